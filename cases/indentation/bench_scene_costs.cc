// Benchmark: a scene pays only for what it uses (issue 19). The default whole cell of
// bench_whole_cell (radius 8, 1500 membrane vertices, the Table 1 network, kinetics, rupture
// bookkeeping, Table 2 pairs, dt = 5e-4) is stepped as it is and with things it does not use:
//
//   empty species  a tool species in the species and pair tables with no particle
//   idle terms     a bond term without bonds and an anchor term without anchors
//   idle plugins   Bell-Dembo kinetics over no ligand and a per-step callback that does nothing
//   all unused     the three above together
//
// and with things it uses sparingly, to show that they cost in proportion to their steps:
//
//   sampled/100    the energies and virials handed to a sampler every 100 steps
//   frames/1000    an HDF5 frame of every particle every 1000 steps
//
// Every variant is its own engine on its own copy of the cell; the rounds step them in turn
// (steps each), so that the machine's drifts hit all alike, and each variant keeps its fastest
// round (the noise of a shared machine only slows). Prints each variant's steps/s and its time
// per step against the baseline's, and exits 1 when an unused thing costs more than `limit`
// (default 0.02) of the step.
// Usage: bench_scene_costs [steps=400] [rounds=7] [limit=0.02]

#include "particles/builders/whole_cell.h"
#include "particles/cytoskeleton/bell_dembo_kinetics.h"
#include "particles/cytoskeleton/bond_harmonic.h"
#include "particles/engine.h"
#include "particles/forces/anchor_springs.h"
#include "particles/forces/pair_dpd.h"
#include "particles/io/particle_output.h"
#include "particles/plugins/step_callback.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace cellmech::particles;

namespace
{
  struct Variant
  {
    std::string                          name;
    bool                                 unused;     ///< held to the limit
    std::unique_ptr<WholeCellParameters> parameters; ///< the terms may keep references to it
    std::unique_ptr<ParticleSystem>      system;
    std::unique_ptr<WholeCell>           cell;
    std::unique_ptr<Engine>              engine;
    std::unique_ptr<io::ParticleOutput>  frames;
    double                               best = 1e300;
  };

  constexpr const char *table2 = "membrane-membrane: 100/45/0.5; membrane-actin: 100/45/0.5; "
                                 "membrane-acp: 100/45/0.5; actin-actin: 100/65/0.25; "
                                 "actin-acp: 100/65/0.25; acp-acp: 100/65/0.25";

  struct Extras
  {
    bool         empty_species = false, idle_terms = false, idle_plugins = false;
    unsigned int sample_interval = 0, frame_interval = 0;
  };

