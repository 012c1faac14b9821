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

    /// Throws InputError "<file>:<line>: <reason>" for anything malformed.
    static SweepFile
    read(const std::filesystem::path &file);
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

  /// expand_sweep() and every run's scene read with its overrides through read_checked_scene():
  /// all that `cellmech sweep` checks before it creates its output folder. Throws InputError.
  std::vector<SweepRun>
  check_sweep(const SweepFile &sweep);

  /// `cellmech sweep FILE [--jobs N] [--threads N] [--output DIR]`; returns the exit code (0 when
  /// every run succeeded). Bad input throws InputError before anything runs or is written; when a
  /// run fails the others go on, and a RunFailure naming the failed runs is thrown at the end,
  /// after sweep_results.csv has been written. Under MPI, --jobs is per rank; every rank returns
  /// the same exit code, and only rank 0 throws (the others return it silently).
  int
  sweep_command(const std::vector<std::string> &arguments);
} // namespace cellmech
