// The scene-wide Units block as the program reads it (cases/common/scene_units.h): the mapping
// resolved and written back, errors located at the entry, the summary.json object, and the
// results written in simulation units and SI.

#include "cases/common/errors.h"
#include "cases/common/result_sink.h"
#include "cases/common/scene.h"
#include "cases/common/scene_units.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

namespace
{
  namespace fs = std::filesystem;
  using cellmech::ParameterOverride;
  using cellmech::particles::Units;

  fs::path
  scene_file(const std::string &name, const std::string &text)
  {
    const fs::path file = fs::temp_directory_path() /
                          ("cellmech_units_" + std::to_string(::getpid()) + "_" + name + ".prm");
    std::ofstream(file) << text;
    return file;
  }

  /// Both passes' second half for a scene that has only the Units block.
  Units
  resolve(const fs::path &file, const std::vector<ParameterOverride> &overrides = {})
  {
    const cellmech::Scene    scene(file, overrides);
    dealii::ParameterHandler prm;
    cellmech::declare_scene_units(prm);
    scene.parse(prm);
    return cellmech::resolve_scene_units(prm, scene);
  }

  std::string
  error_of(const fs::path &file, const std::vector<ParameterOverride> &overrides = {})
  {
    try
      {
        resolve(file, overrides);
      }
    catch (const cellmech::InputError &error)
      {
        return error.what();
      }
    return "accepted";
  }


  TEST(SceneUnits, ResolvesTheMappingAndWritesItsValuesBack)
  {
    const fs::path file = scene_file("thermal", "subsection Units\n  set Mapping = thermal\nend\n");
    const cellmech::Scene    scene(file, {});
    dealii::ParameterHandler prm;
    cellmech::declare_scene_units(prm);
    scene.parse(prm);
    const Units units = cellmech::resolve_scene_units(prm, scene);
    EXPECT_EQ(units.mapping, Units::Mapping::thermal);
    EXPECT_EQ(units.length_m, Units::thermal().length_m);
    prm.enter_subsection("Units");
    EXPECT_EQ(prm.get_double("Length"), Units::thermal().length_m);
    EXPECT_EQ(prm.get_double("Energy"), 4.1164e-21);
    prm.leave_subsection();
    // The default, and --set over the file.
    EXPECT_EQ(resolve(scene_file("empty", "")).mapping, Units::Mapping::mechanical);
    const Units custom = resolve(file,
                                 {ParameterOverride::parse("Units/Mapping=custom"),
                                  ParameterOverride::parse("Units/Length=2e-6")});
    EXPECT_EQ(custom.mapping, Units::Mapping::custom);
    EXPECT_EQ(custom.length_m, 2e-6);
    EXPECT_EQ(custom.energy_J, 1.15e-18);
    fs::remove(file);
  }


  TEST(SceneUnits, LocatesWhatTheMappingDoesNotAllow)
  {
    const fs::path zero =
        scene_file("zero", "subsection Units\n  set Mapping = custom\n  set Time = 0\nend\n");
    EXPECT_EQ(error_of(zero),
              zero.string() +
                  ":3: Units/Time: must be positive and finite with Mapping = custom, got 0 s");
    EXPECT_EQ(error_of(zero, {ParameterOverride::parse("Units/Time=0")}),
              "--set: Units/Time: must be positive and finite with Mapping = custom, got 0 s");
    // A named mapping with a base unit set, even to the declared default: refused.
    const fs::path conflict = scene_file(
        "conflict", "subsection Units\n  set Mapping = thermal\n  set Length = 1e-6\nend\n");
    EXPECT_EQ(error_of(conflict),
              conflict.string() + ":3: Units/Length: 1e-06 m is not what Mapping = thermal derives "
                                  "(5.982874109380511e-08 m); the three base units are read "
                                  "only with Mapping = custom");
    fs::remove(zero);
    fs::remove(conflict);
  }


  TEST(SceneUnits, SummaryObjectAndLine)
  {
    const auto json = cellmech::units_to_json(Units::thermal()).to_string();
    EXPECT_NE(json.find("\"mapping\": \"thermal\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"length_m\": 5.982874109380511e-08"), std::string::npos) << json;
    EXPECT_NE(json.find("\"energy_J\": 4.1164e-21"), std::string::npos) << json;
    EXPECT_NE(json.find("\"pressure_Pa\": 19.22"), std::string::npos) << json;
    EXPECT_LT(json.find("\"mapping\""), json.find("\"length_m\""));
    EXPECT_EQ(cellmech::describe_units(Units::mechanical())
                  .rfind("units: mechanical mapping, 1 "
                         "length = 1e-06 m, 1 energy = "
                         "1.15e-18 J, 1 time = 3.333e-05 s",
                         0),
              0u);
  }


  TEST(SceneUnits, ResultsInSimulationUnitsAndSi)
  {
    const fs::path folder =
        fs::temp_directory_path() / ("cellmech_units_sink_" + std::to_string(::getpid()));
    fs::create_directories(folder);
    cellmech::ResultSink results(folder);
    const Units          thermal = Units::thermal();
    cellmech::set_sim_result(results, thermal, "young_modulus", 1000, "kPa");
    cellmech::set_si_result(results, thermal, "max_force", 2.0, "nN");
    const auto &n = results.numeric_results();
    EXPECT_EQ(n.at("young_modulus_sim"), 1000);
    EXPECT_DOUBLE_EQ(n.at("young_modulus_kPa"), thermal.pressure_kPa(1000));
    EXPECT_NEAR(n.at("young_modulus_kPa"), 19.2215, 1e-4);
    EXPECT_EQ(n.at("max_force_nN"), 2.0);
    EXPECT_DOUBLE_EQ(n.at("max_force_sim"), 2.0 / thermal.force_nN(1.0));
    EXPECT_THROW(cellmech::set_sim_result(results, thermal, "x", 1, "parsec"),
                 std::invalid_argument);
    fs::remove_all(folder);
  }
} // namespace
