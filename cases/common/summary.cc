#include "cases/common/summary.h"

#include "cases/common/result_sink.h"
#include "cases/common/scene.h"
#include "cases/common/scene_units.h"
#include "cellmech/version.h"
#include "continuum/mpi_environment.h"
#include "particles/core/simd_target.h"

#include <deal.II/base/timer.h>

namespace cellmech
{
  RunSummary
  describe_run(const std::string                           &case_name,
               const dealii::ParameterHandler              &prm,
               const particles::Units                      &units,
               const unsigned int                           threads,
               const dealii::TimerOutput                   &timer,
               const std::chrono::steady_clock::time_point &start)
  {
    RunSummary summary;
    summary.case_name             = case_name;
    summary.version               = version_string;
    summary.git_hash              = git_hash;
    summary.scene                 = parameters_to_json(prm);
    summary.units                 = units_to_json(units);
    summary.threads               = threads;
    summary.simd_target           = particles::simd_target();
    summary.timers                = timer.get_summary_data(dealii::TimerOutput::total_wall_time);
    summary.finite_element_meshes = continuum::meshes_built();
    summary.mpi_initialized       = continuum::mpi_initialized();
    summary.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
  }


  JsonValue
  make_summary(const RunSummary &run, const ResultSink &results)
  {
    JsonValue summary   = JsonValue::object();
    summary["case"]     = JsonValue::string(run.case_name);
    summary["version"]  = JsonValue::string(run.version);
    summary["git_hash"] = JsonValue::string(run.git_hash);
    summary["scene"]    = run.scene;
    if (run.units.kind() != JsonValue::Kind::null)
      summary["units"] = run.units;
    summary["wall_seconds"] = JsonValue::number(run.wall_seconds);
    summary["steps"]        = JsonValue::integer(static_cast<long long>(results.steps()));
    summary["threads"]      = JsonValue::integer(run.threads);
    summary["simd_target"]  = JsonValue::string(run.simd_target);
    summary["n_particles"]  = JsonValue::integer(static_cast<long long>(results.particle_count()));
    summary["finite_element_meshes"] =
        JsonValue::integer(static_cast<long long>(run.finite_element_meshes));
    summary["mpi_initialized"] = JsonValue::boolean(run.mpi_initialized);
    summary["stop_reason"] =
        results.stop_reason().empty() ? JsonValue() : JsonValue::string(results.stop_reason());

    JsonValue &timers = summary["timers"] = JsonValue::object();
    for (const auto &[section, seconds] : run.timers)
      timers[section] = JsonValue::number(seconds);

    // Numeric and text results share one namespace (ResultSink keeps them disjoint); sorted by
    // name so that two summaries diff cleanly.
    std::map<std::string, JsonValue> sorted_results;
    for (const auto &[name, value] : results.numeric_results())
      sorted_results[name] = JsonValue::number(value);
    for (const auto &[name, value] : results.text_results())
      sorted_results[name] = JsonValue::string(value);
    JsonValue &result_object = summary["results"] = JsonValue::object();
    for (auto &[name, value] : sorted_results)
      result_object[name] = std::move(value);

    return summary;
  }


  void
  write_summary(const std::filesystem::path &path, const RunSummary &run, const ResultSink &results)
  {
    write_file_atomically(path, make_summary(run, results).to_string() + "\n");
  }
} // namespace cellmech
