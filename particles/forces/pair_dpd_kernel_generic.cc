// Portable DPD pair kernel: the same single-precision arithmetic as the AVX-512 kernel, one pair at
// a time. It is the fallback on CPUs without AVX-512 and the reference the SIMD kernel is tested
// against.

#include "particles/core/force_buffer.h"
#include "particles/core/random.h"
#include "particles/forces/pair_dpd_kernel.h"

#include <cmath>

namespace cellmech::particles::dpd_kernel
{
  namespace
  {
    inline void
    tally(VirialTally &t, float dx, float dy, float dz, float fc, float fd, float fr, float energy)
    {
      // Every pair is listed twice, so each listing carries half of the pair's energy and virial.
      const double d[3]     = {dx, dy, dz};
      const int    ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
      for (int c = 0; c < 6; ++c)
        {
          const double dd = 0.5 * d[ab[c][0]] * d[ab[c][1]];
          t.conservative[c] += dd * fc;
          t.dissipative[c] += dd * fd;
          t.random[c] += dd * fr;
        }
      t.energy += 0.5 * energy;
    }
  } // namespace

  void
  compute_generic(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
  {
    const float scale = static_cast<float>(force_fixed_point_scale);
    for (std::size_t i = begin; i < end; ++i)
      {
        const float       xi = in.px[i], yi = in.py[i], zi = in.pz[i];
        const float       ui = in.qx[i], vi = in.qy[i], wi = in.qz[i];
        std::int64_t      ax = 0, ay = 0, az = 0;
        const std::size_t row =
            in.uniform ? 0 : static_cast<std::size_t>(in.species[i]) * in.n_species;
        const std::uint32_t id_i = in.id[i];
        VirialTally        *t    = tallies ? tallies + (in.bin_of ? in.bin_of[i] : 0) : nullptr;
        for (std::uint32_t k = in.row_begin[i]; k < in.row_end[i]; ++k)
          {
            const std::uint32_t j  = in.neighbours[k];
            float               dx = xi - in.px[j];
            float               dy = yi - in.py[j];
            float               dz = zi - in.pz[j];
            float               du = ui - in.qx[j];
            const float         ky = std::nearbyint(dy * in.inv_length[1]);
            dy -= ky * in.length[1];
            dx -= ky * in.le_offset;
            du -= ky * in.le_velocity;
            dx -= std::nearbyint(dx * in.inv_length[0]) * in.length[0];
            dz -= std::nearbyint(dz * in.inv_length[2]) * in.length[2];
            const float       r2 = dx * dx + dy * dy + dz * dz;
            const std::size_t p  = in.uniform ? 0 : row + static_cast<std::size_t>(in.species[j]);
            if (!(r2 < in.rc2[p]) || r2 == 0.0f)
              continue;
            const float dv    = vi - in.qy[j];
            const float dw    = wi - in.qz[j];
            const float rinv  = 1.0f / std::sqrt(r2);
            const float r     = r2 * rinv;
            const float w     = 1.0f - r * in.inv_rc[p];
            const float rv    = dx * du + dy * dv + dz * dw;
            const float xi_ij = unit_variance_uniform(pair_random_bits(in.key, id_i, in.id[j]));
            // Magnitudes over r, so that multiplying by the separation gives the force vector.
            const float fc = in.a[p] * w * rinv;
            const float fd = -in.gamma[p] * w * w * rv * rinv * rinv;
            const float fr = in.sigma_dt[p] * w * xi_ij * rinv;
            const float f  = fc + fd + fr;
            ax += static_cast<std::int64_t>(std::nearbyint(f * dx * scale));
            ay += static_cast<std::int64_t>(std::nearbyint(f * dy * scale));
            az += static_cast<std::int64_t>(std::nearbyint(f * dz * scale));
            if (t)
              tally(*t, dx, dy, dz, fc, fd, fr, in.half_a_rc[p] * w * w);
          }
        in.fx[i] += ax;
        in.fy[i] += ay;
        in.fz[i] += az;
      }
  }
} // namespace cellmech::particles::dpd_kernel
