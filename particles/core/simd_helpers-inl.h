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
  } // namespace HWY_NAMESPACE
} // namespace cellmech::particles::simd
HWY_AFTER_NAMESPACE();

#endif // include guard per target
