// JsonValue and summary.json: the result-file contract later issues and users rely on.

#include "cases/common/json.h"
#include "cases/common/result_sink.h"
#include "cases/common/summary.h"

#include <gtest/gtest.h>

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <cmath>
#include <fstream>
#include <unistd.h>

namespace
{
  namespace fs = std::filesystem;
  using cellmech::JsonValue;

  TEST(JsonValue, WritesNestedObjectsInInsertionOrder)
  {
    JsonValue root  = JsonValue::object();
    root["zeta"]    = JsonValue::integer(3);
    root["alpha"]   = JsonValue::boolean(true);
    JsonValue &list = root["list"] = JsonValue::array();
    list.push_back(JsonValue::number(0.5));
    list.push_back(JsonValue());
    root["empty"] = JsonValue::object();
    EXPECT_EQ(root.to_string(),
              "{\n"
              "  \"zeta\": 3,\n"
              "  \"alpha\": true,\n"
              "  \"list\": [\n"
              "    0.5,\n"
              "    null\n"
              "  ],\n"
              "  \"empty\": {}\n"
              "}");
  }


  TEST(JsonValue, EscapesStringsAndKeepsNumbersFloating)
  {
    EXPECT_EQ(JsonValue::string("a \"quoted\"\\path\n\t").to_string(),
              "\"a \\\"quoted\\\"\\\\path\\n\\t\"");
    EXPECT_EQ(JsonValue::string(std::string(1, '\x01')).to_string(), "\"\\u0001\"");
    EXPECT_EQ(JsonValue::number(2).to_string(), "2.0");
    EXPECT_EQ(JsonValue::number(1e-300).to_string(), "1e-300");
    EXPECT_EQ(JsonValue::number(std::nan("")).to_string(), "null");
    EXPECT_EQ(JsonValue::number(HUGE_VAL).to_string(), "null");
  }


  TEST(JsonValue, RejectsMisuse)
  {
    JsonValue number = JsonValue::number(1);
    EXPECT_THROW(number["key"], std::logic_error);
    EXPECT_THROW(number.push_back(JsonValue()), std::logic_error);
    JsonValue object = JsonValue::object();
    object["a"]      = JsonValue::integer(1);
    object["a"]      = JsonValue::integer(2);
    ASSERT_NE(object.find("a"), nullptr);
    EXPECT_EQ(object.find("a")->to_string(), "2");
    EXPECT_EQ(object.find("b"), nullptr);
  }


  TEST(Summary, HoldsEveryKeyOfTheContract)
  {
    const fs::path folder =
        fs::temp_directory_path() / ("cellmech_summary_" + std::to_string(::getpid()));
    fs::remove_all(folder);
    fs::create_directories(folder);

    cellmech::ResultSink results(folder);
    results.set_steps(1200);
    results.set_particle_count(4096);
    results.set_stop_reason("membrane rupture: membrane ruptured: bond 3-4");
    results.set_result("young_modulus_kPa", 1.25);
    results.set_result("fit", "converged");
    results.set_result("bad_fit_kPa", std::nan(""));

    cellmech::RunSummary run;
    run.case_name                = "indentation";
    run.version                  = "0.1.0";
    run.git_hash                 = "abc123";
    run.scene                    = JsonValue::object();
    run.scene["Case"]            = JsonValue::string("indentation");
    run.scene["Probe"]           = JsonValue::object();
    run.scene["Probe"]["Radius"] = JsonValue::number(2.5);
    run.wall_seconds             = 12.5;
    run.threads                  = 2;
    run.simd_target              = "avx2";
    run.timers["forces"]         = 8.0;
    run.timers["neighbours"]     = 3.5;

    const fs::path path = folder / "summary.json";
    cellmech::write_summary(path, run, results);
    EXPECT_FALSE(fs::exists(folder / "summary.json.tmp"));

    // Read it back with an independent JSON parser.
    boost::property_tree::ptree summary;
    std::ifstream               in(path);
    boost::property_tree::read_json(in, summary);
    EXPECT_EQ(summary.get<std::string>("case"), "indentation");
    EXPECT_EQ(summary.get<std::string>("version"), "0.1.0");
    EXPECT_EQ(summary.get<std::string>("git_hash"), "abc123");
    EXPECT_EQ(summary.get<double>("scene.Probe.Radius"), 2.5);
    EXPECT_EQ(summary.get<double>("wall_seconds"), 12.5);
    EXPECT_EQ(summary.get<unsigned long long>("steps"), 1200u);
    EXPECT_EQ(summary.get<unsigned int>("threads"), 2u);
    EXPECT_EQ(summary.get<std::string>("simd_target"), "avx2");
    EXPECT_EQ(summary.get<unsigned long long>("n_particles"), 4096u);
    EXPECT_EQ(summary.get<unsigned long long>("finite_element_meshes"), 0u);
    EXPECT_EQ(summary.get<std::string>("mpi_initialized"), "false");
    EXPECT_EQ(summary.get<std::string>("stop_reason"),
              "membrane rupture: membrane ruptured: bond 3-4");
    EXPECT_EQ(summary.get<double>("timers.forces"), 8.0);
    EXPECT_EQ(summary.get<double>("results.young_modulus_kPa"), 1.25);
    EXPECT_EQ(summary.get<std::string>("results.fit"), "converged");
    EXPECT_EQ(summary.get<std::string>("results.bad_fit_kPa"), "null");

    // Top-level keys in the documented order.
    std::vector<std::string> keys;
    for (const auto &[key, value] : summary)
      keys.push_back(key);
    const std::vector<std::string> expected = {"case",
                                               "version",
                                               "git_hash",
                                               "scene",
                                               "wall_seconds",
                                               "steps",
                                               "threads",
                                               "simd_target",
                                               "n_particles",
                                               "finite_element_meshes",
                                               "mpi_initialized",
                                               "stop_reason",
                                               "timers",
                                               "results"};
    EXPECT_EQ(keys, expected);
    fs::remove_all(folder);
  }
} // namespace
