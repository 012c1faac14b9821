#pragma once
// The scene-wide `Units` section (particles/core/units.h): every case has it, the program reads
// it once per scene (errors located at the offending entry), writes it into summary.json, and the
// cases report each dimensional result twice through it: in simulation units ("<name>_sim", the
// same under every mapping) and in SI ("<name>_<unit>", which depends on the mapping).

#include "cases/common/json.h"
#include "particles/core/units.h"

#include <string>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech
{
  class ResultSink;
  class Scene;

  /// Declares `Units` (Mapping, Length, Energy, Time).
  void
  declare_scene_units(dealii::ParameterHandler &prm);

  /// The units of a parsed scene. Writes the three values the mapping derives back into `prm`
  /// (a listing of the scene and summary.json's scene show the values in use). Throws InputError
  /// "<file>:<line>: Units/<entry>: <reason>" for a value the mapping does not allow.
  particles::Units
  resolve_scene_units(dealii::ParameterHandler &prm, const Scene &scene);

  /// summary.json "units": the mapping's name, the three base units and the derived force,
  /// pressure and frequency units, all in SI.
  JsonValue
  units_to_json(const particles::Units &units);

  /// One line for the end of a run: the mapping and what one unit of each base quantity is.
  std::string
  describe_units(const particles::Units &units);

  /// A result computed in simulation units: "<name>_sim" = sim_value and "<name>_<si_unit>" its
  /// SI value (si_unit as Units::si_per_unit names it).
  void
  set_sim_result(ResultSink             &results,
                 const particles::Units &units,
                 const std::string      &name,
                 double                  sim_value,
                 const std::string      &si_unit);

  /// A result computed in SI (the continuum cases, whose inputs are SI): "<name>_<si_unit>" =
  /// si_value and "<name>_sim" what it is in simulation units under the scene's mapping.
  void
  set_si_result(ResultSink             &results,
                const particles::Units &units,
                const std::string      &name,
                double                  si_value,
                const std::string      &si_unit);
} // namespace cellmech
