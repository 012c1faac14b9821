// The DPD pair kernel, written once with Google Highway and compiled for every target (AVX-512,
// AVX2, SSE4, SSSE3 and plain scalar code; NEON and SVE on ARM). Particles are taken in
// batches of consecutive indices:
//  1. compaction: a particle's listed neighbours are tested a vector at a time; those inside the
//     cutoff (about half of a list with skin) are compressed in registers and stored with their
//     separations, so that the random numbers and forces are computed only for pairs that
//     interact;
//  2. pair forces: whole vectors of compacted pairs, whatever particle they belong to (one
//     particle alone has about 12.6, which would leave lanes empty): Philox-2x32-10 in all lanes,
//     single-precision pair maths; each pair's force is rounded to fixed point on its own;
//  3. each particle sums its own pairs in 64-bit fixed point (and, on steps that observe, tallies
//     the energy and virial of its pairs in double, pair by pair).
// With particle weights (PairDpd::set_particle_weights) a variant of stages 1 and 2 also carries
// the i-particle's weight, gathers the neighbour's, and scales the coefficients of each pair; the
// unweighted variant compiles that out and stays the kernel it was.
// A neighbour's position and species, its predicted velocity and id, and a species pair's
// coefficients are 16-byte records (KernelState), each read with one 128-bit load and
// transposed in registers (load_records) rather than gathered field by field.
//
// The same result on every target: the pair maths uses only operations IEEE 754 rounds exactly
// (add, subtract, multiply, divide, square root, round to nearest even), in the order of the
// scalar formulas below, with no fused multiply-add (this file is compiled with
// -ffp-contract=off, and Highway's Mul and Add stay separate instructions); the fixed-point sums
// are exact (integer additions, or additions in double of integers small enough that no sum
// rounds), and the tallies are summed in pair order in double. So a trajectory does
// not depend on the instruction set, the thread count or a restart.

// foreach_target.h includes this file once per target, each time with another HWY_NAMESPACE.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "particles/forces/pair_dpd_kernel.cc"
#include <hwy/foreach_target.h> // must come before highway.h

#include "particles/core/force_buffer.h"
#include "particles/core/random.h"
#include "particles/forces/pair_dpd_kernel.h"

#include <hwy/highway.h>

#include <cstring>
#include <vector>

#include "particles/core/simd_helpers-inl.h"

HWY_BEFORE_NAMESPACE();
namespace cellmech::particles::dpd_kernel
{
  namespace HWY_NAMESPACE
  {
    namespace hn = hwy::HWY_NAMESPACE;

    using DF = hn::ScalableTag<float>;
    using DI = hn::RebindToSigned<DF>;
    using DU = hn::RebindToUnsigned<DF>;
    using VF = hn::Vec<DF>;
    using VI = hn::Vec<DI>;
    using VU = hn::Vec<DU>;

    /// Philox-2x32-10 in every lane; returns the first output word (Random123's ctr.v[0]).
    inline VU
    philox2x32_10(VU c0, VU c1, std::uint32_t key)
    {
#if HWY_TARGET == HWY_SCALAR
      // One lane, too narrow to hold a 64-bit product: Random123's own rounds.
      return hn::Set(DU(), pair_random_bits(key, hn::GetLane(c0), hn::GetLane(c1)));
#else
      const DU                        du;
      const hn::RepartitionToWide<DU> dw;
      const VU                        multiplier = hn::Set(du, philox_multiplier);
      const VU                        weyl       = hn::Set(du, philox_weyl);
      VU                              k          = hn::Set(du, key);
      for (unsigned int round = 0; round < philox_rounds; ++round)
        {
          if (round > 0)
            k = hn::Add(k, weyl);
          // 32x32->64 products of the even lanes, and of the odd lanes moved down to even.
          const auto even = hn::MulEven(c0, multiplier);
          const auto odd =
              hn::MulEven(hn::BitCast(du, hn::ShiftRight<32>(hn::BitCast(dw, c0))), multiplier);
          // High and low words of each product, back in the lane of its factor.
          const VU hi =
              hn::OddEven(hn::BitCast(du, odd), hn::BitCast(du, hn::ShiftRight<32>(even)));
          const VU lo = hn::OddEven(hn::BitCast(du, hn::ShiftLeft<32>(odd)), hn::BitCast(du, even));
          c0          = hn::Xor(hn::Xor(hi, k), c1);
          c1          = lo;
        }
      return c0;
#endif
    }

