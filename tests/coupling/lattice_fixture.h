#pragma once
// A ball of springs around the patch centre inside a finite-element block: the smallest
// particle-continuum coupling. The particles sit on a simple cubic lattice of spacing a, bonded
// to their 6 nearest and 12 face-diagonal neighbours by equal linear springs k; that network is
// isotropic with Lame constants lambda = mu = k / a (nu = 1/4), so the block's material can be
// the same solid.
#include "continuum/viscoelastic_solid.h"
#include "coupling/coupled_driver.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/engine.h"

#include <deal.II/base/mpi.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

namespace cellmech::coupling::testing
{
  inline bool
  rank0()
  {
    return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  }

  /// A clamped face's value.
  inline continuum::Vec3
  no_displacement(const continuum::Vec3 &, double)
  {
    return {0, 0, 0};
  }

  inline HandshakeZone
  zone_at(const Eigen::Vector3d &centre, double patch_radius, double width)
  {
    HandshakeZone z;
    z.centre       = centre;
    z.patch_radius = patch_radius;
    z.width        = width;
    return z;
  }

  /// Current positions of the particles `ids`, as points for the finite-element side.
  inline std::vector<continuum::Vec3>
  positions(const particles::ParticleSystem &s, const std::vector<std::uint32_t> &ids)
  {
    std::vector<continuum::Vec3> x;
    for (const auto id : ids)
      {
        const std::size_t i = s.index(id);
        x.push_back({s.x[i], s.y[i], s.z[i]});
      }
    return x;
  }

  inline particles::SpeciesTable
  lattice_species()
  {
    particles::SpeciesTable s;
    s.add("node", 1.0);
    return s;
  }

  struct SpringBall
  {
    particles::ParticleSystem                 system{lattice_species()};
    std::vector<Eigen::Vector3d>              sites;
    std::vector<std::array<std::uint32_t, 2>> bonds;
    std::vector<double>                       rest;

    /// Sites of the lattice (spacing a, offset so that no site sits on a cell face of the block)
    /// within `radius` of `centre`.
    SpringBall(const Eigen::Vector3d &centre, double radius, double a)
    {
      const int n = static_cast<int>(std::ceil(radius / a)) + 1;
      std::map<std::tuple<int, int, int>, std::uint32_t> id_of;
      const Eigen::Vector3d offset(0.5 * a + 1e-3, 0.5 * a + 2e-3, 0.5 * a + 3e-3);
      for (int i = -n; i <= n; ++i)
        for (int j = -n; j <= n; ++j)
          for (int k = -n; k <= n; ++k)
            {
              const Eigen::Vector3d x = centre + offset + a * Eigen::Vector3d(i, j, k);
              if ((x - centre).norm() >= radius)
                continue;
              id_of[{i, j, k}] = static_cast<std::uint32_t>(sites.size());
              sites.push_back(x);
              system.add_particle(0, x[0], x[1], x[2]);
            }
      const int neighbours[9][3] = {{1, 0, 0},
                                    {0, 1, 0},
                                    {0, 0, 1},
                                    {1, 1, 0},
                                    {1, -1, 0},
                                    {1, 0, 1},
                                    {1, 0, -1},
                                    {0, 1, 1},
                                    {0, 1, -1}};
      for (const auto &[ijk, a_id] : id_of)
        for (const auto &d : neighbours)
          {
            const auto it = id_of.find(
                {std::get<0>(ijk) + d[0], std::get<1>(ijk) + d[1], std::get<2>(ijk) + d[2]});
            if (it == id_of.end())
              continue;
            bonds.push_back({a_id, it->second});
            rest.push_back((sites[a_id] - sites[it->second]).norm());
          }
    }
  };

  /// Block [0, L]^3 in n^3 cells of an elastic material with shear modulus G (> 0) and nu = 1/4.
  inline continuum::Parameters
  block(double L, unsigned int n, double G)
  {
    continuum::Parameters p;
    p.geometry.block_min               = {0, 0, 0};
    p.geometry.block_max               = {L, L, L};
    p.geometry.subdivisions            = {n, n, n};
    p.material.long_term_shear_modulus = G;
    p.material.poisson_ratio           = 0.25;
    p.linear_solver.tolerance          = 1e-12;
    p.time_integration.initial_step    = 1e-3;
    return p;
  }
} // namespace cellmech::coupling::testing
