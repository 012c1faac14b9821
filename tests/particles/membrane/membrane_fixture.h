#pragma once
// A small membrane for the membrane tests: a mesh in a particle system, and direct evaluation of
// one term (forces, energy, virial) without an engine.

#include "particles/forces/force_term.h"
#include "particles/membrane/membrane_mesh.h"

#include <cmath>
#include <memory>
#include <vector>

namespace cellmech::particles::testing
{
  struct Evaluation
  {
    double              energy = 0;
    VirialTally         tally;
    std::vector<double> f; ///< 3 per particle, by index
  };

  inline Evaluation
  evaluate(ForceTerm            &term,
           const ParticleSystem &s,
           const Box            &box,
           double                dt   = 0.01,
           std::uint64_t         step = 0,
           std::uint32_t         seed = 1)
  {
    KernelState ks;
    ks.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        ks.set_position(i, s.x[i], s.y[i], s.z[i], s.species[i]);
        ks.set_velocity(i, s.vx[i], s.vy[i], s.vz[i], s.id[i]);
      }
    std::vector<VirialTally> tallies(1);
    ForceBuffer              fb;
    fb.resize(s.size());
    const ForceContext c{s, box, nullptr, ks, s.time, dt, step, seed, &tallies, nullptr};
    term.compute(c, fb);
    Evaluation e;
    e.energy = tallies[0].energy;
    e.tally  = tallies[0];
    for (std::size_t i = 0; i < s.size(); ++i)
      e.f.insert(e.f.end(), {fb.x(i), fb.y(i), fb.z(i)});
    return e;
  }

  /// F = -grad U of one term by central differences of its tallied energy: the forces of `e0`
  /// (the term evaluated at the current positions) against the differences.
  struct GradientCheck
  {
    double error = 0; ///< |F - F_fd| / |F_fd|
    double norm2 = 0; ///< |F_fd|^2
  };
  inline GradientCheck
  check_gradient(ForceTerm &term, ParticleSystem &s, const Box &box, const Evaluation &e0)
  {
    const double h    = 1e-6;
    double       diff = 0, norm = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      for (int d = 0; d < 3; ++d)
        {
          std::vector<double> &coord = d == 0 ? s.x : d == 1 ? s.y : s.z;
          const double         keep  = coord[i];
          coord[i]                   = keep + h;
          const double up            = evaluate(term, s, box).energy;
          coord[i]                   = keep - h;
          const double down          = evaluate(term, s, box).energy;
          coord[i]                   = keep;
          const double fd            = -(up - down) / (2 * h);
          diff += std::pow(e0.f[3 * i + d] - fd, 2);
          norm += fd * fd;
        }
    return {std::sqrt(diff / norm), norm};
  }

  /// A deterministic pseudo-random number in [-1, 1) (portable across standard libraries).
  inline double
  hash_uniform(std::uint64_t k)
  {
    k = (k + 0x9E3779B97F4A7C15ull) * 0xBF58476D1CE4E5B9ull;
    k = (k ^ (k >> 31)) * 0x94D049BB133111EBull;
    k ^= k >> 29;
    return static_cast<double>(k >> 11) / 4503599627370496.0 - 1.0;
  }

  /// Move every particle by up to `amplitude` in each direction.
  inline void
  jiggle(ParticleSystem &s, double amplitude, std::uint64_t salt)
  {
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        s.x[i] += amplitude * hash_uniform(3 * i + salt * 1000003);
        s.y[i] += amplitude * hash_uniform(3 * i + 1 + salt * 1000003);
        s.z[i] += amplitude * hash_uniform(3 * i + 2 + salt * 1000003);
      }
  }

  inline SpeciesTable
  membrane_species()
  {
    SpeciesTable t;
    t.add("membrane", 1.0);
    return t;
  }
} // namespace cellmech::particles::testing
