#pragma once
// The volume constraint of a coupled cell (docs/coupling.md, "Volume"): a closed cell keeps its
// volume, U = k_v (V - V0)^2 / (2 V0), but in a coupled cell its surface is partly the particle
// cap and partly the finite-element ball. Both take their part of V over the same origin o (the
// cell centre), weighted by the blending weights, which add up to one in the handshake shell:
//
//   V = V_p(x) + V_s(u),  V_p = sum_t alpha_t (x_a - o) . ((x_b - o) x (x_c - o)) / 6
//
// over the cap's triangles (alpha_t at the centroid as built), V_s the ball's boundary weighted
// by 1 - alpha (ViscoelasticSolid::set_volume_coupling). The pressure p = k_v (V - V0) / V0 acts
// on both: -p alpha_t dV_t/dx on the particles, with V_s that of the last continuum window
// (moved on with its rate when the targets are), and -p (1 - alpha) N on the ball, implicitly,
// with V_p the mean over the window's particle steps (WindowLoadAverage).

#include "coupling/handshake_zone.h"
#include "particles/core/topology.h"
#include "particles/forces/force_term.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cellmech::coupling
{
  class PatchVolume : public particles::ForceTerm
  {
  public:
    /// `triangles`: the cap's triangles (particle ids, outward oriented); their weights are
    /// alpha at the centroids of the current positions (as built); `origin`: o.
    PatchVolume(const std::vector<std::array<std::uint32_t, 3>> &triangles,
                const particles::ParticleSystem                 &system,
                const particles::Box                            &box,
                const HandshakeZone                             &zone,
                const Eigen::Vector3d                           &origin,
                double                                           kv);

    std::string
    name() const override
    {
      return "coupled volume";
    }
    const char *
    timer_section() const override
    {
      return "coupling";
    }
    /// The pressure acts across an open cap: the forces on the particles alone do not sum to
    /// zero (the ball takes the rest).
    bool
    conserves_momentum() const override
    {
      return false;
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

    /// V_p of the current positions.
    double
    patch_volume(const particles::ParticleSystem &system, const particles::Box &box) const;
    /// The ball's part V_s and its rate at `time` (after each continuum window); with
    /// `extrapolate` V_s moves on with the rate until the next call.
    void
    set_continuum_part(double volume, double rate, double time, bool extrapolate);
    void
    set_target_volume(double V0)
    {
      target = V0;
    }
    double
    target_volume() const
    {
      return target;
    }
    double
    stiffness() const
    {
      return kv;
    }
    /// V_p and p of the last evaluation.
    double
    last_patch_volume() const
    {
      return last_volume;
    }
    double
    last_pressure() const
    {
      return pressure;
    }

  private:
    particles::Topology<3> triangles;
    std::vector<double>    weight; ///< alpha_t
    Eigen::Vector3d        origin;
    double                 kv;
    double                 target           = 0;
    double                 continuum_volume = 0, continuum_rate = 0, continuum_time = 0;
    bool                   extrapolate = false;
    double                 last_volume = 0, pressure = 0;
  };
} // namespace cellmech::coupling
