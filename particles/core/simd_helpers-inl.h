// Per-target helpers of the Highway kernels (included once per target, after foreach_target.h):
// the first n lanes, and stream compaction of the lanes a mask keeps to the front of a vector.
//
// Highway 1.0's Iota (and FirstN below AVX-512, which uses it) writes the lane values to the stack
// one by one and loads them back as a vector; in a loop that store-forwarding stall cost a third
// of the list build. LaneIndex makes the vector 0, 1, 2, ... once.
//
// Compaction: targets with a compress instruction (AVX-512, SVE) use it. The others (AVX2, SSE4,
// SSSE3, NEON) permute the lanes through a lookup table indexed by the mask bits, built once at
// compile time and stored once per target; one table look-up serves every vector compressed with
// the same mask. (Highway 1.0's own Compress builds its table as a local array that GCC 12 copied
// onto the stack at every call: 40 % of the list build's time on AVX2.)

#if defined(CELLMECH_SIMD_HELPERS_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef CELLMECH_SIMD_HELPERS_INL_H_
#undef CELLMECH_SIMD_HELPERS_INL_H_
#else
#define CELLMECH_SIMD_HELPERS_INL_H_
#endif

#include <hwy/highway.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

HWY_BEFORE_NAMESPACE();
namespace cellmech::particles::simd
{
  namespace HWY_NAMESPACE
  {
    namespace hn = hwy::HWY_NAMESPACE;

#if (HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3) || HWY_HAVE_SCALABLE || HWY_TARGET == HWY_SCALAR
#define CELLMECH_NATIVE_COMPRESS 1
#else
#define CELLMECH_NATIVE_COMPRESS 0
#endif

#if !CELLMECH_NATIVE_COMPRESS
    /// For each mask of `lanes` bits, the indices of its set lanes in order, then zeros.
    template <std::size_t lanes>
    constexpr std::array<std::array<std::int32_t, lanes>, (1u << lanes)>
    compress_table()
    {
      std::array<std::array<std::int32_t, lanes>, (1u << lanes)> table{};
      for (std::size_t bits = 0; bits < (1u << lanes); ++bits)
        {
          std::size_t n = 0;
          for (std::size_t lane = 0; lane < lanes; ++lane)
            if (bits & (1u << lane))
              table[bits][n++] = static_cast<std::int32_t>(lane);
        }
      return table;
    }

    template <std::size_t lanes>
    struct CompressTable
    {
      alignas(64) static constexpr auto indices = compress_table<lanes>();
    };
#endif

    /// The lane numbers 0, 1, 2, ... of 32-bit vectors, made once.
    template <class DI>
    class LaneIndex
    {
    public:
      LaneIndex()
      {
        alignas(64) std::int32_t lanes[hn::MaxLanes(DI())];
        for (std::size_t k = 0; k < hn::MaxLanes(DI()); ++k)
          lanes[k] = static_cast<std::int32_t>(k);
        index = hn::Load(DI(), lanes);
      }

      /// first + 0, first + 1, ...
      hn::Vec<DI>
      from(std::int32_t first) const
      {
        return hn::Add(hn::Set(DI(), first), index);
      }

      /// The first `count` lanes (all of them when count >= the lane count).
      hn::Mask<DI>
      first(std::uint32_t count) const
      {
        const auto n = static_cast<std::int32_t>(std::min<std::uint32_t>(count, 1u << 30));
        return hn::Lt(index, hn::Set(DI(), n));
      }

    private:
      hn::Vec<DI> index;
    };

    /// Moves the lanes of 32-bit vectors that one mask keeps to their front, in order; count()
    /// of them. The lanes behind hold anything.
    template <class DI>
    class Compressor
    {
    public:
      using VI = hn::Vec<DI>;
      using MI = hn::Mask<DI>;

      explicit Compressor(MI keep)
          : mask(keep)
          , kept(hn::CountTrue(DI(), keep))
      {
#if !CELLMECH_NATIVE_COMPRESS
        constexpr std::size_t lanes = hn::MaxLanes(DI());
        static_assert(lanes <= 8, "the lookup table is for up to 8 lanes");
        std::uint8_t bits[8] = {};
        hn::StoreMaskBits(DI(), keep, bits);
        indices = hn::IndicesFromVec(
            DI(), hn::LoadU(DI(), CompressTable<lanes>::indices[bits[0]].data()));
#endif
      }

