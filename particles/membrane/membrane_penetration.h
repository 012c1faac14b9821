#pragma once
// Whether a tool went through the membrane instead of deforming it: every `interval` steps the
// generalised winding number of the membrane (membrane_winding_numbers) at query points just
// behind the tool's front (inside its wall, beyond the cutoff and the sag of a triangle draped
// over its edge). A point with a winding number above 1/2 is inside the cell: the tool slipped
// between the vertices, which on a continuous membrane is a puncture.

#include "particles/membrane/membrane_mesh.h"
#include "particles/plugins/engine_plugin.h"

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cellmech::particles
{
  class MembranePenetration : public EnginePlugin
  {
  public:
    /// The query points of the current state.
    using QueryPoints = std::function<std::vector<Eigen::Vector3d>(const ParticleSystem &)>;

    struct Finding
    {
      bool            inside  = false; ///< a point's winding number exceeds 1/2
      double          winding = 0;     ///< the largest winding number of the points
      Eigen::Vector3d where   = Eigen::Vector3d::Zero();
    };

    /// With `stop`, the first penetration found ends the run. An open mesh (a coupled run's
    /// patch) needs `closure`, a point inside the cell far from its boundary
    /// (membrane_winding_numbers).
    MembranePenetration(const MembraneMesh            &mesh,
                        QueryPoints                    points,
                        unsigned int                   interval,
                        bool                           stop,
                        std::optional<Eigen::Vector3d> closure = std::nullopt);

    std::string
    name() const override
    {
      return "membrane penetration";
    }
    const char *
    timer_section() const override
    {
      return "sampling";
    }
    void
    end_of_step(PluginContext &context) override;
    std::optional<std::string>
    stop_request() const override;

    /// The check on a state, now (the check before a tool starts moving).
    /// The step count and the last finding.
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

    Finding
    check(const ParticleSystem &system, const Box &box) const;
    /// What the last periodic check found.
    const Finding &
    last_finding() const
    {
      return finding;
    }

  private:
    const MembraneMesh            &mesh;
    QueryPoints                    points;
    unsigned int                   interval;
    bool                           stop;
    std::optional<Eigen::Vector3d> closure;
    Finding                        finding;
    unsigned long long             steps = 0;
  };
} // namespace cellmech::particles
