// Checkpoint and restart of a coupled run (CoupledDriver::write_checkpoint, read_checkpoint). The
// run's state is the engine's (particles, terms with the tether's targets, step and time: the
// counter-based random streams follow from the step; the window load average's partial sums),
// the solid's, the window counter and the particle steps taken in the current window; the
// point-spring anchors are set before every continuum window, so they need no saving.
#include "continuum/viscoelastic_solid.h"
#include "coupling/coupled_driver.h"
#include "particles/io/hdf5_file.h"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace cellmech::coupling
{
  namespace
  {
    std::filesystem::path
    part(const std::filesystem::path &prefix, const char *what)
    {
      return prefix.string() + "_" + what + ".h5";
    }

    std::filesystem::path
    temporary(const std::filesystem::path &path)
    {
      return path.string() + ".tmp";
    }
  } // namespace

  void
  CoupledDriver::write_checkpoint(const std::filesystem::path &prefix) const
  {
    // Inside a window the particles are ahead of the continuum, which is still at the window's
    // start: the set holds the particle steps taken in it, and the load average its partial sums
    // (an engine plugin's state).
    const auto particles_file = part(prefix, "particles");
    const auto continuum_file = part(prefix, "continuum");
    const auto coupling_file  = part(prefix, "coupling");
    // An older set under the same prefix must not pass for this one if the writing stops half
    // way: its manifest goes first. The solid writes next, since it refuses several ranks before
    // it creates a file.
    std::filesystem::remove(coupling_file);
    solid.write_checkpoint(temporary(continuum_file).string());
    std::filesystem::rename(temporary(continuum_file), continuum_file);
    engine.write_checkpoint(particles_file);
    {
      particles::io::Hdf5File h5(temporary(coupling_file), particles::io::Hdf5File::Mode::create);
      h5.write_attribute("windows", static_cast<std::uint64_t>(n_windows));
      h5.write_attribute("pending", static_cast<std::uint64_t>(pending));
      h5.write_attribute("tether_energy", tether_energy);
      h5.write_attribute("substeps", static_cast<std::uint64_t>(substeps));
      h5.write_attribute("handshake_particles", static_cast<std::uint64_t>(tether.ids().size()));
      h5.write_attribute("particle_step", static_cast<std::uint64_t>(engine.system().step));
      h5.write_attribute("continuum_time", solid.time());
      h5.close();
    }
    std::filesystem::rename(temporary(coupling_file), coupling_file);
  }

  void
  CoupledDriver::read_checkpoint(const std::filesystem::path &prefix)
  {
    const auto              coupling_file = part(prefix, "coupling");
    particles::io::Hdf5File h5(coupling_file, particles::io::Hdf5File::Mode::read);
    if (h5.read_uint_attribute("substeps") != substeps ||
        h5.read_uint_attribute("handshake_particles") != tether.ids().size())
      throw std::runtime_error(coupling_file.string() +
                               ": the checkpoint was written by a coupled run with another "
                               "window length or handshake shell");
    engine.read_checkpoint(part(prefix, "particles"));
    solid.read_checkpoint(part(prefix, "continuum").string());
    // Files of different checkpoints under one prefix (a set overwritten half way by a writer
    // that stopped) would restart a state that never existed.
    if (engine.system().step != h5.read_uint_attribute("particle_step") ||
        solid.time() != h5.read_double_attribute("continuum_time"))
      throw std::runtime_error(prefix.string() +
                               "_*.h5: the particle, continuum and coupling files are not of "
                               "the same checkpoint");
    n_windows     = static_cast<unsigned int>(h5.read_uint_attribute("windows"));
    pending       = static_cast<unsigned int>(h5.read_uint_attribute("pending"));
    tether_energy = h5.read_double_attribute("tether_energy");
  }
} // namespace cellmech::coupling
