#pragma once
// A caller's sampling as a plugin: its function runs at the end of every step (with the step's
// observables every `observe_interval` steps), counted from when it was attached. What a case
// measures along a run (frames of tracked particles, a time series) goes here instead of a loop
// around Engine::step.

#include "particles/plugins/engine_plugin.h"

#include <functional>
#include <string>

namespace cellmech::particles
{
  class StepCallback : public EnginePlugin
  {
  public:
    /// `steps`: the steps since the plugin was attached, this one included.
    using Callback = std::function<void(PluginContext &, unsigned long long steps)>;

    /// `observe_interval` 0: never with observables.
    StepCallback(std::string name, unsigned int observe_interval, Callback callback)
        : label(std::move(name))
        , observe_interval(observe_interval)
        , callback(std::move(callback))
    {
    }

    std::string
    name() const override
    {
      return label;
    }
    const char *
    timer_section() const override
    {
      return "sampling";
    }
    bool
    wants_observables(std::uint64_t) const override
    {
      return observe_interval > 0 && (steps + 1) % observe_interval == 0;
    }
    void
    end_of_step(PluginContext &context) override
    {
      callback(context, ++steps);
    }
    /// The step count since attaching (it decides the observation steps).
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      file.write(group + "steps", std::vector<std::uint64_t>{steps});
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override
    {
      steps = file.read<std::uint64_t>(group + "steps").at(0);
    }

  private:
    std::string        label;
    unsigned int       observe_interval;
    Callback           callback;
    unsigned long long steps = 0;
  };
} // namespace cellmech::particles
