#pragma once
// Oscillatory bulk shear of whatever an Engine holds (the cross-linked network, or a plain DPD
// fluid for the pipeline test), driven by the Lees-Edwards boundary or by two plates (ShearPlates,
// below). Lees-Edwards: strain gamma(t) = gamma0 sin(2 pi f t) (paper eq 17;
// flow x, gradient y), the shear stress tau_xy = -P_xy from the virial and kinetic tensor sampled
// along the run, a least-squares sinusoid fit of the stress after the start-up cycles, and the
// moduli |G*|, G' = |G*| cos phi, G'' = |G*| sin phi (eq 18).
//
// The particles of the bottom slab (a fraction of the height) can be held fixed, as the paper
// immobilizes the bottom 5 %. Under Lees-Edwards images the slab is then both plates at once: it is
// at rest and its image one box up moves with the imposed offset. The strain of the deformable
// part is gamma / (1 - fraction), while the virial average misses the slab's own (constraint)
// stress, i.e. measures tau (1 - fraction); the two factors cancel in G* = tau / gamma to first
// order, so the moduli are computed from the box strain and the virial stress as they are (see
// docs/cytoskeleton.md; the pipeline test checks it on a fluid of known viscosity).

#include "cases/analysis/sinusoid_fit.h"
#include "particles/engine.h"

#include <functional>
#include <vector>

namespace cellmech
{
  class RunCheckpoint;
}

namespace cellmech::rheology
{
  /// The other driving (Rheology/Driving = plates): the sample cut into a slab between two rigid
  /// plates made of its own particles, the box open in y (periodic in x and z, no Lees-Edwards).
  /// The bottom plate is fixed, the top plate is moved along x by gap * gamma(t), so that the
  /// strain between the plates is gamma(t); the shear stress is the x-force the rest of the system
  /// exerts on the top plate over the plate area, with the sign of an elastic solid's stress, tau =
  /// -F_x / (L_x L_z) (a solid pulls the displaced plate back).
  struct ShearPlates
  {
    /// The rigid bodies' names (Engine::rigid_body).
    static constexpr const char *bottom_name = "bottom plate", *top_name = "top plate";
    std::vector<std::uint32_t>   bottom_ids, top_ids;
    double bottom_height = 0, top_height = 0; ///< [length] mean y of each plate's particles
    double gap  = 0;                          ///< [length] H = top_height - bottom_height
    double area = 0;                          ///< [length^2] L_x L_z
    /// Bonded tuples removed by the cut (they crossed the periodic y boundary), and how many of
    /// them had a member outside the plates (the others joined the two plates only).
    std::size_t cut_bonds = 0, cut_angles = 0, cut_dihedrals = 0, cut_with_free_members = 0;
  };

  /// Cut the periodic sample of `engine` (a box of height L_y) into a slab between two plates: the
  /// box becomes open in y (it stays periodic in x and z; Lees-Edwards off), every tuple of the
  /// engine's BondHarmonic, AngleHarmonic and DihedralTorsion terms that crosses the y boundary
  /// (its members' y span more than L_y / 2) is removed, the particles with y < fraction L_y form
  /// the fixed bottom plate and those with y >= (1 - fraction) L_y the top plate (at rest until
  /// run_frequency drives it), both appended to the engine's rigid bodies. wall_force > 0 adds a
  /// uniform confining force of that magnitude on the dynamic particles inside either plate's
  /// height range, pointing back into the gap (a fluid streams through a plate of its own frozen
  /// particles; the field acts only along y and only on dynamic particles, so it adds nothing to
  /// the plates' x-force). Calls engine.setup().
  ShearPlates
  make_shear_plates(particles::Engine &engine, double fraction, double wall_force = 0);

  struct OscillationProtocol
  {
    double       strain_amplitude  = 0.02; ///< gamma0
    unsigned int cycles            = 10;   ///< cycles per frequency
    unsigned int discard_cycles    = 2;    ///< start-up cycles left out of the fit
    unsigned int samples_per_cycle = 500;
    /// Start-up and stop ramps: the amplitude rises as gamma0 sin^2(pi t / (2 T_r)) over the first
    /// ramp_cycles cycles (part of the discarded ones) and falls the same way over ramp_cycles
    /// extra cycles after the last (not sampled), so that the image of the slab, one box up,
    /// never jumps to the velocity gamma0 omega L_y (at f = 16 that jump kicked beads past the
    /// engine's step limit). 0: no ramps.
    unsigned int ramp_cycles = 1;
    /// [length] Height at which the imposed flow is at rest: the immobilized slab (0), or the
    /// middle of the box for a free sample (L_y / 2, where momentum conservation keeps it).
    double profile_origin = 0;
    /// Drive these plates (make_shear_plates) instead of the Lees-Edwards boundary; null: the
    /// Lees-Edwards boundary. With plates the stress is sampled at every step and averaged over
    /// each sampling interval (time-stamped at the interval's middle), profile_origin is ignored
    /// (the bottom plate's mean height is the height at rest).
    const ShearPlates *plates = nullptr;
    /// Points per cycle of the top plate's piecewise-linear path (PrescribedMotion::path: the
    /// rigid bodies have no ramped sinusoid). Between points the plate moves at the chord's
    /// velocity; 200 points keep the fundamental of that velocity within sinc(pi / 200) - 1 =
    /// -4e-5 of the sinusoid's, with no phase shift.
    unsigned int plate_path_points_per_cycle = 200;
  };

  struct FrequencyResult
  {
    double                   frequency = 0; ///< [1/time]
    analysis::SinusoidFit    fit;
    analysis::ComplexModulus modulus;
    std::vector<double>      time, strain, stress; ///< the samples of the fitted cycles
    unsigned long long       steps       = 0;      ///< all steps, the stop ramp included
    double                   temperature = 0;      ///< mean kinetic temperature of the samples
  };

  /// Hold the particles with y < fraction * L_y fixed (driven, at rest); returns their ids.
  std::vector<std::uint32_t>
  immobilize_bottom(particles::ParticleSystem &system, double fraction, double height);

  /// Oscillate at frequency f for protocol.cycles cycles from the engine's current state (the time
  /// is reset to 0 so that the strain starts from zero; with the ramps, see OscillationProtocol);
  /// `on_step(step, total)` reports progress. With a `checkpoint` the oscillation is one of the
  /// run's phases (run_checkpoint.h), its samples in the checkpoints.
  FrequencyResult
  run_frequency(particles::Engine                                                 &engine,
                double                                                             frequency,
                const OscillationProtocol                                         &protocol,
                const std::function<void(unsigned long long, unsigned long long)> &on_step = {},
                RunCheckpoint *checkpoint = nullptr);

  struct Spectrum
  {
    double crossover_frequency =
        0; ///< first f where G'' overtakes G' (log interpolation); NaN if none
    double high_frequency_exponent = 0; ///< d log|G*| / d log f at the highest frequency
    double storage_low_frequency   = 0; ///< G' at the lowest frequency
    double loss_low_frequency      = 0;
  };

  /// Moduli against frequency: crossover and the high-frequency slope from a second-degree
  /// polynomial fit of log|G*| against log f (the paper's method, after its ref. 29).
  Spectrum
  analyse_spectrum(std::vector<FrequencyResult> results);
} // namespace cellmech::rheology
