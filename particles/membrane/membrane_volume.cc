#include "particles/membrane/membrane_volume.h"

#include "particles/membrane/membrane_geometry.h"
#include <deal.II/base/parameter_handler.h>

namespace cellmech::particles
{
  void
  MembraneVolume::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("k_v",
                      "7500",
                      dealii::Patterns::Double(0.0),
                      "[energy/length^3] Volume constant (Table 1).");
  }

  void
  MembraneVolume::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    kv = prm.get_double("k_v");
  }

  namespace
  {
    /// r_i - r_o from unwrapped positions (box crossings counted): the membrane may be larger
    /// than half the box, where the minimum image of a long chord would be wrong.
    Eigen::Vector3d
    unwrapped(const ForceContext &c, std::uint32_t i, std::uint32_t o)
    {
      const auto &s = c.system;
      const auto &L = c.box.lengths();
      return {s.x[i] - s.x[o] + (s.image_x[i] - s.image_x[o]) * L[0],
              s.y[i] - s.y[o] + (s.image_y[i] - s.image_y[o]) * L[1],
              s.z[i] - s.z[o] + (s.image_z[i] - s.image_z[o]) * L[2]};
    }

    /// Positions of a triangle's vertices relative to the reference vertex o.
    std::array<Eigen::Vector3d, 3>
    from_reference(const ForceContext &c, const std::array<std::uint32_t, 3> &idx, std::uint32_t o)
    {
      return {{unwrapped(c, idx[0], o), unwrapped(c, idx[1], o), unwrapped(c, idx[2], o)}};
    }
  } // namespace

  MembraneVolume::MembraneVolume(const MembraneMesh   &mesh,
                                 const ParticleSystem &system,
                                 const Box            &box,
                                 const Parameters     &parameters)
      : prm(parameters)
  {
    for (const auto &t : mesh.triangle_ids())
      triangles.add(t);
    reference.add({{mesh.particle_id.at(0)}});
    on_reorder(system);
    V0 = prm.target_volume > 0 ? prm.target_volume : volume(system, box);
  }

  double
  MembraneVolume::volume(const ParticleSystem &system, const Box &box) const
  {
    const ForceContext probe{system, box, nullptr, KernelState{}, system.time, 0, 0, 0};
    const auto         o = reference.indices(0)[0];
    double             v = 0;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto r = from_reference(probe, triangles.indices(k), o);
        v += r[0].cross(r[1]).dot(r[2]) / 6;
      }
    return v;
  }

  void
  MembraneVolume::compute(const ForceContext &context, ForceBuffer &forces)
  {
    const double                   V = volume(context.system, context.box);
    const double                   c = prm.kv * (V - V0) / V0;
    const auto                     o = reference.indices(0)[0];
    std::array<Eigen::Vector3d, 3> f;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto &idx = triangles.indices(k);
        const auto  r   = from_reference(context, idx, o);
        // dV/da = (b x c) / 6 and cyclic; the reference vertex itself gets no force from a
        // triangle that does not hold it (the sum over the closed surface is translation-free).
        f[0] = -c / 6 * r[1].cross(r[2]);
        f[1] = -c / 6 * r[2].cross(r[0]);
        f[2] = -c / 6 * r[0].cross(r[1]);
        membrane::add_forces<3>(forces, idx, f);
        if (context.tallies)
          tally_tuple<3>(
              context, idx, r, f, prm.kv * (V - V0) * (V - V0) / (2 * V0) / triangles.size());
      }
  }
} // namespace cellmech::particles
