#include "cases/common/cli.h"

#include "cases/common/calibration.h"
#include "cases/common/command_line_options.h"
#include "cases/common/errors.h"
#include "cases/common/experiment.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"
#include "cases/common/scene.h"
#include "cases/common/scene_units.h"
#include "cases/common/study.h"
#include "cases/common/summary.h"
#include "cases/common/sweep.h"
#include "cellmech/version.h"
#include "continuum/mpi_environment.h"
#include "continuum/solve_failure.h"
#include "particles/core/instability_error.h"
#include "particles/core/parameter_error.h"
#include "particles/core/simd_target.h"
#include "particles/io/hdf5_file.h"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/logstream.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <omp.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace cellmech
{
  namespace
  {
    const char *const usage_text =
        R"(Usage:
  cellmech run SCENE.prm [--set 'Section/Subsection/Name=value']... [--output DIR]
                         [--resume DIR] [--threads N] [--quiet]
      Run the virtual experiment the scene names in its top-level `Case` parameter. Results go
      to DIR (default results/<case>/): summary.json, CSV time series, and whatever the case
      writes besides. Scene files may also be JSON (SCENE.json). A run keeps checkpoints in
      DIR/checkpoint/ (Output/Checkpoint interval, Output/Checkpoint wall interval); SIGINT or
      SIGTERM ends it after the current step with a checkpoint (exit 130, 143). --resume DIR
      continues the interrupted run in DIR from its newest checkpoint, with the same scene and
      --set options (a changed physics parameter is refused; Output parameters may change).
  cellmech sweep SWEEP_FILE [--jobs N] [--threads N] [--output DIR]
      Run the scene a sweep file names once per combination of its parameter lists, each run in
      DIR/<values>/ (default DIR: results/sweeps/<sweep file name>/), N runs at a time; a re-run
      skips runs that finished and resumes interrupted ones from their checkpoints; a failed run
      is retried once. Results of all runs: DIR/sweep_results.csv (docs/analysis.md).
      Under `mpirun -np R` (or srun) the runs are spread over the R ranks, N at a time per rank;
      rank 0 writes the results (DIR on a file system every node sees).
  cellmech study STUDY_FILE [--jobs N] [--threads N] [--output DIR]
      Run the fidelity variants of a study file (a sweep file with a reference, the observables'
      error definitions and seeds) as `cellmech sweep` does (default DIR: results/studies/<study
      file name>/), then write DIR/pareto.csv (each variant's mean, standard error, error, CPU
      and wall seconds, seeds for a 5 % relative standard error, time to solution, whether it is
      on the Pareto front) and DIR/pareto.png (docs/accuracy.md).
  cellmech calibrate INPUT [--output FILE] [--branches-per-decade X] [--poisson-ratio NU]
                           [--min-relaxation-time T] [--long-term-modulus lowest|fit]
                           [--units SCENE.prm]
      Fit a Prony series to a measured complex shear modulus and write it as a scene fragment
      (subsection Continuum / subsection Material; default FILE: calibrated_bulk.prm) that a
      scene includes with `include FILE`. INPUT: a CSV with columns frequency_Hz, G_storage_Pa,
      G_loss_Pa (SI, converted with the default unit mapping or that of SCENE's Units block), or
      the output folder of a cytoskeleton_rheology run (its moduli.csv). T: the shortest
      relaxation time of the fit [sim], at least 20 coupled windows for a coupled scene.
      --long-term-modulus lowest: G_inf is G' of the lowest frequency (data whose lowest
      frequency is on the equilibrium plateau), the branches fit the rest. docs/bulk.md.
  cellmech params [SCENE.prm]
      List every parameter of the scene's case (of all cases without a scene) with its default,
      allowed values, unit and documentation.
  cellmech --version
      Print the version and the git commit it was built from.
  cellmech help
      Print this text.

Exit codes: 0 success, 1 internal error, 2 bad input, 3 the run failed (an instability, a solve
that does not converge, an output file that cannot be written), 130/143 interrupted by
SIGINT/SIGTERM (resumable with --resume). docs/reliability.md.
)";


    /// One line, whatever the message: newlines and runs of blanks become single spaces, so that
    /// every error is exactly one line on stderr.
    std::string
    one_line(const std::string &text)
    {
      std::string line;
      bool        blank = false;
      for (const char c : text)
        if (c == '\n' || c == '\r' || c == '\t' || c == ' ')
          blank = !line.empty();
        else
          {
            if (blank)
              line += ' ';
            blank = false;
            line += c;
          }
      return line;
    }


    struct RunOptions
    {
      std::filesystem::path                scene;
      std::vector<ParameterOverride>       overrides;
      std::optional<std::filesystem::path> output;
      std::optional<std::filesystem::path> resume;
      std::optional<unsigned int>          threads;
      bool                                 quiet = false;
      std::vector<std::string>             arguments; ///< as given
    };


    /// Accepts both "--option value" and "--option=value".
    RunOptions
    parse_run_options(const std::vector<std::string> &arguments)
    {
      RunOptions options;
      options.arguments = arguments;
      std::optional<std::string> scene;
      OptionReader               reader(arguments);
      while (reader.next())
        {
          const std::string &argument = reader.argument();
          const std::string &name     = reader.name();
          const auto         value    = [&]() { return reader.value(); };

          if (name == "--set")
            options.overrides.push_back(ParameterOverride::parse(value()));
          else if (name == "--output")
            options.output = value();
          else if (name == "--resume")
            options.resume = value();
          else if (name == "--threads")
            options.threads = parse_positive_count("--threads", value());
          else if (name == "--quiet" && !reader.has_inline_value())
            options.quiet = true;
          else if (!argument.empty() && argument[0] == '-')
            throw InputError("run: unknown option '" + argument + "'; try 'cellmech help'");
          else if (scene)
            throw InputError("run: unexpected argument '" + argument +
                             "' (one scene file per run); try 'cellmech help'");
          else
            scene = argument;
        }
      if (!scene)
        throw InputError("run: missing the scene file; try 'cellmech help'");
      if (options.resume && options.output &&
          std::filesystem::weakly_canonical(*options.resume) !=
              std::filesystem::weakly_canonical(*options.output))
        throw InputError("run: --resume " + options.resume->string() + " and --output " +
                         options.output->string() +
                         " name different folders (a resumed run writes where it was "
                         "interrupted)");
      options.scene = *scene;
      return options;
    }


    /// Create the output folder and make sure files can be written there, before any work is
    /// done. A summary.json left by an earlier run is removed, so that a run that fails now cannot
    /// be mistaken for a success.
    void
    prepare_output_folder(const std::filesystem::path &folder)
    {
      const std::string label = folder.string();
      std::error_code   error;
      std::filesystem::create_directories(folder, error);
      if (error)
        throw InputError::at(label, 0, "", "cannot create output folder: " + error.message());
      if (!std::filesystem::is_directory(folder, error))
        throw InputError::at(label, 0, "", "output folder is not a directory");

      const std::filesystem::path probe = folder / ".cellmech-write-check";
      {
        std::ofstream out(probe);
        out << "probe\n";
        out.close();
        if (!out)
          {
            std::filesystem::remove(probe, error);
            throw InputError::at(label, 0, "", "output folder is not writable");
          }
      }
      std::filesystem::remove(probe, error);

      std::filesystem::remove(folder / "summary.json", error);
      if (error)
        throw InputError::at(
            label, 0, "", "cannot remove the summary.json of an earlier run: " + error.message());
    }


    /// A word as the shell reads it back ('...' where needed).
    std::string
    shell_quoted(const std::string &word)
    {
      if (!word.empty() &&
          word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                 "0123456789_-+=/.,:@%") == std::string::npos)
        return word;
      std::string quoted = "'";
      for (const char c : word)
        quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      return quoted + "'";
    }


    /// The command that continues an interrupted run: its own arguments, with --resume DIR in
    /// place of --output and --resume.
    std::string
    resume_command(const RunOptions &options, const std::filesystem::path &output)
    {
      std::string  command = "cellmech run";
      OptionReader reader(options.arguments);
      while (reader.next())
        {
          const std::string &name = reader.name();
          if (name == "--output" || name == "--resume")
            {
              if (!reader.has_inline_value())
                reader.value();
              continue;
            }
          command += " " + shell_quoted(reader.argument());
          if ((name == "--set" || name == "--threads") && !reader.has_inline_value())
            command += " " + shell_quoted(reader.value());
        }
      return command + " --resume " + shell_quoted(output.string());
    }


    int
    run_command(const std::vector<std::string> &arguments)
    {
      const auto       start   = std::chrono::steady_clock::now();
      const RunOptions options = parse_run_options(arguments);
      const Scene      scene(options.scene, options.overrides);

      dealii::ParameterHandler    prm;
      std::string                 case_name;
      particles::Units            units;
      std::unique_ptr<Experiment> experiment = read_checked_scene(scene, prm, case_name, &units);

      const std::filesystem::path output =
          options.resume
              ? *options.resume
              : (options.output ? *options.output : std::filesystem::path("results") / case_name);
      CheckpointSettings checkpoint_settings;
      checkpoint_settings.parse_parameters(prm);
      ResultSink                     results(output);
      std::unique_ptr<RunCheckpoint> checkpoint;
      // A resume reads and compares before anything is written; a new run starts its
      // checkpoint folder once the output folder is there.
      // Under an MPI launcher the ranks would write one checkpoint folder together.
      const bool mpi_launched = continuum::launched_by_mpi();
      if (mpi_launched && options.resume)
        throw InputError("run: --resume continues a run of one process, not one under mpirun");
      if (mpi_launched)
        checkpoint = std::make_unique<RunCheckpoint>(results);
      if (options.resume)
        {
          if (std::filesystem::exists(output / "summary.json") &&
              !std::filesystem::exists(output / "checkpoint" / "manifest"))
            throw InputError::at(output.string(),
                                 0,
                                 "",
                                 "--resume: the run finished already (summary.json, no "
                                 "checkpoint)");
          checkpoint = std::make_unique<RunCheckpoint>(
              output, checkpoint_settings, physics_parameters(prm), true, results);
        }
      prepare_output_folder(output);
      if (!checkpoint)
        checkpoint = std::make_unique<RunCheckpoint>(
            output, checkpoint_settings, physics_parameters(prm), false, results);

      if (options.threads)
        omp_set_num_threads(static_cast<int>(*options.threads));
      const unsigned int threads =
          options.threads ? *options.threads : static_cast<unsigned int>(omp_get_max_threads());

      dealii::TimerOutput timer(
          std::cout, dealii::TimerOutput::never, dealii::TimerOutput::wall_times);
      Progress   progress(options.quiet);
      RunContext context{
          threads, options.quiet, timer, progress, results, checkpoint.get(), &scene};

      install_stop_signal_handlers();
      try
        {
          experiment->run(context);
        }
      catch (const RunInterrupted &interrupted)
        {
          std::cerr << "cellmech: " << interrupted.what() << "; checkpoint in "
                    << (output / "checkpoint").string()
                    << "; continue with: " << resume_command(options, output) << std::endl;
          return 128 + interrupted.signal;
        }
      catch (const particles::ParameterError &error)
        {
          // A value refused only once the run builds its system (filaments that do not fit in
          // the cell): the run failed, with the parameter named.
          throw RunFailure(error.path() + ": " + error.reason());
        }
      catch (const particles::io::Hdf5Error &error)
        {
          // An output or checkpoint file that could not be written (a full disk, the output
          // folder removed) or read: the run failed, with the file named.
          throw RunFailure(error.what());
        }
      catch (const std::filesystem::filesystem_error &error)
        {
          throw RunFailure(error.what());
        }
      catch (const continuum::SolveFailure &failure)
        {
          // A finite-element solve that failed (no convergence, an inverted element).
          throw RunFailure(failure.what());
        }

      const RunSummary summary = describe_run(case_name, prm, units, threads, timer, start);
      // Under mpirun only rank 0 writes and prints (the continuum cases are MPI-parallel).
      if (!writes_output())
        return 0;
      write_summary(output / "summary.json", summary, results);
      checkpoint->finish();

      if (!options.quiet)
        timer.print_summary();
      if (results.headlines().empty())
        for (const auto &[name, value] : results.numeric_results())
          std::cout << name << " = " << format_double(value) << '\n';
      for (const std::string &line : results.headlines())
        std::cout << line << '\n';
      std::cout << describe_units(units) << '\n';
      std::cout << "Results: " << output.string() << std::endl;
      return 0;
    }


    void
    print_parameter_list(std::ostream &out, const ParameterCatalog &catalog, const bool with_values)
    {
      for (const ParameterInfo &info : catalog.parameters())
        {
          out << "  " << join_parameter_path(info.path) << '\n';
          out << "      default: " << info.default_value << '\n';
          if (with_values && info.value != info.default_value)
            out << "      value:   " << info.value << '\n';
          if (!info.unit().empty())
            out << "      unit:    " << info.unit() << '\n';
          out << "      allowed: " << info.pattern_description << '\n';
          if (!info.description().empty())
            out << "      " << info.description() << '\n';
        }
    }


    int
    params_command(const std::vector<std::string> &arguments)
    {
      if (arguments.size() > 1)
        throw InputError("params: expects at most one scene file; try 'cellmech help'");
      for (const std::string &argument : arguments)
        if (!argument.empty() && argument[0] == '-')
          throw InputError("params: unknown option '" + argument + "'; try 'cellmech help'");

      const auto &entries = ExperimentRegistry::instance().entries();
      if (arguments.empty())
        {
          for (const auto &[name, entry] : entries)
            {
              dealii::ParameterHandler prm;
              Scene::declare_case_parameter(prm, registered_case_names(), name);
              declare_scene_units(prm);
              CheckpointSettings::declare_parameters(prm);
              entry.factory()->declare_parameters(prm);
              std::cout << "Case " << name << ": " << entry.description << "\n";
              print_parameter_list(std::cout, ParameterCatalog(prm), false);
              std::cout << '\n';
            }
          return 0;
        }

      const Scene              scene(arguments.front(), {});
      dealii::ParameterHandler prm;
      std::string              case_name;
      particles::Units         units;
      read_scene(scene, prm, case_name, &units);
      std::cout << "Case " << case_name << ": " << entries.at(case_name).description << "\n"
                << "(values from " << scene.file().string() << " where they differ)\n";
      print_parameter_list(std::cout, ParameterCatalog(prm), true);
      std::cout << describe_units(units) << '\n';
      return 0;
    }


    /// The command and its arguments, to the function that carries it out.
    int
    dispatch(const std::vector<std::string> &arguments)
    {
      if (arguments.empty())
        throw InputError("missing command; try 'cellmech help'");

      const std::string              command = arguments.front();
      const std::vector<std::string> rest(arguments.begin() + 1, arguments.end());
      if (command == "run" || command == "sweep" || command == "study")
        {
          // A bad CELLMECH_SIMD_TARGET is bad input, reported before anything is written.
          try
            {
              particles::select_simd_target_from_environment();
            }
          catch (const std::invalid_argument &error)
            {
              throw InputError(error.what());
            }
        }
      if (command == "run")
        return run_command(rest);
      if (command == "params")
        return params_command(rest);
      if (command == "sweep")
        return sweep_command(rest);
      if (command == "study")
        return study_command(rest);
      if (command == "calibrate")
        return calibrate_command(rest);
      if (command == "--version" || command == "version")
        {
          std::cout << "cellmech " << version_string << " (git " << git_hash << ")\n";
          return 0;
        }
      if (command == "help" || command == "--help" || command == "-h")
        {
          std::cout << usage_text;
          return 0;
        }
      if (!command.empty() && command[0] == '-')
        throw InputError("unknown option '" + command + "'; try 'cellmech help'");
      throw InputError("unknown command '" + command + "'; try 'cellmech help'");
    }
  } // namespace


  int
  run_main(int argc, char **argv)
  {
    quiet_dealii();
    const std::vector<std::string> arguments(argv + 1, argv + argc);
    return report_errors([&]() { return dispatch(arguments); }, std::cerr);
  }


  void
  quiet_dealii()
  {
    dealii::deallog.depth_console(0);
    dealii::deal_II_exceptions::disable_abort_on_exception();
    dealii::deal_II_exceptions::suppress_stacktrace_in_exceptions();
  }


  int
  report_errors(const std::function<int()> &body, std::ostream &err)
  {
    try
      {
        return body();
      }
    catch (const InputError &error)
      {
        err << "cellmech: error: " << one_line(error.what()) << std::endl;
        return 2;
      }
    catch (const RunFailure &failure)
      {
        err << "cellmech: run failed: " << one_line(failure.what()) << std::endl;
        return 3;
      }
    catch (const particles::InstabilityError &instability)
      {
        // A case that did not turn it into a RunFailure: still a failed run, not a bug.
        err << "cellmech: run failed: " << one_line(instability.what()) << std::endl;
        return 3;
      }
    catch (const dealii::ExceptionBase &exception)
      {
        std::ostringstream info;
        exception.print_info(info);
        err << "cellmech: internal error: " << one_line(info.str()) << std::endl;
        return 1;
      }
    catch (const std::exception &exception)
      {
        err << "cellmech: internal error: " << one_line(exception.what()) << std::endl;
        return 1;
      }
  }
} // namespace cellmech
