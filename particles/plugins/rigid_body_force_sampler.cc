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

  void
  RigidBodyForceSampler::write_state(io::Hdf5File &file, const std::string &group) const
  {
    std::vector<double> values{static_cast<double>(steps)};
    for (const auto &s : sums)
      values.insert(values.end(), {s.x(), s.y(), s.z()});
    file.write(group + "steps_and_sums", values);
  }

  void
  RigidBodyForceSampler::read_state(const io::Hdf5File &file, const std::string &group)
  {
    const auto values = file.read<double>(group + "steps_and_sums");
    if (values.size() != 1 + 3 * sums.size())
      throw std::runtime_error(file.path().string() + ": " + group +
                               "steps_and_sums: not a sampler of " + std::to_string(sums.size()) +
                               " bodies");
    steps = static_cast<unsigned long long>(values[0]);
    for (std::size_t b = 0; b < sums.size(); ++b)
      sums[b] = Eigen::Vector3d(values[1 + 3 * b], values[2 + 3 * b], values[3 + 3 * b]);
  }
} // namespace cellmech::particles
