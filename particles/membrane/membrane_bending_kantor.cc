#include "particles/membrane/membrane_bending_kantor.h"

#include "particles/membrane/membrane_geometry.h"

#include <cmath>
#include <deal.II/base/parameter_handler.h>

namespace cellmech::particles
{
  void
  MembraneBendingKantor::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("Bending stiffness",
                      "65",
                      dealii::Patterns::Double(0.0),
                      "[energy] Kantor dihedral constant k_bending (eq 8; Figure 4: 65, 100).");
  }

  void
  MembraneBendingKantor::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    kb = prm.get_double("Bending stiffness");
  }

  MembraneBendingKantor::MembraneBendingKantor(const MembraneMesh   &mesh,
                                               const ParticleSystem &system,
                                               const Box            &box,
                                               const Parameters     &parameters)
      : prm(parameters)
  {
    for (const auto &q : mesh.dihedral_ids())
      quads.add(q);
    quads.refresh(system);
    const ForceContext probe{system, box, nullptr, KernelState{}, system.time, 0, 0, 0};
    for (std::size_t k = 0; k < quads.size(); ++k)
      theta0.push_back(
          prm.stress_free
              ? membrane::dihedral_angle(relative_positions<4>(probe, quads.indices(k)), nullptr)
              : prm.theta0);
  }

  void
  MembraneBendingKantor::compute(const ForceContext &context, ForceBuffer &forces)
  {
    std::array<Eigen::Vector3d, 4> grad, f;
    for (std::size_t k = 0; k < quads.size(); ++k)
      {
        const auto  &idx      = quads.indices(k);
        const auto   r        = relative_positions<4>(context, idx);
        const double theta    = membrane::dihedral_angle(r, &grad);
        const bool   weighted = !quad_weights.empty();
        const bool   corners  = weighted && blend == Blending::force;
        double       dU       = prm.kb * std::sin(theta - theta0[k]);
        if (weighted && !corners)
          dU *= quad_weights[k];
        for (int c = 0; c < 4; ++c)
          f[c] = -dU * grad[c];
        const double w = corners    ? weigh_members<4>(f, quad_weights, k)
                         : weighted ? quad_weights[k]
                                    : 1.0;
        membrane::add_forces<4>(forces, idx, f);
        if (context.tallies)
          {
            const double energy = prm.kb * (1 - std::cos(theta - theta0[k]));
            tally_tuple<4>(context, idx, r, f, weighted ? w * energy : energy);
          }
      }
  }
} // namespace cellmech::particles
