#include "cases/common/plateau_criterion.h"

#include "cases/common/errors.h"

#include <deal.II/base/parameter_handler.h>

#include <stdexcept>

namespace cellmech
{
  void
  PlateauCriterion::declare_parameters(dealii::ParameterHandler &prm, const Names &names) const
  {
    using dealii::Patterns::Integer;
    prm.declare_entry(
        names.min_steps, std::to_string(min_steps), Integer(0), "[steps] Run at least this long.");
    prm.declare_entry(names.max_steps,
                      std::to_string(max_steps),
                      Integer(0),
                      "[steps] Give up waiting for the plateau after this many steps (reported).");
    prm.declare_entry(names.check_interval,
                      std::to_string(check_interval),
                      Integer(1),
                      "[steps] Steps between two plateau checks.");
    prm.declare_entry(names.consecutive_checks,
                      std::to_string(consecutive_checks),
                      Integer(1),
                      "[count] The plateau holds when this many checks in a row pass.");
  }

  void
  PlateauCriterion::parse_parameters(dealii::ParameterHandler &prm,
                                     const std::string        &section,
                                     const Names              &names)
  {
    min_steps          = prm.get_integer(names.min_steps);
    max_steps          = prm.get_integer(names.max_steps);
    check_interval     = prm.get_integer(names.check_interval);
    consecutive_checks = prm.get_integer(names.consecutive_checks);
    if (max_steps < min_steps)
      throw InputError(section + "/" + names.max_steps + ": must be at least " + section + "/" +
                       names.min_steps);
  }

  PlateauWatch::PlateauWatch(const PlateauCriterion &criterion, Hooks hooks)
      : criterion(criterion)
      , hooks(std::move(hooks))
  {
  }

  bool
  PlateauWatch::check_due(const unsigned long long step) const
  {
    return step % criterion.check_interval == 0 || step == criterion.max_steps;
  }

  void
  PlateauWatch::setup(particles::PluginContext &context)
  {
    started = true;
    if (hooks.start)
      hooks.start(context);
  }

  bool
  PlateauWatch::wants_observables(std::uint64_t) const
  {
    return hooks.observables && (!started || check_due(steps_done + 1));
  }

  void
  PlateauWatch::end_of_step(particles::PluginContext &context)
  {
    ++steps_done;
    ++in_interval;
    // A step at which an earlier plugin stopped the run (a broken membrane) is not checked.
    if (context.stopping || plateau)
      return;
    if (hooks.sample && hooks.sample_every > 0 && in_interval % hooks.sample_every == 0)
      hooks.sample(context);
    if (!check_due(steps_done))
      return;
    in_interval = 0;
    passed      = hooks.check(context) ? passed + 1 : 0;
    plateau     = passed >= criterion.consecutive_checks && steps_done >= criterion.min_steps &&
              (!hooks.ready || hooks.ready());
  }

  void
  PlateauWatch::write_state(particles::io::Hdf5File &file, const std::string &group) const
  {
    file.write(group + "counters",
               std::vector<std::uint64_t>{started, steps_done, in_interval, passed, plateau});
  }

  void
  PlateauWatch::read_state(const particles::io::Hdf5File &file, const std::string &group)
  {
    const auto c = file.read<std::uint64_t>(group + "counters");
    if (c.size() != 5)
      throw std::runtime_error(file.path().string() + ": " + group + "counters: 5 expected");
    started     = c[0] != 0;
    steps_done  = c[1];
    in_interval = static_cast<unsigned int>(c[2]);
    passed      = static_cast<unsigned int>(c[3]);
    plateau     = c[4] != 0;
  }

  std::optional<std::string>
  PlateauWatch::stop_request() const
  {
    if (plateau)
      return "plateau reached after " + std::to_string(steps_done) + " steps";
    return std::nullopt;
  }
} // namespace cellmech
