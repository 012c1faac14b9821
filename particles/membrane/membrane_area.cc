#include "particles/membrane/membrane_area.h"

#include "particles/membrane/membrane_geometry.h"
#include <deal.II/base/parameter_handler.h>

namespace cellmech::particles
{
  void
  MembraneArea::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("k_a",
                      "7500",
                      dealii::Patterns::Double(0.0),
                      "[energy/length^2] Global area constant (Table 1).");
    prm.declare_entry("k_d",
                      "300",
                      dealii::Patterns::Double(0.0),
                      "[energy/length^2] Local area constant (Table 1).");
  }

  void
  MembraneArea::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    ka = prm.get_double("k_a");
    kd = prm.get_double("k_d");
  }

  MembraneArea::MembraneArea(const MembraneMesh   &mesh,
                             const ParticleSystem &system,
                             const Box            &box,
                             const Parameters     &parameters)
      : prm(parameters)
  {
    for (const auto &t : mesh.triangle_ids())
      triangles.add(t);
    triangles.refresh(system);
    const ForceContext probe{system, box, nullptr, KernelState{}, system.time, 0, 0, 0};
    double             initial = 0;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        A0_local.push_back(
            membrane::triangle_area(relative_positions<3>(probe, triangles.indices(k)), nullptr));
        initial += A0_local.back();
      }
    A0 = initial;
    if (prm.target_area > 0)
      {
        A0 = prm.target_area;
        for (auto &a : A0_local)
          a = A0 / triangles.size();
      }
  }

  double
  MembraneArea::area(const ParticleSystem &system, const Box &box) const
  {
    const ForceContext probe{system, box, nullptr, KernelState{}, system.time, 0, 0, 0};
    double             total = 0;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      total += membrane::triangle_area(relative_positions<3>(probe, triangles.indices(k)), nullptr);
    return total;
  }

  void
  MembraneArea::set_weight_field(const WeightField    &field,
                                 const ParticleSystem &system,
                                 const Box            &box,
                                 const Blending        blending)
  {
    blend = blending;
    triangle_weights =
        blended_weights(field, triangles, system, box, all_members<3>(), name(), blend);
    sum_weighted_target();
  }

  void
  MembraneArea::sum_weighted_target()
  {
    A0_weighted = 0;
    if (!triangle_weights.empty())
      for (std::size_t k = 0; k < triangles.size(); ++k)
        A0_weighted += area_weight(k) * A0_local[k];
  }

  void
  MembraneArea::read_state(const io::Hdf5File &file, const std::string &group)
  {
    triangle_weights = read_blended_weights(
        file, group + "weights", group + "corner_weights", triangles.size(), 3, blend);
    sum_weighted_target();
  }

  void
  MembraneArea::compute_weighted(const ForceContext &context, ForceBuffer &forces) const
  {
    const std::size_t   n = triangles.size();
    std::vector<double> a(n);
    double              A_w = 0;
    for (std::size_t k = 0; k < n; ++k)
      {
        a[k] =
            membrane::triangle_area(relative_positions<3>(context, triangles.indices(k)), nullptr);
        A_w += area_weight(k) * a[k];
      }
    // dU_global/dx = k_a (A_w - A0_w) / A0_w sum_j w_j dA_j/dx.
    const double global = A0_weighted > 0 ? prm.ka * (A_w - A0_weighted) / A0_weighted : 0.0;
    const double global_energy =
        A0_weighted > 0 ? prm.ka * (A_w - A0_weighted) * (A_w - A0_weighted) / (2 * A0_weighted)
                        : 0.0;
    std::array<Eigen::Vector3d, 3> grad, f;
    for (std::size_t k = 0; k < n; ++k)
      {
        const auto  &idx     = triangles.indices(k);
        const auto   r       = relative_positions<3>(context, idx);
        const double ak      = membrane::triangle_area(r, &grad);
        const double wk      = area_weight(k);
        const bool   corners = blend == Blending::force;
        const double c =
            (corners ? 1.0 : wk) * (global + prm.kd * (ak - A0_local[k]) / A0_local[k]);
        for (int j = 0; j < 3; ++j)
          f[j] = -c * grad[j];
        if (corners)
          weigh_members<3>(f, triangle_weights, k);
        membrane::add_forces<3>(forces, idx, f);
        if (context.tallies)
          {
            // The global energy shared by the triangles in proportion to their weighted area.
            const double energy =
                wk * prm.kd * (ak - A0_local[k]) * (ak - A0_local[k]) / (2 * A0_local[k]) +
                (A_w > 0 ? global_energy * wk * ak / A_w : 0.0);
            tally_tuple<3>(context, idx, r, f, energy);
          }
      }
  }

  void
  MembraneArea::compute(const ForceContext &context, ForceBuffer &forces)
  {
    if (!triangle_weights.empty())
      {
        compute_weighted(context, forces);
        return;
      }
    const double                   A      = area(context.system, context.box);
    const double                   global = prm.ka * (A - A0) / A0;
    std::array<Eigen::Vector3d, 3> grad, f;
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        const auto  &idx = triangles.indices(k);
        const auto   r   = relative_positions<3>(context, idx);
        const double a   = membrane::triangle_area(r, &grad);
        const double c   = global + prm.kd * (a - A0_local[k]) / A0_local[k];
        for (int j = 0; j < 3; ++j)
          f[j] = -c * grad[j];
        membrane::add_forces<3>(forces, idx, f);
        if (context.tallies)
          {
            // The global energy shared by the triangles in proportion to their area.
            const double energy =
                prm.kd * (a - A0_local[k]) * (a - A0_local[k]) / (2 * A0_local[k]) +
                prm.ka * (A - A0) * (A - A0) / (2 * A0) * a / A;
            tally_tuple<3>(context, idx, r, f, energy);
          }
      }
  }
} // namespace cellmech::particles
