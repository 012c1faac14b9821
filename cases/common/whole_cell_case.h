#pragma once
// What the whole-cell cases (indentation, microinjection) share: the scene blocks of the cell and
// its engine with the Table 2 interaction table, and one run's set-up, phases and saved states.
// A case adds its tools (probe, substrate, pipettes) and its loading protocol; the engine's call
// points do the rest (CellAssembly, PlateauWatch, RigidBodyForceSampler, MembranePenetration).

#include "cases/common/experiment.h"
#include "cases/common/run_checkpoint.h"
#include "particles/builders/cell_patch.h"
#include "particles/builders/whole_cell.h"
#include "particles/core/units.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cellmech
{
  /// The DPD coefficients "a/gamma/cutoff" of one tool species with each of the cell's species.
  struct ToolInteractions
  {
    std::string tool;
    std::string with_membrane, with_actin, with_acp;
  };

  /// The `Pair DPD/Interactions` default of a whole-cell scene: Table 2 among the cell's species,
  /// the given rows for the tools, and no interaction between tools (they are frozen).
  std::string
  table2_interactions(const std::vector<ToolInteractions> &tools);

  /// The parameters every whole-cell scene has: the cell's blocks (`Cell`, `Membrane`,
  /// `Cytoskeleton`), `Integrator` (time step 5e-4 by default) and `Pair DPD`; `units` is read
  /// from the scene-wide `Units` block, which the program declares for every case
  /// (scene_units.h).
  struct WholeCellScene
  {
    particles::WholeCellParameters cell;
    particles::Engine::Parameters  engine;
    particles::PairDpd::Parameters pair;
    particles::Units               units;
    std::vector<std::string>       tool_species;

    static void
    declare_parameters(dealii::ParameterHandler &prm, const std::vector<ToolInteractions> &tools);
    /// Reads the blocks; `tool_species` is set by the case (the tools of its scene).
    void
    parse_parameters(dealii::ParameterHandler &prm);
    particles::SpeciesTable
    species() const
    {
      return particles::whole_cell_species(tool_species);
    }
  };

  /// One run of a whole-cell case: the system with the cell built, the engine once the tools are
  /// in, the phases run with progress reports, the states saved into the output folder. A case
  /// derives its own run state from it (what its phases hand on: tool ids, sampled curves).
  class WholeCellRun
  {
  public:
    /// With `patch` the run's particles are only the patch of the cell around a tool
    /// (build_cell_patch: a fine membrane cap and the network under it), the rest being a
    /// continuum the case couples in (set_window_runner).
    WholeCellRun(RunContext                           &context,
                 const WholeCellScene                 &scene,
                 const particles::CellPatchParameters *patch = nullptr);
    WholeCellRun(const WholeCellRun &) = delete;
    WholeCellRun &
    operator=(const WholeCellRun &) = delete;

    RunContext &
    context() const
    {
      return run_context;
    }

    /// Frozen particles of a tool species at these points (before start_engine).
    std::vector<std::uint32_t>
    add_tool(const std::string &species, const std::vector<Eigen::Vector3d> &points);

    /// The engine in a closed box: DPD pairs, the cell's terms and plugins (install), the
    /// relaxation's Langevin damping, and after the relaxation `protocol_friction` on the same
    /// particles (a coupled run's Coupling/Patch friction; 0 for a particle cell); the last good
    /// state goes to last_good_state.h5 on failure.
    particles::Engine &
    start_engine(const std::array<double, 3>             &box_lengths,
                 const particles::CellAssemblyParameters &assembly,
                 double                                   protocol_friction = 0);

    /// What advances a coupled run by about `steps` particle steps (whole coupling windows);
    /// `tick(steps done)` after each window.
    using WindowRunner = std::function<particles::Engine::RunResult(
        unsigned long long                             steps,
        const std::function<void(unsigned long long)> &tick)>;
    /// From now on the phases advance through `runner` (a coupled run's windows).
    void
    set_window_runner(WindowRunner runner)
    {
      window_runner = std::move(runner);
    }

    /// Up to `max_steps` steps as the progress phase `name` (fewer when a plugin stops the run;
    /// in a coupled run whole windows, so up to one window more); counts the steps of the run.
    particles::Engine::RunResult
    run_phase(const std::string &name, unsigned long long max_steps);

    /// A case variable the steps change, kept in the run's checkpoints while the handle lives.
    template <typename Value>
    [[nodiscard]] RunCheckpoint::Tracked
    track(const std::string &name, Value &value) const
    {
      return cellmech::track(run_context.checkpoint, name, value);
    }

    /// The relaxation is over: its damping goes (the case's protocol runs with the protocol
    /// friction of start_engine, none for a particle cell).
    void
    end_relaxation();

    /// The current state, checkpointed to `file_name` in the output folder (written completely
    /// or not at all).
    void
    save_state(const std::string &file_name) const;

    /// Steps, plots: after the analysis.
    void
    finish(const std::filesystem::path &plot_script);

    particles::ParticleSystem &
    system()
    {
      return particle_system;
    }
    const particles::ParticleSystem &
    system() const
    {
      return particle_system;
    }
    particles::WholeCell &
    cell()
    {
      return patch ? patch->cell : whole_cell;
    }
    /// The particle patch of a coupled run (null for a whole-cell run).
    particles::CellPatch *
    cell_patch()
    {
      return patch ? &*patch : nullptr;
    }
    /// The terms start_engine created for the cell, and its DPD pair term.
    const particles::CellTerms &
    cell_terms() const
    {
      return terms;
    }
    particles::PairDpd *
    pair_term() const
    {
      return pair;
    }
    particles::Engine &
    engine()
    {
      return *particle_engine;
    }
    const particles::SpeciesTable &
    species() const
    {
      return species_table;
    }
    unsigned long long
    steps() const
    {
      return steps_done;
    }

  private:
    RunContext                         &run_context;
    const WholeCellScene               &scene;
    particles::SpeciesTable             species_table;
    particles::ParticleSystem           particle_system;
    std::optional<particles::CellPatch> patch;
    particles::WholeCell                whole_cell;
    std::unique_ptr<particles::Engine>  particle_engine;
    particles::CellTerms                terms;
    particles::PairDpd                 *pair = nullptr;
    WindowRunner                        window_runner;
    particles::LangevinThermostat      *relaxation_damping = nullptr;
    double                              protocol_friction  = 0;
    unsigned long long                  steps_done         = 0;
  };

  /// Runs `protocol`; a numerical instability inside it (particles::InstabilityError, the last
  /// good state already saved) becomes a RunFailure with its message.
  void
  run_reporting_instability(const std::function<void()> &protocol);
} // namespace cellmech
