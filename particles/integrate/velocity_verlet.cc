#include "particles/integrate/velocity_verlet.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace cellmech::particles
{
  GrootWarrenIntegrator::GrootWarrenIntegrator(double time_step, double lambda)
      : dt(time_step)
      , lam(lambda)
  {
    if (!(dt > 0))
      throw std::invalid_argument("the time step must be positive");
    if (!(lam >= 0 && lam <= 1))
      throw std::invalid_argument("lambda must lie in [0, 1]");
  }

  namespace
  {
    /// Raw views of the arrays the per-step loops touch: restrict pointers and a branch-free body
    /// let the compiler vectorise them (with AVX-512 where the CPU has it, via target_clones).
    struct StepArrays
    {
      double *__restrict x, *__restrict y, *__restrict z;
      double *__restrict vx, *__restrict vy, *__restrict vz;
      int *__restrict ix, *__restrict iy, *__restrict iz;
      const std::int64_t *__restrict fx, *__restrict fy, *__restrict fz;
      const SpeciesIndex *__restrict species;
      const std::uint32_t *__restrict id;
      const Mobility *__restrict mobility;
      const double *__restrict inverse_mass;
      float *__restrict positions;  ///< KernelState records: x, y, z, species
      float *__restrict velocities; ///< u, v, w, id
    };

    StepArrays
    arrays_of(ParticleSystem &s, KernelState &k)
    {
      return {s.x.data(),
              s.y.data(),
              s.z.data(),
              s.vx.data(),
              s.vy.data(),
              s.vz.data(),
              s.image_x.data(),
              s.image_y.data(),
              s.image_z.data(),
              s.force.fx.data(),
              s.force.fy.data(),
              s.force.fz.data(),
              s.species.data(),
              s.id.data(),
              s.mobility.data(),
              s.inverse_masses().data(),
              k.positions.data(),
              k.velocities.data()};
    }

    struct WrapGeometry
    {
      double length[3];
      double inverse_length[3]; ///< 0 in open directions: no wrap there
      double image_offset;      ///< Lees-Edwards x shift of the image one box length up in y
      double image_velocity;
    };

    /// One block [begin, end) of the fused step; returns the largest squared move (infinite for
    /// NaN).
    /// With one mass for all species the inverse mass is a scalar (GCC 12 does not vectorise the
    /// gather by a byte-sized species index; mixed masses take the scalar loop).
    template <bool uniform_mass>
    inline __attribute__((always_inline)) double
    drift_predict_wrap_loop(const StepArrays  &a,
                            const WrapGeometry g,
                            double             dt,
                            double             lambda,
                            std::size_t        begin,
                            std::size_t        end)
    {
      const double predict       = (lambda - 0.5) * dt;
      const double uniform_im    = a.inverse_mass[0];
      std::int64_t max_move_bits = 0;
      // No branch and no conditional store in the body: a driven particle gets zero time step and
      // zero prediction, which leaves its position and velocity as they are and its copies equal
      // to them (its body or wall set both). (GCC 12 still does not vectorise this loop with its
      // mix of 1-, 4- and 8-byte arrays; fusing the passes is what pays: integration went from
      // 0.87 s to 0.47 s per 2000 steps of the 24,000-particle benchmark.)
      for (std::size_t i = begin; i < end; ++i)
        {
          const bool   dynamic = a.mobility[i] == Mobility::dynamic;
          const double dt_i    = dynamic ? dt : 0.0;
          const double im      = uniform_mass ? uniform_im : a.inverse_mass[a.species[i]];
          const double ax      = static_cast<double>(a.fx[i]) * force_fixed_point_inv_scale * im;
          const double ay      = static_cast<double>(a.fy[i]) * force_fixed_point_inv_scale * im;
          const double az      = static_cast<double>(a.fz[i]) * force_fixed_point_inv_scale * im;
          double       vx      = a.vx[i] + 0.5 * dt_i * ax;
          const double vy      = a.vy[i] + 0.5 * dt_i * ay;
          const double vz      = a.vz[i] + 0.5 * dt_i * az;
          const double mx = dt_i * vx, my = dt_i * vy, mz = dt_i * vz;
          double       x = a.x[i] + mx, y = a.y[i] + my, z = a.z[i] + mz;
          const double predict_i = dynamic ? predict : 0.0;
          double       qx        = vx + predict_i * ax;
          // As Box::wrap: y first, since leaving through the top of a Lees-Edwards box shifts x
          // and v_x (and the predicted v_x with it).
          const double ky = std::floor(y * g.inverse_length[1]);
          y -= ky * g.length[1];
          x -= ky * g.image_offset;
          vx -= ky * g.image_velocity;
          qx -= ky * g.image_velocity;
          const double kx = std::floor(x * g.inverse_length[0]);
          x -= kx * g.length[0];
          const double kz = std::floor(z * g.inverse_length[2]);
          z -= kz * g.length[2];
          a.x[i]  = x;
          a.y[i]  = y;
          a.z[i]  = z;
          a.vx[i] = vx;
          a.vy[i] = vy;
          a.vz[i] = vz;
          a.ix[i] += static_cast<int>(kx);
          a.iy[i] += static_cast<int>(ky);
          a.iz[i] += static_cast<int>(kz);
          float *p = a.positions + KernelState::record * i;
          float *q = a.velocities + KernelState::record * i;
          p[0]     = static_cast<float>(x);
          p[1]     = static_cast<float>(y);
          p[2]     = static_cast<float>(z);
          p[3]     = KernelState::bits_as_float(a.species[i]);
          q[0]     = static_cast<float>(qx);
          q[1]     = static_cast<float>(vy + predict_i * ay);
          q[2]     = static_cast<float>(vz + predict_i * az);
          q[3]     = KernelState::bits_as_float(a.id[i]);
          // The largest move as the largest bit pattern: for non-negative doubles the order of the
          // bits is the order of the values, and a NaN (sign cleared) lies above +inf, so the
          // stability monitor sees it. An integer maximum vectorises, a floating-point one does
          // not.
          const double m2 = mx * mx + my * my + mz * mz;
          std::int64_t bits;
          std::memcpy(&bits, &m2, sizeof bits);
          max_move_bits = std::max(max_move_bits, bits & std::int64_t{0x7fffffffffffffff});
        }
      double max_move2;
      std::memcpy(&max_move2, &max_move_bits, sizeof max_move2);
      return max_move2;
    }

    __attribute__((target_clones("arch=x86-64-v4", "default"))) double
    drift_predict_wrap_uniform_mass(const StepArrays  &a,
                                    const WrapGeometry g,
                                    double             dt,
                                    double             lambda,
                                    std::size_t        begin,
                                    std::size_t        end)
    {
      return drift_predict_wrap_loop<true>(a, g, dt, lambda, begin, end);
    }

    double
    drift_predict_wrap_mixed_mass(const StepArrays  &a,
                                  const WrapGeometry g,
                                  double             dt,
                                  double             lambda,
                                  std::size_t        begin,
                                  std::size_t        end)
    {
      return drift_predict_wrap_loop<false>(a, g, dt, lambda, begin, end);
    }

    template <bool uniform_mass>
    inline __attribute__((always_inline)) void
    kick_loop(const StepArrays &a, double dt, std::size_t begin, std::size_t end)
    {
      const double half_dt    = 0.5 * dt;
      const double uniform_im = a.inverse_mass[0];
      for (std::size_t i = begin; i < end; ++i)
        {
          const double im = uniform_mass ? uniform_im : a.inverse_mass[a.species[i]];
          const double h =
              a.mobility[i] == Mobility::dynamic ? half_dt * force_fixed_point_inv_scale * im : 0.0;
          a.vx[i] += h * static_cast<double>(a.fx[i]);
          a.vy[i] += h * static_cast<double>(a.fy[i]);
          a.vz[i] += h * static_cast<double>(a.fz[i]);
        }
    }

    __attribute__((target_clones("arch=x86-64-v4", "default"))) void
    kick_uniform_mass(const StepArrays &a, double dt, std::size_t begin, std::size_t end)
    {
      kick_loop<true>(a, dt, begin, end);
    }

    void
    kick_mixed_mass(const StepArrays &a, double dt, std::size_t begin, std::size_t end)
    {
      kick_loop<false>(a, dt, begin, end);
    }

    bool
    has_uniform_mass(const ParticleSystem &s)
    {
      const auto &m = s.inverse_masses();
      return std::all_of(m.begin(), m.end(), [&](double v) { return v == m.front(); });
    }

    /// The block of thread t of n_threads (static schedule, the same blocks for every loop).
    std::pair<std::size_t, std::size_t>
    block_of(std::size_t n, int t, int n_threads)
    {
      return {n * static_cast<std::size_t>(t) / static_cast<std::size_t>(n_threads),
              n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(n_threads)};
    }
  } // namespace

  double
  GrootWarrenIntegrator::drift_predict_and_wrap(ParticleSystem &s,
                                                KernelState    &k,
                                                const Box      &box,
                                                double          new_time) const
  {
    const StepArrays a = arrays_of(s, k);
    WrapGeometry     g{};
    for (unsigned int d = 0; d < 3; ++d)
      {
        g.length[d]         = box.lengths()[d];
        g.inverse_length[d] = box.inverse_periodic_lengths()[d];
      }
    if (box.lees_edwards_mode() != LeesEdwardsMode::none)
      {
        g.image_offset   = box.image_offset(new_time);
        g.image_velocity = box.image_velocity(new_time);
      }
    const std::size_t n         = s.size();
    const bool        uniform   = has_uniform_mass(s);
    double            max_move2 = 0;
#pragma omp parallel reduction(max : max_move2)
    {
      const auto [begin, end] = block_of(n, omp_get_thread_num(), omp_get_num_threads());
      max_move2               = uniform ? drift_predict_wrap_uniform_mass(a, g, dt, lam, begin, end)
                                        : drift_predict_wrap_mixed_mass(a, g, dt, lam, begin, end);
    }
    return max_move2;
  }

  void
  GrootWarrenIntegrator::final_kick(ParticleSystem &s) const
  {
    KernelState       unused;
    const StepArrays  a       = arrays_of(s, unused);
    const std::size_t n       = s.size();
    const bool        uniform = has_uniform_mass(s);
#pragma omp parallel
    {
      const auto [begin, end] = block_of(n, omp_get_thread_num(), omp_get_num_threads());
      if (uniform)
        kick_uniform_mass(a, dt, begin, end);
      else
        kick_mixed_mass(a, dt, begin, end);
    }
  }
} // namespace cellmech::particles
