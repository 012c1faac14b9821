#pragma once
// What acts on a run from outside the force terms (Mirheo's SimulationPlugin, LAMMPS's fix call
// points): binding and unbinding kinetics that add and remove bonds, rupture bookkeeping, probe
// force sampling, a coupling that reads and adds forces, a criterion that ends the run. The
// engine calls every plugin, in the order they were added, at these points of a step:
//
//   drift + predict -> place bodies -> wrap -> list check
//     -> before_forces -> force terms -> after_forces -> final kick
//     -> end_of_step, then stop_request, plugin by plugin (a reason ends Engine::run)
//
// before_forces and after_forces run at every force evaluation (each step, Engine::setup and
// Engine::observe_now), so that the forces of a state do not depend on why they were computed:
// what they do must be a function of the state. end_of_step runs once a step and sees the state a
// checkpoint at that step would hold. Random numbers must be counter-based
// (particles/core/random.h) so that a run is thread-count independent and restart-exact.

#include "particles/core/box.h"
#include "particles/core/engine_component.h"
#include "particles/core/force_buffer.h"
#include "particles/core/neighbour_list.h"
#include "particles/core/observables.h"
#include "particles/core/particle_system.h"
#include "particles/io/hdf5_file.h"

#include <cstdint>
#include <optional>
#include <string>

namespace cellmech::particles
{
  class Engine;

  struct PluginContext
  {
    ParticleSystem      &system;
    const Box           &box;
    const NeighbourList *neighbour_list; ///< null when no pair term needs one
    double               time;
    double               time_step;
    std::uint64_t        step;
    std::uint32_t        seed;
    /// The engine, to read what it owns (rigid bodies and their loads, terms); a plugin never
    /// steps it. Null for a plugin driven outside an engine (a unit test).
    const Engine *engine = nullptr;
    /// At end_of_step (and setup): this step's observables when a plugin asked for them
    /// (EnginePlugin::wants_observables), else null.
    const Observables *observables = nullptr;
    /// At end_of_step: an earlier plugin requested a stop at this step (samplers skip the step,
    /// as the caller of a hand-written loop would have).
    bool stopping = false;
  };

  class EnginePlugin : public EngineComponent
  {
  public:
    const char *
    timer_section() const override
    {
      return "kinetics";
    }

    /// Once in Engine::setup(), after the first force evaluation (with its observables when a
    /// plugin wants them for the set-up's step).
    virtual void
    setup(PluginContext &)
    {
    }

    /// Before the force terms: the positions of the step are final; the force buffer still holds
    /// the previous evaluation's forces.
    virtual void
    before_forces(PluginContext &)
    {
    }

    /// After the force terms, before the final kick: `forces` holds every term's forces and may
    /// be added to. Forces added here carry no energy or virial in the observables (a force with
    /// an energy belongs in a ForceTerm, e.g. ExternalParticleForces).
    virtual void
    after_forces(PluginContext &, ForceBuffer & /*forces*/)
    {
    }

    /// After the final kick of every step.
    virtual void
    end_of_step(PluginContext &)
    {
    }

    /// Whether end_of_step of `step` (the step being completed) needs the observables (energy
    /// per term, virial, kinetic parts); the engine then takes them from that step's force
    /// evaluation, as LAMMPS computes energies only on thermo steps.
    virtual bool
    wants_observables(std::uint64_t /*step*/) const
    {
      return false;
    }

    /// A reason to end the run now (a ruptured membrane, a criterion met), or none. Polled after
    /// the plugin's end_of_step (and at the start of Engine::run); Engine::run stops at the first
    /// step for which a plugin gives one.
    virtual std::optional<std::string>
    stop_request() const
    {
      return std::nullopt;
    }
  };
} // namespace cellmech::particles
