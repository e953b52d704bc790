// The per-pixel prologue the Highway AO kernels share (HBAO, GTAO, SAO;
// AoKernelArgs), one lane per pixel: the twin of ao_pixel.h, the same
// operations in the same order (declared exact: no MulAdd, no Approximate*).
// Included after <hwy/highway.h> by each foreach_target kernel file.

// Per-target include guard (Highway's -inl.h idiom): compiled once per
// HWY_TARGET.
#if defined(AO_HBAO_AO_PIXEL_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef AO_HBAO_AO_PIXEL_INL_H_
#undef AO_HBAO_AO_PIXEL_INL_H_
#else
#define AO_HBAO_AO_PIXEL_INL_H_
#endif

#include <hwy/highway.h>

#include <cstddef>
#include <cstdint>

#include "ao_pixel.h"
#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The broadcasts of AoKernelArgs every kernel uses, set once per call.
template <class D>
struct AoConsts {
  using V = hn::Vec<D>;
  using VI = hn::Vec<hn::RebindToSigned<D>>;
  V one, zero, half, minLen2;
  V kx, cx, ky, cy;
  V radiusScale, maxRadius, steps;
  V epsBase, epsPerDepth, epsMin, epsMax;
  VI width, iota;
  // Gather indices oy * stride + ox (SampleIndex).
  bool smallIndex;
  V strideF, magic;
  VI strideI, magicBits;

  AoConsts(D d, const AoKernelArgs& a) {
    const hn::RebindToSigned<D> di;
    one = hn::Set(d, 1.0f);
    zero = hn::Zero(d);
    half = hn::Set(d, 0.5f);
    minLen2 = hn::Set(d, kMinLength2);
    kx = hn::Set(d, a.kx);
    cx = hn::Set(d, a.cx);
    ky = hn::Set(d, a.ky);
    cy = hn::Set(d, a.cy);
    radiusScale = hn::Set(d, a.radiusScale);
    maxRadius = hn::Set(d, a.maxRadiusPx);
    steps = hn::Set(d, float(a.steps));
    epsBase = hn::Set(d, a.sinEpsilonBase);
    epsPerDepth = hn::Set(d, a.sinEpsilonPerDepth);
    epsMin = hn::Set(d, kSinEpsilonMin);
    epsMax = hn::Set(d, kSinEpsilonMax);
    width = hn::Set(di, a.width);
    iota = hn::Iota(di, 0);
    // Sample offsets reach at most maxRadiusPx + 1 pixels (and rows) from the
    // pixel (AoKernelArgs).
    const double maxOffset = (double(a.maxRadiusPx) + 2.0) * double(a.stride + 1);
    smallIndex = maxOffset < double(1 << 22);
    strideF = hn::Set(d, float(a.stride));
    magic = hn::Set(d, 12582912.0f);  // 1.5 * 2^23
    strideI = hn::Set(di, std::int32_t(a.stride));
    magicBits = hn::Set(di, 0x4B400000);
  }
};

// One vector of pixels (AoPixel's lanes): columns [x, x + lanes) of row y at
// plane index c.
template <class D>
struct AoLanes {
  using V = hn::Vec<D>;
  std::ptrdiff_t x, c;
  int y, patternRow;
  V depth, radiusPx, rx, ry;
  hn::Mask<D> active;  // the working lanes (ForEachAoPixel's rule)
};

