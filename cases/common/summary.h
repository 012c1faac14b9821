#pragma once
// summary.json: the one file that says what a run was and what it found. Written by the program,
// last, and only after the experiment returned successfully.

#include "cases/common/json.h"

#include <chrono>
#include <filesystem>
#include <map>
#include <string>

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

  struct RunSummary
  {
    std::string  case_name;
    std::string  version;
    std::string  git_hash;
    JsonValue    scene; ///< all resolved parameters, nested by subsection
    JsonValue    units; ///< the unit mapping in SI (scene_units.h); null: not written
    double       wall_seconds = 0;
    unsigned int threads      = 1;
    std::string  simd_target;             ///< instruction set of the particle kernels
    std::map<std::string, double> timers; ///< TimerOutput section -> wall seconds
    /// What the run built of the finite-element side: meshes (make_grid calls) and whether MPI
    /// was started. A scene without a continuum must show 0 and false.
    std::size_t finite_element_meshes = 0;
    bool        mpi_initialized       = false;
  };

  /// The summary of a run of `case_name` with the resolved parameters `prm` and `units` on
  /// `threads` threads, begun at `start` and timed by `timer`: this program's version, the
  /// instruction set, what it built of the finite-element side, the wall time until now.
  RunSummary
  describe_run(const std::string                           &case_name,
               const dealii::ParameterHandler              &prm,
               const particles::Units                      &units,
               unsigned int                                 threads,
               const dealii::TimerOutput                   &timer,
               const std::chrono::steady_clock::time_point &start);

  /// {"case", "version", "git_hash", "scene", "units" (when set), "wall_seconds", "steps",
  /// "threads", "simd_target", "n_particles", "finite_element_meshes", "mpi_initialized",
  /// "timers", "results"}; steps, particle count and results come from the sink.
  JsonValue
  make_summary(const RunSummary &run, const ResultSink &results);

  /// Write make_summary(run, results) to `path` atomically (temporary file, then rename).
  void
  write_summary(const std::filesystem::path &path,
                const RunSummary            &run,
                const ResultSink            &results);
} // namespace cellmech
