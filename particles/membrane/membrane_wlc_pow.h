#pragma once
// The membrane's in-plane elasticity: every edge is a worm-like chain (attractive) plus a power-law
// repulsion (Fedosov, Caswell & Karniadakis, Biophys. J. 98, 2010; paper eq 6):
//   U_wlc = kBT l_max / (4 p) (3 x^2 - 2 x^3) / (1 - x),   x = l / l_max,
//   U_pow = k_p / ((m - 1) l^(m-1))   (m != 1;  -k_p ln l for m = 1).
// The scene gives mu0, x0 = l0 / l_max and m; p and k_p follow from two conditions: the rest length
// l0 is force-free, k_p = l0^m kBT/p (1/(4(1-x0)^2) - 1/4 + x0), and the linear shear modulus of
// the hexagonal network equals mu0 (eq 6), which gives
//   p = sqrt(3) kBT (C + (m + 1) B) / (4 l0 mu0),  B = 1/(4(1-x0)^2) - 1/4 + x0,
//                                                  C = x0/(2(1-x0)^3) - 1/(4(1-x0)^2) + 1/4.
// With the stress-free option each edge has its own l0 (its initial length), l_max = l0 / x0 and
// its own p, k_p, so every edge is force-free at the start and the network modulus is mu0. A bond
// at or beyond l_max has no finite energy: compute() throws InstabilityError naming it. With a
// weight field (particles/core/weight_field.h) each bond's WLC and POW parts, energy and virial are
// multiplied by the field's value at the bond's midpoint in the positions of set_weight_field().

#include "particles/core/topology.h"
#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"
#include "particles/membrane/membrane_mesh.h"

#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::particles
{
  class MembraneWlcPow : public ForceTerm
  {
  public:
    struct BondConstants
    {
      double l0 = 1, l_max = 2.2, p = 1, kp = 1;
    };

    struct Parameters
    {
      double kBT = 1;
      double mu0 = 100;
      double x0  = 1 / 2.2;
      double m   = 2;
      /// Each edge's initial length is its rest length; otherwise all edges share rest_length.
      bool   stress_free = true;
      double rest_length = 0; ///< used when !stress_free; 0: the mean initial edge length

      /// Declares Shear modulus, x0, Exponent (kBT comes from Pair DPD) in the current subsection
      /// (the scene's `Membrane`), with Table 1 values as defaults.
      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(const dealii::ParameterHandler &prm);
    };

    /// p and k_p of a bond with rest length l0 (see the header comment).
    static BondConstants
    derive(double kBT, double mu0, double x0, double m, double l0);

    /// Energy and force magnitude along the bond (positive = attractive, toward the partner).
    static double
    bond_energy(const BondConstants &b, double kBT, double m, double l);
    static double
    bond_tension(const BondConstants &b, double kBT, double m, double l);

    /// Bonds on the mesh's edges; the initial lengths are taken from the particles (minimum image
    /// in `box`).
    MembraneWlcPow(const MembraneMesh   &mesh,
                   const ParticleSystem &system,
                   const Box            &box,
                   const Parameters     &parameters);

    std::string
    name() const override
    {
      return "membrane wlc pow";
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

    /// Weigh every bond by `field` at its midpoint (energy blending) or at each of its ends
    /// (force blending) in the current positions (see particles/core/weight_field.h); the weights
    /// go into checkpoints, and read_state() restores them (set the blending first).
    void
    set_weight_field(const WeightField    &field,
                     const ParticleSystem &system,
                     const Box            &box,
                     Blending              blending = Blending::energy);

    /// Per-bond weights in the order of bonds(), two a bond under force blending; empty when
    /// unweighted (every weight 1).
    const std::vector<double> &
    weights() const
    {
      return bond_weights;
    }

    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    const Topology<2> &
    bonds() const
    {
      return bond_list;
    }
    const BondConstants &
    constants(std::size_t k) const
    {
      return bond_constants[k];
    }
    const Parameters &
    parameters() const
    {
      return prm;
    }

    /// Remove the bonds for which broken(k) is true (rupture); returns how many.
    template <typename Predicate>
    std::size_t
    remove_bonds(Predicate broken)
    {
      std::size_t out = 0;
      for (std::size_t k = 0; k < bond_constants.size(); ++k)
        if (!broken(k))
          bond_constants[out++] = bond_constants[k];
      bond_constants.resize(out);
      compact_weights(bond_weights, [&](std::size_t k) { return !broken(k); });
      return bond_list.keep_if([&](std::size_t k) { return !broken(k); });
    }

  private:
    Parameters                 prm;
    Topology<2>                bond_list;
    std::vector<BondConstants> bond_constants;
    std::vector<double>        bond_weights; ///< empty: unweighted
    Blending                   blend = Blending::energy;
  };
} // namespace cellmech::particles
