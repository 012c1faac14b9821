#include "particles/plugins/rigid_body_force_sampler.h"

#include "particles/engine.h"

#include <stdexcept>

namespace cellmech::particles
{
  RigidBodyForceSampler::RigidBodyForceSampler(std::vector<std::string> bodies,
                                               const unsigned int       interval,
                                               Callback                 callback)
      : bodies(std::move(bodies))
      , interval(interval)
      , callback(std::move(callback))
      , sums(this->bodies.size(), Eigen::Vector3d::Zero())
  {
    if (interval == 0)
      throw std::invalid_argument("RigidBodyForceSampler: the interval must be at least 1 step");
  }

  void
  RigidBodyForceSampler::end_of_step(PluginContext &context)
  {
    if (context.stopping)
      return;
    if (!context.engine)
      throw std::logic_error("RigidBodyForceSampler: runs only inside an engine");
    for (std::size_t b = 0; b < bodies.size(); ++b)
      sums[b] += context.engine->rigid_body(bodies[b]).force();
    if (++steps % interval != 0)
      return;
    std::vector<Eigen::Vector3d> means(bodies.size());
    for (std::size_t b = 0; b < bodies.size(); ++b)
      {
        means[b] = sums[b] / static_cast<double>(interval);
        sums[b].setZero();
      }
    callback(context, means);
  }
} // namespace cellmech::particles
