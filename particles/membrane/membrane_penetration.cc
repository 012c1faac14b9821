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
