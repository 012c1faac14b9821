#pragma once
// Particle states for visualisation: an HDF5 file holding positions (unwrapped or wrapped),
// velocities, species and ids per frame, and an XDMF file beside it that ParaView opens as a time
// series of point clouds.

#include "particles/core/box.h"
#include "particles/core/particle_system.h"

#include <filesystem>
#include <string>
#include <vector>

namespace cellmech::particles::io
{
  class Hdf5File;

  /// An XDMF grid (point cloud) over the particles of an Engine checkpoint file `h5_name` (its
  /// x, y, z, vx, vy, vz and species datasets, n particles), for an XDMF file beside it that
  /// shows the particles together with other grids of the same instant (a coupled run's mesh).
  std::string
  checkpoint_xdmf_grid(const std::string &h5_name, std::size_t n, const std::string &indent);

  class ParticleOutput
  {
  public:
    /// Each frame is one HDF5 group, written when it is taken; finish() writes the XDMF index.
    ParticleOutput(std::filesystem::path hdf5_file, std::filesystem::path xdmf_file);
    ~ParticleOutput();

    void
    write_frame(const ParticleSystem &system);

    /// Close the HDF5 file and write the XDMF index; both appear under their final names only now.
    void
    finish();

  private:
    std::filesystem::path hdf5_path, xdmf_path, hdf5_temporary;
    struct Frame
    {
      double        time;
      std::uint64_t step;
      std::size_t   n;
    };
    std::vector<Frame> frames;
    Hdf5File          *file = nullptr;
  };
} // namespace cellmech::particles::io
