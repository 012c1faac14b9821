#pragma once
// Membrane viscosity: a dissipative and a random force on every edge (Fedosov et al. 2010,
// Espanol's fluid-particle model):
//   F_D = -gamma_T v_ij - gamma_C (v_ij . e_ij) e_ij,
//   F_R dt = sqrt(2 kBT) ( sqrt(2 gamma_T) dW^S_ij + sqrt(3 gamma_C - gamma_T) tr[dW_ij]/3 1 ) .
//   e_ij,
// dW_ij a 3x3 matrix of independent Wiener increments, dW^S its traceless symmetric part, e_ij the
// unit bond vector. The covariance of F_R is then 2 kBT (gamma_T 1 + gamma_C e e^T) / dt, which is
// fluctuation-dissipation for F_D (docs/membrane.md has the two-line proof); 3 gamma_C >= gamma_T.
// The membrane viscosity is eta_m = sqrt(3) (gamma_T + gamma_C / 4); the scene gives eta_m and the
// ratio gamma_C / gamma_T (Fedosov: 1/3). The nine variates of a bond at a step are Philox-4x32 of
// (min id, max id, k) under the key of RandomStream::membrane_bonds: never the DPD noise of the
// same pair, independent of thread count and order, and restart-exact. With a weight field
// (particles/core/weight_field.h) a bond of weight w has gamma_T, gamma_C times w and its random
// force times sqrt(w): the covariance of F_R is then 2 kBT w (gamma_T 1 + gamma_C e e^T) / dt,
// fluctuation-dissipation bond by bond.

#include "particles/core/topology.h"
#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"
#include "particles/membrane/membrane_mesh.h"

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class MembraneViscousBonds : public ForceTerm
  {
  public:
    struct Parameters
    {
      double kBT   = 1;
      double eta_m = 1;         ///< membrane viscosity
      double ratio = 1.0 / 3.0; ///< gamma_C / gamma_T, at least 1/3

      /// Declares Membrane viscosity, Gamma ratio (kBT comes from Pair DPD) in the current
      /// subsection (the scene's `Membrane`), with Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    MembraneViscousBonds(const MembraneMesh   &mesh,
                         const ParticleSystem &system,
                         const Parameters     &p);

    std::string
    name() const override
    {
      return "membrane viscous bonds";
    }
    const char *
    timer_section() const override
    {
      return "membrane";
    }
    void
    compute(const ForceContext &context, ForceBuffer &forces) override;
    void
    on_reorder(const ParticleSystem &system) override
    {
      bond_list.refresh(system);
    }
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      bond_list.write(file, group + "bonds");
      write_weights(file, group + "bond_weights", bond_weights);
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override
    {
      bond_list.read(file, group + "bonds");
      bond_weights = read_weights(file, group + "bond_weights", bond_list.size());
    }

    /// Weigh every bond by `field` at its midpoint in the current positions (see
    /// particles/core/weight_field.h); the weights go into checkpoints.
    void
    set_weight_field(const WeightField &field, const ParticleSystem &system, const Box &box)
    {
      bond_weights = field ? tuple_weights(field, bond_list, system, box, all_members<2>(), name())
                           : std::vector<double>{};
    }

    /// Per-bond weights in the order of bonds(); empty when unweighted (every weight 1).
    const std::vector<double> &
    weights() const
    {
      return bond_weights;
    }

    double
    gamma_T() const
    {
      return gT;
    }
    double
    gamma_C() const
    {
      return gC;
    }
    const Topology<2> &
    bonds() const
    {
      return bond_list;
    }

    /// Remove the bond between the particles with ids a and b, if present (rupture).
    bool
    remove_bond(std::uint32_t a, std::uint32_t b);

    /// The nine unit-variance variates of bond (a, b) at a step key (tests).
    static std::array<double, 9>
    variates(std::uint32_t key, std::uint32_t a, std::uint32_t b);

  private:
    Parameters          prm;
    double              gT = 0, gC = 0;
    Topology<2>         bond_list;
    std::vector<double> bond_weights; ///< empty: unweighted
  };
} // namespace cellmech::particles
