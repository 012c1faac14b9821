#include "cases/common/experiment.h"

#include "cases/common/errors.h"
#include "cases/common/run_checkpoint.h"
#include "cases/common/scene.h"
#include "cases/common/scene_units.h"
#include "particles/core/parameter_error.h"

#include <deal.II/base/parameter_handler.h>

#include <stdexcept>

namespace cellmech
{
  ExperimentRegistry &
  ExperimentRegistry::instance()
  {
    // A function-local static is constructed on first use, so registrations from static
    // initializers in other translation units never see an unconstructed registry.
    static ExperimentRegistry registry;
    return registry;
  }


  bool
  ExperimentRegistry::add(const std::string &name, const std::string &description, Factory factory)
  {
    // Two cases with the same name are a programming error that must not be resolved silently by
    // link order.
    if (!registry.emplace(name, Entry{description, std::move(factory)}).second)
      throw std::logic_error("experiment '" + name + "' is registered twice");
    return true;
  }


  std::unique_ptr<Experiment>
  ExperimentRegistry::create(const std::string &name) const
  {
    const auto entry = registry.find(name);
    if (entry == registry.end())
      throw InputError::at("", 0, "Case", "unknown case '" + name + "'");
    return entry->second.factory();
  }


  std::vector<std::string>
  registered_case_names()
  {
    std::vector<std::string> names;
    for (const auto &entry : ExperimentRegistry::instance().entries())
      names.push_back(entry.first);
    return names;
  }


  std::unique_ptr<Experiment>
  read_scene(const Scene              &scene,
             dealii::ParameterHandler &prm,
             std::string              &case_name,
             particles::Units         *units)
  {
    const std::vector<std::string> cases   = registered_case_names();
    case_name                              = scene.case_name(cases);
    std::unique_ptr<Experiment> experiment = ExperimentRegistry::instance().create(case_name);
    Scene::declare_case_parameter(prm, cases, case_name);
    declare_scene_units(prm);
    CheckpointSettings::declare_parameters(prm);
    experiment->declare_parameters(prm);
    scene.parse(prm);
    const particles::Units resolved = resolve_scene_units(prm, scene);
    if (units)
      *units = resolved;
    return experiment;
  }


  std::unique_ptr<Experiment>
  read_checked_scene(const Scene              &scene,
                     dealii::ParameterHandler &prm,
                     std::string              &case_name,
                     particles::Units         *units)
  {
    std::unique_ptr<Experiment> experiment = read_scene(scene, prm, case_name, units);
    try
      {
        experiment->parse_parameters(prm);
      }
    catch (const InputError &error)
      {
        // The case knows which parameters clash but not which file they came from.
        throw InputError::at(scene.file().string(), 0, "", error.what());
      }
    catch (const particles::ParameterError &error)
      {
        // A value the particle library refuses while the case checks its scene (a pair table,
        // a pipette's geometry): a bad input like any other.
        throw InputError::at(scene.file().string(), 0, error.path(), error.reason());
      }
    return experiment;
  }
} // namespace cellmech