      VI
      operator()(VI v) const
      {
#if CELLMECH_NATIVE_COMPRESS
        return hn::Compress(v, mask);
#else
        return hn::TableLookupLanes(v, indices);
#endif
      }

      /// The same for float lanes (of the same width).
      template <class VF>
      VF
      floats(VF v) const
      {
        const hn::DFromV<VF> df;
        return hn::BitCast(df, (*this)(hn::BitCast(DI(), v)));
      }

      std::size_t
      count() const
      {
        return kept;
      }

    private:
      MI          mask;
      std::size_t kept;
#if !CELLMECH_NATIVE_COMPRESS
      decltype(hn::IndicesFromVec(DI(), hn::Zero(DI()))) indices;
#endif
    };

#undef CELLMECH_NATIVE_COMPRESS

    /// Four-float records (16 bytes) of the particles idx[0], idx[1], ... (one a
    /// lane), transposed: lane l of c0 ... c3 holds fields 0 ... 3 of record idx[l]. One 128-bit
    /// load a record and a 4 x 4 transpose in each 128-bit block, in place of four gathers: a
    /// gather of eight lanes costs about as much as eight loads on AVX2 CPUs, and reads one field
    /// where a load brings all four.
    template <class DF>
    HWY_INLINE void
    load_records(DF                  df,
                 const float        *records,
                 const std::int32_t *idx,
                 hn::Vec<DF>        &c0,
                 hn::Vec<DF>        &c1,
                 hn::Vec<DF>        &c2,
                 hn::Vec<DF>        &c3)
    {
#if HWY_HAVE_SCALABLE
      const hn::RebindToSigned<DF> di;
      const auto                   base = hn::ShiftLeft<2>(hn::LoadU(di, idx));
      c0                                = hn::GatherIndex(df, records, base);
      c1                                = hn::GatherIndex(df, records + 1, base);
      c2                                = hn::GatherIndex(df, records + 2, base);
      c3                                = hn::GatherIndex(df, records + 3, base);
#elif HWY_TARGET == HWY_SCALAR
      const float *r = records + 4 * static_cast<std::ptrdiff_t>(idx[0]);
      c0 = hn::Set(df, r[0]), c1 = hn::Set(df, r[1]), c2 = hn::Set(df, r[2]);
      c3 = hn::Set(df, r[3]);
#else
      constexpr std::size_t lanes = hn::MaxLanes(df);
      static_assert(lanes % 4 == 0, "records are read whole 128-bit blocks at a time");
      {
        const hn::Full128<float> d4;
        auto                     record = [&](std::size_t lane) {
          return hn::LoadU(d4, records + 4 * static_cast<std::ptrdiff_t>(idx[lane]));
        };
        // Row k holds, in block b, the record of lane 4 b + k.
        hn::Vec<DF> row[4];
        for (std::size_t k = 0; k < 4; ++k)
          {
            if constexpr (lanes == 4)
              row[k] = record(k);
            else if constexpr (lanes == 8)
              row[k] = hn::Combine(df, record(k + 4), record(k));
            else
              {
                static_assert(lanes == 16, "up to four 128-bit blocks");
                const hn::Half<DF> d8;
                row[k] = hn::Combine(df,
                                     hn::Combine(d8, record(k + 12), record(k + 8)),
                                     hn::Combine(d8, record(k + 4), record(k)));
              }
          }
        // The transpose within each block: pairs of fields, then 64-bit halves.
        const hn::Repartition<double, DF> dd;
        const auto t0 = hn::BitCast(dd, hn::InterleaveLower(df, row[0], row[1]));
        const auto t1 = hn::BitCast(dd, hn::InterleaveLower(df, row[2], row[3]));
        const auto t2 = hn::BitCast(dd, hn::InterleaveUpper(df, row[0], row[1]));
        const auto t3 = hn::BitCast(dd, hn::InterleaveUpper(df, row[2], row[3]));
        c0            = hn::BitCast(df, hn::InterleaveLower(dd, t0, t1));
        c1            = hn::BitCast(df, hn::InterleaveUpper(dd, t0, t1));
        c2            = hn::BitCast(df, hn::InterleaveLower(dd, t2, t3));
        c3            = hn::BitCast(df, hn::InterleaveUpper(dd, t2, t3));
      }
#endif
    }
  } // namespace HWY_NAMESPACE
} // namespace cellmech::particles::simd
HWY_AFTER_NAMESPACE();

#endif // include guard per target