// ForEachAoPixel for vectors: runs `lanes(const AoLanes<D>&, std::int64_t&
// rowSamples) -> V` on every vector with a working lane and stores its
// accessibility clamped to [0, 1] on the working lanes, 1 on the others (and on
// vectors without work).
template <bool kPerspective, class D, class F>
HWY_INLINE void ForEachAoVector(D d, const AoKernelArgs& a, const AoConsts<D>& k, int y0, int y1, F&& lanes) {
  using V = hn::Vec<D>;
  const hn::RebindToSigned<D> di;
  const int n = int(hn::Lanes(d));
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  for (int y = y0; y < y1; ++y) {
    const int patternRow = y % a.patternSize;
    const std::ptrdiff_t row = std::ptrdiff_t(y) * a.stride;
    float* out = a.out + std::ptrdiff_t(y) * a.outStride;
    const V ry = kPerspective ? hn::Add(hn::Mul(k.ky, hn::Set(d, float(y))), k.cy) : k.zero;
    std::int64_t rowSamples = 0;
    for (std::ptrdiff_t x = 0; x < rowLen; x += n) {
      const std::ptrdiff_t c = row + x;
      const auto xi = hn::Add(k.iota, hn::Set(di, std::int32_t(x)));
      const V depth = hn::LoadU(d, a.depth + c);
      const V radiusPx = hn::Min(kPerspective ? hn::Div(k.radiusScale, depth) : k.radiusScale, k.maxRadius);
      const auto active =
          hn::And(hn::And(hn::RebindMask(d, hn::Lt(xi, k.width)), hn::Gt(depth, k.zero)), hn::Ge(radiusPx, k.one));
      if (hn::AllFalse(d, active)) {
        hn::StoreU(k.one, d, out + x);
        continue;
      }
      const V rx = kPerspective ? hn::Add(hn::Mul(k.kx, hn::ConvertTo(d, xi)), k.cx) : k.zero;
      const V acc = lanes(AoLanes<D>{x, c, y, patternRow, depth, radiusPx, rx, ry, active}, rowSamples);
      const V clamped = hn::Min(hn::Max(acc, k.zero), k.one);
      hn::StoreU(hn::IfThenElse(active, clamped, k.one), d, out + x);
    }
    if (a.rowSteps != nullptr) a.rowSteps[y] = rowSamples;
  }
}

// StepRule per lane: nSteps = min(Ns, floor(radiusPx)) (1 on idle lanes, which
// never sample), steps of radiusPx / nSteps (0 on idle lanes); lanes past their
// n repeat their last offset (lastStep), masked by k < nSteps. `total` sums n
// over the working lanes, maxSteps is the largest.
template <class D>
struct AoStepsV {
  hn::Vec<D> nSteps, lastStep, stepPx;
  std::int64_t total;
  int maxSteps;
};
template <class D>
HWY_INLINE AoStepsV<D> StepRule(D d, const AoConsts<D>& k, const AoLanes<D>& p) {
  const hn::RebindToSigned<D> di;
  AoStepsV<D> s;
  s.nSteps = hn::IfThenElse(p.active, hn::Min(k.steps, hn::Floor(p.radiusPx)), k.one);
  s.lastStep = hn::Sub(s.nSteps, k.one);
  s.stepPx = hn::IfThenElseZero(p.active, hn::Div(p.radiusPx, s.nSteps));
  const auto nInt = hn::IfThenElseZero(hn::RebindMask(di, p.active), hn::ConvertTo(di, s.nSteps));
  s.total = hn::GetLane(hn::SumOfLanes(di, nInt));
  s.maxSteps = hn::GetLane(hn::MaxOfLanes(di, nInt));
  return s;
}

// PixelTangents per lane.
template <class D>
struct TangentFrameV {
  hn::Vec<D> ux, uy, uz, vx, vy, vz;
};
template <bool kPerspective, class D>
HWY_INLINE TangentFrameV<D> PixelTangents(D d, const AoKernelArgs& a, const AoConsts<D>& k, const AoLanes<D>& p) {
  const hn::Vec<D> zu = hn::LoadU(d, a.zu + p.c), zv = hn::LoadU(d, a.zv + p.c);
  TangentFrameV<D> t;
  t.ux = kPerspective ? hn::Add(hn::Mul(k.kx, p.depth), hn::Mul(p.rx, zu)) : k.kx;
  t.uy = kPerspective ? hn::Mul(p.ry, zu) : k.zero;
  t.uz = hn::Neg(zu);
  t.vx = kPerspective ? hn::Mul(p.rx, zv) : k.zero;
  t.vy = kPerspective ? hn::Add(hn::Mul(k.ky, p.depth), hn::Mul(p.ry, zv)) : k.ky;
  t.vz = hn::Neg(zv);
  return t;
}