    /// The integer whose bits a KernelState record's float holds (species, id).
    inline std::int32_t
    bits_of(float f)
    {
      std::int32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      return bits;
    }

    /// Scratch rows of the compacted pairs of one batch, one set per thread.
    struct Scratch
    {
      // Per pair: neighbour, pair-table index, separation, image shift in y (Lees-Edwards), the
      // i-particle's predicted velocity and id.
      std::vector<std::int32_t> j, pair, id_i;
      std::vector<float>        dx, dy, dz, ky, ui, vi, wi, weight_i;
      // Per pair: the scaled force, ready for fixed point; on observed steps the magnitudes over r
      // and the energy.
      std::vector<float> fx, fy, fz, fc, fd, fr, energy;
      /// Where each particle's pairs start in the batch.
      std::vector<std::uint32_t> start;

      /// Raw pointers to the rows. The kernels keep these in local variables: a SIMD store may
      /// alias anything, so the compiler would otherwise reload a vector's data pointer after
      /// every store.
      struct Rows
      {
        std::int32_t *j, *pair, *id_i;
        float *dx, *dy, *dz, *ky, *ui, *vi, *wi, *fx, *fy, *fz, *fc, *fd, *fr, *energy, *weight_i;
      };

      Rows
      rows()
      {
        return {j.data(),
                pair.data(),
                id_i.data(),
                dx.data(),
                dy.data(),
                dz.data(),
                ky.data(),
                ui.data(),
                vi.data(),
                wi.data(),
                fx.data(),
                fy.data(),
                fz.data(),
                fc.data(),
                fd.data(),
                fr.data(),
                energy.data(),
                weight_i.data()};
      }

      void
      reserve(std::size_t n, bool observe, bool weighted)
      {
        if (weighted && weight_i.size() < n)
          weight_i.resize(n);
        if (j.size() < n)
          for (auto *row : {&j, &pair, &id_i})
            row->resize(n);
        if (dx.size() < n)
          for (auto *row : {&dx, &dy, &dz, &ky, &ui, &vi, &wi, &fx, &fy, &fz})
            row->resize(n);
        if (observe && fc.size() < n)
          for (auto *row : {&fc, &fd, &fr, &energy})
            row->resize(n);
      }
    };

    /// Pairs collected from consecutive particles before their forces are computed: enough that
    /// the one partly filled vector at the end of a batch costs little.
    constexpr std::uint32_t batch_pairs = 256;

    /// The broadcast constants.
    struct Constants
    {
      DF                                 df;
      simd::HWY_NAMESPACE::LaneIndex<DI> lane;
      VF                                 one, zero, scale, uscale;
      VF len_x, len_y, len_z, inv_x, inv_y, inv_z, le_offset, le_velocity;
      VF a, gamma, sigma, inv_rc, rc2, half_a_rc; ///< the uniform coefficient set (entry 0)

      explicit Constants(const Input &in)
          : one(hn::Set(df, 1.0f))
          , zero(hn::Zero(df))
          , scale(hn::Set(df, static_cast<float>(force_fixed_point_scale)))
          , uscale(hn::Set(df, 1.7320508075688772f / 2147483648.0f))
          , len_x(hn::Set(df, in.length[0]))
          , len_y(hn::Set(df, in.length[1]))
          , len_z(hn::Set(df, in.length[2]))
          , inv_x(hn::Set(df, in.inv_length[0]))
          , inv_y(hn::Set(df, in.inv_length[1]))
          , inv_z(hn::Set(df, in.inv_length[2]))
          , le_offset(hn::Set(df, in.le_offset))
          , le_velocity(hn::Set(df, in.le_velocity))
          , a(hn::Set(df, in.pair_records[0]))
          , gamma(hn::Set(df, in.pair_records[1]))
          , sigma(hn::Set(df, in.pair_records[2]))
          , inv_rc(hn::Set(df, in.pair_records[3]))
          , rc2(hn::Set(df, in.rc2[0]))
          , half_a_rc(hn::Set(df, in.half_a_rc[0]))
      {
      }
    };

