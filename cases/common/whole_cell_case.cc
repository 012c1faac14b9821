#include "cases/common/whole_cell_case.h"

#include "cases/common/errors.h"
#include "cases/common/plotting.h"
#include "cases/common/progress.h"
#include "cases/common/result_sink.h"
#include "cases/common/run_checkpoint.h"
#include "particles/builders/cone_probe.h"
#include "particles/core/instability_error.h"
#include "particles/forces/langevin_thermostat.h"

#include <algorithm>
#include <deal.II/base/parameter_handler.h>

namespace cellmech
{
  using namespace particles;

  std::string
  table2_interactions(const std::vector<ToolInteractions> &tools)
  {
    std::string table = "membrane-membrane: 100/45/0.5; membrane-actin: 100/45/0.5; "
                        "membrane-acp: 100/45/0.5; ";
    for (const auto &t : tools)
      table += "membrane-" + t.tool + ": " + t.with_membrane + "; ";
    table += "actin-actin: 100/65/0.25; actin-acp: 100/65/0.25; ";
    for (const auto &t : tools)
      table += "actin-" + t.tool + ": " + t.with_actin + "; ";
    table += "acp-acp: 100/65/0.25; ";
    for (const auto &t : tools)
      table += "acp-" + t.tool + ": " + t.with_acp + "; ";
    for (std::size_t a = 0; a < tools.size(); ++a)
      for (std::size_t b = a; b < tools.size(); ++b)
        table += tools[a].tool + "-" + tools[b].tool + ": none; ";
    return table.substr(0, table.size() - 2);
  }

  void
  WholeCellScene::declare_parameters(dealii::ParameterHandler            &prm,
                                     const std::vector<ToolInteractions> &tools)
  {
    WholeCellParameters::declare_parameters(prm);
    Engine::Parameters::declare_parameters(prm);
    prm.enter_subsection("Integrator");
    prm.set("Time step", "5e-4");
    prm.leave_subsection();
    PairDpd::Parameters::declare_parameters(prm);
    prm.enter_subsection("Pair DPD");
    prm.set("Interactions", table2_interactions(tools));
    prm.leave_subsection();
  }

  void
  WholeCellScene::parse_parameters(dealii::ParameterHandler &prm)
  {
    cell.parse_parameters(prm);
    engine.parse_parameters(prm);
    pair.parse_parameters(prm);
    units.parse_parameters(prm);
    cell.kBT       = pair.kBT;
    cell.noise_kBT = pair.noise_kBT();
  }

  WholeCellRun::WholeCellRun(RunContext                &context,
                             const WholeCellScene      &scene,
                             const CellPatchParameters *patch_parameters)
      : run_context(context)
      , scene(scene)
      , species_table(scene.species())
      , particle_system(species_table)
  {
    if (patch_parameters)
      patch = build_cell_patch(particle_system, scene.cell, *patch_parameters);
    else
      whole_cell = build_whole_cell(particle_system, scene.cell);
  }

  std::vector<std::uint32_t>
  WholeCellRun::add_tool(const std::string &species, const std::vector<Eigen::Vector3d> &points)
  {
    return add_particles(particle_system, species_table.index(species), points);
  }

  Engine &
  WholeCellRun::start_engine(const std::array<double, 3>  &box_lengths,
                             const CellAssemblyParameters &assembly,
                             const double                  friction_after_relaxation)
  {
    protocol_friction = friction_after_relaxation;
    particle_engine   = std::make_unique<Engine>(
        particle_system, Box(box_lengths, {{false, false, false}}), scene.engine);
    Engine &eng = *particle_engine;
    eng.set_timer(&run_context.timer);
    eng.set_failure_state_path(run_context.results.directory() / "last_good_state.h5");
    auto pair_dpd = std::make_unique<PairDpd>(scene.pair, particle_system.species_table());
    pair          = pair_dpd.get();
    eng.add_force_term(std::move(pair_dpd));
    terms              = patch ? install_patch(*patch, eng, scene.cell)
                               : install_cell_terms(whole_cell, eng, scene.cell, CellSurface::closed);
    relaxation_damping = add_relaxation_damping(
        eng, species_table, std::max(assembly.friction, protocol_friction), scene.pair.noise_kBT());
    if (relaxation_damping)
      relaxation_damping->set_friction(assembly.friction);
    if (run_context.checkpoint)
      run_context.checkpoint->set_engine(eng);
    return eng;
  }

  Engine::RunResult
  WholeCellRun::run_phase(const std::string &name, const unsigned long long max_steps)
  {
    // Through the run's checkpoint: a resumed run reads a phase it had finished back instead of
    // stepping it (run_checkpoint.h).
    const RunCheckpoint::PhaseRunner runner = [&](const unsigned long long       done,
                                                  const unsigned long long       steps,
                                                  const RunCheckpoint::StepHook &hook) {
      run_context.progress.begin_phase(name, steps);
      unsigned long long taken = done;
      const auto         result =
          window_runner
                      ? window_runner(steps - done,
                              [&](unsigned long long s) {
                                run_context.progress.update(done + s, particle_system.time);
                                hook(done + s);
                              })
                      : particle_engine->run(steps - done, [&](Engine &e) {
                  run_context.progress.update(++taken, e.system().time);
                  hook(taken);
                });
      run_context.progress.end_phase();
      return result;
    };
    const auto result = cellmech::run_phase(run_context.checkpoint, name, max_steps, runner);
    steps_done += result.steps;
    return result;
  }

  void
  WholeCellRun::end_relaxation()
  {
    if (relaxation_damping)
      relaxation_damping->set_friction(protocol_friction);
  }

  void
  WholeCellRun::save_state(const std::string &file_name) const
  {
    // Under mpirun (a coupled run: the continuum distributed) every rank holds the same
    // particles, the random streams being counter-based: rank 0 alone writes them, as two
    // writers of one HDF5 file fail.
    if (writes_output())
      particle_engine->write_checkpoint(run_context.results.temporary_path(file_name));
    run_context.results.commit_file(file_name);
  }

  void
  WholeCellRun::finish(const std::filesystem::path &plot_script)
  {
    run_context.results.set_steps(steps_done);
    draw_plots(plot_script, run_context.results.directory(), run_context.quiet);
  }

  void
  run_reporting_instability(const std::function<void()> &protocol)
  {
    try
      {
        protocol();
      }
    catch (const InstabilityError &e)
      {
        throw RunFailure(e.what());
      }
  }
} // namespace cellmech
