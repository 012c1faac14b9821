#include "coupling/patch_volume.h"

#include "particles/membrane/membrane_geometry.h"

#include <stdexcept>

namespace cellmech::coupling
{
  namespace
  {
    /// x_i - o with the box crossings undone: the cap of a cell larger than half the box keeps
    /// its shape.
    Eigen::Vector3d
    from_origin(const particles::ParticleSystem &s,
                const particles::Box            &box,
                std::size_t                      i,
                const Eigen::Vector3d           &o)
    {
      const auto &L = box.lengths();
      return Eigen::Vector3d(s.x[i] + s.image_x[i] * L[0],
                             s.y[i] + s.image_y[i] * L[1],
                             s.z[i] + s.image_z[i] * L[2]) -
             o;
    }
  } // namespace

  PatchVolume::PatchVolume(const std::vector<std::array<std::uint32_t, 3>> &cap,
                           const particles::ParticleSystem                 &system,
                           const particles::Box                            &box,
                           const HandshakeZone                             &zone,
                           const Eigen::Vector3d                           &o,
                           const double                                     k)
      : origin(o)
      , kv(k)
  {
    if (!(kv >= 0))
      throw std::invalid_argument("PatchVolume: k_v must not be negative");
    for (const auto &t : cap)
      triangles.add(t);
    triangles.refresh(system);
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto     &idx = triangles.indices(k);
        Eigen::Vector3d centroid =
            (from_origin(system, box, idx[0], origin) + from_origin(system, box, idx[1], origin) +
             from_origin(system, box, idx[2], origin)) /
                3 +
            origin;
        weight.push_back(zone.alpha(centroid));
      }
  }

  double
  PatchVolume::patch_volume(const particles::ParticleSystem &system,
                            const particles::Box            &box) const
  {
    double v = 0;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto &idx = triangles.indices(k);
        v += weight[k] *
             from_origin(system, box, idx[0], origin)
                 .dot(from_origin(system, box, idx[1], origin)
                          .cross(from_origin(system, box, idx[2], origin))) /
             6;
      }
    return v;
  }

  void
  PatchVolume::set_continuum_part(const double volume,
                                  const double rate,
                                  const double time,
                                  const bool   move_on)
  {
    continuum_volume = volume;
    continuum_rate   = rate;
    continuum_time   = time;
    extrapolate      = move_on;
  }

  void
  PatchVolume::compute(const particles::ForceContext &context, particles::ForceBuffer &forces)
  {
    last_volume = patch_volume(context.system, context.box);
    if (!(target > 0) || kv == 0)
      {
        pressure = 0;
        return;
      }
    const double Vs =
        continuum_volume + (extrapolate ? continuum_rate * (context.time - continuum_time) : 0.0);
    const double V = last_volume + Vs;
    pressure       = kv * (V - target) / target;
    // The energy of the whole constraint is counted here, spread over the cap's triangles: the
    // ball's part of it is the same energy seen from the other side.
    const double energy = kv * (V - target) * (V - target) / (2 * target) /
                          static_cast<double>(std::max<std::size_t>(triangles.size(), 1));
    std::array<Eigen::Vector3d, 3> r, f;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto &idx = triangles.indices(k);
        for (int a = 0; a < 3; ++a)
          r[a] = from_origin(context.system, context.box, idx[a], origin);
        const double c = pressure * weight[k] / 6;
        f[0]           = -c * r[1].cross(r[2]);
        f[1]           = -c * r[2].cross(r[0]);
        f[2]           = -c * r[0].cross(r[1]);
        particles::membrane::add_forces<3>(forces, idx, f);
        if (context.tallies)
          particles::tally_tuple<3>(context, idx, r, f, energy);
      }
  }

  void
  PatchVolume::write_state(particles::io::Hdf5File &file, const std::string &group) const
  {
    file.write(
        group + "coupled_volume",
        std::vector<double>{
            target, continuum_volume, continuum_rate, continuum_time, extrapolate ? 1.0 : 0.0});
  }

  void
  PatchVolume::read_state(const particles::io::Hdf5File &file, const std::string &group)
  {
    const auto v = file.read<double>(group + "coupled_volume");
    if (v.size() != 5)
      throw std::runtime_error("coupled volume: the checkpoint's state has another size");
    target           = v[0];
    continuum_volume = v[1];
    continuum_rate   = v[2];
    continuum_time   = v[3];
    extrapolate      = v[4] != 0;
  }
} // namespace cellmech::coupling