    /// Stage 1 for particle i: appends its listed neighbours inside the cutoff to the scratch rows
    /// from slot m on, with their separations, the i-particle's quantities, and the image shift
    /// and pair-table index where used; returns the new end. The rows have a vector of room past
    /// any end.
    template <bool uniform, bool sliding, bool weighted>
    inline std::uint32_t
    compact_neighbours(const Input         &in,
                       const Constants     &c,
                       std::size_t          i,
                       const Scratch::Rows &rows,
                       std::uint32_t        m)
    {
      const Scratch::Rows s = rows;
      const DF            df;
      const DI            di;
      constexpr auto      lanes = static_cast<std::uint32_t>(hn::MaxLanes(df));
      const float        *pi    = in.positions + KernelState::record * i;
      const float        *qi    = in.velocities + KernelState::record * i;
      const VF            xi    = hn::Set(df, pi[0]);
      const VF            yi    = hn::Set(df, pi[1]);
      const VF            zi    = hn::Set(df, pi[2]);
      const VI            row =
          hn::Set(di, uniform ? 0 : bits_of(pi[3]) * static_cast<std::int32_t>(in.n_species));
      const VF            ui    = hn::Set(df, qi[0]);
      const VF            vi    = hn::Set(df, qi[1]);
      const VF            wi    = hn::Set(df, qi[2]);
      const VI            id_i  = hn::Set(di, bits_of(qi[3]));
      const auto         *list  = reinterpret_cast<const std::int32_t *>(in.neighbours);
      const std::uint32_t first = in.row_begin[i], last = in.row_end[i];
      for (std::uint32_t k = first; k < last; k += lanes)
        {
          // Lanes past the row read the next row or the list's zeros behind the block: particle
          // indices all (NeighbourList::neighbours()), dropped by the in_list mask below.
          const auto in_list = c.lane.first(last - k);
          const VI   j       = hn::LoadU(di, list + k);
          VF         xj, yj, zj, species_j;
          simd::HWY_NAMESPACE::load_records(df, in.positions, list + k, xj, yj, zj, species_j);
          VF       dx         = hn::Sub(xi, xj);
          VF       dy         = hn::Sub(yi, yj);
          VF       dz         = hn::Sub(zi, zj);
          const VF ky         = hn::Round(hn::Mul(dy, c.inv_y));
          dy                  = hn::Sub(dy, hn::Mul(ky, c.len_y));
          dx                  = hn::Sub(dx, hn::Mul(ky, c.le_offset));
          dx                  = hn::Sub(dx, hn::Mul(hn::Round(hn::Mul(dx, c.inv_x)), c.len_x));
          dz                  = hn::Sub(dz, hn::Mul(hn::Round(hn::Mul(dz, c.inv_z)), c.len_z));
          const VF r2         = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
          VF       rc2        = c.rc2;
          VI       pair_index = hn::Zero(di);
          if constexpr (!uniform)
            {
              pair_index = hn::Add(row, hn::BitCast(di, species_j));
              rc2        = hn::GatherIndex(df, in.rc2, pair_index);
            }
          // r2 > 0: a particle at the very position of another exerts no force (no direction).
          const auto inside_f =
              hn::And(hn::RebindMask(df, in_list), hn::And(hn::Lt(r2, rc2), hn::Gt(r2, c.zero)));
          const simd::HWY_NAMESPACE::Compressor<DI> compress(hn::RebindMask(di, inside_f));
          hn::StoreU(compress(j), di, s.j + m);
          hn::StoreU(compress.floats(dx), df, s.dx + m);
          hn::StoreU(compress.floats(dy), df, s.dy + m);
          hn::StoreU(compress.floats(dz), df, s.dz + m);
          if constexpr (sliding)
            hn::StoreU(compress.floats(ky), df, s.ky + m);
          if constexpr (!uniform)
            hn::StoreU(compress(pair_index), di, s.pair + m);
          // Broadcasts need no compression: every lane holds particle i's value.
          hn::StoreU(ui, df, s.ui + m);
          hn::StoreU(vi, df, s.vi + m);
          hn::StoreU(wi, df, s.wi + m);
          hn::StoreU(id_i, di, s.id_i + m);
          if constexpr (weighted)
            hn::StoreU(hn::Set(df, in.weights[i]), df, s.weight_i + m);
          m += static_cast<std::uint32_t>(compress.count());
        }
      return m;
    }

