#include "particles/membrane/membrane_penetration.h"

#include "particles/membrane/membrane_observables.h"

#include <sstream>
#include <stdexcept>

namespace cellmech::particles
{
  MembranePenetration::MembranePenetration(const MembraneMesh            &mesh,
                                           QueryPoints                    points,
                                           const unsigned int             interval,
                                           const bool                     stop,
                                           std::optional<Eigen::Vector3d> closure)
      : mesh(mesh)
      , points(std::move(points))
      , interval(interval)
      , stop(stop)
      , closure(std::move(closure))
  {
    if (interval == 0)
      throw std::invalid_argument("MembranePenetration: the interval must be at least 1 step");
    if (!mesh.boundary_edges.empty() && !this->closure)
      throw std::invalid_argument("MembranePenetration: an open membrane needs a closure point");
  }

  MembranePenetration::Finding
  MembranePenetration::check(const ParticleSystem &system, const Box &box) const
  {
    const auto query = points(system);
    const auto w =
        membrane_winding_numbers(mesh, system, box, query, closure ? &*closure : nullptr);
    Finding f;
    for (std::size_t q = 0; q < w.size(); ++q)
      if (w[q] > f.winding)
        f.winding = w[q], f.where = query[q];
    f.inside = f.winding > 0.5;
    return f;
  }

  void
  MembranePenetration::end_of_step(PluginContext &context)
  {
    if (context.stopping || ++steps % interval != 0)
      return;
    finding = check(context.system, context.box);
  }

  void
  MembranePenetration::write_state(io::Hdf5File &file, const std::string &group) const
  {
    file.write(group + "state",
               std::vector<double>{static_cast<double>(steps),
                                   finding.inside ? 1.0 : 0.0,
                                   finding.winding,
                                   finding.where.x(),
                                   finding.where.y(),
                                   finding.where.z()});
  }

  void
  MembranePenetration::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const auto v = file.read<double>(group + "state");
    if (v.size() != 6)
      throw std::runtime_error(file.path().string() + ": " + group + "state: 6 values expected");
    steps           = static_cast<unsigned long long>(v[0]);
    finding.inside  = v[1] != 0;
    finding.winding = v[2];
    finding.where   = Eigen::Vector3d(v[3], v[4], v[5]);
  }

  std::optional<std::string>
  MembranePenetration::stop_request() const
  {
    if (!stop || !finding.inside)
      return std::nullopt;
    std::ostringstream what;
    what << "a point behind the tool's front, at (" << finding.where.x() << ", "
         << finding.where.y() << ", " << finding.where.z()
         << "), is inside the membrane (winding number " << finding.winding << ")";
    return what.str();
  }
} // namespace cellmech::particles
