#pragma once
// What every term that acts on tuples of particles (bonds, angles, dihedrals, triangles) shares:
// minimum-image separations, a tuple's positions relative to its first member (so a tuple that
// wraps around a periodic box is seen unbroken), and the one tally of its energy and virial. A
// tuple of N particles contributes W = sum_k r_k (x) F_k, symmetrised (the antisymmetric part is
// the tuple's torque, zero for a rotation-invariant potential); r relative to any common origin,
// since the tuple's forces sum to zero. In binned observations each member's bin receives 1/N of
// the energy and the virial: an interaction has no single owner, and an equal split keeps the sum
// over bins equal to the whole-system tally.

#include "particles/forces/force_term.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace cellmech::particles
{
  /// r_i - r_j by the minimum image.
  inline Eigen::Vector3d
  separation(const ForceContext &c, std::uint32_t i, std::uint32_t j)
  {
    const auto &s  = c.system;
    double      dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j], dv = 0;
    c.box.minimum_image(dx, dy, dz, dv, c.time);
    return {dx, dy, dz};
  }

  /// Positions of the particles of a tuple relative to its first one.
  template <std::size_t N>
  std::array<Eigen::Vector3d, N>
  relative_positions(const ForceContext &c, const std::array<std::uint32_t, N> &idx)
  {
    std::array<Eigen::Vector3d, N> r;
    r[0].setZero();
    for (std::size_t k = 1; k < N; ++k)
      r[k] = separation(c, idx[k], idx[0]);
    return r;
  }

  /// Which virial part a tally goes to.
  enum class VirialPart
  {
    conservative,
    dissipative,
    random
  };

  /// Add the energy and virial sum_k r_k (x) F_k of one tuple (r relative to any common origin:
  /// the tuple's forces sum to zero) to the tallies, split evenly over the bins of its particles.
  template <std::size_t N>
  void
  tally_tuple(const ForceContext                   &c,
              const std::array<std::uint32_t, N>   &idx,
              const std::array<Eigen::Vector3d, N> &r,
              const std::array<Eigen::Vector3d, N> &f,
              double                                energy,
              VirialPart                            part = VirialPart::conservative)
  {
    if (!c.tallies)
      return;
    Eigen::Matrix3d w = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < N; ++k)
      w += r[k] * f[k].transpose();
    const SymmetricTensor v   = {w(0, 0),
                                 w(1, 1),
                                 w(2, 2),
                                 0.5 * (w(0, 1) + w(1, 0)),
                                 0.5 * (w(0, 2) + w(2, 0)),
                                 0.5 * (w(1, 2) + w(2, 1))};
    auto                  add = [&](VirialTally &t, double share) {
      t.energy += share * energy;
      SymmetricTensor &target = part == VirialPart::conservative  ? t.conservative
                                                 : part == VirialPart::dissipative ? t.dissipative
                                                                                   : t.random;
      for (int k = 0; k < 6; ++k)
        target[k] += share * v[k];
    };
    if (!c.bin_of)
      add((*c.tallies)[0], 1.0);
    else
      for (std::size_t k = 0; k < N; ++k)
        add((*c.tallies)[(*c.bin_of)[idx[k]]], 1.0 / N);
  }

} // namespace cellmech::particles
