#include "particles/io/hdf5_file.h"

#include <hdf5.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <stdexcept>

namespace cellmech::particles::io
{
  namespace
  {
    template <typename T>
    hid_t
    native_type();
    template <>
    hid_t
    native_type<double>()
    {
      return H5T_NATIVE_DOUBLE;
    }
    template <>
    hid_t
    native_type<float>()
    {
      return H5T_NATIVE_FLOAT;
    }
    template <>
    hid_t
    native_type<std::int64_t>()
    {
      return H5T_NATIVE_INT64;
    }
    template <>
    hid_t
    native_type<std::uint64_t>()
    {
      return H5T_NATIVE_UINT64;
    }
    template <>
    hid_t
    native_type<std::int32_t>()
    {
      return H5T_NATIVE_INT32;
    }
    template <>
    hid_t
    native_type<std::uint32_t>()
    {
      return H5T_NATIVE_UINT32;
    }
    template <>
    hid_t
    native_type<std::uint8_t>()
    {
      return H5T_NATIVE_UINT8;
    }

    [[noreturn]] void
    fail(const std::filesystem::path &file, const std::string &what)
    {
      throw Hdf5Error(file.string() + ": " + what);
    }
  } // namespace

  Hdf5File::Hdf5File(const std::filesystem::path &path, Mode mode)
      : file_path(path)
      , exceptions_at_open(std::uncaught_exceptions())
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (mode == Mode::create)
      {
        // Built in memory (the core driver without a backing store) and written by close():
        // a write that fails there (a full disk) leaves HDF5 nothing half-flushed to retry. With
        // the default driver a failed H5Fclose left the file in HDF5's table, and its clean-up at
        // exit crashed (found by tests/cli/check_faults.sh hdf5_limit).
        const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
        H5Pset_fapl_core(access, 1 << 20, 0);
        handle = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access);
        H5Pclose(access);
        in_memory = true;
      }
    else
      {
        if (!std::filesystem::exists(path))
          fail(path, "file does not exist");
        handle = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      }
    if (handle < 0)
      fail(path, mode == Mode::create ? "cannot create HDF5 file" : "not a readable HDF5 file");
  }

  Hdf5File::~Hdf5File()
  {
    if (handle < 0)
      return;
    // A file written without close(): written now, unless an exception is unwinding (then the
    // file is not created at all).
    if (in_memory && std::uncaught_exceptions() == exceptions_at_open)
      {
        try
          {
            close();
          }
        catch (const Hdf5Error &)
          {
          }
        return;
      }
    H5Fclose(handle);
  }

  void
  Hdf5File::close()
  {
    if (handle < 0)
      return;
    const hid_t file = handle;
    handle           = -1;
    if (!in_memory)
      {
        H5Fclose(file);
        return;
      }
    // The image of the whole file; closing a core file without a backing store writes nothing.
    std::vector<char> image;
    bool              complete = H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0;
    const ssize_t     size     = complete ? H5Fget_file_image(file, nullptr, 0) : -1;
    if (size > 0)
      {
        image.resize(static_cast<std::size_t>(size));
        complete = H5Fget_file_image(file, image.data(), image.size()) == size;
      }
    H5Fclose(file);
    if (!complete || size <= 0)
      fail(file_path, "cannot make the file's image");

    errno = 0;
    std::ofstream out(file_path, std::ios::binary | std::ios::trunc);
    out.write(image.data(), static_cast<std::streamsize>(image.size()));
    out.close();
    if (!out)
      {
        const int       error_number = errno;
        std::error_code ignored;
        std::filesystem::remove(file_path, ignored);
        fail(file_path,
             std::string("cannot write the file") +
                 (error_number != 0 ? ": " + std::string(std::strerror(error_number)) : ""));
      }
  }

  void
  Hdf5File::ensure_groups(const std::string &name)
  {
    std::size_t pos = 0;
    while ((pos = name.find('/', pos + 1)) != std::string::npos)
      {
        const std::string group = name.substr(0, pos);
        if (H5Lexists(handle, group.c_str(), H5P_DEFAULT) <= 0)
          {
            const hid_t g =
                H5Gcreate2(handle, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            if (g < 0)
              fail(file_path, "cannot create group " + group);
            H5Gclose(g);
          }
      }
  }

  bool
  Hdf5File::has(const std::string &name) const
  {
    return H5Lexists(handle, name.c_str(), H5P_DEFAULT) > 0;
  }

  bool
  Hdf5File::has_attribute(const std::string &name) const
  {
    return H5Aexists(handle, name.c_str()) > 0;
  }

  template <typename T>
  void
  Hdf5File::write(const std::string &name, const std::vector<T> &data)
  {
    write_matrix(name, data, 1);
  }

  template <typename T>
  void
  Hdf5File::write_matrix(const std::string &name, const std::vector<T> &data, std::size_t columns)
  {
    ensure_groups(name);
    const hsize_t dims[2] = {static_cast<hsize_t>(data.size() / columns),
                             static_cast<hsize_t>(columns)};
    const hid_t   space   = H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr);
    const hid_t   set     = H5Dcreate2(
        handle, name.c_str(), native_type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set < 0)
      {
        H5Sclose(space);
        fail(file_path, "cannot create dataset " + name);
      }
    const herr_t status =
        data.empty() ? 0
                     : H5Dwrite(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    H5Dclose(set);
    H5Sclose(space);
    if (status < 0)
      fail(file_path, "cannot write dataset " + name);
  }

  template <typename T>
  std::vector<T>
  Hdf5File::read(const std::string &name) const
  {
    if (!has(name))
      fail(file_path, "dataset " + name + " is missing");
    const hid_t set = H5Dopen2(handle, name.c_str(), H5P_DEFAULT);
    if (set < 0)
      fail(file_path, "cannot open dataset " + name);
    const hid_t    space = H5Dget_space(set);
    const hssize_t n     = H5Sget_simple_extent_npoints(space);
    std::vector<T> data(static_cast<std::size_t>(n < 0 ? 0 : n));
    const herr_t   status =
        data.empty() ? 0
                       : H5Dread(set, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
    H5Sclose(space);
    H5Dclose(set);
    if (status < 0)
      fail(file_path, "cannot read dataset " + name);
    return data;
  }

  void
  Hdf5File::write_attribute(const std::string &name, double value)
  {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr =
        H5Acreate2(handle, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t st = attr < 0 ? -1 : H5Awrite(attr, H5T_NATIVE_DOUBLE, &value);
    if (attr >= 0)
      H5Aclose(attr);
    H5Sclose(space);
    if (st < 0)
      fail(file_path, "cannot write attribute " + name);
  }

  void
  Hdf5File::write_attribute(const std::string &name, std::uint64_t value)
  {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr =
        H5Acreate2(handle, name.c_str(), H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t st = attr < 0 ? -1 : H5Awrite(attr, H5T_NATIVE_UINT64, &value);
    if (attr >= 0)
      H5Aclose(attr);
    H5Sclose(space);
    if (st < 0)
      fail(file_path, "cannot write attribute " + name);
  }

  double
  Hdf5File::read_double_attribute(const std::string &name) const
  {
    double      v    = 0;
    const hid_t attr = H5Aopen(handle, name.c_str(), H5P_DEFAULT);
    if (attr < 0 || H5Aread(attr, H5T_NATIVE_DOUBLE, &v) < 0)
      {
        if (attr >= 0)
          H5Aclose(attr);
        fail(file_path, "attribute " + name + " is missing");
      }
    H5Aclose(attr);
    return v;
  }

  std::uint64_t
  Hdf5File::read_uint_attribute(const std::string &name) const
  {
    std::uint64_t v    = 0;
    const hid_t   attr = H5Aopen(handle, name.c_str(), H5P_DEFAULT);
    if (attr < 0 || H5Aread(attr, H5T_NATIVE_UINT64, &v) < 0)
      {
        if (attr >= 0)
          H5Aclose(attr);
        fail(file_path, "attribute " + name + " is missing");
      }
    H5Aclose(attr);
    return v;
  }

#define CELLMECH_HDF5_INSTANTIATE(T)                                             \
  template void Hdf5File::write<T>(const std::string &, const std::vector<T> &); \
  template void Hdf5File::write_matrix<T>(                                       \
      const std::string &, const std::vector<T> &, std::size_t);                 \
  template std::vector<T> Hdf5File::read<T>(const std::string &) const;
  CELLMECH_HDF5_INSTANTIATE(double)
  CELLMECH_HDF5_INSTANTIATE(float)
  CELLMECH_HDF5_INSTANTIATE(std::int64_t)
  CELLMECH_HDF5_INSTANTIATE(std::uint64_t)
  CELLMECH_HDF5_INSTANTIATE(std::int32_t)
  CELLMECH_HDF5_INSTANTIATE(std::uint32_t)
  CELLMECH_HDF5_INSTANTIATE(std::uint8_t)
#undef CELLMECH_HDF5_INSTANTIATE
} // namespace cellmech::particles::io
