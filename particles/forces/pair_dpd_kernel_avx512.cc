// AVX-512 DPD pair kernel, in two stages:
//  1. distance test of a particle's listed neighbours, 16 at a time; the pairs inside the cutoff
//     (about half of a list with skin) are compress-stored with their separations;
//  2. forces of the compacted pairs, 16 at a time: Philox-2x32-10 in all lanes, single-precision
//     pair maths, 64-bit fixed-point sums.
// Steps that only need forces batch the pairs of several particles into full 16-lane blocks;
// steps that also tally the virial and energy go one particle at a time.
// Compacting first means the random numbers and forces are only computed for pairs that interact.
// Compiled with AVX-512 flags; called only when the CPU reports AVX-512F and DQ.

#include "particles/core/force_buffer.h"
#include "particles/core/random.h"
#include "particles/forces/pair_dpd_kernel.h"

#include <immintrin.h>

#include <vector>

namespace cellmech::particles::dpd_kernel
{
  namespace
  {
    /// Philox-2x32-10 in 16 lanes; returns the first output word (Random123's ctr.v[0]).
    inline __m512i
    philox2x32_10(__m512i c0, __m512i c1, std::uint32_t key)
    {
      const __m512i multiplier = _mm512_set1_epi32(static_cast<int>(philox_multiplier));
      const __m512i weyl       = _mm512_set1_epi32(static_cast<int>(philox_weyl));
      __m512i       k          = _mm512_set1_epi32(static_cast<int>(key));
      for (unsigned int round = 0; round < philox_rounds; ++round)
        {
          if (round > 0)
            k = _mm512_add_epi32(k, weyl);
          // 32x32->64 products of the even and of the odd lanes.
          const __m512i even = _mm512_mul_epu32(c0, multiplier);
          const __m512i odd  = _mm512_mul_epu32(_mm512_srli_epi64(c0, 32), multiplier);
          const __m512i hi   = _mm512_mask_blend_epi32(0xAAAA, _mm512_srli_epi64(even, 32), odd);
          const __m512i lo   = _mm512_mask_blend_epi32(0xAAAA, even, _mm512_slli_epi64(odd, 32));
          c0                 = _mm512_xor_si512(_mm512_xor_si512(hi, k), c1);
          c1                 = lo;
        }
      return c0;
    }

    inline __m512
    round_nearest(__m512 x)
    {
      return _mm512_roundscale_ps(x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    }

    inline __mmask16
    first_lanes(std::uint32_t count)
    {
      return count >= 16 ? static_cast<__mmask16>(0xFFFF)
                         : static_cast<__mmask16>((1u << count) - 1u);
    }

    inline __m512i
    to_fixed_lo(__m512 f)
    {
      return _mm512_cvtps_epi64(_mm512_castps512_ps256(f));
    }
    inline __m512i
    to_fixed_hi(__m512 f)
    {
      return _mm512_cvtps_epi64(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(f), 1)));
    }

    /// Scratch rows of the compacted pairs, one set per thread.
    struct Scratch
    {
      std::vector<std::int32_t> j, pair;
      std::vector<float>        dx, dy, dz, ky;
      // Batched kernel only: the i-particle quantities of each compacted pair, and where each
      // particle's pairs start.
      std::vector<float>         ui, vi, wi;
      std::vector<std::int32_t>  id_i;
      std::vector<std::uint32_t> start;

      void
      reserve(std::size_t n, bool batched)
      {
        if (j.size() < n)
          {
            j.resize(n), pair.resize(n), dx.resize(n), dy.resize(n), dz.resize(n), ky.resize(n);
          }
        if (batched && ui.size() < n)
          ui.resize(n), vi.resize(n), wi.resize(n), id_i.resize(n);
      }
    };

    /// Pairs collected from consecutive particles before their forces are computed: enough that
    /// the one partly filled 16-lane block at the end of a batch costs little.
    constexpr std::uint32_t batch_pairs = 256;

