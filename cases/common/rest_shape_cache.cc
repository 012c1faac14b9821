#include "cases/common/rest_shape_cache.h"

#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"
#include "cases/common/scene.h"
#include "cases/common/summary.h"
#include "cellmech/version.h"
#include "continuum/mpi_environment.h"
#include "particles/builders/cell_patch.h"
#include "particles/core/parameter_error.h"
#include "particles/core/units.h"

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <fcntl.h>
#include <mpi.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace cellmech
{
  namespace
  {
    /// 64-bit FNV-1a: a stable hash (std::hash may differ between libraries and versions, and
    /// the key names files that outlive the program).
    std::uint64_t
    fnv1a(const std::string &text)
    {
      std::uint64_t hash = 14695981039346656037ull;
      for (const unsigned char c : text)
        {
          hash ^= c;
          hash *= 1099511628211ull;
        }
      return hash;
    }

    /// An exclusive lock on a file while it lives (flock: released when the process ends, so a
    /// killed run leaves no stale lock).
    class FileLock
    {
    public:
      explicit FileLock(const std::filesystem::path &path)
          : descriptor(::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644))
      {
        if (descriptor < 0 || ::flock(descriptor, LOCK_EX) != 0)
          throw RunFailure("Coupling/Rest shape cache: cannot lock " + path.string() + ": " +
                           std::strerror(errno));
      }
      ~FileLock()
      {
        ::flock(descriptor, LOCK_UN);
        ::close(descriptor);
      }
      FileLock(const FileLock &) = delete;
      FileLock &
      operator=(const FileLock &) = delete;

    private:
      int descriptor;
    };

    /// The command that makes the same relaxation by hand.
    std::string
    relaxation_command(const Scene &scene)
    {
      std::string command = "cellmech run " + scene.file().string();
      for (const ParameterOverride &o : scene.parameter_overrides())
        command += " --set '" + join_parameter_path(o.path) + "=" + o.value + "'";
      return command;
    }

    /// Run the particles-only relaxation of `scene` into `folder` (resuming its checkpoint when
    /// an earlier making was interrupted) and write its summary.json.
    void
    make_rest_shape(const Scene                 &scene,
                    dealii::ParameterHandler    &prm,
                    Experiment                  &relaxation,
                    const particles::Units      &units,
                    const std::filesystem::path &folder,
                    const unsigned int           threads,
                    const bool                   quiet)
    {
      const auto start = std::chrono::steady_clock::now();
      std::filesystem::create_directories(folder);
      ResultSink         results(folder);
      CheckpointSettings settings;
      settings.parse_parameters(prm);
      const bool resume = std::filesystem::exists(folder / "checkpoint" / "manifest");
      const std::unique_ptr<RunCheckpoint> checkpoint =
          continuum::launched_by_mpi()
              ? std::make_unique<RunCheckpoint>(results)
              : std::make_unique<RunCheckpoint>(
                    folder, settings, physics_parameters(prm), resume, results);
      dealii::TimerOutput timer(
          std::cout, dealii::TimerOutput::never, dealii::TimerOutput::wall_times);
      Progress   progress(quiet);
      RunContext context{threads, quiet, timer, progress, results, checkpoint.get(), &scene};
      try
        {
          relaxation.run(context);
        }
      catch (const RunInterrupted &interrupted)
        {
          // The making keeps its own checkpoint: the run's --resume continues it there.
          throw RunInterrupted(interrupted.signal,
                               interrupted.step,
                               "making the rest shape; its checkpoint: " +
                                   (folder / "checkpoint").string());
        }
      catch (const particles::ParameterError &error)
        {
          throw RunFailure(
              "Coupling/Rest shape: auto: the particles-only relaxation failed: " + error.path() +
              ": " + error.reason() + " (its files: " + folder.string() + ")");
        }
      catch (const RunFailure &failure)
        {
          throw RunFailure(std::string("Coupling/Rest shape: auto: the particles-only relaxation "
                                       "failed: ") +
                           failure.what() + " (its files: " + folder.string() + ")");
        }
      const RunSummary summary =
          describe_run(dealii::Utilities::trim(prm.get("Case")), prm, units, threads, timer, start);
      write_summary(folder / "summary.json", summary, results);
      write_file_atomically(folder / "command.txt", relaxation_command(scene) + "\n");
      checkpoint->finish();
    }
  } // namespace


  void
  RestShapeRecipe::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Coupling");
    prm.declare_entry("Rest shape vertices",
                      "0",
                      dealii::Patterns::Integer(0),
                      "[count] Rest shape = auto: the membrane vertices of the particles-only "
                      "cell whose relaxation gives the rest shape (0: Cell/Membrane vertices). "
                      "The particles-only reference at the patch's resolution under the tip "
                      "(edge 0.35 on radius 8) has about 7700.");
    prm.declare_entry("Rest shape steps",
                      "10000",
                      dealii::Patterns::Integer(1),
                      "[steps] Rest shape = auto: the length of that relaxation, without thermal "
                      "noise or binding kinetics (with friction 1 the default cell's height is "
                      "flat within 0.01 from step 8000).");
    prm.declare_entry("Rest shape friction",
                      "1",
                      dealii::Patterns::Double(0),
                      "[mass/time] Rest shape = auto: its Relaxation/Friction (the default 10 "
                      "overdamps the cell's slow shape mode, cases/indentation/README.md).");
    prm.declare_entry("Rest shape cache",
                      "results/rest_shapes",
                      dealii::Patterns::Anything(),
                      "[folder] Rest shape = auto: where the rest shapes are kept, one folder a "
                      "cell (a hash of the program's version and the parameters that shape it: "
                      "its relaxed_state.h5, summary.json and the command that makes it); "
                      "relative to the working directory. Remove a folder to make it again.");
    prm.declare_entry("Relaxation steps in rest shape",
                      "0",
                      dealii::Patterns::Integer(0),
                      "[steps] With a rest shape (auto or a file): the coupled run's relaxation, "
                      "Min steps = Max steps, in place of the scene's Relaxation/Min steps and "
                      "Max steps. The cell starts relaxed: only its patch thermalises and the "
                      "ball settles (its Prony times are ~0.1, 200 steps). 0: the scene's "
                      "Relaxation, as the particles-only run.");
    prm.leave_subsection();
  }


  void
  RestShapeRecipe::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("Coupling");
    vertices         = static_cast<unsigned int>(prm.get_integer("Rest shape vertices"));
    steps            = static_cast<unsigned long long>(prm.get_integer("Rest shape steps"));
    friction         = prm.get_double("Rest shape friction");
    cache            = dealii::Utilities::trim(prm.get("Rest shape cache"));
    relaxation_steps = static_cast<unsigned int>(prm.get_integer("Relaxation steps in rest shape"));
    prm.leave_subsection();
    if (cache.empty())
      throw InputError("Coupling/Rest shape cache: must name a folder");
  }


  std::vector<ParameterOverride>
  RestShapeRecipe::relaxation_overrides() const
  {
    const auto set = [](const std::string &path, const std::string &value) {
      return ParameterOverride::parse(path + "=" + value);
    };
    std::ostringstream friction_text;
    friction_text << std::setprecision(17) << friction;
    std::vector<ParameterOverride> overrides{
        set("Model", "particles"),
        set("Pair DPD/Thermal noise", "false"),
        set("Cytoskeleton/ACP kinetics/Enabled", "false"),
        set("Cytoskeleton/Link kinetics/Enabled", "false"),
        // Without noise and kinetics the seed changes nothing: one shape for every seed.
        set("Integrator/Seed", "1"),
        set("Relaxation/Friction", friction_text.str()),
        set("Relaxation/Only", "true"),
        set("Coupling/Rest shape", "sphere")};
    for (const std::string &entry : relaxation_length_entries)
      overrides.push_back(set(entry, std::to_string(steps)));
    if (vertices > 0)
      overrides.push_back(set("Cell/Membrane vertices", std::to_string(vertices)));
    return overrides;
  }


  std::string
  rest_shape_key(const dealii::ParameterHandler &relaxation_prm,
                 const std::vector<std::string> &after_relaxation)
  {
    std::vector<std::string> unused = {
        "Output/", "Units/", "Coupling/", "Continuum/", "Continuum model/"};
    for (const std::string &entry : after_relaxation)
      unused.push_back(!entry.empty() && entry.back() == '/' ? entry : entry + " =");
    std::string        shaping = std::string(version_string) + "\n" + git_hash + "\n";
    std::istringstream lines(physics_parameters(relaxation_prm));
    std::string        line;
    while (std::getline(lines, line))
      {
        bool used = true;
        for (const std::string &prefix : unused)
          used = used && line.rfind(prefix, 0) != 0;
        if (used)
          shaping += line + "\n";
      }
    std::ostringstream key;
    key << std::hex << std::setw(16) << std::setfill('0') << fnv1a(shaping);
    return key.str();
  }


  RestShape
  ensure_rest_shape(const Scene           &scene,
                    const RestShapeRecipe &recipe,
                    const unsigned int     threads,
                    const bool             quiet)
  {
    std::vector<ParameterOverride> overrides = scene.parameter_overrides();
    for (ParameterOverride &o : recipe.relaxation_overrides())
      overrides.push_back(std::move(o));
    const Scene                 relaxation_scene(scene.file(), overrides);
    dealii::ParameterHandler    prm;
    std::string                 case_name;
    particles::Units            units;
    std::unique_ptr<Experiment> relaxation;
    try
      {
        relaxation = read_checked_scene(relaxation_scene, prm, case_name, &units);
      }
    catch (const InputError &error)
      {
        throw InputError(std::string("Coupling/Rest shape: auto: the scene's particles-only "
                                     "relaxation is refused: ") +
                         error.what());
      }

    RestShape shape;
    shape.key                          = rest_shape_key(prm, recipe.entries_after_relaxation);
    const std::filesystem::path folder = recipe.cache / shape.key;
    shape.state                        = folder / "relaxed_state.h5";
    const bool mpi                     = continuum::launched_by_mpi();
    if (mpi)
      continuum::ensure_mpi_initialized();
    if (writes_output() && !std::filesystem::exists(shape.state))
      {
        std::error_code error;
        std::filesystem::create_directories(recipe.cache, error);
        if (error)
          throw RunFailure("Coupling/Rest shape cache: cannot create " + recipe.cache.string() +
                           ": " + error.message());
        // Runs of one cell started together (a sweep's jobs) make it once: the others wait
        // here and then find it.
        const FileLock lock(recipe.cache / (shape.key + ".lock"));
        if (!std::filesystem::exists(shape.state))
          {
            const std::filesystem::path partial = recipe.cache / (shape.key + ".partial");
            if (!quiet)
              std::cout << "rest shape (Coupling/Rest shape = auto): relaxing the particles-only "
                           "cell for "
                        << recipe.steps << " steps into " << folder.string() << std::endl;
            const auto start = std::chrono::steady_clock::now();
            make_rest_shape(relaxation_scene, prm, *relaxation, units, partial, threads, quiet);
            std::filesystem::remove_all(folder);
            std::filesystem::rename(partial, folder);
            shape.made = true;
            shape.seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          }
      }
    if (mpi)
      MPI_Barrier(MPI_COMM_WORLD);
    return shape;
  }


  RestShapeStart
  start_in_rest_shape(const RunContext               &context,
                      const RestShapeRecipe          &recipe,
                      particles::CellPatchParameters &patch)
  {
    RestShapeStart start;
    if (patch.rest_shape_file == "auto")
      {
        if (!context.scene)
          throw std::logic_error("Coupling/Rest shape = auto needs the run's scene");
        start.made_or_cached =
            ensure_rest_shape(*context.scene, recipe, context.threads, context.quiet);
        patch.rest_shape_file = start.made_or_cached->state.string();
      }
    if (!patch.rest_shape_file.empty() && recipe.relaxation_steps > 0)
      start.relaxation_steps = recipe.relaxation_steps;
    return start;
  }


  void
  report_rest_shape(ResultSink &results, const RestShapeStart &start)
  {
    if (!start.made_or_cached)
      return;
    const RestShape &shape = *start.made_or_cached;
    results.set_result("rest_shape_seconds", shape.seconds);
    results.add_headline("rest shape (Coupling/Rest shape = auto): " + shape.state.string() +
                         (shape.made ? ", made now in " + format_double(std::round(shape.seconds)) +
                                           " s by the particles-only relaxation"
                                     : ", from the cache"));
  }
} // namespace cellmech
