#include "particles/membrane/membrane_wlc_pow.h"

#include "particles/core/instability_error.h"
#include "particles/membrane/membrane_geometry.h"

#include <cmath>
#include <deal.II/base/parameter_handler.h>
#include <sstream>
#include <stdexcept>

namespace cellmech::particles
{
  void
  MembraneWlcPow::Parameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("Shear modulus",
                      "100",
                      dealii::Patterns::Double(0.0),
                      "[energy/length^2] mu0 of the WLC-POW network (eq 6; Figure 4: 5-300); p and "
                      "k_p follow from it and a force-free rest length.");
    prm.declare_entry(
        "x0", "0.45", dealii::Patterns::Double(0.0, 1.0), "[-] l0 / l_max of every edge.");
    prm.declare_entry(
        "Exponent", "2", dealii::Patterns::Double(0.0), "[-] Exponent m of the POW repulsion.");
  }

  void
  MembraneWlcPow::Parameters::parse_parameters(const dealii::ParameterHandler &prm)
  {
    mu0 = prm.get_double("Shear modulus");
    x0  = prm.get_double("x0");
    m   = prm.get_double("Exponent");
  }

  MembraneWlcPow::BondConstants
  MembraneWlcPow::derive(double kBT, double mu0, double x0, double m, double l0)
  {
    if (!(x0 > 0 && x0 < 1) || !(mu0 > 0) || !(l0 > 0) || !(m > 0))
      throw std::invalid_argument("WLC-POW: need 0 < x0 < 1, mu0 > 0, l0 > 0, m > 0");
    const double  u = 1 - x0;
    const double  B = 1 / (4 * u * u) - 0.25 + x0;
    const double  C = x0 / (2 * u * u * u) - 1 / (4 * u * u) + 0.25;
    BondConstants b;
    b.l0    = l0;
    b.l_max = l0 / x0;
    b.p     = std::sqrt(3.0) * kBT * (C + (m + 1) * B) / (4 * l0 * mu0);
    b.kp    = std::pow(l0, m) * kBT / b.p * B;
    return b;
  }

  double
  MembraneWlcPow::bond_energy(const BondConstants &b, double kBT, double m, double l)
  {
    const double x     = l / b.l_max;
    const double u_wlc = kBT * b.l_max / (4 * b.p) * x * x * (3 - 2 * x) / (1 - x);
    const double u_pow = m == 1 ? -b.kp * std::log(l) : b.kp / ((m - 1) * std::pow(l, m - 1));
    return u_wlc + u_pow;
  }

  double
  MembraneWlcPow::bond_tension(const BondConstants &b, double kBT, double m, double l)
  {
    const double x = l / b.l_max, u = 1 - x;
    return kBT / b.p * (1 / (4 * u * u) - 0.25 + x) - b.kp / std::pow(l, m);
  }

  MembraneWlcPow::MembraneWlcPow(const MembraneMesh   &mesh,
                                 const ParticleSystem &system,
                                 const Box            &box,
                                 const Parameters     &parameters)
      : prm(parameters)
  {
    const auto          ids = mesh.edge_ids();
    std::vector<double> length(ids.size());
    double              mean = 0;
    for (std::size_t k = 0; k < ids.size(); ++k)
      {
        const auto i = system.index(ids[k][0]), j = system.index(ids[k][1]);
        double     dx = system.x[i] - system.x[j], dy = system.y[i] - system.y[j],
               dz = system.z[i] - system.z[j], dv = 0;
        box.minimum_image(dx, dy, dz, dv, system.time);
        length[k] = std::sqrt(dx * dx + dy * dy + dz * dz);
        mean += length[k] / ids.size();
      }
    const double uniform = prm.rest_length > 0 ? prm.rest_length : mean;
    for (std::size_t k = 0; k < ids.size(); ++k)
      {
        bond_list.add(ids[k]);
        bond_constants.push_back(
            derive(prm.kBT, prm.mu0, prm.x0, prm.m, prm.stress_free ? length[k] : uniform));
      }
    bond_list.refresh(system);
  }

  void
  MembraneWlcPow::compute(const ForceContext &context, ForceBuffer &forces)
  {
    const std::size_t n             = bond_list.size();
    std::size_t       failed        = n;
    double            failed_length = 0;
    for (std::size_t k = 0; k < n; ++k)
      {
        const auto           &idx = bond_list.indices(k);
        const Eigen::Vector3d d   = separation(context, idx[0], idx[1]);
        const double          l   = d.norm();
        const BondConstants  &b   = bond_constants[k];
        if (!(l < b.l_max))
          {
            failed        = k;
            failed_length = l;
            break;
          }
        // Tension > 0 pulls the two ends together.
        const double t = bond_tension(b, prm.kBT, prm.m, l);
        // Weighted: the force and energy of the bond times its weight (WLC and POW alike);
        // unweighted, the very expressions of before.
        const bool      weighted = !bond_weights.empty();
        Eigen::Vector3d fi       = -t / l * d;
        if (weighted && blend == Blending::force)
          {
            std::array<Eigen::Vector3d, 2> f = {{fi, -fi}};
            const double                   w = weigh_members<2>(f, bond_weights, k);
            forces.add(idx[0], f[0][0], f[0][1], f[0][2]);
            forces.add(idx[1], f[1][0], f[1][1], f[1][2]);
            if (context.tallies)
              tally_tuple<2>(context,
                             idx,
                             {{d, Eigen::Vector3d::Zero()}},
                             f,
                             w * bond_energy(b, prm.kBT, prm.m, l));
            continue;
          }
        if (weighted)
          fi *= bond_weights[k];
        forces.add(idx[0], fi[0], fi[1], fi[2]);
        forces.add(idx[1], -fi[0], -fi[1], -fi[2]);
        if (context.tallies)
          tally_tuple<2>(context,
                         idx,
                         {{d, Eigen::Vector3d::Zero()}},
                         {{fi, -fi}},
                         weighted ? bond_weights[k] * bond_energy(b, prm.kBT, prm.m, l)
                                  : bond_energy(b, prm.kBT, prm.m, l));
      }
    if (failed < n)
      {
        const auto        &ids = bond_list.ids(failed);
        std::ostringstream what;
        what << "membrane WLC bond between particles " << ids[0] << " and " << ids[1]
             << " reached length " << failed_length
             << " >= l_max = " << bond_constants[failed].l_max
             << " (the worm-like chain has no finite energy there; reduce the time step or the "
                "load, or enable rupture below l_max)";
        throw InstabilityError(what.str());
      }
  }

  void
  MembraneWlcPow::set_weight_field(const WeightField    &field,
                                   const ParticleSystem &system,
                                   const Box            &box,
                                   const Blending        blending)
  {
    blend        = blending;
    bond_weights = blended_weights(field, bond_list, system, box, all_members<2>(), name(), blend);
  }

  void
  MembraneWlcPow::write_state(io::Hdf5File &file, const std::string &group) const
  {
    write_weights(file,
                  group + (blend == Blending::force ? "bond_end_weights" : "bond_weights"),
                  bond_weights);
    bond_list.write(file, group + "bonds");
    std::vector<double> c;
    for (const auto &b : bond_constants)
      c.insert(c.end(), {b.l0, b.l_max, b.p, b.kp});
    file.write_matrix(group + "bond_constants", c, 4);
  }

  void
  MembraneWlcPow::read_state(const io::Hdf5File &file, const std::string &group)
  {
    bond_list.read(file, group + "bonds");
    const auto c = file.read<double>(group + "bond_constants");
    if (c.size() != 4 * bond_list.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               "bond_constants does not match the bond list");
    bond_constants.resize(bond_list.size());
    for (std::size_t k = 0; k < bond_list.size(); ++k)
      bond_constants[k] = {c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]};
    bond_weights = read_blended_weights(
        file, group + "bond_weights", group + "bond_end_weights", bond_list.size(), 2, blend);
  }
} // namespace cellmech::particles
