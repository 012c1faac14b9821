#pragma once
// The inner loop of the list build: which slots of a contiguous run [begin, end) lie within
// sqrt(r2max) of a point (minimum image). Written once with Google Highway (neighbour_filter.cc)
// and run on the SIMD target in use (particles/core/simd_target.h); internal to the neighbour
// list.

#include <cmath>
#include <cstdint>

namespace cellmech::particles::neighbour_filter
{
  /// Slack, in elements, that SIMD loads and whole-vector stores may touch past the end of an
  /// array: the widest vector of 32-bit lanes any target has (AVX-512: 16; SVE up to 64).
  inline constexpr std::uint32_t simd_slack = 64;

  struct Geometry
  {
    float length[3], inv_length[3];
    float le_offset;
  };

  /// Squared minimum-image distance in single precision, the same arithmetic as the SIMD filter.
  inline float
  distance2(const Geometry &g, float dx, float dy, float dz)
  {
    const float ky = std::nearbyint(dy * g.inv_length[1]);
    dy -= ky * g.length[1];
    dx -= ky * g.le_offset;
    dx -= std::nearbyint(dx * g.inv_length[0]) * g.length[0];
    dz -= std::nearbyint(dz * g.inv_length[2]) * g.length[2];
    return dx * dx + dy * dy + dz * dz;
  }

  /// Write the slots of the runs (pairs begin, end) within reach of slot `self`, except `self`, to
  /// out (which needs room for all candidates plus simd_slack); returns how many were written.
  /// x, y, z must be readable for simd_slack elements past the last slot of any run.
  std::uint32_t
  filter(const float         *x,
         const float         *y,
         const float         *z,
         const std::uint32_t *runs,
         std::uint32_t        n_runs,
         std::uint32_t        self,
         float                r2max,
         const Geometry      &g,
         std::uint32_t       *out);
} // namespace cellmech::particles::neighbour_filter
