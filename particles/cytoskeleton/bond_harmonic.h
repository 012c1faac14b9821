#pragma once
// Harmonic bonds of the filament network (paper eq 7): filament bonds (k_f) between neighbouring
// beads of a filament, ACP bonds (k_A) between an ACP and the bead it holds, and filament-membrane
// links. The paper's convention has no factor 1/2:
//   U = k (r - r0)^2,   F_a = -2 k (r - r0) r^,   r = x_a - x_b,
// so the Table 1 values (k_f = 8e4, k_A = 8e3) enter as written and the spring constant in the
// usual 1/2 k x^2 sense is 2k. Each bond carries its own rest length (filaments differ in bead
// spacing). Bonds are stored by particle id (Topology<2>) and may be added and removed during the
// run (binding kinetics); the bond list and rest lengths go into checkpoints. With a weight field
// (particles/core/weight_field.h) each bond's force, energy and virial are multiplied by the
// field's value at its midpoint: for the bonds present, in the positions of set_weight_field(); for
// a bond added later, in the positions when it is added (or, by the add_bond that has no
// positions, at the next compute()). With force blending (Blending::force) the force on each end
// is multiplied by the field's value at that end instead. The weights go into checkpoints with
// the bonds.

#include "particles/core/topology.h"
#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace cellmech::particles::cytoskeleton
{
  class BondHarmonic : public ForceTerm
  {
  public:
    /// `max_length`: a bond longer than this is over-stretched (InstabilityError).
    BondHarmonic(std::string term_name,
                 double      k,
                 double      max_length = std::numeric_limits<double>::infinity());

    std::string
    name() const override
    {
      return term_name;
    }
    const char *
    timer_section() const override
    {
      return "bonded";
    }

    void
    add_bond(std::uint32_t id_a, std::uint32_t id_b, double rest_length);
    /// The same, weighing the bond at its midpoint in `system`'s positions now if a weight field
    /// is set (binding kinetics).
    void
    add_bond(std::uint32_t         id_a,
             std::uint32_t         id_b,
             double                rest_length,
             const ParticleSystem &system,
             const Box            &box);

    /// Weigh every bond by `field` at its midpoint (energy blending) or at each of its ends
    /// (force blending) in the current positions, and the bonds added from now on at theirs; an
    /// empty field makes the term unweighted again. Before a restart, set the field first:
    /// read_state() then restores the checkpoint's weights.
    void
    set_weight_field(const WeightField    &field,
                     const ParticleSystem &system,
                     const Box            &box,
                     Blending              blending = Blending::energy);
    /// Per-bond weights in the order of bonds(); empty when unweighted (every weight 1), and
    /// under force blending two a bond (its ends in bond order).
    const std::vector<double> &
    weights() const
    {
      return bond_weights;
    }
    Blending
    blending() const
    {
      return blend;
    }

    /// Remove every bond for which remove(k) is true; returns how many were removed.
    std::size_t
    remove_bonds_if(const std::function<bool(std::size_t)> &remove);

    /// Move every rest length above `target` down by at most `step` (a relaxation that pulls
    /// as-built stretched bonds to their rest length gradually); returns how many are still above.
    std::size_t
    shrink_rest_lengths(double target, double step);

    const Topology<2> &
    bonds() const
    {
      return topology;
    }
    double
    rest_length(std::size_t k) const
    {
      return r0[k];
    }
    double
    stiffness() const
    {
      return k;
    }

    void
    compute(const ForceContext &context, ForceBuffer &forces) override;
    void
    on_reorder(const ParticleSystem &system) override;
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    /// Energy of one bond and the force on its first particle for separation d = x_a - x_b.
    static double
    bond_energy(double k, double r0, double r)
    {
      return k * (r - r0) * (r - r0);
    }

  private:
    std::string         term_name;
    double              k;
    double              max_length;
    Topology<2>         topology;
    std::vector<double> r0;
    WeightField         weight_field;
    std::vector<double> bond_weights; ///< empty: unweighted; NaN: not yet weighed
    Blending            blend           = Blending::energy;
    bool                pending_weights = false; ///< some bonds wait for their weight

    /// Weights a bond: 1, or 2 under force blending.
    std::size_t
    stride() const
    {
      return blend == Blending::force ? 2 : 1;
    }
    /// The weights of bond `b` from `field` in the current positions.
    void
    weigh_bond(std::size_t b, const ParticleSystem &system, const Box &box);

    void
    weigh_pending(const ParticleSystem &system, const Box &box);
  };
} // namespace cellmech::particles::cytoskeleton
