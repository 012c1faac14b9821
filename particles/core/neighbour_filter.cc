// The list-build filter, written once with Google Highway: a vector of candidate slots per
// iteration, the accepted slots compressed in registers and stored as a whole vector (the output
// has simd_slack slots of room): natively on AVX-512, through a lookup table of lane permutations
// on AVX2, SSE4 and NEON (simd_helpers-inl.h).
//
// The distance uses the scalar distance2's operations in its order (multiply, then subtract: no
// fused multiply-add; round to nearest even), so every target accepts the same slots.

// foreach_target.h includes this file once per target, each time with another HWY_NAMESPACE.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "particles/core/neighbour_filter.cc"
#include <hwy/foreach_target.h> // must come before highway.h

#include "particles/core/neighbour_filter.h"

#include <hwy/highway.h>

#include "particles/core/simd_helpers-inl.h"

HWY_BEFORE_NAMESPACE();
namespace cellmech::particles::neighbour_filter
{
  namespace HWY_NAMESPACE
  {
    namespace hn = hwy::HWY_NAMESPACE;

    std::uint32_t
    filter_target(const float         *x,
                  const float         *y,
                  const float         *z,
                  const std::uint32_t *runs,
                  std::uint32_t        n_runs,
                  std::uint32_t        self,
                  float                r2max,
                  const Geometry      &g,
                  std::uint32_t       *out)
    {
      const hn::ScalableTag<float>           df;
      const hn::RebindToSigned<decltype(df)> di;
      const auto px = hn::Set(df, x[self]), py = hn::Set(df, y[self]), pz = hn::Set(df, z[self]);
      const auto lx = hn::Set(df, g.length[0]), ly = hn::Set(df, g.length[1]),
                 lz = hn::Set(df, g.length[2]);
      const auto ix = hn::Set(df, g.inv_length[0]), iy = hn::Set(df, g.inv_length[1]),
                 iz   = hn::Set(df, g.inv_length[2]);
      const auto off  = hn::Set(df, g.le_offset);
      const auto rmax = hn::Set(df, r2max);
      const auto me   = hn::Set(di, static_cast<std::int32_t>(self));
      const simd::HWY_NAMESPACE::LaneIndex<decltype(di)> lane;
      const auto    lanes   = static_cast<std::uint32_t>(hn::Lanes(df));
      auto         *written = reinterpret_cast<std::int32_t *>(out);
      std::uint32_t n       = 0;
      for (std::uint32_t r = 0; r < n_runs; ++r)
        for (std::uint32_t j = runs[2 * r], end = runs[2 * r + 1]; j < end; j += lanes)
          {
            const auto live = hn::RebindMask(df, lane.first(end - j));
            auto       dx   = hn::Sub(px, hn::LoadU(df, x + j));
            auto       dy   = hn::Sub(py, hn::LoadU(df, y + j));
            auto       dz   = hn::Sub(pz, hn::LoadU(df, z + j));
            const auto ky   = hn::Round(hn::Mul(dy, iy));
            dy              = hn::Sub(dy, hn::Mul(ky, ly));
            dx              = hn::Sub(dx, hn::Mul(ky, off));
            dx              = hn::Sub(dx, hn::Mul(hn::Round(hn::Mul(dx, ix)), lx));
            dz              = hn::Sub(dz, hn::Mul(hn::Round(hn::Mul(dz, iz)), lz));
            const auto r2   = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
            const auto slot = lane.from(static_cast<std::int32_t>(j));
            const auto keep =
                hn::And(hn::RebindMask(di, hn::And(live, hn::Lt(r2, rmax))), hn::Ne(slot, me));
            const simd::HWY_NAMESPACE::Compressor<decltype(di)> compress(keep);
            hn::StoreU(compress(slot), di, written + n);
            n += static_cast<std::uint32_t>(compress.count());
          }
      return n;
    }
  } // namespace HWY_NAMESPACE
} // namespace cellmech::particles::neighbour_filter
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace cellmech::particles::neighbour_filter
{
  HWY_EXPORT(filter_target);

  std::uint32_t
  filter(const float         *x,
         const float         *y,
         const float         *z,
         const std::uint32_t *runs,
         std::uint32_t        n_runs,
         std::uint32_t        self,
         float                r2max,
         const Geometry      &g,
         std::uint32_t       *out)
  {
    return HWY_DYNAMIC_DISPATCH(filter_target)(x, y, z, runs, n_runs, self, r2max, g, out);
  }
} // namespace cellmech::particles::neighbour_filter
#endif
