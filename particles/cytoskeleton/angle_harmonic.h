#pragma once
// Harmonic angles of the filament network (paper eq 7 without 1/2): filament bending (k_fbend,
// theta0 = pi: straight filaments) between three consecutive beads, and ACP-filament bending
// (k_f-A) between a filament neighbour, the bead an ACP holds and the ACP.
//   U = k (theta - theta0)^2,   theta = angle at the middle particle b of the triple (a, b, c).
// theta is computed as atan2(|u x v|, u . v) (accurate at 0 and pi, where acos loses half its
// digits), and the force is written as -(dU/dtheta / sin theta) (cos theta u^ - v^)/|u| for the
// end a (likewise for c). Where sin theta -> 0 with theta0 at that same degenerate angle, the ratio
// (theta - theta0)/sin theta tends to +-1 and is evaluated by its limit, so a straight filament at
// theta0 = pi has finite (zero) forces; with theta0 elsewhere the degenerate configuration is a
// maximum of U whose gradient direction is undefined, and sin theta is floored (1e-8) there. The
// force stays bounded in every case, |F_a| = 2k |theta - theta0| / |u|, because
// |cos theta u^ - v^| = sin theta exactly. With a weight field (particles/core/weight_field.h)
// each angle's forces, energy and virial are multiplied by the field's value at the centroid of its
// three particles: for the angles present, in the positions of set_weight_field(); for an angle
// added later (binding kinetics), in the positions of the next compute(). The weights go into
// checkpoints with the angles.

#include "particles/core/topology.h"
#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"

#include <functional>
#include <string>
#include <vector>

namespace cellmech::particles::cytoskeleton
{
  class AngleHarmonic : public ForceTerm
  {
  public:
    AngleHarmonic(std::string term_name, double k);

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

    /// Angle at `middle` between the arms to `end_a` and `end_c`, rest angle theta0 [rad].
    void
    add_angle(std::uint32_t end_a, std::uint32_t middle, std::uint32_t end_c, double theta0);

    std::size_t
    remove_angles_if(const std::function<bool(std::size_t)> &remove);

    /// Weigh every angle by `field` at its centroid (energy blending) or at each of its three
    /// particles (force blending) in the current positions, and the angles added from now on at
    /// theirs; an empty field makes the term unweighted again. Before a restart, set the field
    /// first: read_state() then restores the checkpoint's weights.
    void
    set_weight_field(const WeightField    &field,
                     const ParticleSystem &system,
                     const Box            &box,
                     Blending              blending = Blending::energy);
    /// Per-angle weights in the order of angles(), three an angle (its ends and middle in angle
    /// order) under force blending; empty when unweighted (every weight 1).
    const std::vector<double> &
    weights() const
    {
      return angle_weights;
    }

    const Topology<3> &
    angles() const
    {
      return topology;
    }
    double
    rest_angle(std::size_t k) const
    {
      return theta0[k];
    }

    void
    compute(const ForceContext &context, ForceBuffer &forces) override;
    void
    on_reorder(const ParticleSystem &system) override;
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    /// Energy of one angle and the forces on its three members for the arms u = x_a - x_b and
    /// v = x_c - x_b (the reference the kernel uses and tests compare against).
    static double
    angle_forces(double       k,
                 double       theta0,
                 const double u[3],
                 const double v[3],
                 double       f_a[3],
                 double       f_b[3],
                 double       f_c[3]);

  private:
    std::string         term_name;
    double              k;
    Topology<3>         topology;
    std::vector<double> theta0;
    WeightField         weight_field;
    std::vector<double> angle_weights; ///< empty: unweighted; NaN: not yet weighed
    Blending            blend           = Blending::energy;
    bool                pending_weights = false; ///< some angles wait for their weight

    std::size_t
    stride() const
    {
      return blend == Blending::force ? 3 : 1;
    }

    void
    weigh_pending(const ParticleSystem &system, const Box &box);
  };
} // namespace cellmech::particles::cytoskeleton
