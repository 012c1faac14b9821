#pragma once
// The Experiment interface: a virtual experiment (a "case") declares its parameters, builds its
// scene, drives the loading protocol, and hands named results and time series to the RunContext.
// The `cellmech` program knows experiments only through this interface and the registry below.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
  class TimerOutput;
} // namespace dealii

namespace cellmech::particles
{
  class Units;
}

namespace cellmech
{
  class ResultSink;
  class Progress;
  class Scene;
  class RunCheckpoint;

  /// What a running experiment may use from the program: output folder (already created, writable),
  /// thread count, timers, progress reporting, the result sink (summary.json, CSV, HDF5 files) and
  /// the checkpoints a resumed run continues from (run_checkpoint.h; null: none) and the scene it
  /// was read from (null: none), for a case that derives another run from it.
  struct RunContext
  {
    unsigned int         threads = 1;
    bool                 quiet   = false;
    dealii::TimerOutput &timer;
    Progress            &progress;
    ResultSink          &results;
    RunCheckpoint       *checkpoint = nullptr;
    const Scene         *scene      = nullptr;
  };

  class Experiment
  {
  public:
    virtual ~Experiment() = default;

    /// Declare every parameter of the case, each component in its own subsection (ASPECT style).
    virtual void
    declare_parameters(dealii::ParameterHandler &prm) const = 0;

    /// Read and validate the parameters. Throws InputError (see errors.h) for values that are
    /// individually valid but jointly impossible (e.g. a box smaller than two cutoffs). Nothing may
    /// be written before this returns.
    virtual void
    parse_parameters(dealii::ParameterHandler &prm) = 0;

    /// Run the experiment and report results through context.results.
    virtual void
    run(RunContext &context) = 0;
  };

  /// Experiments register themselves by name (the value of the scene's top-level `Case` parameter).
  class ExperimentRegistry
  {
  public:
    using Factory = std::function<std::unique_ptr<Experiment>()>;

    struct Entry
    {
      std::string description;
      Factory     factory;
    };

    static ExperimentRegistry &
    instance();

    bool
    add(const std::string &name, const std::string &description, Factory factory);

    std::unique_ptr<Experiment>
    create(const std::string &name) const;

    const std::map<std::string, Entry> &
    entries() const
    {
      return registry;
    }

  private:
    std::map<std::string, Entry> registry;
  };

  /// Both passes of reading a scene: the case it names (among the registered ones), created, with
  /// every parameter it declares read into `prm` (file, then overrides, then the pattern checks).
  /// The case's own parse_parameters() is left to the caller. The scene's `Units` are declared
  /// and resolved too (into `units` when given).
  std::unique_ptr<Experiment>
  read_scene(const Scene              &scene,
             dealii::ParameterHandler &prm,
             std::string              &case_name,
             particles::Units         *units = nullptr);

  /// read_scene() and then the case's own parse_parameters(): every check `cellmech run` makes
  /// before it creates the output folder, so nothing is written for a scene this rejects. An
  /// InputError or a particles::ParameterError from parse_parameters() is rethrown as an
  /// InputError naming the scene file.
  std::unique_ptr<Experiment>
  read_checked_scene(const Scene              &scene,
                     dealii::ParameterHandler &prm,
                     std::string              &case_name,
                     particles::Units         *units = nullptr);

  /// The names of the registered cases, sorted.
  std::vector<std::string>
  registered_case_names();
} // namespace cellmech

/// Register an experiment class under a case name; place in the case's .cc file.
#define CELLMECH_REGISTER_EXPERIMENT(classname, name, description)             \
  namespace                                                                    \
  {                                                                            \
    const bool cellmech_registered_##classname =                               \
        ::cellmech::ExperimentRegistry::instance().add(name, description, [] { \
          return std::make_unique<classname>();                                \
        });                                                                    \
  }
