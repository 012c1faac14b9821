#pragma once
// The load on rigid bodies averaged over a sample interval: the probe force of an indentation, the
// injection force of a pipette. The dissipative and random pair forces of a single step are far
// larger than the elastic signal, so a force-travel curve is made of these means.

#include "particles/plugins/engine_plugin.h"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace cellmech::particles
{
  class RigidBodyForceSampler : public EnginePlugin
  {
  public:
    /// Gets the mean force on each body (in the order named) over the last `interval` steps.
    using Callback =
        std::function<void(PluginContext &, const std::vector<Eigen::Vector3d> &mean_forces)>;

    RigidBodyForceSampler(std::vector<std::string> bodies,
                          unsigned int             interval,
                          Callback                 callback);

    std::string
    name() const override
    {
      return "rigid body force sampler";
    }
    const char *
    timer_section() const override
    {
      return "sampling";
    }
    /// Adds this step's loads; every `interval` steps since it was attached hands the means to
    /// the callback. A step at which an earlier plugin stopped the run is not sampled.
    void
    end_of_step(PluginContext &context) override;
    /// The partial sums of the current interval (a checkpoint inside an interval).
    void
    write_state(io::Hdf5File &file, const std::string &group) const override;
    void
    read_state(const io::Hdf5File &file, const std::string &group) override;

  private:
    std::vector<std::string>     bodies;
    unsigned int                 interval;
    Callback                     callback;
    std::vector<Eigen::Vector3d> sums;
    unsigned long long           steps = 0;
  };
} // namespace cellmech::particles