    /// Stage 2 for the compacted pairs [p, p + lanes) of a batch with m pairs:
    ///   w = 1 - r/rc,  fc = a w / r,  fd = -gamma w^2 (r . v) / r^2,  fr = sigma/sqrt(dt) w xi /
    ///   r,
    /// and the force (fc + fd + fr) d scaled to fixed-point units and rounded; with observe also
    /// the magnitudes and the energy a rc/2 w^2.
    template <bool uniform, bool sliding, bool observe, bool weighted>
    inline void
    pair_forces(const Input         &in,
                const Constants     &c,
                const Scratch::Rows &s,
                std::uint32_t        p,
                std::uint32_t        m,
                VI                  &largest_bits)
    {
      const DF   df;
      const DI   di;
      const auto live_i = c.lane.first(m - p);
      const auto live   = hn::RebindMask(df, live_i);
      // Slots past m hold index 0 (kernel() clears them) and get r2 = 1: harmless.
      const VF dx = hn::LoadU(df, s.dx + p);
      const VF dy = hn::LoadU(df, s.dy + p);
      const VF dz = hn::LoadU(df, s.dz + p);
      // Recomputed rather than stored: cheaper than another compacted row.
      const VF r2 = hn::IfThenElse(
          live, hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz)), c.one);

      VF a = c.a, gamma = c.gamma, sigma = c.sigma, inv_rc = c.inv_rc, half_a_rc = c.half_a_rc;
      if constexpr (!uniform)
        {
          // Slots past m hold table entry 0 (kernel() clears them).
          simd::HWY_NAMESPACE::load_records(
              df, in.pair_records, s.pair + p, a, gamma, sigma, inv_rc);
          if constexpr (observe)
            half_a_rc = hn::GatherIndex(df, in.half_a_rc, hn::LoadU(di, s.pair + p));
        }
      if constexpr (weighted)
        {
          // w_ij = (w_i + w_j) / 2 (slots past m hold particle 0: harmless); gamma times w_ij and
          // sigma times sqrt(w_ij) keep fluctuation-dissipation, sigma^2 = 2 gamma kBT, per pair.
          // Only exactly rounded operations: the same bits on every target. w_ij = 0 zeroes all
          // three coefficients, so such a pair's force is exactly zero.
          const VF w_j  = hn::GatherIndex(df, in.weights, hn::LoadU(di, s.j + p));
          const VF w_i  = hn::LoadU(df, s.weight_i + p);
          const VF w_ij = hn::Mul(hn::Add(w_i, w_j), hn::Set(df, 0.5f));
          // Under force blending the conservative force on i is weighed by i alone, as the
          // bonded terms weigh their members: a pre-stressed membrane then stays balanced where
          // the weight varies (docs/coupling.md, Force blending on the cell).
          const VF w_a = in.conservative_by_member ? w_i : w_ij;
          a            = hn::Mul(a, w_a);
          gamma        = hn::Mul(gamma, w_ij);
          sigma        = hn::Mul(sigma, hn::Sqrt(w_ij));
          if constexpr (observe)
            half_a_rc = hn::Mul(half_a_rc, w_a);
        }

      VF uj, vj, wj, id_j;
      simd::HWY_NAMESPACE::load_records(df, in.velocities, s.j + p, uj, vj, wj, id_j);
      VF du = hn::Sub(hn::LoadU(df, s.ui + p), uj);
      if constexpr (sliding)
        {
          // Lees-Edwards: the image above moves faster in x.
          du = hn::Sub(du, hn::Mul(hn::LoadU(df, s.ky + p), c.le_velocity));
        }
      const VF dv   = hn::Sub(hn::LoadU(df, s.vi + p), vj);
      const VF dw   = hn::Sub(hn::LoadU(df, s.wi + p), wj);
      const VI id_i = hn::LoadU(di, s.id_i + p);

      const VF rinv = hn::Div(c.one, hn::Sqrt(r2));
      const VF r    = hn::Mul(r2, rinv);
      const VF w    = hn::Sub(c.one, hn::Mul(r, inv_rc));
      const VF rv   = hn::Add(hn::Add(hn::Mul(dx, du), hn::Mul(dy, dv)), hn::Mul(dz, dw));

      const DU du32;
      const VU key_i = hn::BitCast(du32, id_i), key_j = hn::BitCast(du32, id_j);
      const VU bits = philox2x32_10(hn::Min(key_i, key_j), hn::Max(key_i, key_j), in.key);
      const VF xi   = hn::Mul(hn::ConvertTo(df, hn::BitCast(di, bits)), c.uscale);

