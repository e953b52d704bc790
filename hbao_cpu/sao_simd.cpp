// Highway 1.0.3 dynamic-dispatch kernel of the SAO-family estimator (hbao_kernels.h, SaoParams;
// McGuire, Mara, Luebke 2012): one lane per pixel, the same operations in the same order as the
// scalar twin in sao_scalar.cpp (declared exact: no MulAdd, no Approximate*, -ffp-contract=off),
// so every target gives bit-identical floats.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sao_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <cstdint>

#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// See SaoRowsScalar for the estimator, the normal and the noise floor of the bias.
template <bool kPerspective>
void SaoRowsT(const AoKernelArgs& a, const SaoParams& p, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  using V = hn::Vec<decltype(d)>;
  const int lanes = int(hn::Lanes(d));
  const std::ptrdiff_t stride = a.stride;
  const std::ptrdiff_t rowLen = (std::ptrdiff_t(a.width) + 15) / 16 * 16;
  const int ns = a.directions;
  const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), half = hn::Set(d, 0.5f);
  const V nsF = hn::Set(d, float(ns));
  const V minLen2 = hn::Set(d, kMinLength2);
  const V invRadius2 = hn::Set(d, a.invRadius2);
  const V biasV = hn::Set(d, p.bias), guardScale = hn::Set(d, kSaoGuardPerEpsilon);
  const V intensity = hn::Set(d, p.intensityOverN);
  const V epsBase = hn::Set(d, a.sinEpsilonBase), epsPerDepth = hn::Set(d, a.sinEpsilonPerDepth);
  const V epsMin = hn::Set(d, kSinEpsilonMin), epsMax = hn::Set(d, kSinEpsilonMax);
  const V radiusScale = hn::Set(d, a.radiusScale), maxRadius = hn::Set(d, a.maxRadiusPx);
  const auto strideV = hn::Set(di, std::int32_t(stride));
  // Sample offsets reach at most maxRadiusPx + 1 pixels (and rows) from the pixel (AoKernelArgs).
  const double maxOffset = (double(a.maxRadiusPx) + 2.0) * double(stride + 1);
  const bool smallIndex = maxOffset < double(1 << 22);
  const V strideF = hn::Set(d, float(stride)), magic = hn::Set(d, 12582912.0f);  // 1.5 * 2^23
  const auto magicBits = hn::Set(di, 0x4B400000), iota = hn::Iota(di, 0);
  const auto widthV = hn::Set(di, a.width);
  const V kx = hn::Set(d, a.kx), kcx = hn::Set(d, a.cx), ky = hn::Set(d, a.ky), kcy = hn::Set(d, a.cy);
  for (int y = y0; y < y1; ++y) {
    const int patternRow = y % a.patternSize;
    const std::ptrdiff_t row = std::ptrdiff_t(y) * stride;
    float* out = a.out + std::ptrdiff_t(y) * a.outStride;
    const V ry = kPerspective ? hn::Add(hn::Mul(ky, hn::Set(d, float(y))), kcy) : zero;
    std::int64_t rowSamples = 0;
    for (std::ptrdiff_t x = 0; x < rowLen; x += lanes) {
      const std::ptrdiff_t c = row + x;
      const auto xi = hn::Add(iota, hn::Set(di, std::int32_t(x)));
      const V depth = hn::LoadU(d, a.depth + c);
      const V radiusPx = hn::Min(kPerspective ? hn::Div(radiusScale, depth) : radiusScale, maxRadius);
      const auto active =
          hn::And(hn::And(hn::RebindMask(d, hn::Lt(xi, widthV)), hn::Gt(depth, zero)), hn::Ge(radiusPx, one));
      if (hn::AllFalse(d, active)) {
        hn::StoreU(one, d, out + x);
        continue;
      }
      rowSamples += std::int64_t(hn::CountTrue(d, active)) * ns;
      // Idle lanes step 0 pixels: every sample reads their own texel (in range), then is discarded.
      const V stepPx = hn::IfThenElseZero(active, hn::Div(radiusPx, nsF));
      const V rx = kPerspective ? hn::Add(hn::Mul(kx, hn::ConvertTo(d, xi)), kcx) : zero;
      const V g = kPerspective ? depth : one;
      // Idle lanes (depth 0) divide by 0 here: their normals are never used.
      const V su = hn::Div(hn::LoadU(d, a.zu + c), hn::Mul(kx, g));
      const V sv = hn::Div(hn::LoadU(d, a.zv + c), hn::Mul(ky, g));
      const V mz = hn::Add(one, hn::Add(hn::Mul(rx, su), hn::Mul(ry, sv)));
      const V m2 = hn::Add(hn::Add(hn::Mul(su, su), hn::Mul(sv, sv)), hn::Mul(mz, mz));
      const V invLen = hn::Div(one, hn::Sqrt(hn::Max(m2, minLen2)));
      const V nx = hn::Mul(su, invLen), ny = hn::Mul(sv, invLen), nz = hn::Mul(mz, invLen);
      const V eps = hn::Min(hn::Max(hn::Add(hn::Mul(depth, epsPerDepth), epsBase), epsMin), epsMax);
      const V bias = hn::Max(hn::Mul(eps, guardScale), biasV);
      const V jit = hn::LoadU(d, a.jitter + std::ptrdiff_t(patternRow) * a.tableRowLen + x);
      const float* base = a.depth + c;
      V sum = zero;
      for (int i = 0; i < ns; ++i) {
        const std::ptrdiff_t t = (std::ptrdiff_t(patternRow) * ns + i) * a.tableRowLen + x;
        const V dc = hn::LoadU(d, a.dirCos + t), ds = hn::LoadU(d, a.dirSin + t);
        const V r = hn::Mul(hn::Add(hn::Set(d, float(i)), jit), stepPx);
        // The twin's floor(0.5 + offset), as an integer-valued float.
        const V fox = hn::Floor(hn::Add(half, hn::Mul(r, dc)));
        const V foy = hn::Floor(hn::Add(half, hn::Mul(r, ds)));
        hn::Vec<decltype(di)> idx;
        if (smallIndex) {  // oy * stride + ox is an integer float below 2^22: its bits past 1.5 * 2^23
          const V fidx = hn::Add(hn::Add(hn::Mul(foy, strideF), fox), magic);
          idx = hn::Add(hn::Sub(hn::BitCast(di, fidx), magicBits), iota);
        } else {
          idx = hn::Add(hn::Add(hn::Mul(hn::ConvertTo(di, foy), strideV), hn::ConvertTo(di, fox)), iota);
        }
        const V sd = hn::GatherIndex(d, base, idx);
        const V sg = kPerspective ? sd : one;
        const V dz = hn::Sub(sd, depth);
        const V vx = hn::Add(hn::Mul(hn::Mul(kx, fox), sg), hn::Mul(rx, dz));
        const V vy = hn::Add(hn::Mul(hn::Mul(ky, foy), sg), hn::Mul(ry, dz));
        const V vz = hn::Neg(dz);
        const V v2 = hn::Add(hn::Add(hn::Mul(vx, vx), hn::Mul(vy, vy)), hn::Mul(vz, vz));
        const auto valid = hn::And(hn::And(hn::Gt(sd, zero), hn::Gt(v2, zero)), active);
        const V nv = hn::Add(hn::Add(hn::Mul(nx, vx), hn::Mul(ny, vy)), hn::Mul(nz, vz));
        const V cosV = hn::Div(nv, hn::Sqrt(hn::Max(v2, minLen2)));
        const V term =
            hn::Mul(hn::Max(hn::Sub(cosV, bias), zero), hn::Max(hn::Sub(one, hn::Mul(v2, invRadius2)), zero));
        // sum >= +0 and term >= +0 on valid lanes, so adding +0 elsewhere changes no bit (the twin
        // skips those samples).
        sum = hn::Add(sum, hn::IfThenElseZero(valid, term));
      }
      const V acc = hn::Sub(one, hn::Mul(intensity, sum));
      const V clamped = hn::Min(hn::Max(acc, zero), one);
      hn::StoreU(hn::IfThenElse(active, clamped, one), d, out + x);
    }
    if (a.rowSteps != nullptr) a.rowSteps[y] = rowSamples;
  }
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
