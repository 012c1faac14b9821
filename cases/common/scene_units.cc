#include "cases/common/scene_units.h"

#include "cases/common/errors.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene.h"
#include "particles/core/parameter_error.h"

#include <deal.II/base/parameter_handler.h>

#include <sstream>
#include <string>

namespace cellmech
{
  void
  declare_scene_units(dealii::ParameterHandler &prm)
  {
    particles::Units::declare_parameters(prm);
  }


  particles::Units
  resolve_scene_units(dealii::ParameterHandler &prm, const Scene &scene)
  {
    particles::Units units;
    // An entry counts as set when a --set or a line of the file names it; a JSON scene has no
    // line index, so there a value other than the declared default counts as set.
    const ParameterCatalog catalog(prm);
    const auto             is_set = [&](const std::string &name) {
      if (const auto known = scene.sets({"Units", name}))
        return *known;
      const ParameterInfo *info = catalog.find({"Units", name});
      return info != nullptr && std::stod(info->value) != std::stod(info->default_value);
    };
    try
      {
        units.parse_parameters(prm, is_set);
      }
    catch (const particles::ParameterError &error)
      {
        // "Units/Length" -> {"Units", "Length"}
        const std::string &path  = error.path();
        const auto         slash = path.find('/');
        const auto [file, line]  = scene.origin_of({path.substr(0, slash), path.substr(slash + 1)});
        throw InputError::at(file, line, path, error.reason());
      }
    units.write_parameters(prm);
    return units;
  }


  JsonValue
  units_to_json(const particles::Units &units)
  {
    JsonValue json          = JsonValue::object();
    json["mapping"]         = JsonValue::string(units.mapping_name());
    json["length_m"]        = JsonValue::number(units.length_m);
    json["energy_J"]        = JsonValue::number(units.energy_J);
    json["time_s"]          = JsonValue::number(units.time_s);
    json["force_N"]         = JsonValue::number(units.si_per_unit("N"));
    json["pressure_Pa"]     = JsonValue::number(units.si_per_unit("Pa"));
    json["tension_N_per_m"] = JsonValue::number(units.si_per_unit("N_per_m"));
    json["frequency_Hz"]    = JsonValue::number(units.si_per_unit("Hz"));
    return json;
  }


  std::string
  describe_units(const particles::Units &units)
  {
    std::ostringstream line;
    line.precision(4);
    line << "units: " << units.mapping_name() << " mapping, 1 length = " << units.length_m
         << " m, 1 energy = " << units.energy_J << " J, 1 time = " << units.time_s << " s (force "
         << units.si_per_unit("N") << " N, pressure " << units.si_per_unit("Pa")
         << " Pa); *_sim results do not depend on it";
    return line.str();
  }


  void
  set_sim_result(ResultSink             &results,
                 const particles::Units &units,
                 const std::string      &name,
                 const double            sim_value,
                 const std::string      &si_unit)
  {
    results.set_result(name + "_sim", sim_value);
    results.set_result(name + "_" + si_unit, sim_value * units.si_per_unit(si_unit));
  }


  void
  set_si_result(ResultSink             &results,
                const particles::Units &units,
                const std::string      &name,
                const double            si_value,
                const std::string      &si_unit)
  {
    results.set_result(name + "_" + si_unit, si_value);
    results.set_result(name + "_sim", si_value / units.si_per_unit(si_unit));
  }
} // namespace cellmech
