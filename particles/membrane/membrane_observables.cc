#include "particles/membrane/membrane_observables.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace cellmech::particles
{
  namespace
  {
    Eigen::Vector3d
    sep(const ParticleSystem &s, const Box &box, std::uint32_t id_a, std::uint32_t id_b)
    {
      const auto i = s.index(id_a), j = s.index(id_b);
      double     dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j], dv = 0;
      box.minimum_image(dx, dy, dz, dv, s.time);
      return {dx, dy, dz};
    }

    Eigen::Vector3d
    unwrapped(const ParticleSystem &s, const Box &box, std::uint32_t id_a, std::uint32_t id_b)
    {
      const auto  i = s.index(id_a), j = s.index(id_b);
      const auto &L = box.lengths();
      return {s.x[i] - s.x[j] + (s.image_x[i] - s.image_x[j]) * L[0],
              s.y[i] - s.y[j] + (s.image_y[i] - s.image_y[j]) * L[1],
              s.z[i] - s.z[j] + (s.image_z[i] - s.image_z[j]) * L[2]};
    }
  } // namespace

  double
  membrane_area(const MembraneMesh &mesh, const ParticleSystem &system, const Box &box)
  {
    double a = 0;
    for (const auto &t : mesh.triangle_ids())
      a += 0.5 * sep(system, box, t[1], t[0]).cross(sep(system, box, t[2], t[0])).norm();
    return a;
  }

  double
  membrane_volume(const MembraneMesh &mesh, const ParticleSystem &system, const Box &box)
  {
    const auto o = mesh.particle_id.at(0);
    double     v = 0;
    for (const auto &t : mesh.triangle_ids())
      v += unwrapped(system, box, t[0], o)
               .cross(unwrapped(system, box, t[1], o))
               .dot(unwrapped(system, box, t[2], o)) /
           6;
    return v;
  }

  std::vector<double>
  membrane_winding_numbers(const MembraneMesh                 &mesh,
                           const ParticleSystem               &system,
                           const Box                          &box,
                           const std::vector<Eigen::Vector3d> &points,
                           const Eigen::Vector3d              *closure)
  {
    // Vertices unwrapped relative to the first one, so a cell across a periodic face is whole.
    const auto                   o  = mesh.particle_id.at(0);
    const auto                   io = system.index(o);
    const Eigen::Vector3d        xo(system.x[io], system.y[io], system.z[io]);
    std::vector<Eigen::Vector3d> vertex(mesh.particle_id.size());
    for (std::size_t v = 0; v < vertex.size(); ++v)
      vertex[v] = unwrapped(system, box, mesh.particle_id[v], o);
    // Van Oosterom and Strackee (IEEE Trans. Biomed. Eng. 30, 1983): the solid angle of a
    // triangle seen from the origin, tan(omega / 2) = a . (b x c) / denominator.
    auto solid_angle =
        [](const Eigen::Vector3d &a, const Eigen::Vector3d &b, const Eigen::Vector3d &c) {
          const double la = a.norm(), lb = b.norm(), lc = c.norm();
          const double det = a.dot(b.cross(c));
          const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
          return 2 * std::atan2(det, den);
        };
    // The closing fan's apex in the vertices' unwrapped frame.
    Eigen::Vector3d apex = Eigen::Vector3d::Zero();
    if (closure)
      {
        double dx = closure->x() - xo.x(), dy = closure->y() - xo.y(), dz = closure->z() - xo.z(),
               dv = 0;
        box.minimum_image(dx, dy, dz, dv, system.time);
        apex = Eigen::Vector3d(dx, dy, dz);
      }
    std::vector<double> winding;
    winding.reserve(points.size());
    for (const auto &p : points)
      {
        // The point relative to the first vertex by the minimum image.
        double dx = p.x() - xo.x(), dy = p.y() - xo.y(), dz = p.z() - xo.z(), dv = 0;
        box.minimum_image(dx, dy, dz, dv, system.time);
        const Eigen::Vector3d q(dx, dy, dz);
        double                omega = 0;
        for (const auto &t : mesh.triangles)
          omega += solid_angle(vertex[t[0]] - q, vertex[t[1]] - q, vertex[t[2]] - q);
        // Boundary edge i -> j of a triangle: the fan triangle (j, i, apex) runs it the other
        // way, as the neighbouring triangle of a closed surface would.
        if (closure)
          for (const auto &e : mesh.boundary_edges)
            omega += solid_angle(vertex[e[1]] - q, vertex[e[0]] - q, apex - q);
        winding.push_back(omega / (4 * M_PI));
      }
    return winding;
  }

  std::vector<double>
  bond_lengths(const std::vector<std::array<std::uint32_t, 2>> &bonds,
               const ParticleSystem                            &system,
               const Box                                       &box)
  {
    std::vector<double> l;
    l.reserve(bonds.size());
    for (const auto &b : bonds)
      l.push_back(sep(system, box, b[0], b[1]).norm());
    return l;
  }

  std::vector<std::size_t>
  histogram(const std::vector<double> &values, double lo, double hi, unsigned int bins)
  {
    std::vector<std::size_t> h(bins, 0);
    for (const double v : values)
      {
        const long k = static_cast<long>(std::floor((v - lo) / (hi - lo) * bins));
        h[static_cast<std::size_t>(std::clamp(k, 0L, static_cast<long>(bins) - 1))]++;
      }
    return h;
  }

  double
  membrane_temperature(const MembraneMesh &mesh, const ParticleSystem &system)
  {
    Eigen::Vector3d p       = Eigen::Vector3d::Zero();
    double          m_total = 0;
    for (const auto id : mesh.particle_id)
      {
        const auto   i = system.index(id);
        const double m = 1 / system.inverse_mass(i);
        p += m * Eigen::Vector3d(system.vx[i], system.vy[i], system.vz[i]);
        m_total += m;
      }
    const Eigen::Vector3d v_cm          = p / m_total;
    double                twice_kinetic = 0;
    for (const auto id : mesh.particle_id)
      {
        const auto i = system.index(id);
        twice_kinetic +=
            (Eigen::Vector3d(system.vx[i], system.vy[i], system.vz[i]) - v_cm).squaredNorm() /
            system.inverse_mass(i);
      }
    return twice_kinetic / (3.0 * (mesh.particle_id.size() - 1));
  }
} // namespace cellmech::particles