      const VF fc = hn::Mul(hn::Mul(a, w), rinv);
      const VF fd =
          hn::Mul(hn::Mul(hn::Mul(hn::Mul(hn::Mul(hn::Neg(gamma), w), w), rv), rinv), rinv);
      const VF fr = hn::Mul(hn::Mul(hn::Mul(sigma, w), xi), rinv);
      const VF f  = hn::IfThenElseZero(live, hn::Add(hn::Add(fc, fd), fr));
      const VF fx = hn::Round(hn::Mul(hn::Mul(f, dx), c.scale));
      const VF fy = hn::Round(hn::Mul(hn::Mul(f, dy), c.scale));
      const VF fz = hn::Round(hn::Mul(hn::Mul(f, dz), c.scale));
      hn::StoreU(fx, df, s.fx + p);
      hn::StoreU(fy, df, s.fy + p);
      hn::StoreU(fz, df, s.fz + p);
      // The largest magnitude as the largest bit pattern with the sign cleared (a NaN lies above
      // infinity), for the choice of the summation below.
      const VI magnitude = hn::Set(di, 0x7fffffff);
      largest_bits       = hn::Max(largest_bits, hn::And(hn::BitCast(di, fx), magnitude));
      largest_bits       = hn::Max(largest_bits, hn::And(hn::BitCast(di, fy), magnitude));
      largest_bits       = hn::Max(largest_bits, hn::And(hn::BitCast(di, fz), magnitude));
      if constexpr (observe)
        {
          hn::StoreU(fc, df, s.fc + p);
          hn::StoreU(fd, df, s.fd + p);
          hn::StoreU(fr, df, s.fr + p);
          hn::StoreU(hn::Mul(hn::Mul(half_a_rc, w), w), df, s.energy + p);
        }
    }

    /// Scaled pair forces below 2^44 in magnitude, at most 2^9 of them a particle: their sums in
    /// double are exact, whatever the order of the additions.
    constexpr float         exact_sum_limit = 17592186044416.0f; // 2^44
    constexpr std::uint32_t exact_sum_terms = 512;

    /// The three sums of the rounded fixed-point forces in slots [b, e), a vector of doubles at a
    /// time. Exact (see exact_sum_limit), hence equal to the integer sums of sum_fixed below on
    /// every target.
    inline void
    sum_fixed_exact(const Scratch::Rows &s,
                    std::uint32_t        b,
                    std::uint32_t        e,
                    std::int64_t        *out_x,
                    std::int64_t        *out_y,
                    std::int64_t        *out_z)
    {
      const hn::Repartition<double, DF>     dd;
      const hn::Rebind<float, decltype(dd)> dh; // the floats of one double vector
      const auto                            lanes = static_cast<std::uint32_t>(hn::Lanes(dd));
      auto                                  sx = hn::Zero(dd), sy = hn::Zero(dd), sz = hn::Zero(dd);
      std::uint32_t                         p = b;
      for (; p + lanes <= e; p += lanes)
        {
          sx = hn::Add(sx, hn::PromoteTo(dd, hn::LoadU(dh, s.fx + p)));
          sy = hn::Add(sy, hn::PromoteTo(dd, hn::LoadU(dh, s.fy + p)));
          sz = hn::Add(sz, hn::PromoteTo(dd, hn::LoadU(dh, s.fz + p)));
        }
      double tx = hn::GetLane(hn::SumOfLanes(dd, sx));
      double ty = hn::GetLane(hn::SumOfLanes(dd, sy));
      double tz = hn::GetLane(hn::SumOfLanes(dd, sz));
      for (; p < e; ++p)
        {
          tx += static_cast<double>(s.fx[p]);
          ty += static_cast<double>(s.fy[p]);
          tz += static_cast<double>(s.fz[p]);
        }
      *out_x += static_cast<std::int64_t>(tx);
      *out_y += static_cast<std::int64_t>(ty);
      *out_z += static_cast<std::int64_t>(tz);
    }

    /// Sum of the rounded fixed-point forces in slots [b, e): exact integers in float.
    inline std::int64_t
    sum_fixed(const float *row, std::uint32_t b, std::uint32_t e)
    {
      std::int64_t sum = 0;
      for (std::uint32_t p = b; p < e; ++p)
        sum += static_cast<std::int64_t>(row[p]);
      return sum;
    }

    /// Energy and virial of the pairs [b, e) of one particle, in double and in pair order; every
    /// pair is listed twice, so each listing carries half.
    inline void
    tally(const Scratch::Rows &s, std::uint32_t b, std::uint32_t e, VirialTally &t)
    {
      constexpr int ab[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
      for (std::uint32_t p = b; p < e; ++p)
        {
          const double d[3] = {s.dx[p], s.dy[p], s.dz[p]};
          for (int k = 0; k < 6; ++k)
            {
              const double dd = 0.5 * d[ab[k][0]] * d[ab[k][1]];
              t.conservative[k] += dd * s.fc[p];
              t.dissipative[k] += dd * s.fd[p];
              t.random[k] += dd * s.fr[p];
            }
          t.energy += 0.5 * static_cast<double>(s.energy[p]);
        }
    }

    template <bool uniform, bool sliding, bool observe, bool weighted>
    void
    kernel(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
    {
      thread_local Scratch scratch;
      const auto           lanes = static_cast<std::uint32_t>(hn::Lanes(DF()));
      scratch.reserve(batch_pairs + in.max_row + 2 * lanes, observe, weighted);
      const Scratch::Rows rows = scratch.rows();
      const Constants     c(in);

      std::size_t i = begin;
      while (i < end)
        {
          const std::size_t batch_begin = i;
          std::uint32_t     m           = 0;
          scratch.start.clear();
          for (; i < end && m < batch_pairs; ++i)
            {
              scratch.start.push_back(m);
              m = compact_neighbours<uniform, sliding, weighted>(in, c, i, rows, m);
            }
          scratch.start.push_back(m);
          // Behind the last pair, indices pair_forces may read (the slots hold stale values of an
          // earlier batch, or of another engine's: the scratch is per thread): particle and table
          // entry 0.
          hn::StoreU(hn::Zero(DI()), DI(), rows.j + m);
          if constexpr (!uniform)
            hn::StoreU(hn::Zero(DI()), DI(), rows.pair + m);

          VI largest_bits = hn::Zero(DI());
          for (std::uint32_t p = 0; p < m; p += lanes)
            pair_forces<uniform, sliding, observe, weighted>(in, c, rows, p, m, largest_bits);
          const bool exact_in_double =
              in.max_row <= exact_sum_terms &&
              hn::GetLane(hn::MaxOfLanes(DI(), largest_bits)) < bits_of(exact_sum_limit);

          for (std::size_t k = batch_begin; k < i; ++k)
            {
              const std::uint32_t b = scratch.start[k - batch_begin];
              const std::uint32_t e = scratch.start[k - batch_begin + 1];
              if (b == e)
                continue;
              if (exact_in_double)
                sum_fixed_exact(rows, b, e, in.fx + k, in.fy + k, in.fz + k);
              else
                {
                  in.fx[k] += sum_fixed(rows.fx, b, e);
                  in.fy[k] += sum_fixed(rows.fy, b, e);
                  in.fz[k] += sum_fixed(rows.fz, b, e);
                }
              if constexpr (observe)
                tally(rows, b, e, tallies[in.bin_of ? in.bin_of[k] : 0]);
            }
        }
    }

    template <bool uniform, bool sliding>
    void
    dispatch_observe(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
    {
      if (in.weights)
        {
          if (tallies)
            kernel<uniform, sliding, true, true>(in, begin, end, tallies);
          else
            kernel<uniform, sliding, false, true>(in, begin, end, tallies);
        }
      else if (tallies)
        kernel<uniform, sliding, true, false>(in, begin, end, tallies);
      else
        kernel<uniform, sliding, false, false>(in, begin, end, tallies);
    }

    void
    compute_target(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
    {
      // Without Lees-Edwards images the velocity correction and its scratch row are compiled out;
      // with one coefficient set the table gathers are.
      const bool sliding = in.le_velocity != 0.0f || in.le_offset != 0.0f;
      if (in.uniform)
        sliding ? dispatch_observe<true, true>(in, begin, end, tallies)
                : dispatch_observe<true, false>(in, begin, end, tallies);
      else
        sliding ? dispatch_observe<false, true>(in, begin, end, tallies)
                : dispatch_observe<false, false>(in, begin, end, tallies);
    }
  } // namespace HWY_NAMESPACE
} // namespace cellmech::particles::dpd_kernel
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace cellmech::particles::dpd_kernel
{
  HWY_EXPORT(compute_target);

  void
  compute(const Input &in, std::size_t begin, std::size_t end, VirialTally *tallies)
  {
    HWY_DYNAMIC_DISPATCH(compute_target)(in, begin, end, tallies);
  }
} // namespace cellmech::particles::dpd_kernel
#endif
