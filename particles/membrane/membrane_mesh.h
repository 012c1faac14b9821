#pragma once
// The triangulated membrane as a mesh of vertices (one DPD particle each), outward-oriented
// triangles, edges (the WLC-POW and viscous bonds) and dihedral quads (bending). The mesh is built
// once, in local vertex numbers; add_to_system() creates the particles and records their ids, which
// is all the force terms keep (particles are reordered in memory at every list build).
//
// Closed meshes (the cell) must be manifolds without boundary; open ones (the patch of a coupled
// run, cut() from a sphere) may have boundary edges, which are bonds without a dihedral.
//
// Builders: an icosahedral sphere (10 * 4^k + 2 vertices), a sphere with any vertex count (points
// relaxed by repulsion on the sphere, then triangulated as their convex hull: on a sphere the hull
// is the Delaunay triangulation), and a flat periodic hexagonal sheet (shear and area moduli).

#include "particles/core/box.h"
#include "particles/core/particle_system.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace cellmech::particles
{
  class MembraneMesh
  {
  public:
    using Triangle = std::array<std::uint32_t, 3>;
    using Edge     = std::array<std::uint32_t, 2>;
    /// (a, b, c, d): shared edge b-c between the triangles (a, b, c) and (d, c, b).
    using Quad = std::array<std::uint32_t, 4>;

    std::vector<Eigen::Vector3d> positions; ///< build-time positions of the vertices
    std::vector<Triangle>        triangles; ///< counter-clockwise seen from outside (or from +z)
    std::vector<Edge>            edges;
    std::vector<Quad>            dihedrals;
    std::vector<std::uint32_t>   particle_id; ///< id of each vertex once add_to_system() ran
    /// Per vertex: on a boundary edge (an edge of one triangle). All false on a closed mesh.
    std::vector<bool> on_boundary;
    /// The boundary edges, directed as in their triangle (empty on a closed mesh); also in edges.
    std::vector<Edge> boundary_edges;

    /// Edges and dihedrals from the triangles; throws std::runtime_error if the surface is not a
    /// consistently oriented manifold (an edge used by more or fewer than two triangles). With
    /// `allow_boundary` (an open mesh, e.g. a cut()) an edge may belong to one triangle: it is a
    /// bond (in edges) without a dihedral; an edge of three or more triangles, an inconsistent
    /// orientation, or a vertex where two boundary loops touch (two fans joined at one vertex)
    /// still throws.
    void
    build_topology(bool allow_boundary = false);

    /// The triangles whose three vertices satisfy `keep`, as an open mesh (topology built with
    /// boundaries, vertices renumbered in their old order, unused ones dropped, no particle ids).
    /// Made a manifold with boundary so that the membrane terms see a clean surface: at a vertex
    /// where several triangle fans meet only the largest fan stays, and only the largest
    /// edge-connected piece. `original` (if given) receives each new vertex's old number.
    MembraneMesh
    cut(const std::function<bool(const Eigen::Vector3d &)> &keep,
        std::vector<std::uint32_t>                         *original = nullptr) const;

    /// The boundary as closed loops of vertices, each in the direction of its boundary edges;
    /// empty on a closed mesh (after build_topology()).
    std::vector<std::vector<std::uint32_t>>
    boundary_loops() const;

    /// V - E + F: 2 for a closed sphere, 1 for a disc (after build_topology()).
    long
    euler_characteristic() const
    {
      return static_cast<long>(positions.size()) - static_cast<long>(edges.size()) +
             static_cast<long>(triangles.size());
    }

    /// Create one particle of species `s` per vertex (at rest) and record their ids.
    void
    add_to_system(ParticleSystem &system, SpeciesIndex s);

    std::size_t
    n_vertices() const
    {
      return positions.size();
    }

    /// The mesh's tuples as particle ids (after add_to_system()).
    std::vector<Edge>
    edge_ids() const;
    std::vector<Triangle>
    triangle_ids() const;
    std::vector<Quad>
    dihedral_ids() const;
  };

  /// Icosahedron subdivided `levels` times, vertices projected onto the sphere of `radius` at
  /// `centre`.
  MembraneMesh
  icosphere(double radius, unsigned int levels, const Eigen::Vector3d &centre);

  /// A sphere with exactly `n_vertices` vertices (at least 12). Counts of the form 10 * 4^k + 2
  /// give the icosphere; others start from a Fibonacci spiral and are relaxed by `relaxation_steps`
  /// steps of short-range repulsion on the sphere before triangulation.
  MembraneMesh
  sphere_mesh(double                 radius,
              unsigned int           n_vertices,
              const Eigen::Vector3d &centre,
              unsigned int           relaxation_steps = 200);

  /// A flat hexagonal (triangular-lattice) sheet in the plane z = z0 with nx x ny vertices and
  /// spacing a, periodic in x and y: the box must have lengths nx a and ny a sqrt(3)/2 there (ny
  /// even). Returns the mesh; periodic_lengths receives the two box lengths.
  MembraneMesh
  hexagonal_sheet(unsigned int nx,
                  unsigned int ny,
                  double       spacing,
                  double       z0,
                  double      &length_x,
                  double      &length_y);

  struct MeshQuality
  {
    std::size_t n_vertices = 0, n_edges = 0, n_triangles = 0;
    double      edge_min = 0, edge_max = 0, edge_mean = 0, edge_std = 0;
    double      area_min = 0, area_max = 0, area_mean = 0;
    double      angle_min = 0; ///< [rad] smallest interior angle of any triangle
    /// (max - min) / mean of the edge lengths.
    double
    edge_spread() const
    {
      return (edge_max - edge_min) / edge_mean;
    }
    std::string
    report() const;
  };

  /// Edge-length and triangle-area statistics of the build-time positions (minimum image in `box`).
  MeshQuality
  mesh_quality(const MembraneMesh &mesh, const Box &box);
} // namespace cellmech::particles
