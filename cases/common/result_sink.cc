#include "cases/common/result_sink.h"

#include "cases/common/errors.h"

#include <mpi.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace cellmech
{
  namespace
  {
    std::filesystem::path
    temporary_name_for(const std::filesystem::path &path)
    {
      return std::filesystem::path(path.string() + ".tmp");
    }


    void
    rename_into_place(const std::filesystem::path &from, const std::filesystem::path &to)
    {
      std::error_code error;
      std::filesystem::rename(from, to, error);
      if (error)
        throw RunFailure("cannot rename " + from.string() + " to " + to.string() + ": " +
                         error.message());
    }


    /// A file that could not be written completely: the system's reason (a full disk, "File too
    /// large" under a size limit) when the failing write left one in errno.
    RunFailure
    write_failure(const std::filesystem::path &temporary, const int error_number)
    {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      return RunFailure("cannot write " + temporary.string() +
                        (error_number != 0 ? ": " + std::string(std::strerror(error_number)) : ""));
    }
  } // namespace


  std::string
  format_double(const double value)
  {
    // std::to_chars without a format gives the shortest representation that round-trips, which
    // keeps files both exact and readable.
    char buffer[64];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
    if (error != std::errc())
      return std::to_string(value);
    return std::string(buffer, end);
  }


  void
  write_file_atomically(const std::filesystem::path &path, const std::string &text)
  {
    const std::filesystem::path temporary = temporary_name_for(path);
    {
      errno = 0;
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      out << text;
      out.close();
      if (!out)
        throw write_failure(temporary, errno);
    }
    rename_into_place(temporary, path);
  }


  struct CsvTable::Impl
  {
    std::ofstream stream;
    bool          discarding = false; ///< rows are checked, not written
    bool          closed     = false; ///< only used while discarding
    /// errno of the first write that failed (the stream's buffer writes during add_row): the
    /// system's reason survives until the table is closed or read back for a checkpoint.
    int write_error = 0;
    /// The sink's list of open tables this one is on (none for a table opened directly).
    std::shared_ptr<detail::OpenCsvTables> listed_in;
    std::string                            file_name;
    std::filesystem::path                  temporary;

    void
    unlist();
  };


  struct detail::OpenCsvTables
  {
    std::map<std::string, CsvTable::Impl *> tables;
  };


  void
  CsvTable::Impl::unlist()
  {
    if (listed_in)
      listed_in->tables.erase(file_name);
    listed_in.reset();
  }


  bool
  writes_output()
  {
    int initialised = 0, finalised = 0;
    MPI_Initialized(&initialised);
    MPI_Finalized(&finalised);
    if (!initialised || finalised)
      return true;
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    return rank == 0;
  }


  CsvTable
  CsvTable::discarding(std::filesystem::path path, std::vector<std::string> columns)
  {
    CsvTable table;
    table.final_path       = std::move(path);
    table.columns          = std::move(columns);
    table.impl             = std::make_unique<Impl>();
    table.impl->discarding = true;
    return table;
  }


  CsvTable::CsvTable(std::filesystem::path path, std::vector<std::string> column_names)
      : final_path(std::move(path))
      , temporary_path(temporary_name_for(final_path))
      , columns(std::move(column_names))
      , impl(std::make_unique<Impl>())
  {
    impl->stream.open(temporary_path, std::ios::binary | std::ios::trunc);
    if (!impl->stream)
      throw RunFailure("cannot open " + temporary_path.string() + " for writing");

    for (std::size_t c = 0; c < columns.size(); ++c)
      impl->stream << (c == 0 ? "" : ",") << columns[c];
    impl->stream << '\n';
    if (!impl->stream && impl->write_error == 0)
      impl->write_error = errno;
  }


  CsvTable::CsvTable(CsvTable &&) noexcept = default;


  CsvTable &
  CsvTable::operator=(CsvTable &&other) noexcept
  {
    if (this != &other)
      {
        // The table being overwritten was never closed: drop its partial file first.
        discard();
        final_path     = std::move(other.final_path);
        temporary_path = std::move(other.temporary_path);
        columns        = std::move(other.columns);
        impl           = std::move(other.impl);
      }
    return *this;
  }


  CsvTable::~CsvTable()
  {
    discard();
  }


  void
  CsvTable::discard() noexcept
  {
    // A moved-from table owns nothing; a closed table has already been renamed.
    if (impl)
      impl->unlist();
    if (impl && impl->stream.is_open())
      {
        impl->stream.close();
        std::error_code ignored;
        std::filesystem::remove(temporary_path, ignored);
      }
  }


  void
  CsvTable::add_row(const std::vector<double> &values)
  {
    const bool open = impl && (impl->discarding ? !impl->closed : impl->stream.is_open());
    if (!open)
      throw std::logic_error("CsvTable::add_row() on a closed table " + final_path.string());
    if (values.size() != columns.size())
      throw std::logic_error("CsvTable " + final_path.string() + ": a row of " +
                             std::to_string(values.size()) + " values for " +
                             std::to_string(columns.size()) + " columns");

    if (impl->discarding)
      return;
    // A non-finite value (a fit that did not converge, a lag without data) is a missing value: an
    // empty field, as summary.json writes null; no result file holds "nan" or "inf".
    errno = 0;
    for (std::size_t c = 0; c < values.size(); ++c)
      impl->stream << (c == 0 ? "" : ",")
                   << (std::isfinite(values[c]) ? format_double(values[c]) : std::string());
    impl->stream << '\n';
    if (!impl->stream && impl->write_error == 0)
      impl->write_error = errno;
  }


  void
  CsvTable::close()
  {
    if (impl && impl->discarding)
      {
        if (impl->closed)
          throw std::logic_error("CsvTable::close() on a closed table " + final_path.string());
        impl->closed = true;
        return;
      }
    if (!impl || !impl->stream.is_open())
      throw std::logic_error("CsvTable::close() on a closed table " + final_path.string());

    impl->unlist();
    const bool failed_before = !impl->stream;
    errno                    = 0;
    impl->stream.close();
    if (failed_before || !impl->stream)
      throw write_failure(temporary_path, impl->write_error != 0 ? impl->write_error : errno);
    rename_into_place(temporary_path, final_path);
  }


  ResultSink::ResultSink(std::filesystem::path directory)
      : open_tables(std::make_shared<detail::OpenCsvTables>())
      , output_directory(std::move(directory))
  {
  }


  void
  ResultSink::set_result(const std::string &name, const double value)
  {
    texts.erase(name);
    numbers[name] = value;
  }


  void
  ResultSink::set_result(const std::string &name, const std::string &value)
  {
    numbers.erase(name);
    texts[name] = value;
  }


  void
  ResultSink::add_headline(const std::string &line)
  {
    headline_lines.push_back(line);
  }


  void
  ResultSink::set_steps(const unsigned long long steps)
  {
    n_steps = steps;
  }


  void
  ResultSink::set_particle_count(const unsigned long long count)
  {
    n_particles = count;
  }


  CsvTable
  ResultSink::open_csv(const std::string &file_name, const std::vector<std::string> &columns) const
  {
    if (!writes_output())
      return CsvTable::discarding(output_directory / file_name, columns);
    CsvTable table(output_directory / file_name, columns);
    if (open_tables->tables.count(file_name))
      throw std::logic_error("ResultSink::open_csv: " + file_name + " is open already");
    table.impl->listed_in          = open_tables;
    table.impl->file_name          = file_name;
    table.impl->temporary          = table.temporary_path;
    open_tables->tables[file_name] = table.impl.get();
    return table;
  }


  ResultSink::Snapshot
  ResultSink::snapshot() const
  {
    Snapshot s{numbers, texts, headline_lines, n_steps, n_particles, stop, {}};
    for (const auto &[name, table] : open_tables->tables)
      {
        // A write that failed (a full disk, a size limit) is the fault to report, not the
        // read-back that follows it.
        errno = 0;
        table->stream.flush();
        if (!table->stream)
          throw write_failure(table->temporary,
                              table->write_error != 0 ? table->write_error : errno);
        errno = 0;
        std::ifstream      in(table->temporary, std::ios::binary);
        const int          open_error = errno;
        std::ostringstream text;
        text << in.rdbuf();
        if (!in)
          throw RunFailure("cannot read back " + table->temporary.string() + " for a checkpoint" +
                           (open_error != 0 ? ": " + std::string(std::strerror(open_error)) : ""));
        s.open_tables[name] = text.str();
      }
    return s;
  }


  void
  ResultSink::restore(const Snapshot &s)
  {
    numbers        = s.numbers;
    texts          = s.texts;
    headline_lines = s.headlines;
    n_steps        = s.steps;
    n_particles    = s.particles;
    stop           = s.stop_reason;
    for (const auto &[name, text] : s.open_tables)
      {
        const auto it = open_tables->tables.find(name);
        if (it == open_tables->tables.end())
          throw std::runtime_error("the checkpoint has the table " + name +
                                   " open, the resumed run does not: not the same protocol");
        CsvTable::Impl &table = *it->second;
        table.stream.close();
        table.stream.open(table.temporary, std::ios::binary | std::ios::trunc);
        table.stream << text;
        if (!table.stream)
          throw RunFailure("cannot write " + table.temporary.string());
      }
  }


  std::filesystem::path
  ResultSink::temporary_path(const std::string &file_name) const
  {
    return temporary_name_for(output_directory / file_name);
  }


  void
  ResultSink::commit_file(const std::string &file_name) const
  {
    // Files written by all ranks together (HDF5) are complete once the collective write returned:
    // rank 0 renames them.
    if (writes_output())
      rename_into_place(temporary_path(file_name), output_directory / file_name);
  }
} // namespace cellmech