    /// The broadcast constants both kernels use.
    struct Constants
    {
      __m512 scale        = _mm512_set1_ps(static_cast<float>(force_fixed_point_scale));
      __m512 uscale       = _mm512_set1_ps(1.7320508075688772f / 2147483648.0f);
      __m512 one          = _mm512_set1_ps(1.0f);
      __m512 zero         = _mm512_setzero_ps();
      __m512 half         = _mm512_set1_ps(0.5f);
      __m512 three_halves = _mm512_set1_ps(1.5f);
      __m512 len_x, len_y, len_z, inv_x, inv_y, inv_z, le_offset, le_vel;
      __m512 u_a, u_gamma, u_sigma, u_invrc, u_rc2, u_harc;

      explicit Constants(const Input &in)
          : len_x(_mm512_set1_ps(in.length[0]))
          , len_y(_mm512_set1_ps(in.length[1]))
          , len_z(_mm512_set1_ps(in.length[2]))
          , inv_x(_mm512_set1_ps(in.inv_length[0]))
          , inv_y(_mm512_set1_ps(in.inv_length[1]))
          , inv_z(_mm512_set1_ps(in.inv_length[2]))
          , le_offset(_mm512_set1_ps(in.le_offset))
          , le_vel(_mm512_set1_ps(in.le_velocity))
          , u_a(_mm512_set1_ps(in.a[0]))
          , u_gamma(_mm512_set1_ps(in.gamma[0]))
          , u_sigma(_mm512_set1_ps(in.sigma_dt[0]))
          , u_invrc(_mm512_set1_ps(in.inv_rc[0]))
          , u_rc2(_mm512_set1_ps(in.rc2[0]))
          , u_harc(_mm512_set1_ps(in.half_a_rc[0]))
      {
      }
    };

