#include "particles/io/particle_output.h"

#include "particles/io/hdf5_file.h"

#include <fstream>
#include <iomanip>
#include <string>

namespace cellmech::particles::io
{
  ParticleOutput::ParticleOutput(std::filesystem::path hdf5_file, std::filesystem::path xdmf_file)
      : hdf5_path(std::move(hdf5_file))
      , xdmf_path(std::move(xdmf_file))
      , hdf5_temporary(hdf5_path.string() + ".tmp")
  {
    file = new Hdf5File(hdf5_temporary, Hdf5File::Mode::create);
  }

  ParticleOutput::~ParticleOutput()
  {
    // An unfinished output (the run failed) leaves nothing under the final names.
    if (file)
      {
        delete file;
        std::error_code ignored;
        std::filesystem::remove(hdf5_temporary, ignored);
      }
  }

  void
  ParticleOutput::write_frame(const ParticleSystem &s)
  {
    const std::string         group = "frame_" + std::to_string(frames.size());
    const std::size_t         n     = s.size();
    std::vector<double>       position(3 * n), velocity(3 * n);
    std::vector<std::int32_t> species(n);
    // In id order, so that a particle keeps its place from frame to frame.
    for (std::size_t i = 0; i < n; ++i)
      {
        const std::size_t k = s.id[i];
        position[3 * k]     = s.x[i];
        position[3 * k + 1] = s.y[i];
        position[3 * k + 2] = s.z[i];
        velocity[3 * k]     = s.vx[i];
        velocity[3 * k + 1] = s.vy[i];
        velocity[3 * k + 2] = s.vz[i];
        species[k]          = s.species[i];
      }
    file->write_matrix(group + "/position", position, 3);
    file->write_matrix(group + "/velocity", velocity, 3);
    file->write(group + "/species", species);
    frames.push_back({s.time, s.step, n});
  }

  void
  ParticleOutput::finish()
  {
    // A close that fails (a full disk) throws; the destructor then removes the temporary file.
    file->close();
    delete file;
    file = nullptr;
    std::filesystem::rename(hdf5_temporary, hdf5_path);
    const std::string           h5             = hdf5_path.filename().string();
    const std::filesystem::path xdmf_temporary = xdmf_path.string() + ".tmp";
    {
      std::ofstream x(xdmf_temporary);
      x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
        << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
      for (std::size_t f = 0; f < frames.size(); ++f)
        {
          const std::string g = "frame_" + std::to_string(f);
          const auto        n = frames[f].n;
          x << "   <Grid Name=\"" << g << "\" GridType=\"Uniform\">\n"
            << "    <Time Value=\"" << std::setprecision(12) << frames[f].time << "\"/>\n"
            << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
            << "    <Geometry GeometryType=\"XYZ\">\n"
            << "     <DataItem Dimensions=\"" << n
            << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":/" << g
            << "/position</DataItem>\n    </Geometry>\n"
            << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
            << "     <DataItem Dimensions=\"" << n
            << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":/" << g
            << "/velocity</DataItem>\n    </Attribute>\n"
            << "    <Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            << "     <DataItem Dimensions=\"" << n
            << "\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << h5 << ":/" << g
            << "/species</DataItem>\n    </Attribute>\n   </Grid>\n";
        }
      x << "  </Grid>\n </Domain>\n</Xdmf>\n";
      x.close();
      if (!x)
        {
          std::error_code ignored;
          std::filesystem::remove(xdmf_temporary, ignored);
          throw Hdf5Error(xdmf_temporary.string() + ": cannot write the XDMF index");
        }
    }
    std::filesystem::rename(xdmf_temporary, xdmf_path);
  }

  std::string
  checkpoint_xdmf_grid(const std::string &h5_name, const std::size_t n, const std::string &indent)
  {
    auto item = [&](const std::string &dataset, const char *type, int precision) {
      return indent + "    <DataItem Dimensions=\"" + std::to_string(n) + "\" NumberType=\"" +
             type + "\" Precision=\"" + std::to_string(precision) + "\" Format=\"HDF\">" + h5_name +
             ":/" + dataset + "</DataItem>\n";
    };
    std::string grid = indent + "<Grid Name=\"particles\" GridType=\"Uniform\">\n" + indent +
                       "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" +
                       std::to_string(n) + "\"/>\n" + indent +
                       "  <Geometry GeometryType=\"X_Y_Z\">\n" + item("x", "Float", 8) +
                       item("y", "Float", 8) + item("z", "Float", 8) + indent + "  </Geometry>\n";
    for (const char *v : {"vx", "vy", "vz"})
      grid += indent + "  <Attribute Name=\"" + v +
              "\" AttributeType=\"Scalar\" Center=\"Node\">\n" + item(v, "Float", 8) + indent +
              "  </Attribute>\n";
    grid += indent + "  <Attribute Name=\"species\" AttributeType=\"Scalar\" Center=\"Node\">\n" +
            item("species", "UChar", 1) + indent + "  </Attribute>\n" + indent + "</Grid>\n";
    return grid;
  }
} // namespace cellmech::particles::io
