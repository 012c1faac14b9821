#pragma once
// Forces are accumulated in 64-bit fixed point. Integer addition is associative, so the total force
// on a particle is bit-identical whatever the order of its contributions: any thread count, any
// neighbour-list order, before and after a restart. One unit is 2^-32 of the force unit (a constant
// field of 0.1 is off by 1e-9 relative); the range (+-2e9) is far beyond any force a stable step
// can produce, and an overflow shows up as a jump the stability monitor stops. A NaN or infinite
// contribution has no fixed-point value (llrint gives an arbitrary one), so add() marks the first
// particle that got one; the engine checks the mark after each force term and names the term.

#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace cellmech::particles
{
  inline constexpr double force_fixed_point_scale     = 4294967296.0; // 2^32
  inline constexpr double force_fixed_point_inv_scale = 1.0 / 4294967296.0;

  inline std::int64_t
  to_fixed_point(double f)
  {
    return std::llrint(f * force_fixed_point_scale);
  }

  inline double
  from_fixed_point(std::int64_t f)
  {
    return static_cast<double>(f) * force_fixed_point_inv_scale;
  }

  class ForceBuffer
  {
  public:
    void
    resize(std::size_t n)
    {
      fx.assign(n, 0);
      fy.assign(n, 0);
      fz.assign(n, 0);
    }

    /// Zero all forces; each thread its own block (the same block it later writes forces into).
    void
    clear()
    {
      const std::size_t n = fx.size();
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < n; ++i)
        fx[i] = fy[i] = fz[i] = 0;
      non_finite.index.store(-1, std::memory_order_relaxed);
    }

    std::size_t
    size() const
    {
      return fx.size();
    }

    void
    add(std::size_t i, double f_x, double f_y, double f_z)
    {
      if (__builtin_expect(!std::isfinite(f_x + f_y + f_z), 0))
        mark_non_finite(i);
      fx[i] += to_fixed_point(f_x);
      fy[i] += to_fixed_point(f_y);
      fz[i] += to_fixed_point(f_z);
    }

    double
    x(std::size_t i) const
    {
      return from_fixed_point(fx[i]);
    }
    double
    y(std::size_t i) const
    {
      return from_fixed_point(fy[i]);
    }
    double
    z(std::size_t i) const
    {
      return from_fixed_point(fz[i]);
    }

    /// The particle (index) of the first non-finite contribution since clear(), if any. Terms that
    /// write fx, fy, fz directly (the SIMD DPD kernel) are not seen here; a NaN there becomes a
    /// jump the engine's step-length check stops.
    std::optional<std::size_t>
    first_non_finite() const
    {
      const std::int64_t i = non_finite.index.load(std::memory_order_relaxed);
      return i < 0 ? std::nullopt : std::optional<std::size_t>(static_cast<std::size_t>(i));
    }

    std::vector<std::int64_t> fx, fy, fz;

  private:
    /// Terms add from several threads; the first mark wins.
    void
    mark_non_finite(const std::size_t i)
    {
      std::int64_t none = -1;
      non_finite.index.compare_exchange_strong(
          none, static_cast<std::int64_t>(i), std::memory_order_relaxed);
    }

    /// An atomic that copies by value, so that a ForceBuffer (and a ParticleSystem) stays copyable.
    struct Mark
    {
      std::atomic<std::int64_t> index{-1};
      Mark() = default;
      Mark(const Mark &other)
          : index(other.index.load(std::memory_order_relaxed))
      {
      }
      Mark &
      operator=(const Mark &other)
      {
        index.store(other.index.load(std::memory_order_relaxed), std::memory_order_relaxed);
        return *this;
      }
    };
    Mark non_finite;
  };
} // namespace cellmech::particles
