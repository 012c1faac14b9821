// Benchmark of the whole cell's step: the default cell of the indentation and microinjection
// scenes (radius 8, 1500 membrane vertices, the Table 1 network with its ACPs and links, Bell-Dembo
// kinetics, rupture bookkeeping) alone in a closed box, Table 2 pairs, dt = 5e-4. Prints steps per
// second and particle-steps per second, best of `repeats` timed blocks (the machine's noise is
// one-sided).
// Usage: bench_whole_cell [steps=500] [repeats=3] [threads=1]

#include "particles/builders/whole_cell.h"
#include "particles/engine.h"
#include "particles/forces/pair_dpd.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>

using namespace cellmech::particles;

int
main(int argc, char **argv)
{
  const unsigned int steps   = argc > 1 ? static_cast<unsigned int>(std::atoi(argv[1])) : 500;
  const unsigned int repeats = argc > 2 ? static_cast<unsigned int>(std::atoi(argv[2])) : 3;
  const int          threads = argc > 3 ? std::atoi(argv[3]) : 1;
  omp_set_num_threads(threads);

  WholeCellParameters cell;
  cell.centre                = Eigen::Vector3d(12, 12, 12);
  const SpeciesTable species = whole_cell_species({});
  ParticleSystem     system(species);
  WholeCell          wc = build_whole_cell(system, cell);
  Engine::Parameters engine_parameters;
  engine_parameters.time_step = 5e-4;
  Engine engine(system, Box({{24, 24, 24}}, {{false, false, false}}), engine_parameters);
  PairDpd::Parameters pair;
  pair.interactions = "membrane-membrane: 100/45/0.5; membrane-actin: 100/45/0.5; "
                      "membrane-acp: 100/45/0.5; actin-actin: 100/65/0.25; "
                      "actin-acp: 100/65/0.25; acp-acp: 100/65/0.25";
  engine.add_force_term(std::make_unique<PairDpd>(pair, species));
  install(wc, engine, cell);
  engine.setup();
  for (unsigned int s = 0; s < steps / 2; ++s) // warm-up: lists, caches
    engine.step();

  double best = 1e300;
  for (unsigned int r = 0; r < repeats; ++r)
    {
      const auto start = std::chrono::steady_clock::now();
      for (unsigned int s = 0; s < steps; ++s)
        engine.step();
      best = std::min(
          best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  std::cout << "whole cell: " << system.size() << " particles, " << threads
            << " thread(s): " << steps / best << " steps/s, "
            << steps * static_cast<double>(system.size()) / best << " particle-steps/s (best of "
            << repeats << " x " << steps << " steps)\n";
  return 0;
}
