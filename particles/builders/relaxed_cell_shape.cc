#include "particles/builders/relaxed_cell_shape.h"

#include "particles/io/hdf5_file.h"
#include "particles/membrane/membrane_geometry.h"
#include "particles/membrane/membrane_mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cellmech::particles
{
  namespace
  {
    double
    signed_volume(const std::vector<Eigen::Vector3d>              &x,
                  const std::vector<std::array<std::uint32_t, 3>> &triangles,
                  const Eigen::Vector3d                           &origin)
    {
      double v = 0;
      for (const auto &t : triangles)
        v += (x[t[0]] - origin).dot((x[t[1]] - origin).cross(x[t[2]] - origin)) / 6;
      return v;
    }

    double
    total_area(const std::vector<Eigen::Vector3d>              &x,
               const std::vector<std::array<std::uint32_t, 3>> &triangles)
    {
      double a = 0;
      for (const auto &t : triangles)
        a += membrane::triangle_area({x[t[0]], x[t[1]], x[t[2]]}, nullptr);
      return a;
    }
  } // namespace

  RelaxedCellShape::RelaxedCellShape(const std::filesystem::path &path,
                                     const WholeCellParameters   &cell,
                                     const SpeciesTable          &species)
      : source(path)
      , centre(cell.centre)
  {
    std::vector<double>       x, y, z;
    std::vector<std::uint8_t> kind;
    try
      {
        const io::Hdf5File h5(path, io::Hdf5File::Mode::read);
        x    = h5.read<double>("x");
        y    = h5.read<double>("y");
        z    = h5.read<double>("z");
        kind = h5.read<std::uint8_t>("species");
      }
    catch (const std::exception &e)
      {
        throw std::runtime_error("cannot read the state: " + std::string(e.what()));
      }
    if (x.size() != kind.size() || y.size() != kind.size() || z.size() != kind.size())
      throw std::runtime_error("the state's position and species arrays differ in length");
    const SpeciesIndex membrane = species.index("membrane");
    std::size_t        n        = 0;
    while (n < kind.size() && kind[n] == membrane)
      ++n;
    if (n < 12)
      throw std::runtime_error("the state does not start with a cell's membrane (" +
                               std::to_string(n) + " membrane particles first)");

    // The membrane's triangles are those of the sphere it was built as (the builder is
    // deterministic); its volume and area as built are the particle cell's targets.
    const MembraneMesh built = sphere_mesh(cell.radius, static_cast<unsigned int>(n), cell.centre);
    triangles                = built.triangles;
    for (std::size_t k = 0; k < n; ++k)
      vertices.emplace_back(x[k], y[k], z[k]);
    built_volume         = signed_volume(built.positions, triangles, centre);
    relaxed_volume       = signed_volume(vertices, triangles, centre);
    built_area           = total_area(built.positions, triangles);
    relaxed_area         = total_area(vertices, triangles);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto &v : vertices)
      mean += v / static_cast<double>(n);
    const double ratio = relaxed_volume / built_volume;
    if (!(ratio > 0.5 && ratio < 2) || (mean - centre).norm() > 0.5 * cell.radius)
      throw std::runtime_error("its membrane does not enclose the scene's cell (volume " +
                               std::to_string(relaxed_volume) + " against " +
                               std::to_string(built_volume) + " as built, centre off by " +
                               std::to_string((mean - centre).norm()) +
                               "): another cell radius or centre?");

    // A ray from the centre can cross only the triangles whose centroid lies within their
    // angular size of it: those are the ones surface_radius() tests.
    double widest = 0;
    for (const auto &t : triangles)
      {
        const Eigen::Vector3d c = ((vertices[t[0]] + vertices[t[1]] + vertices[t[2]]) / 3 - centre);
        if (!(c.norm() > 0))
          throw std::runtime_error("a relaxed membrane triangle lies on the cell centre");
        triangle_direction.push_back(c.normalized());
        for (const auto v : t)
          {
            const Eigen::Vector3d r = (vertices[v] - centre).normalized();
            widest                  = std::max(widest,
                              std::acos(std::clamp(r.dot(triangle_direction.back()), -1.0, 1.0)));
          }
      }
    cos_search = std::cos(std::min(M_PI, 1.5 * widest));

    const SpeciesIndex actin = species.index("actin"), acp = species.index("acp");
    for (std::size_t k = n; k < kind.size() && (kind[k] == actin || kind[k] == acp); ++k)
      {
        network.emplace_back(x[k], y[k], z[k]);
        network_species_of.push_back(kind[k]);
      }
  }

  double
  RelaxedCellShape::surface_radius(const Eigen::Vector3d &direction) const
  {
    const Eigen::Vector3d d    = direction.normalized();
    double                best = std::numeric_limits<double>::infinity();
    // Möller-Trumbore, with a tolerance that lets a ray through an edge or a vertex hit.
    for (std::size_t k = 0; k < triangles.size(); ++k)
      {
        if (d.dot(triangle_direction[k]) < cos_search)
          continue;
        const auto           &t   = triangles[k];
        const Eigen::Vector3d e1  = vertices[t[1]] - vertices[t[0]];
        const Eigen::Vector3d e2  = vertices[t[2]] - vertices[t[0]];
        const Eigen::Vector3d p   = d.cross(e2);
        const double          det = e1.dot(p);
        if (std::abs(det) < 1e-14 * e1.squaredNorm())
          continue;
        const Eigen::Vector3d s   = centre - vertices[t[0]];
        const double          u   = s.dot(p) / det;
        const Eigen::Vector3d q   = s.cross(e1);
        const double          v   = d.dot(q) / det;
        const double          eps = 1e-10;
        if (u < -eps || v < -eps || u + v > 1 + eps)
          continue;
        const double distance = e2.dot(q) / det;
        if (distance > 0)
          best = std::min(best, distance);
      }
    if (!std::isfinite(best))
      throw std::runtime_error("the relaxed membrane is not closed around the cell centre (no "
                               "triangle in one direction)");
    return best;
  }

  Eigen::Vector3d
  RelaxedCellShape::surface_point(const Eigen::Vector3d &direction) const
  {
    return centre + surface_radius(direction) * direction.normalized();
  }

  Eigen::Vector3d
  RelaxedCellShape::network_position(const std::size_t k) const
  {
    return network.at(k);
  }

  SpeciesIndex
  RelaxedCellShape::network_species(const std::size_t k) const
  {
    return network_species_of.at(k);
  }
} // namespace cellmech::particles
