#pragma once
// A constraint a coupled cell keeps over both of its halves (docs/coupling.md, "Volume and
// area"): a closed cell holds a measure M of its surface (its volume, its area) with
// U = k (M - M0)^2 / (2 M0), but in a coupled cell the surface is partly the particle cap and
// partly the finite-element ball. Each half takes its part of M, weighted by the blending
// weights, which add up to one in the handshake shell:
//
//   M = M_p(x) + M_s(u),  M_p = sum_t alpha_t m(x_a, x_b, x_c)
//
// over the cap's triangles (alpha_t at the centroid as built), M_s the ball's part weighted by
// 1 - alpha (ViscoelasticSolid::set_volume_coupling / set_area_coupling). The conjugate force
// p = k (M - M0) / M0 (a pressure for the volume, a tension for the area) acts on both: -p alpha_t
// dm/dx on the particles, with M_s that of the last continuum window (moved on with its rate when
// the targets are), and -p (1 - alpha) dM_s/du on the ball, implicitly, with M_p the mean over the
// window's particle steps (WindowLoadAverage). The triangle measure m is the derived class's.
// Under force blending (particles::Blending::force) the force on corner a of a triangle is
// -p alpha(x_a) dm/dx_a instead, alpha at the corner's position as built, as the membrane's own
// terms weigh their members; M_p keeps the centroid weights (a measure, not a force).

#include "coupling/handshake_zone.h"
#include "particles/core/topology.h"
#include "particles/core/weight_field.h"
#include "particles/forces/force_term.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cellmech::coupling
{
  class PatchConstraint : public particles::ForceTerm
  {
  public:
    const char *
    timer_section() const override
    {
      return "coupling";
    }
    void
    on_reorder(const particles::ParticleSystem &system) override
    {
      triangles.refresh(system);
    }
    void
    compute(const particles::ForceContext &context, particles::ForceBuffer &forces) override;
    void
    write_state(particles::io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const particles::io::Hdf5File &file, const std::string &group) override;

    /// M_p of the current positions.
    double
    patch_part(const particles::ParticleSystem &system, const particles::Box &box) const;
    /// The ball's part M_s and its rate at `time` (after each continuum window); with
    /// `extrapolate` M_s moves on with the rate until the next call.
    void
    set_continuum_part(double value, double rate, double time, bool extrapolate);
    void
    set_target(double M0)
    {
      target_value = M0;
    }
    double
    target() const
    {
      return target_value;
    }
    double
    stiffness() const
    {
      return k;
    }
    particles::Blending
    blending() const
    {
      return corner_weight.empty() ? particles::Blending::energy : particles::Blending::force;
    }
    /// M_p and p of the last evaluation.
    double
    last_patch_part() const
    {
      return last_part;
    }
    double
    last_pressure() const
    {
      return pressure;
    }

  protected:
    /// `cap`: the cap's triangles (particle ids, outward oriented); `origin`: the point the
    /// positions are taken from (the cell centre; the volume's origin).
    PatchConstraint(const std::vector<std::array<std::uint32_t, 3>> &cap,
                    const particles::ParticleSystem                 &system,
                    const particles::Box                            &box,
                    const HandshakeZone                             &zone,
                    const Eigen::Vector3d                           &origin,
                    double                                           stiffness,
                    std::string                                      state_name,
                    particles::Blending                              blending);

    /// m of one triangle, positions from the origin, with its gradient if `grad`.
    virtual double
    triangle_measure(const std::array<Eigen::Vector3d, 3> &r,
                     std::array<Eigen::Vector3d, 3>       *grad) const = 0;

  private:
    std::array<Eigen::Vector3d, 3>
    corners(const particles::ParticleSystem &system,
            const particles::Box            &box,
            std::size_t                      triangle) const;

    particles::Topology<3> triangles;
    std::vector<double>    weight;        ///< alpha_t
    std::vector<double>    corner_weight; ///< force blending: alpha at the corners, 3 a triangle
    Eigen::Vector3d        origin;
    double                 k;
    std::string            state_name;
    double                 target_value   = 0;
    double                 continuum_part = 0, continuum_rate = 0, continuum_time = 0;
    bool                   extrapolate = false;
    double                 last_part = 0, pressure = 0;
    std::vector<std::array<Eigen::Vector3d, 3>> gradients; ///< compute()'s scratch
  };
} // namespace cellmech::coupling
