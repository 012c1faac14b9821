// Benchmark of the Groot-Warren fluid (rho = 3, a = 25, gamma = 4.5, kBT = 1, rc = 1, periodic cube
// of side 20: 24,000 particles, dt = 0.01): particle-steps per second for 1 and 2 threads, peak
// memory, and the time split between pairs, neighbour lists and integration.
// Usage: bench_dpd_fluid [steps=2000] [threads...]   (the SIMD target in use: CELLMECH_SIMD_TARGET)
//        bench_dpd_fluid STEPS targets                (one thread on every SIMD target, side by
//        side)

#include "particles/builders/fluid_fill.h"
#include "particles/core/simd_target.h"
#include "particles/engine.h"
#include "particles/forces/external_field.h"
#include "particles/forces/pair_dpd.h"

#include <deal.II/base/timer.h>

#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace cellmech::particles;

namespace
{
  double
  peak_rss_megabytes()
  {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
  }

  /// Resident set size now (from /proc/self/statm), in MB.
  double
  current_rss_megabytes()
  {
    std::FILE *f           = std::fopen("/proc/self/statm", "r");
    long       pages_total = 0, pages_resident = 0;
    if (f)
      {
        if (std::fscanf(f, "%ld %ld", &pages_total, &pages_resident) != 2)
          pages_resident = 0;
        std::fclose(f);
      }
    return static_cast<double>(pages_resident) * 4096.0 / 1048576.0;
  }

  /// extras: 0 = the plain fluid; 1 = plus a declared species without particles (interactions
  /// `none`); 2 = also an external field acting on that species. A scene pays only for what it
  /// contains, so all three should run at the same speed.
  double
  run(unsigned int steps, int threads, int extras = 0)
  {
    omp_set_num_threads(threads);
    const double rss_before = current_rss_megabytes();
    SpeciesTable species;
    species.add("fluid", 1.0);
    if (extras > 0)
      species.add("unused", 1.0);
    ParticleSystem system(species);
    fill_block(system, 0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(20.0), 3.0, 1.0, 7);
    Box                box({{20, 20, 20}}, {{true, true, true}});
    Engine::Parameters p;
    p.time_step         = 0.01;
    p.snapshot_interval = 0;
    if (const char *skin = std::getenv("CELLMECH_BENCH_SKIN"))
      p.skin = std::atof(skin);
    Engine engine(system, box, p);
    if (extras == 0)
      engine.add_force_term(
          std::make_unique<PairDpd>(1.0, 1, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}}));
    else
      engine.add_force_term(std::make_unique<PairDpd>(
          1.0, 2, std::vector<DpdCoefficients>{{25.0, 4.5, 1.0}, {}, {}, {}}));
    if (extras > 1)
      engine.add_force_term(std::make_unique<ExternalField>(std::vector<bool>{false, true},
                                                            Region::everywhere(),
                                                            ExternalField::Shape::uniform,
                                                            Eigen::Vector3d(0, 0, -1),
                                                            Eigen::Vector3d::Zero(),
                                                            0.0));
    engine.setup();
    // Let the random start relax before timing (overlapping particles make the first steps stiff).
    for (int s = 0; s < 200; ++s)
      engine.step();

    std::ostringstream  sink;
    dealii::TimerOutput timer(sink, dealii::TimerOutput::never, dealii::TimerOutput::wall_times);
    engine.set_timer(&timer);
    const auto builds_before = engine.neighbour_list()->n_builds();
    const auto start         = std::chrono::steady_clock::now();
    for (unsigned int s = 0; s < steps; ++s)
      engine.step();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double       rate    = static_cast<double>(system.size()) * steps / seconds;
    const auto         data    = timer.get_summary_data(dealii::TimerOutput::total_wall_time);
    static const char *label[] = {"", " [+ unused species]", " [+ unused species and field]"};
    std::printf(
        "threads %d%s: %.3f M particle-steps/s (%zu particles, %u steps, %.2f s, SIMD target %s)\n",
        threads,
        label[extras],
        rate / 1e6,
        system.size(),
        steps,
        seconds,
        simd_target().c_str());
    for (const auto &[section, t] : data)
      std::printf("  %-16s %6.3f s  %5.1f %%\n", section.c_str(), t, 100 * t / seconds);
    std::printf(
        "  neighbour-list builds: %llu, list entries per particle: %.1f\n",
        static_cast<unsigned long long>(engine.neighbour_list()->n_builds() - builds_before),
        static_cast<double>(engine.neighbour_list()->n_entries()) / system.size());
    std::printf(
        "  engine memory: %.1f bytes/particle resident; process RSS grew by %.1f bytes/particle "
        "(%.1f MB -> %.1f MB); peak RSS %.1f MB\n",
        static_cast<double>(engine.memory_bytes()) / system.size(),
        (current_rss_megabytes() - rss_before) * 1048576.0 / system.size(),
        rss_before,
        current_rss_megabytes(),
        peak_rss_megabytes());
    return rate;
  }
} // namespace

int
main(int argc, char **argv)
{
  try
    {
      select_simd_target_from_environment();
    }
  catch (const std::invalid_argument &e)
    {
      std::fprintf(stderr, "bench_dpd_fluid: %s\n", e.what());
      return 2;
    }
  const unsigned int steps = argc > 1 ? static_cast<unsigned int>(std::atoi(argv[1])) : 2000;
  if (argc > 2 && std::string(argv[2]) == "targets")
    {
      // One thread on every SIMD target the CPU has, back to back, then the table.
      std::vector<std::pair<std::string, double>> rates;
      for (const auto &target : available_simd_targets())
        {
          const ScopedSimdTarget on(target);
          rates.emplace_back(target, run(steps, 1));
        }
      std::printf("\nparticle-steps/s on one thread, by SIMD target:\n");
      for (const auto &[target, rate] : rates)
        std::printf("  %-8s %6.3f M\n", target.c_str(), rate / 1e6);
      return 0;
    }
  if (argc > 2)
    for (int a = 2; a < argc; ++a)
      run(steps, std::atoi(argv[a]));
  else
    {
      for (const int t : {1, 2})
        run(steps, t);
      run(steps, 1, 1);
      run(steps, 1, 2);
    }
  return 0;
}
