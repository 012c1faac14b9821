#pragma once
// The particle engine: owns the force terms, rigid bodies, neighbour list and integrator, and
// advances a ParticleSystem in a Box. One step: drift + predict -> place bodies -> wrap ->
// neighbour-list check -> forces -> body loads -> final kick. Observables are taken from the same
// force evaluation, only on the steps that ask for them.

#include "particles/bodies/rigid_body.h"
#include "particles/core/box.h"
#include "particles/core/instability_error.h"
#include "particles/core/neighbour_list.h"
#include "particles/core/observables.h"
#include "particles/core/particle_system.h"
#include "particles/forces/force_term.h"
#include "particles/integrate/velocity_verlet.h"
#include "particles/plugins/engine_plugin.h"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dealii
{
  class ParameterHandler;
  class TimerOutput;
} // namespace dealii

namespace cellmech::particles
{
  class Engine
  {
  public:
    struct Parameters
    {
      double        time_step = 0.01;
      double        lambda    = 0.5;
      std::uint32_t seed      = 1;
      double        skin      = 0.3;
      /// A particle moving farther than this fraction of the smallest cutoff in one step means the
      /// time step is past the stable limit.
      double max_step_fraction = 0.25;
      /// Steps between in-memory snapshots of the last good state (0: none).
      unsigned int snapshot_interval = 1000;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    Engine(ParticleSystem &system, Box box, const Parameters &parameters);
    ~Engine();

    /// A term added after setup() joins at once: the engine redoes its preparation (neighbour
    /// list, forces of the current state with the new term) as setup() does, without calling the
    /// plugins' setup again; the next step starts from those forces (suction switched on mid-run).
    void
    add_force_term(std::unique_ptr<ForceTerm> term);
    RigidBody &
    add_rigid_body(RigidBody body);
    /// Kinetics, rupture, sampling, coupling and stop criteria: what acts at the engine's call
    /// points (particles/plugins/engine_plugin.h), in the order added.
    void
    add_plugin(std::unique_ptr<EnginePlugin> plugin);
    /// Adds the plugin and returns it, for a caller that reads it later.
    template <class Plugin>
    Plugin *
    attach(std::unique_ptr<Plugin> plugin)
    {
      Plugin *raw = plugin.get();
      add_plugin(std::move(plugin));
      return raw;
    }
    /// Detach a plugin (one that acts during one phase of a run, e.g. a plateau criterion); it is
    /// destroyed. Throws std::invalid_argument if it is not attached.
    void
    remove_plugin(const EnginePlugin *plugin);

    /// Build the neighbour list and compute the forces of the initial state. Call after all terms
    /// and bodies were added, and again after changing the state by hand.
    void
    setup();

    /// Advance one time step; fill `observables` (if given) from this step's force evaluation.
    void
    step(Observables *observables = nullptr, const ObservationBins *bins = nullptr);

    struct RunResult
    {
      std::uint64_t              steps = 0;   ///< steps taken by this call
      std::optional<std::string> stop_reason; ///< "plugin: reason" when a plugin ended the run
    };

    /// Up to `steps` steps, fewer when a plugin requests a stop (EnginePlugin::stop_request); then
    /// the state is written to the stop-state path, if one is set. The requests are polled before
    /// the first step too: a condition that still holds (a ruptured membrane) ends the run at
    /// once. `after_each_step` (optional) runs after every step (progress reports).
    RunResult
    run(std::uint64_t steps, const std::function<void(Engine &)> &after_each_step = {});

    /// The stop a plugin requested ("plugin: reason") at setup() or at a step; it stays until the
    /// next setup() or run(). None while no plugin asked.
    const std::optional<std::string> &
    stop_requested() const
    {
      return stop_reason;
    }

    /// Where run() writes the state when a plugin stops it (empty: nowhere).
    void
    set_stop_state_path(std::filesystem::path path)
    {
      stop_state_path = std::move(path);
    }

    /// Recompute the forces of the current state and fill `observables` (energy, virial, kinetic
    /// parts) without advancing; the forces are identical to those of the step that produced the
    /// state.
    void
    observe_now(Observables &observables, const ObservationBins *bins = nullptr);

    /// Where the last good state is written when the run becomes unstable (empty: nowhere).
    void
    set_failure_state_path(std::filesystem::path path);

    /// Timers for the phases (pairs, neighbour list, integration, ...); optional.
    void
    set_timer(dealii::TimerOutput *timer_output)
    {
      timer = timer_output;
    }

