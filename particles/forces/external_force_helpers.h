#pragma once
// What the terms that act on chosen particles from outside share (forces set by a coupling,
// springs to fixed anchors): the unwrapped position a force from outside is tallied at, its
// virial, and the check that no particle is chosen twice.

#include "particles/forces/force_term.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellmech::particles
{
  /// Particle i's position with its box crossings undone (and the Lees-Edwards offset of those
  /// through the sheared face): the virial of a force from outside depends on where the particle
  /// is, not on which image of the box holds it.
  inline std::array<double, 3>
  unwrapped_position(const ParticleSystem &s,
                     const Box            &box,
                     const double          time,
                     const std::size_t     i)
  {
    const auto  &L = box.lengths();
    const double le =
        box.lees_edwards_mode() != LeesEdwardsMode::none ? box.image_offset(time) : 0.0;
    return {s.x[i] + s.image_x[i] * L[0] + s.image_y[i] * le,
            s.y[i] + s.image_y[i] * L[1],
            s.z[i] + s.image_z[i] * L[2]};
  }
  inline std::array<double, 3>
  unwrapped_position(const ForceContext &context, const std::size_t i)
  {
    return unwrapped_position(context.system, context.box, context.time, i);
  }

  /// W_ab += x_a F_b (LAMMPS's tally of an external force) into particle i's tally.
  inline void
  tally_external_virial(VirialTally &tally, const std::array<double, 3> &x, const double *f)
  {
    const int ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    for (int c = 0; c < 6; ++c)
      tally.conservative[c] += x[ab[c][0]] * f[ab[c][1]];
  }

  /// Throws std::invalid_argument naming the first id that `ids` holds twice.
  inline void
  require_distinct_ids(std::vector<std::uint32_t> ids, const std::string &term_name)
  {
    std::sort(ids.begin(), ids.end());
    if (const auto twice = std::adjacent_find(ids.begin(), ids.end()); twice != ids.end())
      throw std::invalid_argument(term_name + ": particle " + std::to_string(*twice) +
                                  " given twice");
  }

  /// Throws std::invalid_argument when `id` is not a particle of the system.
  inline void
  require_particle(const ParticleSystem &s, const std::uint32_t id, const std::string &term_name)
  {
    if (id >= s.size())
      throw std::invalid_argument(term_name + ": no particle with id " + std::to_string(id) +
                                  " (the system has " + std::to_string(s.size()) + ")");
  }
} // namespace cellmech::particles
