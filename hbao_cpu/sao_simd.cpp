// Highway 1.0.3 dynamic-dispatch kernel of the SAO-family estimator
// (hbao_kernels.h, SaoParams; McGuire, Mara, Luebke 2012): one lane per pixel,
// the same operations in the same order as the scalar twin in sao_scalar.cpp
// (declared exact: no MulAdd, no Approximate*, -ffp-contract=off), so every
// target gives bit-identical floats.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sao_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <cstdint>

#include "ao_pixel-inl.h"
#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// See SaoRowsScalar for the estimator, the normal and the noise floor of the
// bias.
template <bool kPerspective>
void SaoRowsT(const AoKernelArgs& a, const SaoParams& p, int y0, int y1) {
  using DF = hn::ScalableTag<float>;
  const DF d;
  using V = hn::Vec<decltype(d)>;
  const AoConsts<DF> k(d, a);
  const V one = k.one, zero = k.zero, half = k.half, minLen2 = k.minLen2;
  const int ns = a.directions;
  const V nsF = hn::Set(d, float(ns));
  const V invRadius2 = hn::Set(d, a.invRadius2);
  const V biasV = hn::Set(d, p.bias), guardScale = hn::Set(d, kSaoGuardPerEpsilon);
  const V intensity = hn::Set(d, p.intensityOverN);
  ForEachAoVector<kPerspective>(d, a, k, y0, y1, [&](const AoLanes<DF>& px, std::int64_t& rowSamples) {
    rowSamples += std::int64_t(hn::CountTrue(d, px.active)) * ns;
    // Idle lanes step 0 pixels: every sample reads their own texel (in
    // range), then is discarded.
    const V stepPx = hn::IfThenElseZero(px.active, hn::Div(px.radiusPx, nsF));
    const V g = kPerspective ? px.depth : one;
    // Idle lanes (depth 0) divide by 0 here: their normals are never used.
    const V su = hn::Div(hn::LoadU(d, a.zu + px.c), hn::Mul(k.kx, g));
    const V sv = hn::Div(hn::LoadU(d, a.zv + px.c), hn::Mul(k.ky, g));
    const V mz = hn::Add(one, hn::Add(hn::Mul(px.rx, su), hn::Mul(px.ry, sv)));
    const V m2 = hn::Add(hn::Add(hn::Mul(su, su), hn::Mul(sv, sv)), hn::Mul(mz, mz));
    const V invLen = hn::Div(one, hn::Sqrt(hn::Max(m2, minLen2)));
    const V nx = hn::Mul(su, invLen), ny = hn::Mul(sv, invLen), nz = hn::Mul(mz, invLen);
    const V bias = hn::Max(hn::Mul(PixelEpsilon(k, px.depth), guardScale), biasV);
    const V jit = PixelJitter(d, a, px);
    const float* base = a.depth + px.c;
    V sum = zero;
    for (int i = 0; i < ns; ++i) {
      const std::ptrdiff_t t = DirectionIndex(a, px, i);
      const V dc = hn::LoadU(d, a.dirCos + t), ds = hn::LoadU(d, a.dirSin + t);
      const V r = hn::Mul(hn::Add(hn::Set(d, float(i)), jit), stepPx);
      // The twin's floor(0.5 + offset), as an integer-valued float.
      const V fox = hn::Floor(hn::Add(half, hn::Mul(r, dc)));
      const V foy = hn::Floor(hn::Add(half, hn::Mul(r, ds)));
      const V sd = hn::GatherIndex(d, base, SampleIndex(d, k, fox, foy));
      const Vec3V<DF> v = SampleOffset<kPerspective>(k, px, fox, foy, sd);
      const V v2 = Length2(v);
      const auto valid = hn::And(hn::And(hn::Gt(sd, zero), hn::Gt(v2, zero)), px.active);
      const V nv = hn::Add(hn::Add(hn::Mul(nx, v.x), hn::Mul(ny, v.y)), hn::Mul(nz, v.z));
      const V cosV = hn::Div(nv, hn::Sqrt(hn::Max(v2, minLen2)));
      const V term = hn::Mul(hn::Max(hn::Sub(cosV, bias), zero), hn::Max(hn::Sub(one, hn::Mul(v2, invRadius2)), zero));
      // sum >= +0 and term >= +0 on valid lanes, so adding +0 elsewhere
      // changes no bit (the twin skips those samples).
      sum = hn::Add(sum, hn::IfThenElseZero(valid, term));
    }
    return hn::Sub(one, hn::Mul(intensity, sum));
  });
}

void SaoRows(const AoKernelArgs& a, const SaoParams& p, int y0, int y1) {
  if (a.perspective)
    SaoRowsT<true>(a, p, y0, y1);
  else
    SaoRowsT<false>(a, p, y0, y1);
}

}  // namespace HWY_NAMESPACE
}  // namespace ao::hbao_detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ao::hbao_detail {

HWY_EXPORT(SaoRows);

void SaoRowsSimd(const AoKernelArgs& a, const SaoParams& p, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(SaoRows)(a, p, y0, y1);
}

}  // namespace ao::hbao_detail
#endif  // HWY_ONCE
