#pragma once
// Everything an experiment writes goes through the ResultSink: named figures for summary.json
// (unit in the key, e.g. "young_modulus_kPa"), CSV time series, and paths for HDF5/XDMF/PNG files.
// Each file is written under a temporary name and renamed when complete; summary.json is written
// last, by the program, only when the run succeeded.

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cellmech
{
  namespace detail
  {
    /// The tables a ResultSink opened and that are still open (result_sink.cc).
    struct OpenCsvTables;
  } // namespace detail

  /// A CSV table with a header line; rows are appended, the file appears atomically on close().
  /// Until close() the rows go to "<name>.tmp"; a table destroyed without close() (a run that
  /// failed half-way) removes its temporary file, so a CSV file in the output folder is always
  /// complete.
  class CsvTable
  {
  public:
    CsvTable(std::filesystem::path path, std::vector<std::string> columns);
    ~CsvTable();
    CsvTable(const CsvTable &) = delete;
    CsvTable &
    operator=(const CsvTable &) = delete;
    CsvTable(CsvTable &&) noexcept;
    CsvTable &
    operator=(CsvTable &&) noexcept;

    /// Append one row; it must have one value per column. Values are written in the shortest form
    /// that reads back to the same double; a NaN or infinity as an empty field (missing).
    void
    add_row(const std::vector<double> &values);

    /// Flush, close and rename into place.
    void
    close();

    const std::filesystem::path &
    path() const
    {
      return final_path;
    }

    /// A table that checks its rows but writes nothing: what the ranks other than 0 of an MPI
    /// run get, so that each file is written once.
    static CsvTable
    discarding(std::filesystem::path path, std::vector<std::string> columns);

  private:
    // The sink keeps the tables it opened listed, for checkpoints.
    friend class ResultSink;
    friend struct detail::OpenCsvTables;
    CsvTable() = default;

    /// Close and remove the temporary file of a table that was not closed.
    void
    discard() noexcept;

    std::filesystem::path    final_path;
    std::filesystem::path    temporary_path;
    std::vector<std::string> columns;
    struct Impl;
    std::unique_ptr<Impl> impl;
  };

  class ResultSink
  {
  public:
    explicit ResultSink(std::filesystem::path output_directory);

    const std::filesystem::path &
    directory() const
    {
      return output_directory;
    }

    /// A named figure for summary.json "results".
    void
    set_result(const std::string &name, double value);
    void
    set_result(const std::string &name, const std::string &value);

    /// A line the program prints at the end of the run (e.g. "Young's modulus: 1.2 kPa"). Without
    /// headlines the program prints every numeric result instead.
    void
    add_headline(const std::string &line);

    /// Run-level facts for summary.json.
    void
    set_steps(unsigned long long steps);
    void
    set_particle_count(unsigned long long n_particles);
    /// Why the run ended before its protocol's last step, as the engine reported it ("membrane
    /// rupture: membrane ruptured: bond 12-40 ..."); summary.json "stop_reason" (null: none).
    void
    set_stop_reason(const std::string &reason)
    {
      stop = reason;
    }
    const std::string &
    stop_reason() const
    {
      return stop;
    }

    /// Open a CSV time series in the output folder.
    CsvTable
    open_csv(const std::string &file_name, const std::vector<std::string> &columns) const;

    /// Temporary and final path for a file the caller writes itself (HDF5, XDMF): write to
    /// temporary_path(name), then call commit_file(name).
    std::filesystem::path
    temporary_path(const std::string &file_name) const;
    void
    commit_file(const std::string &file_name) const;

    // Read by the program when writing summary.json.
    const std::map<std::string, double> &
    numeric_results() const
    {
      return numbers;
    }
    const std::map<std::string, std::string> &
    text_results() const
    {
      return texts;
    }
    const std::vector<std::string> &
    headlines() const
    {
      return headline_lines;
    }
    unsigned long long
    steps() const
    {
      return n_steps;
    }
    unsigned long long
    particle_count() const
    {
      return n_particles;
    }

    /// What a checkpoint keeps of the sink (cases/common/run_checkpoint.h): results, headlines,
    /// counts, and the rows written so far of every table still open.
    struct Snapshot
    {
      std::map<std::string, double>      numbers;
      std::map<std::string, std::string> texts;
      std::vector<std::string>           headlines;
      unsigned long long                 steps = 0, particles = 0;
      std::string                        stop_reason;
      std::map<std::string, std::string> open_tables; ///< file name -> its text so far
    };
    Snapshot
    snapshot() const;
    /// Back to a snapshot: the open tables it names get its text (each must be open now, as the
    /// run that wrote the snapshot had them open at that point).
    void
    restore(const Snapshot &snapshot);

  private:
    std::shared_ptr<detail::OpenCsvTables> open_tables;
    std::filesystem::path                  output_directory;
    std::map<std::string, double>          numbers;
    std::map<std::string, std::string>     texts;
    std::vector<std::string>               headline_lines;
    unsigned long long                     n_steps     = 0;
    unsigned long long                     n_particles = 0;
    std::string                            stop;
  };

  /// Whether this process writes the run's files and prints its results: always, except on the
  /// ranks other than 0 of an MPI job (the continuum cases run under mpirun; MPI is initialised
  /// by the case itself, so this is asked when writing, not at start-up).
  bool
  writes_output();

  /// Write `text` to `path` atomically: into "<path>.tmp", then rename. Readers either see the old
  /// file or the complete new one, never a half-written file. Throws RunFailure on I/O errors.
  void
  write_file_atomically(const std::filesystem::path &path, const std::string &text);

  /// The shortest decimal form of `value` that reads back to the same double ("0.1", "1e-12").
  std::string
  format_double(double value);
} // namespace cellmech
