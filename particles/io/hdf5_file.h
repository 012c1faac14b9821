#pragma once
// A small RAII layer over the HDF5 C API for checkpoints and particle output: one-dimensional
// datasets of plain numbers and scalar attributes. Errors throw Hdf5Error naming the file and
// dataset (HDF5's own error stack printing is switched off). A file being created is built in
// memory and written to disk, whole, by close() (or by the destructor when no exception is
// unwinding): a full disk shows up there, as an Hdf5Error.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellmech::particles::io
{
  /// A file that cannot be created, read or written (missing, truncated, not HDF5, a full disk):
  /// one line naming the file and what failed.
  class Hdf5Error : public std::runtime_error
  {
  public:
    explicit Hdf5Error(const std::string &what)
        : std::runtime_error(what)
    {
    }
  };

  class Hdf5File
  {
  public:
    enum class Mode
    {
      create, ///< truncate or create
      read
    };

    Hdf5File(const std::filesystem::path &path, Mode mode);
    /// A created file not yet closed is written as by close() (errors ignored), unless an exception
    /// is unwinding: then nothing is written.
    ~Hdf5File();
    Hdf5File(const Hdf5File &) = delete;
    Hdf5File &
    operator=(const Hdf5File &) = delete;

    /// Datasets: `name` may contain groups ("frame_00012/x"); groups are created as needed.
    template <typename T>
    void
    write(const std::string &name, const std::vector<T> &data);
    /// Two-dimensional (rows x columns, row-major) dataset, e.g. positions as n x 3.
    template <typename T>
    void
    write_matrix(const std::string &name, const std::vector<T> &data, std::size_t columns);
    template <typename T>
    std::vector<T>
    read(const std::string &name) const;

    void
    write_attribute(const std::string &name, double value);
    void
    write_attribute(const std::string &name, std::uint64_t value);
    double
    read_double_attribute(const std::string &name) const;
    std::uint64_t
    read_uint_attribute(const std::string &name) const;

    bool
    has(const std::string &name) const;
    bool
    has_attribute(const std::string &name) const;

    /// Write a created file to disk and close it; throws Hdf5Error (and leaves no file) when it
    /// could not be written completely.
    void
    close();

    const std::filesystem::path &
    path() const
    {
      return file_path;
    }

  private:
    void
    ensure_groups(const std::string &name);

    std::filesystem::path file_path;
    std::int64_t          handle             = -1;
    bool                  in_memory          = false; ///< created: written to file_path by close()
    int                   exceptions_at_open = 0;
  };
} // namespace cellmech::particles::io
