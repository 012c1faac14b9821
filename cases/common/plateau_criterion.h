#pragma once
// When a relaxation (or an aspiration) has settled: every `Check interval` steps a case-specific
// check compares what it watches (energy and height, aspirated length) with the previous check;
// the phase ends when `Consecutive checks` checks in a row passed after at least `Min steps`, and
// gives up after `Max steps` (the case reports whether the plateau was reached). PlateauWatch is
// the engine plugin that runs the checks and requests the stop.

#include "particles/plugins/engine_plugin.h"

#include <functional>
#include <string>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech
{
  /// Entry names of one criterion: a case with two phases names the second's steps apart
  /// ("Aspiration min steps") in the same subsection.
  struct PlateauEntryNames
  {
    std::string min_steps          = "Min steps";
    std::string max_steps          = "Max steps";
    std::string check_interval     = "Check interval";
    std::string consecutive_checks = "Consecutive checks";
  };

  struct PlateauCriterion
  {
    using Names = PlateauEntryNames;

    unsigned int min_steps          = 2000;
    unsigned int max_steps          = 20000;
    unsigned int check_interval     = 500;
    unsigned int consecutive_checks = 3;

    /// Declares the four entries in the current subsection, with this object's values as
    /// defaults.
    void
    declare_parameters(dealii::ParameterHandler &prm, const Names &names = {}) const;
    /// Reads them from the current subsection `section` (named in errors); throws InputError when
    /// Max steps is below Min steps.
    void
    parse_parameters(dealii::ParameterHandler &prm,
                     const std::string        &section,
                     const Names              &names = {});
  };

  class PlateauWatch : public particles::EnginePlugin
  {
  public:
    /// `check` runs at the end of every check interval (and at Max steps, after a shorter last
    /// interval) and says whether this check passed. With `observables` the engine computes
    /// them on those steps (PluginContext::observables). `ready` (optional) must also hold for
    /// the plateau (e.g. the cell has been assembled). `sample` (optional) runs every
    /// `sample_every` steps of an interval (the means a check compares). `start` (optional)
    /// sees the state at Engine::setup (with its observables when `observables` is set): the
    /// values the first check compares with.
    struct Hooks
    {
      std::function<void(particles::PluginContext &)> start;
      std::function<bool(particles::PluginContext &)> check;
      bool                                            observables = false;
      std::function<bool()>                           ready;
      std::function<void(particles::PluginContext &)> sample;
      unsigned int                                    sample_every = 0;
    };

    PlateauWatch(const PlateauCriterion &criterion, Hooks hooks);

    std::string
    name() const override
    {
      return "plateau";
    }
    const char *
    timer_section() const override
    {
      return "sampling";
    }
    void
    setup(particles::PluginContext &context) override;
    bool
    wants_observables(std::uint64_t step) const override;
    void
    end_of_step(particles::PluginContext &context) override;
    std::optional<std::string>
    stop_request() const override;
    /// The counters (a checkpoint inside the phase); what the hooks compare is the case's.
    void
    write_state(particles::io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const particles::io::Hdf5File &file, const std::string &group) override;

    bool
    reached() const
    {
      return plateau;
    }
    /// Steps since the watch was attached.
    unsigned long long
    steps() const
    {
      return steps_done;
    }

  private:
    bool
    check_due(unsigned long long step) const;

    PlateauCriterion   criterion;
    Hooks              hooks;
    bool               started     = false;
    unsigned long long steps_done  = 0;
    unsigned int       in_interval = 0;
    unsigned int       passed      = 0;
    bool               plateau     = false;
  };
} // namespace cellmech
