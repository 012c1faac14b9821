#pragma once
// The particle side of the handshake (weak coupling of the bridging-domain kind, with the
// tether acting on the coarse motion only). For the handshake particles a (reference position
// X_a, displacement u_a = x_a - X_a, velocity v_a) and the finite-element displacement and
// velocity at their reference positions (targets ubar_a, vbar_a, set by the coupled driver from
// the continuum's evaluate):
//
//   coarse mismatch   delta  = N P (u - ubar),      delta' = N P (v - vbar)
//                     (= N P u - ubar when P is exact: P reproduces the FE field ubar = N u_h)
//   FE-side load      g_a    = beta_a (k delta_a + c delta'_a),    beta_a = 1 - alpha(X_a)
//   tether force      f      = -N (N^T N)^-1 N^T g        (= -P^T N^T g: the tether energy
//                                                          0.5 k sum_a beta_a |delta_a|^2 is
//                                                          a function of P u only)
//   fine friction     f'     = -(I - N P)[gamma B (I - N P) v - sqrt(2 gamma kBT / dt) B^1/2 xi]
//
// g is the load the tether puts on the continuum at X_a: the tether forces on the particles and
// g are equal and opposite (N^T of a partition of unity). The coupled driver applies its spring
// part to the continuum implicitly (point springs beta_a k to the mean N P u of a window) and
// keeps the damping on the particle side (coupling/coupled_driver.h). The fine friction damps only
// what the finite elements cannot represent (outgoing short waves) and its noise, with the same
// symmetric idempotent I - N P, holds the temperature (fluctuation-dissipation exactly); it never
// reaches the finite elements. xi is counter-based, keyed on (seed, step, particle id), so runs do
// not depend on the thread count or a restart.

#include "coupling/coarse_projection.h"
#include "coupling/handshake_zone.h"
#include "coupling/patch_constraint.h"
#include "particles/forces/force_term.h"
#include "particles/plugins/engine_plugin.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::coupling
{
  struct TetherParameters
  {
    double stiffness     = 100; ///< k [force/length] per particle at beta = 1
    double damping       = 10;  ///< c [force time/length] per particle at beta = 1
    double fine_friction = 5;   ///< gamma [force time/length] at beta = 1
    double ridge         = 0;   ///< of the projection (CoarseProjection); 0: exact
    double kBT           = 1;   ///< set by the case from the scene's temperature

    /// Declares "Tether stiffness", "Tether damping", "Fine friction" and "Projection ridge" in
    /// the current
    /// subsection (the scene's `Coupling`).
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(const dealii::ParameterHandler &prm);
  };

  class HandshakeTether : public particles::ForceTerm
  {
  public:
    /// `ids`: the handshake particles, whose current (unwrapped) positions are their reference
    /// positions; `anchors`: where the continuum meets each of them (its points for N, the
    /// targets and the loads: the reference positions, or those pulled just inside a mesh whose
    /// faces are chords of a curved surface); `rows`: N at the anchors, in the same order.
    HandshakeTether(const particles::ParticleSystem                &system,
                    const particles::Box                           &box,
                    const HandshakeZone                            &zone,
                    std::vector<std::uint32_t>                      ids,
                    std::vector<continuum::Vec3>                    anchors,
                    const std::vector<continuum::InterpolationRow> &rows,
                    const TetherParameters                         &parameters);

    std::string
    name() const override
    {
      return "handshake tether";
    }
    const char *
    timer_section() const override
    {
      return "coupling";
    }
    bool
    conserves_momentum() const override
    {
      return false;
    }

    /// The finite-element displacement and velocity at the reference positions at `time`; with
    /// `extrapolate` the target moves on with the velocity until the next call (else it is
    /// frozen).
    void
    set_targets(const std::vector<continuum::Vec3> &displacement,
                const std::vector<continuum::Vec3> &velocity,
                double                              time,
                bool                                extrapolate);

    void
    compute(const particles::ForceContext &context, particles::ForceBuffer &forces) override;

    void
    write_state(particles::io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const particles::io::Hdf5File &file, const std::string &group) override;

    const std::vector<std::uint32_t> &
    ids() const
    {
      return particle_ids;
    }
    /// Reference positions, one row per handshake particle.
    const std::vector<continuum::Vec3> &
    reference_points() const
    {
      return reference;
    }
    /// The continuum's points of the handshake particles (evaluate, point springs).
    const std::vector<continuum::Vec3> &
    anchor_points() const
    {
      return anchors;
    }
    const std::vector<double> &
    beta() const
    {
      return tether_weight;
    }
    const TetherParameters &
    parameters() const
    {
      return prm;
    }
    const CoarseProjection &
    projection() const
    {
      return coarse;
    }
    /// g of the last evaluation: the load on the finite elements at the reference points.
    const Field3 &
    last_load() const
    {
      return load;
    }
    /// N P u of the last evaluation: the coarse displacement at the reference points.
    const Field3 &
    last_coarse_displacement() const
    {
      return coarse_displacement;
    }
    /// Tether forces on the particles of the last evaluation (without the fine friction):
    /// -N P of the load, computed on request (the step applies it summed with the friction).
    Field3
    last_tether_forces() const;
    /// The tether energy 0.5 k sum beta |delta|^2 of the last evaluation.
    double
    last_energy() const
    {
      return energy;
    }

  private:
    std::vector<std::uint32_t>   particle_ids;
    std::vector<continuum::Vec3> reference;
    std::vector<continuum::Vec3> anchors;
    std::vector<double>          tether_weight; ///< beta_a
    CoarseProjection             coarse;
    TetherParameters             prm;

    Field3 target_u, target_v;
    double target_time = 0;
    bool   extrapolate = false;

    Field3 load, coarse_displacement;
    double energy = 0;
  };

  /// Averages the tether's load on the finite elements (and what the continuum needs to apply it
  /// implicitly: the coarse displacement) over the steps of a coupling window
  /// (the step's own force evaluation, not the extra ones of a set-up or an observation).
  class WindowLoadAverage : public particles::EnginePlugin
  {
  public:
    explicit WindowLoadAverage(const HandshakeTether &tether)
        : tether(tether)
    {
    }
    std::string
    name() const override
    {
      return "handshake load average";
    }
    void
    end_of_step(particles::PluginContext &) override;
    /// The partial sums of a window not yet complete (a checkpoint inside it).
    void
    write_state(particles::io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const particles::io::Hdf5File &file, const std::string &group) override;
    /// The means since the last reset (zero before any step) of the load g and of the coarse
    /// displacement (the continuum's point-spring anchors).
    Field3
    mean() const
    {
      return average(sum);
    }
    Field3
    mean_coarse_displacement() const
    {
      return average(coarse_sum);
    }

    /// Mean tether energy over the same steps.
    double
    mean_energy() const
    {
      return steps ? energy_sum / steps : 0.0;
    }
    /// Average the cap's part of a coupled constraint (its volume, its area) too
    /// (mean_patch_part).
    void
    average_constraint(const PatchConstraint &term)
    {
      constraints.push_back({&term, 0.0});
    }
    /// Mean M_p of `term` over the same steps (its current value before any step; 0 for a term
    /// not averaged).
    double
    mean_patch_part(const PatchConstraint &term) const;
    void
    reset();

  private:
    Field3
    average(const Field3 &total) const;

    const HandshakeTether &tether;
    Field3                 sum, coarse_sum;
    double                 energy_sum = 0;
    /// Each averaged constraint with the sum of its M_p.
    std::vector<std::pair<const PatchConstraint *, double>> constraints;
    unsigned int                                            steps = 0;
  };
} // namespace cellmech::coupling