// PixelEpsilon, PixelJitter and DirectionIndex per lane.
template <class D>
HWY_INLINE hn::Vec<D> PixelEpsilon(const AoConsts<D>& k, hn::Vec<D> depth) {
  return hn::Min(hn::Max(hn::Add(hn::Mul(depth, k.epsPerDepth), k.epsBase), k.epsMin), k.epsMax);
}
template <class D>
HWY_INLINE hn::Vec<D> PixelJitter(D d, const AoKernelArgs& a, const AoLanes<D>& p) {
  return hn::LoadU(d, a.jitter + std::ptrdiff_t(p.patternRow) * a.tableRowLen + p.x);
}
template <class D>
HWY_INLINE std::ptrdiff_t DirectionIndex(const AoKernelArgs& a, const AoLanes<D>& p, int dir) {
  return (std::ptrdiff_t(p.patternRow) * a.directions + dir) * a.tableRowLen + p.x;
}

// Gather index of the texel at integer-valued offsets (fox, foy) from each
// lane's pixel.
template <class D>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> SampleIndex(D d, const AoConsts<D>& k, hn::Vec<D> fox, hn::Vec<D> foy) {
  (void)d;
  const hn::RebindToSigned<D> di;
  if (k.smallIndex) {  // oy * stride + ox is an integer float below 2^22: its
                       // bits past 1.5 * 2^23
    const hn::Vec<D> fidx = hn::Add(hn::Add(hn::Mul(foy, k.strideF), fox), k.magic);
    return hn::Add(hn::Sub(hn::BitCast(di, fidx), k.magicBits), k.iota);
  }
  return hn::Add(hn::Add(hn::Mul(hn::ConvertTo(di, foy), k.strideI), hn::ConvertTo(di, fox)), k.iota);
}

// SampleOffset and TangentPoint per lane.
template <class D>
struct Vec3V {
  hn::Vec<D> x, y, z;
};
template <bool kPerspective, class D>
HWY_INLINE Vec3V<D> SampleOffset(const AoConsts<D>& k, const AoLanes<D>& p, hn::Vec<D> fox, hn::Vec<D> foy,
                                 hn::Vec<D> sd) {
  const hn::Vec<D> sg = kPerspective ? sd : k.one;
  const hn::Vec<D> dz = hn::Sub(sd, p.depth);
  return Vec3V<D>{hn::Add(hn::Mul(hn::Mul(k.kx, fox), sg), hn::Mul(p.rx, dz)),
                  hn::Add(hn::Mul(hn::Mul(k.ky, foy), sg), hn::Mul(p.ry, dz)), hn::Neg(dz)};
}
template <class D>
HWY_INLINE Vec3V<D> TangentPoint(const TangentFrameV<D>& t, hn::Vec<D> fox, hn::Vec<D> foy) {
  return Vec3V<D>{hn::Add(hn::Mul(t.ux, fox), hn::Mul(t.vx, foy)), hn::Add(hn::Mul(t.uy, fox), hn::Mul(t.vy, foy)),
                  hn::Add(hn::Mul(t.uz, fox), hn::Mul(t.vz, foy))};
}
// |v|^2 = (x^2 + y^2) + z^2, the twins' order.
template <class D>
HWY_INLINE hn::Vec<D> Length2(const Vec3V<D>& v) {
  return hn::Add(hn::Add(hn::Mul(v.x, v.x), hn::Mul(v.y, v.y)), hn::Mul(v.z, v.z));
}

}  // namespace HWY_NAMESPACE
}  // namespace ao::hbao_detail
HWY_AFTER_NAMESPACE();

#endif  // AO_HBAO_AO_PIXEL_INL_H_ per-target guard
