#pragma once
// Which instruction set the SIMD kernels (the DPD pair kernel and the neighbour-list filter) run
// on. Both are written once with Google Highway and compiled for every x86-64 target (AVX-512
// with and without the Ice Lake extensions, AVX2, SSE4, SSSE3 and plain scalar code, one lane)
// or, on ARM, NEON and SVE; the best target the CPU supports is chosen at run time.
//
// Every target does the same IEEE single-precision arithmetic in the same order (no fused
// multiply-add, a correctly rounded square root and division, round-to-nearest-even), so forces,
// lists and trajectories are bit-identical on every target; the tests check this by running each
// target the machine has.
//
// CELLMECH_SIMD_TARGET=<name> in the environment (e.g. avx2, scalar) forces one target for the
// whole process: see select_simd_target_from_environment().

#include <string>
#include <vector>

namespace cellmech::particles
{
  /// The target the kernels use now, by its name in simd_target_names() ("avx3", "avx2", ...).
  std::string
  simd_target();

  /// Names of the targets this build holds that the CPU can run, best first; the last is plain
  /// scalar code, "scalar".
  std::vector<std::string>
  available_simd_targets();

  /// Make the kernels use `name` (a name of available_simd_targets(), or an alias: "avx512" for
  /// avx3, "scalar" for the lowest target, "best" for the default choice) from now on, in
  /// every thread. Throws std::invalid_argument naming the available targets if the CPU or the
  /// build lacks it.
  void
  use_simd_target(const std::string &name);

  /// Apply CELLMECH_SIMD_TARGET if it is set and not empty. Throws std::invalid_argument with a
  /// one-line reason if the value names no available target. The program calls it first, to
  /// report a bad value as bad input; the kernels call apply_simd_target_environment_once().
  void
  select_simd_target_from_environment();

  /// select_simd_target_from_environment() the first time it is called in the process, nothing
  /// afterwards; every entry point of the kernels calls it, so that the variable acts in any
  /// program (tests, benchmarks) without each one asking for it.
  void
  apply_simd_target_environment_once();

  /// Restores the target that was in use when it was made (tests that switch targets).
  class ScopedSimdTarget
  {
  public:
    explicit ScopedSimdTarget(const std::string &name);
    ~ScopedSimdTarget();
    ScopedSimdTarget(const ScopedSimdTarget &) = delete;
    ScopedSimdTarget &
    operator=(const ScopedSimdTarget &) = delete;

  private:
    std::string previous;
  };
} // namespace cellmech::particles
