#pragma once
// The relaxation of a network built with stretched cross-links: before the forces of every step
// the rest lengths above the target move down by at most `rate` (BondHarmonic::
// shrink_rest_lengths), so the network contracts gradually instead of in one jolt. Acting before
// the forces of a new step is the same as acting before its drift: the drift does not depend on
// the rest lengths, the forces do.

#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/plugins/engine_plugin.h"

#include <cstdint>
#include <string>

namespace cellmech::particles::cytoskeleton
{
  class RestLengthShrink : public EnginePlugin
  {
  public:
    /// `current_step`: the system's step now; the shrinking starts with the next step.
    RestLengthShrink(BondHarmonic &bonds, double target, double rate, std::uint64_t current_step)
        : bonds(bonds)
        , target(target)
        , rate(rate)
        , last_step(current_step)
    {
    }

    std::string
    name() const override
    {
      return "rest length shrink";
    }
    /// Once per step: the force evaluations of Engine::setup and observe_now leave it alone.
    void
    before_forces(PluginContext &context) override
    {
      if (context.step == last_step)
        return;
      last_step = context.step;
      bonds.shrink_rest_lengths(target, rate);
    }
    /// The step of the last shrink: a restart's force evaluation of that step must not shrink
    /// again.
    void
    write_state(io::Hdf5File &file, const std::string &group) const override
    {
      file.write(group + "last_step", std::vector<std::uint64_t>{last_step});
    }
    void
    read_state(const io::Hdf5File &file, const std::string &group) override
    {
      last_step = file.read<std::uint64_t>(group + "last_step").at(0);
    }

  private:
    BondHarmonic &bonds;
    double        target;
    double        rate;
    std::uint64_t last_step;
  };
} // namespace cellmech::particles::cytoskeleton