  Variant
  make_variant(const std::string &name, bool unused, const Extras &extras)
  {
    Variant v;
    v.name                     = name;
    v.unused                   = unused;
    v.parameters               = std::make_unique<WholeCellParameters>();
    WholeCellParameters &cell  = *v.parameters;
    cell.centre                = Eigen::Vector3d(12, 12, 12);
    const SpeciesTable species = whole_cell_species(
        extras.empty_species ? std::vector<std::string>{"tool"} : std::vector<std::string>{});
    v.system = std::make_unique<ParticleSystem>(species);
    v.cell   = std::make_unique<WholeCell>(build_whole_cell(*v.system, cell));
    Engine::Parameters engine_parameters;
    engine_parameters.time_step = 5e-4;
    v.engine                    = std::make_unique<Engine>(
        *v.system, Box({{24, 24, 24}}, {{false, false, false}}), engine_parameters);
    PairDpd::Parameters pair;
    pair.interactions = table2;
    if (extras.empty_species)
      pair.interactions += std::string("; membrane-tool: 100/45/0.25; actin-tool: 100/45/0.25; ") +
                           "acp-tool: 100/45/0.25; tool-tool: none";
    v.engine->add_force_term(std::make_unique<PairDpd>(pair, species));
    install(*v.cell, *v.engine, cell);
    if (extras.idle_terms)
      {
        v.engine->add_force_term(std::make_unique<cytoskeleton::BondHarmonic>("idle bonds", 100));
        v.engine->add_force_term(std::make_unique<AnchorSprings>("idle anchors", 100));
      }
    if (extras.idle_plugins)
      {
        // Kinetics over no ligand, with a bond term of its own (as each kinetics has).
        auto &network   = *v.cell->network;
        auto  bonds     = std::make_unique<cytoskeleton::BondHarmonic>("idle kinetics bonds", 100);
        auto &bond_term = *bonds;
        v.engine->add_force_term(std::move(bonds));
        v.engine->add_plugin(
            std::make_unique<cytoskeleton::BellDemboKinetics>("idle kinetics",
                                                              cell.acp_binding,
                                                              std::vector<std::uint32_t>{},
                                                              network.beads,
                                                              network.map,
                                                              bond_term));
        v.engine->add_plugin(
            std::make_unique<StepCallback>("idle callback", 0, [](PluginContext &, auto) {}));
      }
    if (extras.sample_interval > 0)
      v.engine->add_plugin(std::make_unique<StepCallback>(
          "sampler", extras.sample_interval, [](PluginContext &c, auto) {
            if (c.observables && !(c.observables->total.potential.energy < 1e300))
              std::abort(); // reads the energy, as a sampler would
          }));
    if (extras.frame_interval > 0)
      {
        const auto dir = std::filesystem::temp_directory_path();
        v.frames       = std::make_unique<io::ParticleOutput>(dir / "bench_scene_costs_frames.h5",
                                                        dir / "bench_scene_costs_frames.xdmf");
        auto              *frames = v.frames.get();
        const unsigned int every  = extras.frame_interval;
        v.engine->add_plugin(std::make_unique<StepCallback>(
            "frames", 0, [frames, every](PluginContext &c, unsigned long long steps) {
              if (steps % every == 0)
                frames->write_frame(c.system);
            }));
      }
    v.engine->setup();
    return v;
  }
} // namespace

int
main(int argc, char **argv)
{
  const unsigned int steps  = argc > 1 ? static_cast<unsigned int>(std::atoi(argv[1])) : 400;
  const unsigned int rounds = argc > 2 ? static_cast<unsigned int>(std::atoi(argv[2])) : 7;
  const double       limit  = argc > 3 ? std::atof(argv[3]) : 0.02;
  omp_set_num_threads(1);

  std::vector<Variant> variants;
  variants.push_back(make_variant("baseline", false, {}));
  variants.push_back(make_variant("empty species", true, {true, false, false, 0, 0}));
  variants.push_back(make_variant("idle terms", true, {false, true, false, 0, 0}));
  variants.push_back(make_variant("idle plugins", true, {false, false, true, 0, 0}));
  variants.push_back(make_variant("all unused", true, {true, true, true, 0, 0}));
  variants.push_back(make_variant("sampled/100", false, {false, false, false, 100, 0}));
  variants.push_back(make_variant("frames/1000", false, {false, false, false, 0, 1000}));

  for (auto &v : variants) // warm-up: lists, caches, the kinetics' first candidates
    for (unsigned int s = 0; s < steps / 2; ++s)
      v.engine->step();
  for (unsigned int r = 0; r < rounds; ++r)
    for (auto &v : variants)
      {
        const auto start = std::chrono::steady_clock::now();
        for (unsigned int s = 0; s < steps; ++s)
          v.engine->step();
        v.best = std::min(
            v.best,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      }

  const double base   = variants.front().best;
  bool         within = true;
  std::printf("scene costs: %zu particles, 1 thread, best of %u rounds x %u steps\n",
              variants.front().system->size(),
              rounds,
              steps);
  for (const auto &v : variants)
    {
      const double extra = v.best / base - 1;
      const bool   over  = v.unused && extra > limit;
      within             = within && !over;
      std::printf("  %-14s %8.1f steps/s  %+6.2f %% of the baseline step%s\n",
                  v.name.c_str(),
                  steps / v.best,
                  100 * extra,
                  over ? "  OVER THE LIMIT" : "");
    }
  for (auto &v : variants)
    if (v.frames)
      v.frames->finish();
  const auto dir = std::filesystem::temp_directory_path();
  std::filesystem::remove(dir / "bench_scene_costs_frames.h5");
  std::filesystem::remove(dir / "bench_scene_costs_frames.xdmf");
  std::printf("unused things within %.0f %% of the step: %s\n", 100 * limit, within ? "yes" : "no");
  return within ? 0 : 1;
}
