#include "particles/core/simd_target.h"

#include <hwy/highway.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <stdexcept>

namespace cellmech::particles
{
  namespace
  {
    std::string
    lower_case(std::string s)
    {
      std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) {
        return static_cast<char>(std::tolower(c));
      });
      return s;
    }

    /// The targets compiled into the kernels (HWY_TARGETS: this file is compiled with the same
    /// HWY_COMPILE_ALL_ATTAINABLE as they are) that the CPU supports, best first. Read from the
    /// CPU itself, not from a target override in force.
    std::vector<std::int64_t>
    runnable_targets()
    {
      static const std::vector<std::int64_t> targets = [] {
        std::vector<std::int64_t> list;
        const std::int64_t        mask = hwy::SupportedTargets() & HWY_TARGETS;
        // Lower bits are better targets.
        for (std::int64_t rest = mask; rest != 0; rest &= rest - 1)
          list.push_back(rest & ~(rest - 1));
        return list;
      }();
      return targets;
    }

    std::int64_t current_override = 0; ///< 0: the best target

    std::string
    joined_names()
    {
      std::string s;
      for (const auto &name : available_simd_targets())
        s += (s.empty() ? "" : ", ") + name;
      return s;
    }
  } // namespace

  std::vector<std::string>
  available_simd_targets()
  {
    std::vector<std::string> names;
    for (const std::int64_t t : runnable_targets())
      names.push_back(lower_case(hwy::TargetName(t)));
    return names;
  }

  std::string
  simd_target()
  {
    apply_simd_target_environment_once();
    const std::int64_t t = current_override != 0 ? current_override : runnable_targets().front();
    return lower_case(hwy::TargetName(t));
  }

  void
  use_simd_target(const std::string &requested)
  {
    std::string name = lower_case(requested);
    if (name == "avx512")
      name = "avx3";
    const auto &targets = runnable_targets();
    if (name == "scalar")
      name = lower_case(hwy::TargetName(targets.back()));
    std::int64_t chosen = 0;
    if (name != "best")
      {
        for (const std::int64_t t : targets)
          if (lower_case(hwy::TargetName(t)) == name)
            chosen = t;
        if (chosen == 0)
          throw std::invalid_argument("SIMD target '" + requested +
                                      "' is not available on this CPU and build (available: " +
                                      joined_names() + "; aliases: avx512, scalar, best)");
      }
    // Highway's documented way of running a chosen target: the dispatch tables see only the
    // targets in the mask (0 restores the CPU's own set) and re-initialise on their next call.
    hwy::SetSupportedTargetsForTest(chosen);
    current_override = chosen == targets.front() ? 0 : chosen;
  }

  void
  apply_simd_target_environment_once()
  {
    static const bool applied = [] {
      select_simd_target_from_environment();
      return true;
    }();
    (void)applied;
  }

  void
  select_simd_target_from_environment()
  {
    const char *value = std::getenv("CELLMECH_SIMD_TARGET");
    if (value == nullptr || *value == '\0')
      return;
    try
      {
        use_simd_target(value);
      }
    catch (const std::invalid_argument &e)
      {
        throw std::invalid_argument(std::string("CELLMECH_SIMD_TARGET: ") + e.what());
      }
  }

  ScopedSimdTarget::ScopedSimdTarget(const std::string &name)
      : previous((apply_simd_target_environment_once(), simd_target()))
  {
    use_simd_target(name);
  }

  ScopedSimdTarget::~ScopedSimdTarget()
  {
    use_simd_target(previous);
  }
} // namespace cellmech::particles
