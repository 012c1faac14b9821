#include "particles/membrane/membrane_viscous_bonds.h"

#include "particles/core/random.h"
#include "particles/membrane/membrane_geometry.h"

#include <Random123/philox.h>

#include <cmath>
#include <deal.II/base/parameter_handler.h>
#include <stdexcept>

namespace cellmech::particles
{
  void
  MembraneViscousBonds::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry(
        "Membrane viscosity",
        "5",
        dealii::Patterns::Double(0.0),
        "[energy time/length^2] eta_m = sqrt(3) (gamma_T + gamma_C / 4) of the viscous bonds.");
    prm.declare_entry(
        "Gamma ratio",
        "0.333333333333333",
        dealii::Patterns::Double(1.0 / 3.0 - 1e-12),
        "[-] gamma_C / gamma_T of the viscous bonds (at least 1/3 for a real random force).");
  }

  void
  MembraneViscousBonds::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    eta_m = prm.get_double("Membrane viscosity");
    ratio = prm.get_double("Gamma ratio");
  }

  MembraneViscousBonds::MembraneViscousBonds(const MembraneMesh   &mesh,
                                             const ParticleSystem &system,
                                             const Parameters     &p)
      : prm(p)
  {
    if (!(prm.ratio >= 1.0 / 3.0 - 1e-12) || !(prm.eta_m >= 0))
      throw std::invalid_argument(
          "membrane viscous bonds: need eta_m >= 0 and gamma_C / gamma_T >= 1/3");
    gT = prm.eta_m / (std::sqrt(3.0) * (1 + prm.ratio / 4));
    gC = prm.ratio * gT;
    for (const auto &e : mesh.edge_ids())
      bond_list.add(e);
    bond_list.refresh(system);
  }

  std::array<double, 9>
  MembraneViscousBonds::variates(std::uint32_t key, std::uint32_t a, std::uint32_t b)
  {
    const r123::Philox4x32           rng;
    const r123::Philox4x32::key_type k = {{key, 0x4D454D42u}}; // "MEMB"
    std::array<double, 9>            w;
    for (std::uint32_t block = 0; block < 3; ++block)
      {
        const r123::Philox4x32::ctr_type c = {{std::min(a, b), std::max(a, b), block, 0}};
        const auto                       r = rng(c, k);
        for (int j = 0; j < 3; ++j)
          w[3 * block + j] = unit_variance_uniform(r[j]);
      }
    return w;
  }

  bool
  MembraneViscousBonds::remove_bond(std::uint32_t a, std::uint32_t b)
  {
    const auto keep = [&](std::size_t k) {
      const auto &ids = bond_list.ids(k);
      return !((ids[0] == a && ids[1] == b) || (ids[0] == b && ids[1] == a));
    };
    // The weights first: keep() reads the ids, which keep_if moves.
    compact_weights(bond_weights, keep);
    return bond_list.keep_if(keep) > 0;
  }

  void
  MembraneViscousBonds::compute(const ForceContext &context, ForceBuffer &forces)
  {
    const auto         &q   = context.kernel_state;
    const std::uint32_t key = stream_key(context.seed, context.step, RandomStream::membrane_bonds);
    const double        scale = std::sqrt(2 * prm.kBT / context.time_step);
    const double        a     = std::sqrt(2 * gT);
    const double        b     = std::sqrt(std::max(0.0, 3 * gC - gT));
    for (std::size_t k = 0; k < bond_list.size(); ++k)
      {
        const auto           &idx = bond_list.indices(k);
        const auto           &ids = bond_list.ids(k);
        const Eigen::Vector3d d   = separation(context, idx[0], idx[1]);
        const Eigen::Vector3d e   = d / d.norm();
        const float          *u0 = q.velocity(idx[0]), *u1 = q.velocity(idx[1]);
        const Eigen::Vector3d v(u0[0] - u1[0], u0[1] - u1[1], u0[2] - u1[2]);
        Eigen::Vector3d       fd = -gT * v - gC * v.dot(e) * e;
        const auto            w  = variates(key, ids[0], ids[1]);
        Eigen::Matrix3d       W;
        W << w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8];
        const double          trace = W.trace() / 3;
        const Eigen::Matrix3d S  = 0.5 * (W + W.transpose()) - trace * Eigen::Matrix3d::Identity();
        Eigen::Vector3d       fr = scale * (a * S * e + b * trace * e);
        if (!bond_weights.empty())
          {
            // gamma times w, sigma times sqrt(w): fluctuation-dissipation for the bond.
            fd *= bond_weights[k];
            fr *= std::sqrt(bond_weights[k]);
          }
        const Eigen::Vector3d f = fd + fr;
        forces.add(idx[0], f[0], f[1], f[2]);
        forces.add(idx[1], -f[0], -f[1], -f[2]);
        if (context.tallies)
          {
            tally_tuple<2>(context,
                           idx,
                           {{d, Eigen::Vector3d::Zero()}},
                           {{fd, -fd}},
                           0,
                           VirialPart::dissipative);
            tally_tuple<2>(
                context, idx, {{d, Eigen::Vector3d::Zero()}}, {{fr, -fr}}, 0, VirialPart::random);
          }
      }
  }
} // namespace cellmech::particles
