#pragma once
// What the engine's force terms and plugins have in common: a name (it keys their checkpoint
// group and their energy in the observables), the timer section their time is booked under, the
// refresh of cached particle indices after the cell sort, and their share of a checkpoint.

#include "particles/core/particle_system.h"
#include "particles/io/hdf5_file.h"

#include <string>

namespace cellmech::particles
{
  class EngineComponent
  {
  public:
    virtual ~EngineComponent() = default;

    /// Registered name, e.g. "pair dpd", "membrane rupture".
    virtual std::string
    name() const = 0;

    /// The engine's timer section this component's time is booked under.
    virtual const char *
    timer_section() const = 0;

    /// The particle arrays were reordered (see ParticleSystem::permute); a component that caches
    /// particle indices refreshes them from ids here.
    virtual void
    on_reorder(const ParticleSystem &)
    {
    }

    /// State that is not particle state (bond lists that kinetics or rupture changed, records,
    /// counters, forces set from outside): written into and read from checkpoints under `group`.
    /// A component whose state is fixed by the scene needs neither.
    virtual void
    write_state(io::Hdf5File &, const std::string & /*group*/) const
    {
    }
    virtual void
    read_state(const io::Hdf5File &, const std::string & /*group*/)
    {
    }
  };
} // namespace cellmech::particles
