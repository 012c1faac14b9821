#pragma once
// Counter-based random numbers for pair forces (Mirheo / Random123 style). The stream of a pair is
// a pure function of (seed, step, min id, max id): xi_ij = xi_ji, and a trajectory does not depend
// on the thread count, the neighbour-list order or on being restarted from a checkpoint.

#include <Random123/philox.h>

#include <cstdint>

namespace cellmech::particles
{
  /// Multiplier and key increment of Philox-2x32 (Salmon et al., SC'11); the SIMD kernels reproduce
  /// these rounds lane by lane and are tested bit-for-bit against Random123's philox2x32.
  inline constexpr std::uint32_t philox_multiplier = 0xD256D193u;
  inline constexpr std::uint32_t philox_weyl       = 0x9E3779B9u;
  inline constexpr unsigned int  philox_rounds     = 10;

  /// The 32-bit Philox key of one time step. Multiplying the step by an odd constant is a bijection
  /// modulo 2^32, so all steps of a run (fewer than 2^32) get distinct keys for a given seed.
  constexpr std::uint32_t
  step_key(std::uint32_t seed, std::uint64_t step)
  {
    return seed ^ static_cast<std::uint32_t>(step * 0x2545F491u + 0x6A09E667u);
  }

  /// Independent streams for the stochastic parts of different terms: the membrane's viscous-bond
  /// noise between two particles must not be the DPD noise of the same pair, nor the draw that
  /// decides whether their bond breaks. Stream 0 is the DPD pair force (its key is step_key).
  enum class RandomStream : std::uint32_t
  {
    pair_dpd       = 0,
    membrane_bonds = 1,
    binding        = 2,
    unbinding      = 3,
    filament_bonds = 4,
    langevin       = 5,
    handshake      = 6, ///< the fine friction of a particle-continuum coupling
    user           = 16 ///< first stream free for tests and new terms
  };

  /// The key of `stream` at one step. Mixing the stream into the seed by an odd multiple keeps
  /// every (stream, step) of a run distinct.
  constexpr std::uint32_t
  stream_key(std::uint32_t seed, std::uint64_t step, RandomStream stream)
  {
    return step_key(seed ^ (static_cast<std::uint32_t>(stream) * 0x85EBCA6Bu), step);
  }

  /// Philox-2x32-10 of the counter (min id, max id) under `key`: the first output word.
  inline std::uint32_t
  pair_random_bits(std::uint32_t key, std::uint32_t id_a, std::uint32_t id_b)
  {
    const r123::Philox2x32           rng;
    const r123::Philox2x32::ctr_type counter = {
        {id_a < id_b ? id_a : id_b, id_a < id_b ? id_b : id_a}};
    const r123::Philox2x32::key_type k = {{key}};
    return rng(counter, k)[0];
  }

  /// Map 32 random bits to a uniform variate of zero mean and unit variance on [-sqrt 3, sqrt 3).
  /// DPD needs only the first two moments of xi (Groot & Warren 1997); a uniform variate is exact
  /// in them and cheaper than a Gaussian.
  inline float
  unit_variance_uniform(std::uint32_t bits)
  {
    constexpr float scale = 1.7320508075688772f / 2147483648.0f; // sqrt(3) / 2^31
    return static_cast<float>(static_cast<std::int32_t>(bits)) * scale;
  }

  /// Map 32 random bits to a uniform variate on [0, 1) (probabilities of kinetic events).
  inline double
  uniform_01(std::uint32_t bits)
  {
    return static_cast<double>(bits) * (1.0 / 4294967296.0);
  }
} // namespace cellmech::particles
