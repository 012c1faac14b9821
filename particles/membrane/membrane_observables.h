#pragma once
// Observables of a membrane from the particle state: total area, enclosed volume, reduced volume
// v = 6 sqrt(pi) V / A^(3/2) (1 for a sphere), centre of mass, bond lengths and their histogram.

#include "particles/core/box.h"
#include "particles/core/particle_system.h"
#include "particles/membrane/membrane_mesh.h"

#include <Eigen/Core>

#include <vector>

namespace cellmech::particles
{
  double
  membrane_area(const MembraneMesh &mesh, const ParticleSystem &system, const Box &box);

  double
  membrane_volume(const MembraneMesh &mesh, const ParticleSystem &system, const Box &box);

  /// Generalised winding number of the closed membrane around each point (Jacobson, Kavan and
  /// Sorkine-Hornung, SIGGRAPH 2013): the sum of the triangles' signed solid angles over 4 pi,
  /// 1 inside, 0 outside, and between the two only within about a triangle of a membrane that
  /// folds through itself. A tool that is inside the cell without a broken bond has cut through the
  /// mesh (it slipped between vertices), which is how a penetration is detected. The surface is
  /// made whole by the particles' images; each point is taken by the minimum image to it.
  /// An open mesh (the patch of a coupled run) encloses nothing: with `closure`, a point inside
  /// the cell far from the mesh's boundary, the fan of triangles from each boundary edge to it
  /// closes the surface (on the patch, a cone through the finite-element part of the cell), so
  /// that a point under the patch has winding number 1 and one outside the cell 0.
  std::vector<double>
  membrane_winding_numbers(const MembraneMesh                 &mesh,
                           const ParticleSystem               &system,
                           const Box                          &box,
                           const std::vector<Eigen::Vector3d> &points,
                           const Eigen::Vector3d              *closure = nullptr);

  inline double
  reduced_volume(double area, double volume)
  {
    return 6 * 1.7724538509055159 * volume / std::pow(area, 1.5);
  }

  /// Lengths of the given bonds (particle ids).
  std::vector<double>
  bond_lengths(const std::vector<std::array<std::uint32_t, 2>> &bonds,
               const ParticleSystem                            &system,
               const Box                                       &box);

  /// Counts of `values` in `bins` equal bins on [lo, hi); values outside go to the end bins.
  std::vector<std::size_t>
  histogram(const std::vector<double> &values, double lo, double hi, unsigned int bins);

  /// Temperature of the mesh's particles: sum m |v - v_cm|^2 / (3 (N - 1)) (the centre-of-mass
  /// motion of the membrane is not thermal).
  double
  membrane_temperature(const MembraneMesh &mesh, const ParticleSystem &system);
} // namespace cellmech::particles
