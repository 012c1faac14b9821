#pragma once
// `cellmech sweep`: one scene run over lists of parameter values, each run in its own folder and
// its own process (the same `cellmech` program with --set overrides), several at a time; results
// gathered into sweep_results.csv and overlaid plots. The file format is in docs/analysis.md and
// in SweepFile below. Under an MPI launcher (`mpirun -np N cellmech sweep FILE`, srun) the runs
// are spread over the ranks of the job: rank 0 hands them out one at a time as ranks free up, each
// rank starts its runs as processes of their own (with the launcher's variables taken out of
// their environment, so that a run that initialises MPI is a singleton), and rank 0 alone gathers
// the outcomes, writes sweep_results.csv and draws the plots (docs/analysis.md, docs/bulk.md).

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cellmech
{
  /// A sweep file, e.g.
  ///
  ///   # Figure 4A-C: E against mu0 for two bending stiffnesses
  ///   scene   = ../cases/indentation/indentation.prm   # relative to this file
  ///   combine = product                                 # or zip
  ///   vary Membrane/Shear modulus     = 5 | 50 | 100 | 300
  ///   vary Membrane/Bending stiffness = 65 | 100
  ///   set  Indentation/Speed          = 0.01             # the same in every run
  ///   name Membrane/Shear modulus     = mu0              # folder-name label (default: the name)
  ///   plot  = young_modulus_kPa vs Membrane/Shear modulus
  ///   curve = force_indentation.csv: force_nN vs depth_um
  ///
  /// One statement a line; '#' starts a comment; values are trimmed; `vary` values are separated
  /// by '|' (deal.II's own separator for alternatives), so a value may contain commas.
  struct SweepFile
  {
    struct Axis
    {
      std::string              path; ///< "Section/Subsection/Name", as for --set
      std::string              label;
      std::vector<std::string> values;
      unsigned int             line = 0;
    };
    struct Plot
    {
      std::string result, parameter; ///< y: a summary.json result, x: a varied parameter
    };
    struct Curve
    {
      std::string csv, y, x; ///< a CSV every run writes, and two of its columns
    };

    std::filesystem::path                            file;
    std::filesystem::path                            scene; ///< resolved against file's folder
    bool                                             zip = false;
    std::vector<Axis>                                axes;
    std::vector<std::pair<std::string, std::string>> fixed; ///< `set` lines: path, value
    std::vector<Plot>                                plots;
    std::vector<Curve>                               curves;

    /// Keywords that a command built on the sweep file adds (`cellmech study`, study.h): every
    /// statement with one of them goes to `statement` with its keyword, the text between the
    /// keyword and '=' (may be empty), its value (not empty) and its line; it throws InputError
    /// for what it cannot accept.
    struct Extension
    {
      std::vector<std::string> keywords;
      std::function<void(const std::string &keyword,
                         const std::string &path,
                         const std::string &value,
                         unsigned int       line)>
          statement;
    };

    /// Throws InputError "<file>:<line>: <reason>" for anything malformed.
    static SweepFile
    read(const std::filesystem::path &file, const Extension *extension = nullptr);
  };

  /// One run of a sweep: its folder name and its overrides (fixed ones first, then the varied).
  struct SweepRun
  {
    std::string                                      name;
    std::vector<std::string>                         values; ///< one per axis
    std::vector<std::pair<std::string, std::string>> overrides;
  };

  /// The runs a sweep file asks for, in order (product: the last axis varies fastest). Throws
  /// InputError for zipped lists of unequal length or two runs with the same folder name.
  std::vector<SweepRun>
  expand_sweep(const SweepFile &sweep);

  /// The pieces of a sweep file's statements and tables, for a file that extends it (study.h): a
  /// `vary` list "a | b" -> {"a", "b"} (empty items kept, for the caller to reject); a parameter's
  /// default label in folder names; a value's folder-name form (characters other than letters,
  /// digits,
  /// '.', '-', '+' as '_').
  std::vector<std::string>
  split_sweep_values(const std::string &text);
  std::string
  sweep_default_label(const std::string &path);
  std::string
  sweep_folder_safe(const std::string &text);
  /// A CSV field: the text as it is, or in double quotes (inner quotes doubled) when it holds a
  /// comma, a quote or a line break.
  std::string
  sweep_csv_field(const std::string &text);

  /// The checks of `cellmech run` before it starts (both passes of the scene, the case's
  /// parse_parameters) for one run's overrides; InputError "<sweep file>: run '<name>': ...".
  void
  check_sweep_run(const SweepFile &sweep, const SweepRun &run);

  /// expand_sweep() and every run's scene read with its overrides through read_checked_scene():
  /// all that `cellmech sweep` checks before it creates its output folder. Throws InputError.
  std::vector<SweepRun>
  check_sweep(const SweepFile &sweep);

  /// The command line of `cellmech sweep` and `cellmech study`: FILE [--jobs N] [--threads N]
  /// [--output DIR]. `command` names the command in error messages.
  struct SweepOptions
  {
    std::filesystem::path                file;
    std::optional<std::filesystem::path> output;
    unsigned int                         jobs    = 1;
    unsigned int                         threads = 0; ///< per run; 0: cores / jobs
  };

  SweepOptions
  parse_sweep_options(const std::vector<std::string> &arguments, const std::string &command);

  /// Everything the scheduler needs before the first run: the file (its scene, the axes that head
  /// sweep_results.csv's columns, the plots), the runs and the output folder.
  struct SweepPlan
  {
    SweepFile             sweep;
    std::vector<SweepRun> runs;
    std::filesystem::path output;
  };

  /// options.output, or `default_parent`/<the file's name without extension>, created. Throws
  /// InputError when it cannot be.
  std::filesystem::path
  create_sweep_output(const SweepOptions &options, const std::filesystem::path &default_parent);

  /// What one run of a sweep left, for a command built on the scheduler.
  struct SweepRunOutcome
  {
    bool   succeeded    = false;
    bool   reused       = false; ///< finished by an earlier sweep of the same folder
    double wall_seconds = 0;     ///< the run's own, from its summary.json
    /// User plus system CPU seconds of the run's process and the processes it waited for (its
    /// plots), every attempt (a retry) counted; from the run folder's sweep_process.json when
    /// the run was reused; NaN when not known (a run finished before CPU time was recorded).
    double                             cpu_seconds = 0;
    std::map<std::string, std::string> results; ///< summary.json results as written
  };

  /// The scheduler of `cellmech sweep` for any plan: `prepare` runs on every rank (under MPI) and
  /// throws InputError for bad input before anything runs; then the runs (skipping finished ones,
  /// resuming interrupted ones, one retry), sweep_results.csv and the sweep plots; then, on rank 0
  /// only, `gather` with every run's outcome in plan order (also when runs failed). Returns the
  /// exit code and throws as sweep_command() does; an InputError or RunFailure from `gather`
  /// becomes exit 2 or 3.
  int
  run_sweep_plan(
      const SweepOptions                                                                 &options,
      const std::function<SweepPlan(const SweepOptions &)>                               &prepare,
      const std::function<void(const SweepPlan &, const std::vector<SweepRunOutcome> &)> &gather);

  /// `cellmech sweep FILE [--jobs N] [--threads N] [--output DIR]`; returns the exit code (0 when
  /// every run succeeded). Bad input throws InputError before anything runs or is written; when a
  /// run fails the others go on, and a RunFailure naming the failed runs is thrown at the end,
  /// after sweep_results.csv has been written. Under MPI, --jobs is per rank; every rank returns
  /// the same exit code, and only rank 0 throws (the others return it silently).
  int
  sweep_command(const std::vector<std::string> &arguments);
} // namespace cellmech
