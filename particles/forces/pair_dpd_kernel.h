#pragma once
// Internal interface between PairDpd and its SIMD kernel (pair_dpd_kernel.cc, written once with
// Google Highway and compiled for every target; see particles/core/simd_target.h). Not a public
// header.

#include "particles/forces/force_term.h"

#include <cstdint>

namespace cellmech::particles::dpd_kernel
{
  struct Input
  {
    std::size_t          n_particles;
    const std::uint32_t *row_begin,
        *row_end; ///< particle i's neighbours: [row_begin[i], row_end[i])
    /// The list; readable for neighbour_filter::simd_slack entries past the last row's end.
    const std::uint32_t *neighbours;
    /// KernelState's records: position and species; predicted velocity and global id (the key of
    /// a pair's random numbers).
    const float *positions, *velocities;
    std::size_t  n_species;
    // Per species pair (n_species^2): records of a, gamma, sigma/sqrt(dt), 1/rc; tables of rc^2
    // and a rc / 2.
    const float        *pair_records, *rc2, *half_a_rc;
    bool                uniform; ///< one coefficient set for all pairs: no table gathers
    float               length[3], inv_length[3];
    float               le_offset, le_velocity;
    std::uint32_t       key;
    std::int64_t       *fx, *fy, *fz; ///< forces are added here
    const std::uint8_t *bin_of;       ///< by particle index; may be null
    /// Weight of each particle by index, or null (unweighted: the kernel of before). A pair of
    /// weight w_ij = (w_i + w_j) / 2 has a and gamma times w_ij and sigma times sqrt(w_ij).
    const float *weights;
    /// With weights: the conservative part on particle i times w_i instead of w_ij (force
    /// blending; the list holds every pair twice, so each side gets its own weight), gamma and
    /// sigma still by pair.
    bool        conservative_by_member = false;
    std::size_t max_row; ///< longest neighbour row (scratch size)
  };

  /// Forces on the particles [begin, end); with tallies non-null also energy and virial
  /// (half of each listed pair, since every pair is listed twice). Runs on the SIMD target in use
  /// (simd_target()); the result is bit-identical on every target.
  void
  compute(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies);
} // namespace cellmech::particles::dpd_kernel