    /// Bit-exact state to HDF5 and back (positions, velocities, fixed-point forces, images, step,
    /// time, seed, and the state of every term and hook: bonds, records, counters). Restarting
    /// continues the identical trajectory.
    ///
    /// A checkpoint carries `format_version`; one of another format (none: written before format
    /// versions existed) is refused with an io::Hdf5Error, as is a truncated or unreadable file,
    /// before the engine's state is touched. A failed write leaves no temporary file and the
    /// checkpoint already under `file` as it was.
    void
    write_checkpoint(const std::filesystem::path &file) const;
    void
    read_checkpoint(const std::filesystem::path &file);

    /// The layout of the checkpoints this build writes and reads; raised when it changes.
    static constexpr std::uint64_t checkpoint_format_version = 1;

    ParticleSystem &
    system()
    {
      return particles;
    }
    const ParticleSystem &
    system() const
    {
      return particles;
    }
    const Box &
    box() const
    {
      return simulation_box;
    }
    Box &
    box()
    {
      return simulation_box;
    }
    const std::vector<std::unique_ptr<ForceTerm>> &
    force_terms() const
    {
      return terms;
    }
    const std::vector<std::unique_ptr<EnginePlugin>> &
    plugins() const
    {
      return attached_plugins;
    }
    const std::vector<RigidBody> &
    rigid_bodies() const
    {
      return bodies;
    }
    /// The body of that name (RigidBody::name); throws std::invalid_argument naming it if there is
    /// none.
    const RigidBody &
    rigid_body(const std::string &name) const;
    /// A new motion for the body of that name from its members' current positions: its reference
    /// configuration becomes the current one, displacement 0 at `start_time` (default: now).
    void
    set_body_motion(const std::string     &name,
                    PrescribedMotion       motion,
                    const Eigen::Vector3d &pivot,
                    std::optional<double>  start_time = std::nullopt);
    const NeighbourList *
    neighbour_list() const
    {
      return list.get();
    }
    const Parameters &
    parameters() const
    {
      return params;
    }
    double
    time_step() const
    {
      return integrator.time_step();
    }

    /// Whether total momentum is conserved (no driven particles, no term that declares it does not
    /// conserve momentum, fully periodic box): then the temperature has 3N - 3 degrees of
    /// freedom.
    bool
    momentum_conserved() const;

    /// Bytes held by the engine and its system (the memory report of the benchmark).
    std::size_t
    memory_bytes() const;

  private:
    void
    compute_forces(Observables *observables, const ObservationBins *bins);
    void
    refresh_kernel_positions();
    /// The positions (by id) and the time of a neighbour-list build.
    struct ListBuild
    {
      std::vector<double> x, y, z;
      double              time = 0;
    };
    /// Build the list and bring the particles into its order; from the positions and time of
    /// `from` instead of the current ones if given (a restart reproduces the interrupted run's
    /// last build, so that its list and order, and when it is next rebuilt, are the same).
    void
    rebuild_neighbour_list(const ListBuild *from = nullptr);
    void
    finish_observation(Observables &observables, const ObservationBins *bins) const;
    void
    take_snapshot();
    [[noreturn]] void
    fail(const std::string &what);
    /// "; largest force on it at step n - 1: <term> |F| = ..." for the particle that jumped in
    /// step n: which term kicked it (each term evaluated alone at the step's start positions).
    std::string
    forces_before_the_jump(std::size_t worst);
    void
    evaluate_forces(Observables *observables, const ObservationBins *bins);
    PluginContext
    plugin_context();
    /// Whether a plugin asks for the observables of `step`.
    bool
    plugins_want_observables(std::uint64_t step) const;
    /// setup() without the plugins' setup hooks; fills `observables` if given.
    void
    prepare(Observables *observables = nullptr, const ListBuild *list_from = nullptr);
    void
    run_end_of_step(const Observables *observables);
    void
    poll_stop_requests();
    void
    write_checkpoint_of(const ParticleSystem &state, const std::filesystem::path &file) const;
    void
    write_checkpoint_contents(const ParticleSystem &state, const std::filesystem::path &file) const;

    ParticleSystem                            &particles;
    Box                                        simulation_box;
    Parameters                                 params;
    GrootWarrenIntegrator                      integrator;
    std::vector<std::unique_ptr<ForceTerm>>    terms;
    std::vector<std::unique_ptr<EnginePlugin>> attached_plugins;
    std::vector<RigidBody>                     bodies;
    std::unique_ptr<NeighbourList>             list;
    ListBuild                                  last_build; ///< of the list, for checkpoints
    KernelState                                kernel_state;
    std::vector<std::uint8_t>                  bin_of; ///< observation bin of each particle
    double                                     max_step_length = 0;
    dealii::TimerOutput                       *timer           = nullptr;
    std::filesystem::path                      failure_path;
    std::filesystem::path                      stop_state_path;
    std::optional<std::string>                 stop_reason;
    bool                                       prepared = false;
    Observables                                plugin_observables;

    struct Snapshot;
    std::unique_ptr<Snapshot> snapshot;
  };
} // namespace cellmech::particles