    /// Stage 1 for particle i: appends its listed neighbours inside the cutoff to the scratch rows
    /// from slot m on (with separations, and the image shift and pair-table index where used);
    /// returns the new end. With batched, the i-particle quantities are written beside each pair.
    template <bool uniform, bool sliding, bool batched>
    inline std::uint32_t
    compact_neighbours(const Input     &in,
                       const Constants &c,
                       std::size_t      i,
                       Scratch         &scratch,
                       std::uint32_t    m)
    {
      const __m512             xi  = _mm512_set1_ps(in.px[i]);
      const __m512             yi  = _mm512_set1_ps(in.py[i]);
      const __m512             zi  = _mm512_set1_ps(in.pz[i]);
      const __m512i            row = uniform
                                         ? _mm512_setzero_si512()
                                         : _mm512_set1_epi32(in.species[i] * static_cast<int>(in.n_species));
      [[maybe_unused]] __m512  ui, vi, wi;
      [[maybe_unused]] __m512i id_i;
      if constexpr (batched)
        {
          ui   = _mm512_set1_ps(in.qx[i]);
          vi   = _mm512_set1_ps(in.qy[i]);
          wi   = _mm512_set1_ps(in.qz[i]);
          id_i = _mm512_set1_epi32(static_cast<int>(in.id[i]));
        }
      const std::uint32_t first = in.row_begin[i], last = in.row_end[i];
      for (std::uint32_t k = first; k < last; k += 16)
        {
          const __mmask16 in_list = first_lanes(last - k);
          const __m512i   j       = _mm512_maskz_loadu_epi32(in_list, in.neighbours + k);
          __m512       dx = _mm512_sub_ps(xi, _mm512_mask_i32gather_ps(xi, in_list, j, in.px, 4));
          __m512       dy = _mm512_sub_ps(yi, _mm512_mask_i32gather_ps(yi, in_list, j, in.py, 4));
          __m512       dz = _mm512_sub_ps(zi, _mm512_mask_i32gather_ps(zi, in_list, j, in.pz, 4));
          const __m512 ky = round_nearest(_mm512_mul_ps(dy, c.inv_y));
          dy              = _mm512_fnmadd_ps(ky, c.len_y, dy);
          dx              = _mm512_fnmadd_ps(ky, c.le_offset, dx);
          dx = _mm512_fnmadd_ps(round_nearest(_mm512_mul_ps(dx, c.inv_x)), c.len_x, dx);
          dz = _mm512_fnmadd_ps(round_nearest(_mm512_mul_ps(dz, c.inv_z)), c.len_z, dz);
          const __m512 r2 = _mm512_fmadd_ps(dx, dx, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dz, dz)));
          __m512       rc2        = c.u_rc2;
          __m512i      pair_index = _mm512_setzero_si512();
          if constexpr (!uniform)
            {
              pair_index = _mm512_add_epi32(
                  row,
                  _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), in_list, j, in.species, 4));
              rc2 = _mm512_mask_i32gather_ps(c.zero, in_list, pair_index, in.rc2, 4);
            }
          const __mmask16 inside = _mm512_mask_cmp_ps_mask(
              _mm512_mask_cmp_ps_mask(in_list, r2, rc2, _CMP_LT_OQ), r2, c.zero, _CMP_GT_OQ);
          // Compress in registers and store whole vectors (the scratch rows have 16 slots of
          // slack): a compressing store to memory is microcoded and slow on AMD Zen 4/5.
          _mm512_storeu_si512(scratch.j.data() + m, _mm512_maskz_compress_epi32(inside, j));
          _mm512_storeu_ps(scratch.dx.data() + m, _mm512_maskz_compress_ps(inside, dx));
          _mm512_storeu_ps(scratch.dy.data() + m, _mm512_maskz_compress_ps(inside, dy));
          _mm512_storeu_ps(scratch.dz.data() + m, _mm512_maskz_compress_ps(inside, dz));
          if constexpr (sliding)
            _mm512_storeu_ps(scratch.ky.data() + m, _mm512_maskz_compress_ps(inside, ky));
          if constexpr (!uniform)
            _mm512_storeu_si512(scratch.pair.data() + m,
                                _mm512_maskz_compress_epi32(inside, pair_index));
          if constexpr (batched)
            {
              // Broadcasts need no compression: every lane holds particle i's value.
              _mm512_storeu_ps(scratch.ui.data() + m, ui);
              _mm512_storeu_ps(scratch.vi.data() + m, vi);
              _mm512_storeu_ps(scratch.wi.data() + m, wi);
              _mm512_storeu_si512(scratch.id_i.data() + m, id_i);
            }
          m += static_cast<std::uint32_t>(__builtin_popcount(inside));
        }
      return m;
    }

    /// Conservative, dissipative and random force magnitudes over r of 16 compacted pairs.
    struct PairForces
    {
      __m512 fc, fd, fr, w;
    };

    /// The pair maths of 16 compacted pairs [p, p + 16) of the scratch rows, given the i-particle
    /// predicted velocity and id in each lane; live marks the lanes that hold a pair.
    template <bool uniform, bool sliding>
    inline PairForces
    pair_forces(const Input     &in,
                const Constants &c,
                const Scratch   &scratch,
                std::uint32_t    p,
                __mmask16        live,
                __m512           ui,
                __m512           vi,
                __m512           wi,
                __m512i          id_i,
                __m512          &dx,
                __m512          &dy,
                __m512          &dz,
                __m512          &half_a_rc)
    {
      const __m512i j = _mm512_maskz_loadu_epi32(live, scratch.j.data() + p);
      dx              = _mm512_maskz_loadu_ps(live, scratch.dx.data() + p);
      dy              = _mm512_maskz_loadu_ps(live, scratch.dy.data() + p);
      dz              = _mm512_maskz_loadu_ps(live, scratch.dz.data() + p);
      // Recomputed rather than stored: cheaper than a fourth compacted row. Lanes past the end get
      // 1 so that rsqrt stays finite.
      const __m512 r2 = _mm512_mask_blend_ps(
          live, c.one, _mm512_fmadd_ps(dx, dx, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dz, dz))));

      __m512 a = c.u_a, gamma = c.u_gamma, sigma = c.u_sigma, inv_rc = c.u_invrc;
      half_a_rc = c.u_harc;
      if constexpr (!uniform)
        {
          const __m512i pair_index = _mm512_maskz_loadu_epi32(live, scratch.pair.data() + p);
          a                        = _mm512_mask_i32gather_ps(c.zero, live, pair_index, in.a, 4);
          gamma     = _mm512_mask_i32gather_ps(c.zero, live, pair_index, in.gamma, 4);
          sigma     = _mm512_mask_i32gather_ps(c.zero, live, pair_index, in.sigma_dt, 4);
          inv_rc    = _mm512_mask_i32gather_ps(c.zero, live, pair_index, in.inv_rc, 4);
          half_a_rc = _mm512_mask_i32gather_ps(c.zero, live, pair_index, in.half_a_rc, 4);
        }

      __m512 du = _mm512_sub_ps(ui, _mm512_mask_i32gather_ps(ui, live, j, in.qx, 4));
      if constexpr (sliding)
        {
          // Lees-Edwards: the image above moves faster in x.
          const __m512 ky = _mm512_maskz_loadu_ps(live, scratch.ky.data() + p);
          du              = _mm512_fnmadd_ps(ky, c.le_vel, du);
        }
      const __m512  dv = _mm512_sub_ps(vi, _mm512_mask_i32gather_ps(vi, live, j, in.qy, 4));
      const __m512  dw = _mm512_sub_ps(wi, _mm512_mask_i32gather_ps(wi, live, j, in.qz, 4));
      const __m512i id_j =
          _mm512_mask_i32gather_epi32(id_i, live, j, reinterpret_cast<const int *>(in.id), 4);

      // 1/r to full single precision: rsqrt14 plus one Newton step.
      __m512 rinv = _mm512_rsqrt14_ps(r2);
      rinv        = _mm512_mul_ps(
          rinv,
          _mm512_fnmadd_ps(_mm512_mul_ps(c.half, r2), _mm512_mul_ps(rinv, rinv), c.three_halves));
      const __m512 w  = _mm512_fnmadd_ps(_mm512_mul_ps(r2, rinv), inv_rc, c.one);
      const __m512 rv = _mm512_fmadd_ps(dx, du, _mm512_fmadd_ps(dy, dv, _mm512_mul_ps(dz, dw)));

      const __m512i bits =
          philox2x32_10(_mm512_min_epu32(id_i, id_j), _mm512_max_epu32(id_i, id_j), in.key);
      const __m512 xi_ij = _mm512_mul_ps(_mm512_cvtepi32_ps(bits), c.uscale);

      // Magnitudes over r: multiplied by the separation they give the force vector.
      const __m512 wr = _mm512_mul_ps(w, rinv);
      PairForces   out;
      out.w  = w;
      out.fc = _mm512_mul_ps(a, wr);
      out.fd = _mm512_mul_ps(_mm512_mul_ps(_mm512_mul_ps(gamma, w), wr),
                             _mm512_mul_ps(rv, _mm512_sub_ps(c.zero, rinv)));
      out.fr = _mm512_mul_ps(_mm512_mul_ps(sigma, xi_ij), wr);
      return out;
    }

    /// Forces and observables, one particle at a time: the i-particle quantities are broadcasts
    /// and the virial goes to the particle's own bin.
    template <bool uniform, bool sliding>
    void
    kernel_observed(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
    {
      thread_local Scratch scratch;
      scratch.reserve(in.max_row + 16, false);
      const Constants c(in);

      for (std::size_t i = begin; i < end; ++i)
        {
          const std::uint32_t m = compact_neighbours<uniform, sliding, false>(in, c, i, scratch, 0);
          if (m == 0)
            continue;

          const __m512i id_i  = _mm512_set1_epi32(static_cast<int>(in.id[i]));
          const __m512  ui    = _mm512_set1_ps(in.qx[i]);
          const __m512  vi    = _mm512_set1_ps(in.qy[i]);
          const __m512  wi    = _mm512_set1_ps(in.qz[i]);
          __m512i       ax_lo = _mm512_setzero_si512(), ax_hi = _mm512_setzero_si512();
          __m512i       ay_lo = _mm512_setzero_si512(), ay_hi = _mm512_setzero_si512();
          __m512i       az_lo = _mm512_setzero_si512(), az_hi = _mm512_setzero_si512();
          __m512        e_acc = c.zero;
          __m512        vc[6], vd[6], vr[6];
          for (int k = 0; k < 6; ++k)
            vc[k] = vd[k] = vr[k] = c.zero;

          for (std::uint32_t p = 0; p < m; p += 16)
            {
              const __mmask16  live = first_lanes(m - p);
              __m512           dx, dy, dz, half_a_rc;
              const PairForces pf = pair_forces<uniform, sliding>(
                  in, c, scratch, p, live, ui, vi, wi, id_i, dx, dy, dz, half_a_rc);
              const __m512 f =
                  _mm512_maskz_mov_ps(live, _mm512_add_ps(_mm512_add_ps(pf.fc, pf.fd), pf.fr));
              const __m512 fx = _mm512_mul_ps(_mm512_mul_ps(f, dx), c.scale);
              const __m512 fy = _mm512_mul_ps(_mm512_mul_ps(f, dy), c.scale);
              const __m512 fz = _mm512_mul_ps(_mm512_mul_ps(f, dz), c.scale);
              ax_lo           = _mm512_add_epi64(ax_lo, to_fixed_lo(fx));
              ax_hi           = _mm512_add_epi64(ax_hi, to_fixed_hi(fx));
              ay_lo           = _mm512_add_epi64(ay_lo, to_fixed_lo(fy));
              ay_hi           = _mm512_add_epi64(ay_hi, to_fixed_hi(fy));
              az_lo           = _mm512_add_epi64(az_lo, to_fixed_lo(fz));
              az_hi           = _mm512_add_epi64(az_hi, to_fixed_hi(fz));

              const __m512 fcm   = _mm512_maskz_mov_ps(live, pf.fc);
              const __m512 fdm   = _mm512_maskz_mov_ps(live, pf.fd);
              const __m512 frm   = _mm512_maskz_mov_ps(live, pf.fr);
              const __m512 dd[6] = {_mm512_mul_ps(dx, dx),
                                    _mm512_mul_ps(dy, dy),
                                    _mm512_mul_ps(dz, dz),
                                    _mm512_mul_ps(dx, dy),
                                    _mm512_mul_ps(dx, dz),
                                    _mm512_mul_ps(dy, dz)};
              for (int k = 0; k < 6; ++k)
                {
                  vc[k] = _mm512_fmadd_ps(dd[k], fcm, vc[k]);
                  vd[k] = _mm512_fmadd_ps(dd[k], fdm, vd[k]);
                  vr[k] = _mm512_fmadd_ps(dd[k], frm, vr[k]);
                }
              e_acc = _mm512_mask_add_ps(
                  e_acc, live, e_acc, _mm512_mul_ps(half_a_rc, _mm512_mul_ps(pf.w, pf.w)));
            }
          in.fx[i] += _mm512_reduce_add_epi64(_mm512_add_epi64(ax_lo, ax_hi));
          in.fy[i] += _mm512_reduce_add_epi64(_mm512_add_epi64(ay_lo, ay_hi));
          in.fz[i] += _mm512_reduce_add_epi64(_mm512_add_epi64(az_lo, az_hi));
          VirialTally &t = tallies[in.bin_of ? in.bin_of[i] : 0];
          for (int k = 0; k < 6; ++k)
            {
              // Half of each pair: it is listed twice.
              t.conservative[k] += 0.5 * static_cast<double>(_mm512_reduce_add_ps(vc[k]));
              t.dissipative[k] += 0.5 * static_cast<double>(_mm512_reduce_add_ps(vd[k]));
              t.random[k] += 0.5 * static_cast<double>(_mm512_reduce_add_ps(vr[k]));
            }
          t.energy += 0.5 * static_cast<double>(_mm512_reduce_add_ps(e_acc));
        }
    }

    /// Sum of the fixed-point conversions of the scaled pair forces in slots [s, e).
    inline std::int64_t
    sum_fixed(const float *row, std::uint32_t s, std::uint32_t e)
    {
      __m512i acc = _mm512_setzero_si512();
      for (std::uint32_t p = s; p < e; p += 16)
        {
          const __m512 f = _mm512_maskz_loadu_ps(first_lanes(e - p), row + p);
          acc            = _mm512_add_epi64(acc, _mm512_add_epi64(to_fixed_lo(f), to_fixed_hi(f)));
        }
      return _mm512_reduce_add_epi64(acc);
    }

    /// Forces only, in batches of consecutive particles: stage 1 collects the interacting pairs
    /// of several particles, stage 2 fills all 16 lanes with pairs whatever particle they belong
    /// to (one particle alone has about 12.6, which left a third of the lanes empty), and each
    /// particle then sums its own pairs. Every pair is converted to fixed point on its own, so the
    /// forces are bit-identical to the one-particle-at-a-time kernel.
    template <bool uniform, bool sliding>
    void
    kernel_batched(const Input &in, std::size_t begin, std::size_t end)
    {
      thread_local Scratch scratch;
      scratch.reserve(batch_pairs + in.max_row + 16, true);
      const Constants c(in);

      std::size_t i = begin;
      while (i < end)
        {
          const std::size_t batch_begin = i;
          std::uint32_t     m           = 0;
          scratch.start.clear();
          for (; i < end && m < batch_pairs; ++i)
            {
              scratch.start.push_back(m);
              m = compact_neighbours<uniform, sliding, true>(in, c, i, scratch, m);
            }
          scratch.start.push_back(m);

          for (std::uint32_t p = 0; p < m; p += 16)
            {
              const __mmask16  live = first_lanes(m - p);
              const __m512     ui   = _mm512_loadu_ps(scratch.ui.data() + p);
              const __m512     vi   = _mm512_loadu_ps(scratch.vi.data() + p);
              const __m512     wi   = _mm512_loadu_ps(scratch.wi.data() + p);
              const __m512i    id_i = _mm512_loadu_si512(scratch.id_i.data() + p);
              __m512           dx, dy, dz, half_a_rc;
              const PairForces pf = pair_forces<uniform, sliding>(
                  in, c, scratch, p, live, ui, vi, wi, id_i, dx, dy, dz, half_a_rc);
              const __m512 f =
                  _mm512_maskz_mov_ps(live, _mm512_add_ps(_mm512_add_ps(pf.fc, pf.fd), pf.fr));
              // The separations are not needed again: their slots take the scaled forces.
              _mm512_storeu_ps(scratch.dx.data() + p, _mm512_mul_ps(_mm512_mul_ps(f, dx), c.scale));
              _mm512_storeu_ps(scratch.dy.data() + p, _mm512_mul_ps(_mm512_mul_ps(f, dy), c.scale));
              _mm512_storeu_ps(scratch.dz.data() + p, _mm512_mul_ps(_mm512_mul_ps(f, dz), c.scale));
            }

          for (std::size_t k = batch_begin; k < i; ++k)
            {
              const std::uint32_t s = scratch.start[k - batch_begin];
              const std::uint32_t e = scratch.start[k - batch_begin + 1];
              if (s == e)
                continue;
              in.fx[k] += sum_fixed(scratch.dx.data(), s, e);
              in.fy[k] += sum_fixed(scratch.dy.data(), s, e);
              in.fz[k] += sum_fixed(scratch.dz.data(), s, e);
            }
        }
    }
  } // namespace

  namespace
  {
    template <bool uniform, bool sliding>
    void
    dispatch_observe(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
    {
      if (tallies)
        kernel_observed<uniform, sliding>(in, begin, end, tallies);
      else
        kernel_batched<uniform, sliding>(in, begin, end);
    }

    template <bool uniform>
    void
    dispatch_sliding(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
    {
      // Without Lees-Edwards images the velocity correction and its scratch row are compiled out.
      if (in.le_velocity != 0.0f || in.le_offset != 0.0f)
        dispatch_observe<uniform, true>(in, begin, end, tallies);
      else
        dispatch_observe<uniform, false>(in, begin, end, tallies);
    }
  } // namespace

  void
  compute_avx512(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
  {
    if (in.uniform)
      dispatch_sliding<true>(in, begin, end, tallies);
    else
      dispatch_sliding<false>(in, begin, end, tallies);
  }
} // namespace cellmech::particles::dpd_kernel
