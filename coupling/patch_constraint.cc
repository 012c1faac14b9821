#include "coupling/patch_constraint.h"

#include "particles/membrane/membrane_geometry.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace cellmech::coupling
{
  PatchConstraint::PatchConstraint(const std::vector<std::array<std::uint32_t, 3>> &cap,
                                   const particles::ParticleSystem                 &system,
                                   const particles::Box                            &box,
                                   const HandshakeZone                             &zone,
                                   const Eigen::Vector3d                           &o,
                                   const double                                     stiffness,
                                   std::string                                      state,
                                   const particles::Blending                        blending)
      : origin(o)
      , k(stiffness)
      , state_name(std::move(state))
  {
    if (!(k >= 0))
      throw std::invalid_argument("coupled constraint: the stiffness must not be negative");
    for (const auto &t : cap)
      triangles.add(t);
    triangles.refresh(system);
    for (std::size_t t = 0; t < triangles.size(); ++t)
      {
        const auto r = corners(system, box, t);
        weight.push_back(zone.alpha((r[0] + r[1] + r[2]) / 3 + origin));
        if (blending == particles::Blending::force)
          for (int a = 0; a < 3; ++a)
            corner_weight.push_back(zone.alpha(r[a] + origin));
      }
  }

  std::array<Eigen::Vector3d, 3>
  PatchConstraint::corners(const particles::ParticleSystem &s,
                           const particles::Box            &box,
                           const std::size_t                triangle) const
  {
    // x_i - o with the box crossings undone: the cap of a cell larger than half the box keeps
    // its shape.
    const auto                    &L   = box.lengths();
    const auto                    &idx = triangles.indices(triangle);
    std::array<Eigen::Vector3d, 3> r;
    for (int a = 0; a < 3; ++a)
      {
        const std::size_t i = idx[a];
        r[a]                = Eigen::Vector3d(s.x[i] + s.image_x[i] * L[0],
                               s.y[i] + s.image_y[i] * L[1],
                               s.z[i] + s.image_z[i] * L[2]) -
               origin;
      }
    return r;
  }

  double
  PatchConstraint::patch_part(const particles::ParticleSystem &system,
                              const particles::Box            &box) const
  {
    double m = 0;
    for (std::size_t t = 0; t < triangles.size(); ++t)
      m += weight[t] * triangle_measure(corners(system, box, t), nullptr);
    return m;
  }

  void
  PatchConstraint::set_continuum_part(const double value,
                                      const double rate,
                                      const double time,
                                      const bool   move_on)
  {
    continuum_part = value;
    continuum_rate = rate;
    continuum_time = time;
    extrapolate    = move_on;
  }

  void
  PatchConstraint::compute(const particles::ForceContext &context, particles::ForceBuffer &forces)
  {
    const bool active = target_value > 0 && k != 0;
    if (!active)
      {
        last_part = patch_part(context.system, context.box);
        pressure  = 0;
        return;
      }
    // One pass for the measure and its gradients (kept until the pressure is known): the
    // measure is the same sum as patch_part()'s.
    gradients.resize(triangles.size());
    last_part = 0;
    for (std::size_t t = 0; t < triangles.size(); ++t)
      last_part +=
          weight[t] * triangle_measure(corners(context.system, context.box, t), &gradients[t]);
    const double Ms =
        continuum_part + (extrapolate ? continuum_rate * (context.time - continuum_time) : 0.0);
    const double M = last_part + Ms;
    pressure       = k * (M - target_value) / target_value;
    // The energy of the whole constraint is counted here, spread over the cap's triangles: the
    // ball's part of it is the same energy seen from the other side.
    const double energy = k * (M - target_value) * (M - target_value) / (2 * target_value) /
                          static_cast<double>(std::max<std::size_t>(triangles.size(), 1));
    std::array<Eigen::Vector3d, 3> f;
    for (std::size_t t = 0; t < triangles.size(); ++t)
      {
        for (int a = 0; a < 3; ++a)
          f[a] = -pressure * (corner_weight.empty() ? weight[t] : corner_weight[3 * t + a]) *
                 gradients[t][a];
        const auto &idx = triangles.indices(t);
        particles::membrane::add_forces<3>(forces, idx, f);
        if (context.tallies)
          particles::tally_tuple<3>(
              context, idx, corners(context.system, context.box, t), f, energy);
      }
  }

  void
  PatchConstraint::write_state(particles::io::Hdf5File &file, const std::string &group) const
  {
    file.write(
        group + state_name,
        std::vector<double>{
            target_value, continuum_part, continuum_rate, continuum_time, extrapolate ? 1.0 : 0.0});
  }

  void
  PatchConstraint::read_state(const particles::io::Hdf5File &file, const std::string &group)
  {
    const auto v = file.read<double>(group + state_name);
    if (v.size() != 5)
      throw std::runtime_error(name() + ": the checkpoint's state has another size");
    target_value   = v[0];
    continuum_part = v[1];
    continuum_rate = v[2];
    continuum_time = v[3];
    extrapolate    = v[4] != 0;
  }
} // namespace cellmech::coupling
