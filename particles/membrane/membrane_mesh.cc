#include "particles/membrane/membrane_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cellmech::particles
{
  namespace
  {
    std::uint64_t
    edge_key(std::uint32_t a, std::uint32_t b)
    {
      return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
    }

    std::uint64_t
    directed_key(std::uint32_t a, std::uint32_t b)
    {
      return (static_cast<std::uint64_t>(a) << 32) | b;
    }

    /// Orient every triangle of a closed surface around `centre` so that its normal points away
    /// from it (valid for star-shaped surfaces such as spheres).
    void
    orient_outward(MembraneMesh &mesh, const Eigen::Vector3d &centre)
    {
      for (auto &t : mesh.triangles)
        {
          const auto &a = mesh.positions[t[0]], &b = mesh.positions[t[1]],
                     &c = mesh.positions[t[2]];
          if ((b - a).cross(c - a).dot((a + b + c) / 3 - centre) < 0)
            std::swap(t[1], t[2]);
        }
    }

    /// Convex hull of points in general position on a sphere (incremental, O(N^2)): every point
    /// is a hull vertex, and the hull of points on a sphere is their Delaunay triangulation.
    std::vector<MembraneMesh::Triangle>
    convex_hull(const std::vector<Eigen::Vector3d> &p)
    {
      struct Face
      {
        std::array<std::uint32_t, 3> v;
        Eigen::Vector3d              n;
        bool                         alive;
      };
      std::vector<Face> faces;
      auto              make = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        Face f{{{a, b, c}}, (p[b] - p[a]).cross(p[c] - p[a]), true};
        faces.push_back(f);
      };
      // Start from a tetrahedron of four points that are not coplanar.
      const std::uint32_t n  = static_cast<std::uint32_t>(p.size());
      std::uint32_t       i3 = 3;
      while (i3 < n && std::abs((p[1] - p[0]).cross(p[2] - p[0]).dot(p[i3] - p[0])) <
                           1e-12 * (p[1] - p[0]).squaredNorm() * (p[1] - p[0]).norm())
        ++i3;
      if (i3 == n)
        throw std::runtime_error("sphere mesh: all points are coplanar");
      std::vector<std::uint32_t> order;
      order.push_back(0), order.push_back(1), order.push_back(2), order.push_back(i3);
      for (std::uint32_t k = 3; k < n; ++k)
        if (k != i3)
          order.push_back(k);
      const Eigen::Vector3d inside       = (p[0] + p[1] + p[2] + p[i3]) / 4;
      auto                  add_oriented = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        if ((p[b] - p[a]).cross(p[c] - p[a]).dot(p[a] - inside) < 0)
          std::swap(b, c);
        make(a, b, c);
      };
      add_oriented(0, 1, 2);
      add_oriented(0, 1, i3);
      add_oriented(0, 2, i3);
      add_oriented(1, 2, i3);
      std::set<std::uint64_t>    visible_edges;
      std::vector<std::uint32_t> visible;
      std::size_t                dead = 0;
      for (std::size_t k = 4; k < order.size(); ++k)
        {
          const std::uint32_t q = order[k];
          visible.clear();
          visible_edges.clear();
          for (std::uint32_t f = 0; f < faces.size(); ++f)
            if (faces[f].alive && faces[f].n.dot(p[q] - p[faces[f].v[0]]) > 1e-14)
              {
                visible.push_back(f);
                for (int e = 0; e < 3; ++e)
                  visible_edges.insert(directed_key(faces[f].v[e], faces[f].v[(e + 1) % 3]));
              }
          if (visible.empty())
            throw std::runtime_error("sphere mesh: a point lies inside the hull (not on a sphere)");
          for (const auto f : visible)
            {
              faces[f].alive = false;
              for (int e = 0; e < 3; ++e)
                {
                  const std::uint32_t a = faces[f].v[e], b = faces[f].v[(e + 1) % 3];
                  // A directed edge whose twin is not visible is on the horizon: keep its direction
                  // so the new face has the outward orientation of the one it replaces.
                  if (!visible_edges.count(directed_key(b, a)))
                    make(a, b, q);
                }
            }
          // Dead faces only lengthen the visibility scan; dropping them keeps the live ones in
          // their order, so the scan finds the same faces in the same order: the same hull.
          dead += visible.size();
          if (2 * dead > faces.size())
            {
              faces.erase(std::remove_if(
                              faces.begin(), faces.end(), [](const Face &f) { return !f.alive; }),
                          faces.end());
              dead = 0;
            }
        }
      std::vector<MembraneMesh::Triangle> out;
      for (const auto &f : faces)
        if (f.alive)
          out.push_back(f.v);
      return out;
    }

    /// Cells of side >= `reach` over the cube [-1, 1]^3 that holds the unit sphere: the points
    /// closer than `reach` to a point lie in the 27 cells around it.
    class UnitCubeGrid
    {
    public:
      explicit UnitCubeGrid(double reach)
          : n(std::max(1, static_cast<int>(std::floor(2.0 / reach))))
          , cells(static_cast<std::size_t>(n) * n * n)
      {
      }

      void
      fill(const std::vector<Eigen::Vector3d> &points)
      {
        for (auto &c : cells)
          c.clear();
        cell_of.resize(points.size());
        for (std::uint32_t k = 0; k < points.size(); ++k)
          {
            coordinates(points[k], cell_of[k].data());
            cells[flat(cell_of[k].data())].push_back(k);
          }
      }

      /// The points of index > i in the cells around point i, ascending.
      void
      candidates_after(std::uint32_t i, std::vector<std::uint32_t> &out) const
      {
        out.clear();
        const auto &c = cell_of[i];
        for (int a = std::max(0, c[0] - 1); a <= std::min(n - 1, c[0] + 1); ++a)
          for (int b = std::max(0, c[1] - 1); b <= std::min(n - 1, c[1] + 1); ++b)
            for (int d = std::max(0, c[2] - 1); d <= std::min(n - 1, c[2] + 1); ++d)
              {
                const int q[3] = {a, b, d};
                for (const auto j : cells[flat(q)])
                  if (j > i)
                    out.push_back(j);
              }
        std::sort(out.begin(), out.end());
      }

    private:
      void
      coordinates(const Eigen::Vector3d &x, int c[3]) const
      {
        for (int k = 0; k < 3; ++k)
          c[k] = std::clamp(static_cast<int>(std::floor((x[k] + 1.0) / 2.0 * n)), 0, n - 1);
      }
      std::size_t
      flat(const int c[3]) const
      {
        return (static_cast<std::size_t>(c[0]) * n + c[1]) * n + c[2];
      }

      int                                     n;
      std::vector<std::vector<std::uint32_t>> cells;
      std::vector<std::array<int, 3>>         cell_of;
    };
  } // namespace

  void
  MembraneMesh::build_topology(const bool allow_boundary)
  {
    edges.clear();
    dihedrals.clear();
    boundary_edges.clear();
    on_boundary.assign(positions.size(), false);
    // For each undirected edge: the two (directed edge, opposite vertex) of its triangles.
    struct Side
    {
      std::uint32_t from, to, opposite;
    };
    std::map<std::uint64_t, std::vector<Side>> sides;
    for (const auto &t : triangles)
      for (int e = 0; e < 3; ++e)
        sides[edge_key(t[e], t[(e + 1) % 3])].push_back({t[e], t[(e + 1) % 3], t[(e + 2) % 3]});
    for (const auto &[key, s] : sides)
      {
        const Edge edge = {
            {static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key & 0xffffffffu)}};
        if (allow_boundary && s.size() == 1)
          {
            edges.push_back(edge);
            boundary_edges.push_back({{s[0].from, s[0].to}});
            on_boundary[s[0].from] = on_boundary[s[0].to] = true;
            continue;
          }
        if (s.size() != 2 || s[0].from != s[1].to || s[0].to != s[1].from)
          throw std::runtime_error("membrane mesh: edge " + std::to_string(key >> 32) + "-" +
                                   std::to_string(key & 0xffffffffu) + " has " +
                                   std::to_string(s.size()) +
                                   " triangles or inconsistent orientation");
        edges.push_back(edge);
        // Triangle (a, b, c) holds the directed edge b -> c, triangle (d, c, b) the edge c -> b.
        dihedrals.push_back({{s[0].opposite, s[0].from, s[0].to, s[1].opposite}});
      }
    // Two boundary edges leaving one vertex: two fans touch there, and the loops are not simple.
    std::vector<unsigned char> leaving(positions.size(), 0);
    for (const auto &e : boundary_edges)
      if (++leaving[e[0]] > 1)
        throw std::runtime_error("membrane mesh: vertex " + std::to_string(e[0]) +
                                 " joins two boundary loops (not a manifold)");
  }

  MembraneMesh
  MembraneMesh::cut(const std::function<bool(const Eigen::Vector3d &)> &keep,
                    std::vector<std::uint32_t>                         *original) const
  {
    std::vector<char> inside(positions.size());
    for (std::size_t v = 0; v < positions.size(); ++v)
      inside[v] = keep(positions[v]) ? 1 : 0;
    std::vector<Triangle> kept;
    for (const auto &t : triangles)
      if (inside[t[0]] && inside[t[1]] && inside[t[2]])
        kept.push_back(t);

    std::vector<std::uint32_t> parent;
    auto                       find = [&](std::uint32_t a) {
      while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
      return a;
    };
    auto unite = [&](std::uint32_t a, std::uint32_t b) {
      a = find(a), b = find(b);
      if (a != b)
        parent[std::max(a, b)] = std::min(a, b);
    };
    // A ragged cut leaves vertices where fans of triangles meet at a point only: drop all but
    // the largest fan there, until none is left (dropping a fan can leave a new such vertex).
    for (bool changed = true; changed;)
      {
        changed = false;
        std::map<std::uint64_t, std::uint32_t> holding; // directed edge -> triangle
        for (std::uint32_t k = 0; k < kept.size(); ++k)
          for (int e = 0; e < 3; ++e)
            holding[directed_key(kept[k][e], kept[k][(e + 1) % 3])] = k;
        std::vector<std::vector<std::uint32_t>> around(positions.size());
        for (std::uint32_t k = 0; k < kept.size(); ++k)
          for (int c = 0; c < 3; ++c)
            around[kept[k][c]].push_back(k);
        std::vector<char> drop(kept.size(), 0);
        parent.resize(kept.size());
        for (std::uint32_t v = 0; v < positions.size(); ++v)
          {
            if (around[v].size() < 2)
              continue;
            for (const auto k : around[v])
              parent[k] = k;
            // Triangle (v, a, b) and the one holding v -> b share the edge v-b: same fan.
            for (const auto k : around[v])
              {
                const auto &t  = kept[k];
                const int   c  = t[0] == v ? 0 : t[1] == v ? 1 : 2;
                const auto  it = holding.find(directed_key(v, t[(c + 2) % 3]));
                if (it != holding.end())
                  unite(k, it->second);
              }
            std::map<std::uint32_t, std::size_t> fan_size;
            for (const auto k : around[v])
              ++fan_size[find(k)];
            if (fan_size.size() < 2)
              continue;
            // The largest fan stays (ties: the one of the lowest triangle, for a fixed result).
            std::uint32_t best = fan_size.begin()->first;
            for (const auto &[root, size] : fan_size)
              if (size > fan_size[best])
                best = root;
            for (const auto k : around[v])
              if (find(k) != best)
                drop[k] = 1, changed = true;
          }
        if (changed)
          {
            std::vector<Triangle> next;
            for (std::uint32_t k = 0; k < kept.size(); ++k)
              if (!drop[k])
                next.push_back(kept[k]);
            kept = std::move(next);
          }
      }

    // The largest edge-connected piece.
    parent.resize(kept.size());
    for (std::uint32_t k = 0; k < kept.size(); ++k)
      parent[k] = k;
    {
      std::map<std::uint64_t, std::uint32_t> first_of_edge;
      for (std::uint32_t k = 0; k < kept.size(); ++k)
        for (int e = 0; e < 3; ++e)
          {
            const auto [it, fresh] =
                first_of_edge.emplace(edge_key(kept[k][e], kept[k][(e + 1) % 3]), k);
            if (!fresh)
              unite(k, it->second);
          }
    }
    std::map<std::uint32_t, std::size_t> piece_size;
    for (std::uint32_t k = 0; k < kept.size(); ++k)
      ++piece_size[find(k)];
    std::uint32_t largest = 0;
    for (const auto &[root, size] : piece_size)
      if (size > piece_size[largest])
        largest = root;

    MembraneMesh               out;
    std::vector<std::uint32_t> renumber(positions.size(), ~0u), used;
    for (std::uint32_t k = 0; k < kept.size(); ++k)
      if (find(k) == largest)
        for (const auto v : kept[k])
          renumber[v] = 0;
    for (std::uint32_t v = 0; v < positions.size(); ++v)
      if (renumber[v] == 0)
        {
          renumber[v] = static_cast<std::uint32_t>(out.positions.size());
          out.positions.push_back(positions[v]);
          used.push_back(v);
        }
    for (std::uint32_t k = 0; k < kept.size(); ++k)
      if (find(k) == largest)
        out.triangles.push_back(
            {{renumber[kept[k][0]], renumber[kept[k][1]], renumber[kept[k][2]]}});
    out.build_topology(true);
    if (original)
      *original = std::move(used);
    return out;
  }

  std::vector<std::vector<std::uint32_t>>
  MembraneMesh::boundary_loops() const
  {
    std::map<std::uint32_t, std::uint32_t> next;
    for (const auto &e : boundary_edges)
      next[e[0]] = e[1];
    std::vector<std::vector<std::uint32_t>> loops;
    std::set<std::uint32_t>                 seen;
    for (const auto &[start, unused] : next)
      {
        if (seen.count(start))
          continue;
        std::vector<std::uint32_t> loop;
        for (std::uint32_t v = start; !seen.count(v);)
          {
            seen.insert(v);
            loop.push_back(v);
            const auto it = next.find(v);
            if (it == next.end())
              throw std::runtime_error("membrane mesh: the boundary is not closed at vertex " +
                                       std::to_string(v));
            v = it->second;
          }
        loops.push_back(std::move(loop));
      }
    return loops;
  }

  void
  MembraneMesh::add_to_system(ParticleSystem &system, SpeciesIndex s)
  {
    particle_id.resize(positions.size());
    for (std::size_t v = 0; v < positions.size(); ++v)
      particle_id[v] = system.add_particle(s, positions[v][0], positions[v][1], positions[v][2]);
  }

  std::vector<MembraneMesh::Edge>
  MembraneMesh::edge_ids() const
  {
    std::vector<Edge> out(edges.size());
    for (std::size_t k = 0; k < edges.size(); ++k)
      out[k] = {{particle_id[edges[k][0]], particle_id[edges[k][1]]}};
    return out;
  }

  std::vector<MembraneMesh::Triangle>
  MembraneMesh::triangle_ids() const
  {
    std::vector<Triangle> out(triangles.size());
    for (std::size_t k = 0; k < triangles.size(); ++k)
      for (int c = 0; c < 3; ++c)
        out[k][c] = particle_id[triangles[k][c]];
    return out;
  }

  std::vector<MembraneMesh::Quad>
  MembraneMesh::dihedral_ids() const
  {
    std::vector<Quad> out(dihedrals.size());
    for (std::size_t k = 0; k < dihedrals.size(); ++k)
      for (int c = 0; c < 4; ++c)
        out[k][c] = particle_id[dihedrals[k][c]];
    return out;
  }

  MembraneMesh
  icosphere(double radius, unsigned int levels, const Eigen::Vector3d &centre)
  {
    MembraneMesh mesh;
    const double phi      = (1 + std::sqrt(5.0)) / 2;
    const double v[12][3] = {{-1, phi, 0},
                             {1, phi, 0},
                             {-1, -phi, 0},
                             {1, -phi, 0},
                             {0, -1, phi},
                             {0, 1, phi},
                             {0, -1, -phi},
                             {0, 1, -phi},
                             {phi, 0, -1},
                             {phi, 0, 1},
                             {-phi, 0, -1},
                             {-phi, 0, 1}};
    for (const auto &q : v)
      mesh.positions.push_back(Eigen::Vector3d(q[0], q[1], q[2]).normalized());
    mesh.triangles = {{{0, 11, 5}}, {{0, 5, 1}},  {{0, 1, 7}},   {{0, 7, 10}}, {{0, 10, 11}},
                      {{1, 5, 9}},  {{5, 11, 4}}, {{11, 10, 2}}, {{10, 7, 6}}, {{7, 1, 8}},
                      {{3, 9, 4}},  {{3, 4, 2}},  {{3, 2, 6}},   {{3, 6, 8}},  {{3, 8, 9}},
                      {{4, 9, 5}},  {{2, 4, 11}}, {{6, 2, 10}},  {{8, 6, 7}},  {{9, 8, 1}}};
    for (unsigned int level = 0; level < levels; ++level)
      {
        std::map<std::uint64_t, std::uint32_t> midpoint;
        auto                                   mid = [&](std::uint32_t a, std::uint32_t b) {
          const auto key = edge_key(a, b);
          const auto it  = midpoint.find(key);
          if (it != midpoint.end())
            return it->second;
          mesh.positions.push_back((mesh.positions[a] + mesh.positions[b]).normalized());
          const auto id = static_cast<std::uint32_t>(mesh.positions.size() - 1);
          midpoint[key] = id;
          return id;
        };
        std::vector<MembraneMesh::Triangle> finer;
        for (const auto &t : mesh.triangles)
          {
            const auto ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
            finer.push_back({{t[0], ab, ca}});
            finer.push_back({{t[1], bc, ab}});
            finer.push_back({{t[2], ca, bc}});
            finer.push_back({{ab, bc, ca}});
          }
        mesh.triangles = std::move(finer);
      }
    for (auto &x : mesh.positions)
      x = centre + radius * x;
    orient_outward(mesh, centre);
    mesh.build_topology();
    return mesh;
  }

  MembraneMesh
  sphere_mesh(double                 radius,
              unsigned int           n_vertices,
              const Eigen::Vector3d &centre,
              unsigned int           relaxation_steps)
  {
    if (n_vertices < 12)
      throw std::invalid_argument("sphere mesh: at least 12 vertices are needed");
    for (unsigned int level = 0, count = 12; count <= n_vertices; ++level, count = 4 * count - 6)
      if (count == n_vertices)
        return icosphere(radius, level, centre);

    // Fibonacci spiral on the unit sphere: nearly uniform from the start.
    const unsigned int           n = n_vertices;
    std::vector<Eigen::Vector3d> p(n);
    const double                 golden = M_PI * (3 - std::sqrt(5.0));
    for (unsigned int k = 0; k < n; ++k)
      {
        const double z = 1 - (2 * k + 1.0) / n, r = std::sqrt(1 - z * z);
        p[k] = Eigen::Vector3d(r * std::cos(golden * k), r * std::sin(golden * k), z);
      }
    // Short-range repulsion (range ~2 mean spacings) moved along the tangent plane, then
    // re-projected: it evens out the spacing that the spiral leaves uneven near the poles.
    const double                 spacing = std::sqrt(4 * M_PI / n * 2 / std::sqrt(3.0));
    const double                 range   = 2 * spacing;
    std::vector<Eigen::Vector3d> f(n);
    // A Verlet list of the partners within range + skin, ascending, rebuilt once a point has
    // moved skin / 2 (a step moves a point by at most 0.05 spacing times its force, a few
    // hundredths of the skin): the same pairs in the same order as a grid search every step.
    const double                            skin = 0.5 * spacing;
    UnitCubeGrid                            grid(range + skin);
    std::vector<std::uint32_t>              candidates;
    std::vector<std::vector<std::uint32_t>> partners(n);
    std::vector<Eigen::Vector3d>            listed_at;
    const auto                              build_list = [&] {
      grid.fill(p);
      for (unsigned int i = 0; i < n; ++i)
        {
          grid.candidates_after(i, candidates);
          partners[i].clear();
          for (const auto j : candidates)
            if ((p[i] - p[j]).squaredNorm() < (range + skin) * (range + skin))
              partners[i].push_back(j);
        }
      listed_at = p;
    };
    for (unsigned int it = 0; it < relaxation_steps; ++it)
      {
        for (auto &x : f)
          x.setZero();
        double moved2 = listed_at.empty() ? std::numeric_limits<double>::infinity() : 0.0;
        for (unsigned int i = 0; i < n && !listed_at.empty(); ++i)
          moved2 = std::max(moved2, (p[i] - listed_at[i]).squaredNorm());
        if (!(moved2 < 0.25 * skin * skin))
          build_list();
        for (unsigned int i = 0; i < n; ++i)
          {
            // Only pairs within the range add a force; visiting the partners in ascending order,
            // as the all-pairs loop did, adds the same terms in the same order (bit-identical
            // meshes, O(N) instead of O(N^2) per step).
            for (const auto j : partners[i])
              {
                const Eigen::Vector3d d  = p[i] - p[j];
                const double          r2 = d.squaredNorm();
                if (r2 < range * range)
                  {
                    const double r = std::sqrt(r2), w = (range - r) / range;
                    f[i] += w * w * d / r;
                    f[j] -= w * w * d / r;
                  }
              }
          }
        for (unsigned int i = 0; i < n; ++i)
          {
            const Eigen::Vector3d t = f[i] - f[i].dot(p[i]) * p[i];
            p[i]                    = (p[i] + 0.05 * spacing * t).normalized();
          }
      }
    MembraneMesh mesh;
    mesh.positions = p;
    mesh.triangles = convex_hull(p);
    // Repulsion leaves the spacing uneven where the spiral's seams meet; a few rounds of tangential
    // Laplacian smoothing (each vertex toward the centroid of its neighbours) and re-triangulation
    // (the hull stays Delaunay) even out the edge lengths.
    for (int round = 0; round < 4; ++round)
      {
        std::vector<std::vector<std::uint32_t>> neighbours(n);
        for (const auto &t : mesh.triangles)
          for (int e = 0; e < 3; ++e)
            neighbours[t[e]].push_back(t[(e + 1) % 3]);
        for (int it = 0; it < 25; ++it)
          {
            std::vector<Eigen::Vector3d> next(n);
            for (unsigned int i = 0; i < n; ++i)
              {
                Eigen::Vector3d c = Eigen::Vector3d::Zero();
                for (const auto j : neighbours[i])
                  c += mesh.positions[j];
                c /= static_cast<double>(neighbours[i].size());
                next[i] = (mesh.positions[i] + 0.5 * (c - mesh.positions[i])).normalized();
              }
            mesh.positions = next;
          }
        mesh.triangles = convex_hull(mesh.positions);
      }
    for (auto &x : mesh.positions)
      x = centre + radius * x;
    orient_outward(mesh, centre);
    mesh.build_topology();
    return mesh;
  }

  MembraneMesh
  hexagonal_sheet(unsigned int nx,
                  unsigned int ny,
                  double       spacing,
                  double       z0,
                  double      &length_x,
                  double      &length_y)
  {
    if (nx < 3 || ny < 4 || ny % 2 != 0)
      throw std::invalid_argument("hexagonal sheet: need nx >= 3 and an even ny >= 4");
    MembraneMesh mesh;
    const double dy = spacing * std::sqrt(3.0) / 2;
    length_x        = nx * spacing;
    length_y        = ny * dy;
    auto vertex     = [&](unsigned int i, unsigned int j) { return (j % ny) * nx + (i % nx); };
    for (unsigned int j = 0; j < ny; ++j)
      for (unsigned int i = 0; i < nx; ++i)
        mesh.positions.emplace_back((i + 0.5 * (j % 2)) * spacing, j * dy, z0);
    for (unsigned int j = 0; j < ny; ++j)
      for (unsigned int i = 0; i < nx; ++i)
        {
          // Row j + 1 is shifted by +a/2 relative to an even row j, by -a/2 relative to an odd one.
          const unsigned int a = vertex(i, j), b = vertex(i + 1, j);
          if (j % 2 == 0)
            {
              const unsigned int c = vertex(i, j + 1), d = vertex(i + 1, j + 1);
              mesh.triangles.push_back({{a, b, c}});
              mesh.triangles.push_back({{b, d, c}});
            }
          else
            {
              const unsigned int c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
              mesh.triangles.push_back({{a, b, c}});
              mesh.triangles.push_back({{a, c, d}});
            }
        }
    mesh.build_topology();
    return mesh;
  }

  MeshQuality
  mesh_quality(const MembraneMesh &mesh, const Box &box)
  {
    MeshQuality q;
    q.n_vertices  = mesh.positions.size();
    q.n_edges     = mesh.edges.size();
    q.n_triangles = mesh.triangles.size();
    auto sep      = [&](std::uint32_t a, std::uint32_t b) {
      Eigen::Vector3d d  = mesh.positions[a] - mesh.positions[b];
      double          dv = 0;
      box.minimum_image(d[0], d[1], d[2], dv, 0);
      return d;
    };
    std::vector<double> l;
    for (const auto &e : mesh.edges)
      l.push_back(sep(e[0], e[1]).norm());
    if (!l.empty())
      {
        q.edge_min  = *std::min_element(l.begin(), l.end());
        q.edge_max  = *std::max_element(l.begin(), l.end());
        q.edge_mean = std::accumulate(l.begin(), l.end(), 0.0) / l.size();
        double s2   = 0;
        for (const double x : l)
          s2 += (x - q.edge_mean) * (x - q.edge_mean);
        q.edge_std = std::sqrt(s2 / l.size());
      }
    q.area_min  = 1e300;
    q.angle_min = M_PI;
    for (const auto &t : mesh.triangles)
      {
        const double a = 0.5 * sep(t[1], t[0]).cross(sep(t[2], t[0])).norm();
        for (int c = 0; c < 3; ++c)
          {
            const Eigen::Vector3d u = sep(t[(c + 1) % 3], t[c]), w = sep(t[(c + 2) % 3], t[c]);
            q.angle_min = std::min(q.angle_min, std::atan2(u.cross(w).norm(), u.dot(w)));
          }
        q.area_min = std::min(q.area_min, a);
        q.area_max = std::max(q.area_max, a);
        q.area_mean += a / mesh.triangles.size();
      }
    return q;
  }

  std::string
  MeshQuality::report() const
  {
    std::ostringstream out;
    out << n_vertices << " vertices, " << n_edges << " edges, " << n_triangles
        << " triangles; edge length mean " << edge_mean << ", std " << edge_std << ", min "
        << edge_min << ", max " << edge_max << " (spread " << edge_spread()
        << "); triangle area mean " << area_mean << ", min " << area_min << ", max " << area_max
        << "; smallest angle " << angle_min * 180 / M_PI << " deg";
    return out.str();
  }
} // namespace cellmech::particles
