#pragma once
// The window loop of a coupled run (staggered, docs/coupling.md): the particles take N_sub steps
// with the handshake tether pulling their coarse motion towards the finite-element field at the
// start of the window (frozen, or moved on with its velocity); then the continuum advances one
// window with the tether's springs acting on it implicitly (point springs from the reference
// positions to the particles' coarse displacement averaged over those steps: a Robin condition,
// stable where the same force as an explicit load is not); then the targets are refreshed from
// the continuum's displacement and velocity at the handshake particles' reference positions.
// Neither half is told it is coupled: the engine sees a force term and a plugin, the solid sees
// point loads and a material weight.

#include "coupling/handshake_tether.h"
#include "coupling/handshake_zone.h"
#include "coupling/patch_area.h"
#include "coupling/patch_volume.h"
#include "particles/core/weight_field.h"
#include "particles/engine.h"

#include <deal.II/base/timer.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
}

namespace cellmech::coupling
{
  /// Every entry of the scene's `Coupling` section.
  struct CouplingParameters
  {
    HandshakeZone       zone;
    TetherParameters    tether;
    unsigned int        substeps          = 20;   ///< N_sub particle steps per continuum window
    bool                extrapolate       = true; ///< move the targets on with the FE velocity
    double              material_floor    = 1e-3; ///< smallest weight of the FE material (inside P)
    bool                volume_constraint = false; ///< the cell's volume over both halves
    bool                area_constraint   = false; ///< the membrane's area over both halves
    double              patch_friction    = 0;     ///< Langevin zeta on the patch after relaxation
    double              far_membrane      = 1;     ///< the ball's surface membrane moduli, relative
    particles::Blending blending          = particles::Blending::energy; ///< how the weights enter
    double padding_width = 1; ///< force blending: particles of weight 0 beyond H [length]

    /// Declares the subsection `Coupling`.
    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// The weight of the finite-element material, max(1 - alpha, floor).
  std::function<double(const continuum::Vec3 &)>
  material_weight(const HandshakeZone &zone, double floor);

  /// The particles of `system` whose current positions lie in the handshake shell (candidates
  /// restricted by `take`, e.g. the cell's own species).
  std::vector<std::uint32_t>
  handshake_particles(const particles::ParticleSystem              &system,
                      const HandshakeZone                          &zone,
                      const std::function<bool(std::size_t index)> &take = {});

  /// The particles of `system` beyond H whose current positions lie within `width` of its outer
  /// edge (candidates restricted by `take`): the padding of a force-blended patch
  /// (CoupledDriver::set_padding).
  std::vector<std::uint32_t>
  padding_particles(const particles::ParticleSystem              &system,
                    const HandshakeZone                          &zone,
                    double                                        width,
                    const std::function<bool(std::size_t index)> &take = {});

  class CoupledDriver
  {
  public:
    /// The engine and the solid are set up; `tether` is one of the engine's terms and `average`
    /// one of its plugins.
    CoupledDriver(particles::Engine            &engine,
                  continuum::ViscoelasticSolid &solid,
                  HandshakeTether              &tether,
                  WindowLoadAverage            &average,
                  unsigned int                  substeps,
                  bool                          extrapolate);

    /// The cell's volume constraint across both halves (coupling/patch_volume.h): `term` is
    /// one of the engine's terms and the solid's volume coupling is set; from now on each
    /// window hands the continuum the mean of the cap's part and the particles the ball's.
    void
    couple_volume(PatchVolume &term);
    /// The same for the membrane's area (coupling/patch_area.h, the solid's area coupling).
    void
    couple_area(PatchArea &term);

    /// The padding of a force-blended patch (particles::Blending::force): particles beyond H,
    /// of weight 0, within the interaction range of its outer edge, so that every particle of
    /// nonzero weight keeps all its neighbours (the padding atoms of a force-based
    /// quasicontinuum). They belong to the continuum: at every window start their positions and
    /// velocities become the continuum's, X + u(X) and du/dt(X), X their positions now (the
    /// reference state: call it before reading a checkpoint, as the tether is built before).
    /// Within the window they move on with that velocity unless a force acts on them.
    /// `points`: where the continuum is evaluated for each (empty: X itself; a membrane vertex
    /// on the sphere may lie just outside the mesh, as the tether's anchors do).
    void
    set_padding(const std::vector<std::uint32_t>   &ids,
                const std::vector<continuum::Vec3> &points = {});

    /// Targets from the solid's current state, and the padding placed on it (call once before
    /// the first window, and after reading a checkpoint of the solid).
    void
    refresh_targets();

    /// What advance did: the particle steps taken and, when a plugin stopped the particles,
    /// its reason.
    struct Advance
    {
      std::uint64_t              steps = 0;
      std::optional<std::string> stop_reason;
    };
    /// Up to `steps` particle steps, the continuum advancing each time a window of N_sub steps
    /// is complete: windows lie at multiples of N_sub steps from the last completed one
    /// whatever chunks the caller asks for (a case sampling every 25 steps does not cut the
    /// windows into 10, 10, 5), so every window has the same length and the continuum keeps
    /// its matrix. When a plugin stops the particles, the continuum advances over the partial
    /// window.
    Advance
    advance(std::uint64_t steps);
    /// Completes the current window (a full one when none is pending); the stop reason when a
    /// plugin stopped the particles early.
    std::optional<std::string>
    advance_window();
    /// Advances the continuum over the particle steps of the current, incomplete window, so
    /// that both halves are at the same instant (before output); nothing when none is pending.
    void
    finish_window();
    /// Particle steps taken in the current window, not yet seen by the continuum.
    unsigned int
    pending_steps() const
    {
      return pending;
    }
    unsigned int
    substeps_per_window() const
    {
      return substeps;
    }

    double
    window_length() const;
    unsigned int
    windows() const
    {
      return n_windows;
    }
    /// Wall time of the particle steps, the continuum windows and the transfers
    /// (projection, loads, targets).
    dealii::TimerOutput &
    timer()
    {
      return timings;
    }
    /// The mean tether energy of the last window.
    double
    last_tether_energy() const
    {
      return tether_energy;
    }

    /// Everything the continuation needs, between two particle steps (at a window boundary or
    /// inside a window): <prefix>_particles.h5 (the engine: particles, its terms' state with the
    /// tether's targets, step and time, so also the random streams, and the load average's
    /// partial sums), <prefix>_continuum.h5 (the solid, with what its lagged preconditioner was
    /// built for) and <prefix>_coupling.h5 (the window counter and the steps taken in the
    /// current window; written last: a set without it is incomplete). One MPI rank only, as the
    /// solid's checkpoint (coupling/coupled_checkpoint.cc).
    void
    write_checkpoint(const std::filesystem::path &prefix) const;
    /// Restores such a set into a driver built as the one that wrote it (same scene, engine
    /// with the same terms and plugins, solid set up): the next advance_window continues the
    /// uninterrupted run bit for bit.
    void
    read_checkpoint(const std::filesystem::path &prefix);

  private:
    particles::Engine            &engine;
    continuum::ViscoelasticSolid &solid;
    HandshakeTether              &tether;
    WindowLoadAverage            &average;
    PatchVolume                  *volume = nullptr;
    PatchArea                    *area   = nullptr;
    unsigned int                  substeps;
    bool                          extrapolate;
    unsigned int                  pending       = 0;
    unsigned int                  n_windows     = 0;
    double                        tether_energy = 0;
    std::vector<std::uint32_t>    padding_ids;
    std::vector<continuum::Vec3>  padding_reference, padding_points;
    dealii::TimerOutput           timings;

    void
    place_padding();
  };
} // namespace cellmech::coupling
