// Highway 1.0.3 dynamic-dispatch kernels of GTAO and its visibility-bitmask variant (hbao_kernels.h,
// GtaoParams): one lane per pixel, the same operations in the same order as the scalar twin in
// gtao_scalar.cpp (declared exact: no MulAdd, no Approximate*, -ffp-contract=off), so every target
// gives bit-identical floats. The equations are stated once, above GtaoRowsScalar.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "gtao_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <cstdint>

#include "gtao_math.h"
#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

namespace gtao_simd {

std::ptrdiff_t RoundUp16(std::ptrdiff_t v) { return (v + 15) / 16 * 16; }

// gtao::Acos.
template <class D, class V>
HWY_INLINE V Acos(D d, V x) {
  const V ax = hn::Abs(x);
  V p = hn::Set(d, gtao::kAcos7);
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos6));
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos5));
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos4));
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos3));
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos2));
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos1));
  p = hn::Add(hn::Mul(p, ax), hn::Set(d, gtao::kAcos0));
  const V r = hn::Mul(hn::Sqrt(hn::Sub(hn::Set(d, 1.0f), ax)), p);
  return hn::IfThenElse(hn::Lt(x, hn::Zero(d)), hn::Sub(hn::Set(d, gtao::kPi), r), r);
}

// gtao::HorizonF.
template <class D, class V>
HWY_INLINE V HorizonF(D d, V c) {
  const V one = hn::Set(d, 1.0f);
  const V s = hn::Sqrt(hn::Max(hn::Mul(hn::Sub(one, c), hn::Add(one, c)), hn::Zero(d)));
  return hn::Sub(Acos(d, c), hn::Mul(c, s));
}

// gtao::SliceWeight.
template <class D, class V>
HWY_INLINE V SliceWeight(D d, V nu, V nv, V c0, V c1) {
  const V t = hn::Sub(hn::Sub(hn::Set(d, 2.0f), hn::Mul(c0, c0)), hn::Mul(c1, c1));
  return hn::Add(hn::Mul(nv, t), hn::Mul(nu, hn::Sub(HorizonF(d, c1), HorizonF(d, c0))));
}

// gtao::SideMeasure.
template <bool kMinus, class D, class V>
HWY_INLINE V SideMeasure(D d, V nu, V nv, V c) {
  const V t = hn::Mul(nv, hn::Sub(hn::Set(d, 1.0f), hn::Mul(c, c)));
  const V f = hn::Mul(nu, HorizonF(d, c));
  return kMinus ? hn::Sub(t, f) : hn::Add(t, f);
}

template <bool kPerspective, bool kBitmask>
void GtaoRowsT(const AoKernelArgs& a, const GtaoParams& g, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::RebindToUnsigned<decltype(d)> du;
  using V = hn::Vec<decltype(d)>;
  using VI = hn::Vec<decltype(di)>;
  using VU = hn::Vec<decltype(du)>;
  const int lanes = int(hn::Lanes(d));
  const std::ptrdiff_t stride = a.stride;
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  const int nd = a.directions;
  const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), half = hn::Set(d, 0.5f);
  const V epsBase = hn::Set(d, a.sinEpsilonBase), epsPerDepth = hn::Set(d, a.sinEpsilonPerDepth);
  const V epsMin = hn::Set(d, kSinEpsilonMin), epsMax = hn::Set(d, kSinEpsilonMax);
  const V minLen2 = hn::Set(d, kMinLength2);
  const V radius2 = hn::Set(d, a.radius2);
  const V radiusScale = hn::Set(d, a.radiusScale), maxRadius = hn::Set(d, a.maxRadiusPx);
  const V stepsV = hn::Set(d, float(a.steps));
  const auto strideV = hn::Set(di, std::int32_t(stride));
  const double maxOffset = (double(a.maxRadiusPx) + 2.0) * double(stride + 1);
  const bool smallIndex = maxOffset < double(1 << 22);
  const V strideF = hn::Set(d, float(stride)), magic = hn::Set(d, 12582912.0f);  // 1.5 * 2^23
  const auto magicBits = hn::Set(di, 0x4B400000), iota = hn::Iota(di, 0);
  const auto widthV = hn::Set(di, a.width);
  const V kx = hn::Set(d, a.kx), kcx = hn::Set(d, a.cx), ky = hn::Set(d, a.ky), kcy = hn::Set(d, a.cy);
  const V sectorsF = hn::Set(d, float(g.sectors)), lastSector = hn::Set(d, float(g.sectors) - 1.0f);
  const V invThickness = hn::Set(d, 1.0f / g.thickness);
  const V minWeight = hn::Set(d, gtao::kMinWeight);
  const VU allOnes = hn::Set(du, 0xFFFFFFFFu), thirtyOne = hn::Set(du, 31u);
  for (int y = y0; y < y1; ++y) {
    const int patternRow = y % a.patternSize;
    const std::ptrdiff_t row = std::ptrdiff_t(y) * stride;
    float* out = a.out + std::ptrdiff_t(y) * a.outStride;
    const V ry = kPerspective ? hn::Add(hn::Mul(ky, hn::Set(d, float(y))), kcy) : zero;
    std::int64_t rowSamples = 0;
    for (std::ptrdiff_t x = 0; x < rowLen; x += lanes) {
      const std::ptrdiff_t c = row + x;
      const auto xi = hn::Add(hn::Iota(di, 0), hn::Set(di, std::int32_t(x)));
      const V depth = hn::LoadU(d, a.depth + c);
      const V radiusPx = hn::Min(kPerspective ? hn::Div(radiusScale, depth) : radiusScale, maxRadius);
      const auto active =
          hn::And(hn::And(hn::RebindMask(d, hn::Lt(xi, widthV)), hn::Gt(depth, zero)), hn::Ge(radiusPx, one));
      if (hn::AllFalse(d, active)) {
        hn::StoreU(one, d, out + x);
        continue;
      }
      const V nSteps = hn::IfThenElse(active, hn::Min(stepsV, hn::Floor(radiusPx)), one);
      const V lastStep = hn::Sub(nSteps, one);
      const V step = hn::IfThenElseZero(active, hn::Div(radiusPx, nSteps));
      const auto nInt = hn::IfThenElseZero(hn::RebindMask(di, active), hn::ConvertTo(di, nSteps));
      rowSamples += std::int64_t(2) * nd * hn::GetLane(hn::SumOfLanes(di, nInt));
      const int maxSteps = hn::GetLane(hn::MaxOfLanes(di, nInt));
      const V rx = kPerspective ? hn::Add(hn::Mul(kx, hn::ConvertTo(d, xi)), kcx) : zero;
      const V zu = hn::LoadU(d, a.zu + c), zv = hn::LoadU(d, a.zv + c);
      const V tux = kPerspective ? hn::Add(hn::Mul(kx, depth), hn::Mul(rx, zu)) : kx;
      const V tuy = kPerspective ? hn::Mul(ry, zu) : zero;
      const V tuz = hn::Neg(zu);
      const V tvx = kPerspective ? hn::Mul(rx, zv) : zero;
      const V tvy = kPerspective ? hn::Add(hn::Mul(ky, depth), hn::Mul(ry, zv)) : ky;
      const V tvz = hn::Neg(zv);
      const V jit = hn::LoadU(d, a.jitter + std::ptrdiff_t(patternRow) * a.tableRowLen + x);
      const V eps = hn::Min(hn::Max(hn::Add(hn::Mul(depth, epsPerDepth), epsBase), epsMin), epsMax);
      V vx = zero, vy = zero, vz = one;
      if (kPerspective) {
        const V iv = hn::Div(one, hn::Sqrt(hn::Add(hn::Add(hn::Mul(rx, rx), hn::Mul(ry, ry)), one)));
        vx = hn::Mul(hn::Sub(zero, rx), iv);
        vy = hn::Mul(hn::Sub(zero, ry), iv);
        vz = iv;
      }
      V nx = hn::Sub(hn::Mul(tuy, tvz), hn::Mul(tuz, tvy));
      V ny = hn::Sub(hn::Mul(tuz, tvx), hn::Mul(tux, tvz));
      V nz = hn::Sub(hn::Mul(tux, tvy), hn::Mul(tuy, tvx));
      const V in =
          hn::Div(one, hn::Sqrt(hn::Max(hn::Add(hn::Add(hn::Mul(nx, nx), hn::Mul(ny, ny)), hn::Mul(nz, nz)), minLen2)));
      nx = hn::Mul(nx, in);
      ny = hn::Mul(ny, in);
      nz = hn::Mul(nz, in);
      const V ndv = hn::Add(hn::Add(hn::Mul(nx, vx), hn::Mul(ny, vy)), hn::Mul(nz, vz));
      const auto flip = hn::Lt(ndv, zero);
      nx = hn::IfThenElse(flip, hn::Neg(nx), nx);
      ny = hn::IfThenElse(flip, hn::Neg(ny), ny);
      nz = hn::IfThenElse(flip, hn::Neg(nz), nz);
      const V nv = hn::IfThenElse(flip, hn::Neg(ndv), ndv);
      const float* base = a.depth + c;
      V sumV = zero, sumU = zero;
      for (int dir = 0; dir < nd; ++dir) {
        const std::ptrdiff_t t = (std::ptrdiff_t(patternRow) * nd + dir) * a.tableRowLen + x;
        const V dc = hn::LoadU(d, a.dirCos + t), ds = hn::LoadU(d, a.dirSin + t);
        const V px = hn::Mul(kx, dc), py = hn::Mul(ky, ds);
        const V dv = hn::Add(hn::Mul(px, vx), hn::Mul(py, vy));
        V ux = hn::Sub(px, hn::Mul(dv, vx)), uy = hn::Sub(py, hn::Mul(dv, vy)), uz = hn::Sub(zero, hn::Mul(dv, vz));
        const V iu = hn::Div(
            one, hn::Sqrt(hn::Max(hn::Add(hn::Add(hn::Mul(ux, ux), hn::Mul(uy, uy)), hn::Mul(uz, uz)), minLen2)));
        ux = hn::Mul(ux, iu);
        uy = hn::Mul(uy, iu);
        uz = hn::Mul(uz, iu);
        const V nu = hn::Add(hn::Add(hn::Mul(nx, ux), hn::Mul(ny, uy)), hn::Mul(nz, uz));
        const V sinG = hn::Div(nu, hn::Sqrt(hn::Max(hn::Add(hn::Mul(nu, nu), hn::Mul(nv, nv)), minLen2)));
        const V cLimPlus = hn::Sub(zero, sinG), cLimMinus = sinG;
        const V uW = SliceWeight(d, nu, nv, cLimMinus, cLimPlus);
        V baseM = zero, scale = zero;
        if (kBitmask) {
          baseM = SideMeasure<true>(d, nu, nv, cLimMinus);
          scale = hn::Div(sectorsF, hn::Max(uW, minWeight));
        }
        VU bits = hn::Zero(du);
        V cMax[2] = {cLimPlus, cLimMinus};
        for (int side = 0; side < 2; ++side) {
          const bool minus = side == 1;
          const V sdc = minus ? hn::Neg(dc) : dc, sds = minus ? hn::Neg(ds) : ds;
          const V cLim = minus ? cLimMinus : cLimPlus;
          const V threshold = hn::Add(cLim, eps);
          V cm = cLim;
          for (int k = 0; k < maxSteps; ++k) {
            const V fk = hn::Set(d, float(k));
            const V r = hn::Mul(hn::Add(hn::Min(fk, lastStep), jit), step);
            const V fox = hn::Floor(hn::Add(half, hn::Mul(r, sdc)));
            const V foy = hn::Floor(hn::Add(half, hn::Mul(r, sds)));
            VI idx;
            if (smallIndex) {
              const V fidx = hn::Add(hn::Add(hn::Mul(foy, strideF), fox), magic);
              idx = hn::Add(hn::Sub(hn::BitCast(di, fidx), magicBits), iota);
            } else {
              idx = hn::Add(hn::Add(hn::Mul(hn::ConvertTo(di, foy), strideV), hn::ConvertTo(di, fox)), iota);
            }
            const V sd = hn::GatherIndex(d, base, idx);
            const V sg = kPerspective ? sd : one;
            const V dz = hn::Sub(sd, depth);
            const V hx = hn::Add(hn::Mul(hn::Mul(kx, fox), sg), hn::Mul(rx, dz));
            const V hy = hn::Add(hn::Mul(hn::Mul(ky, foy), sg), hn::Mul(ry, dz));
            const V hz = hn::Neg(dz);
            const V h2 = hn::Add(hn::Add(hn::Mul(hx, hx), hn::Mul(hy, hy)), hn::Mul(hz, hz));
            const V lenH = hn::Sqrt(hn::Max(h2, minLen2));
            const V qx = hn::Add(hn::Mul(tux, fox), hn::Mul(tvx, foy));
            const V qy = hn::Add(hn::Mul(tuy, fox), hn::Mul(tvy, foy));
            const V qz = hn::Add(hn::Mul(tuz, fox), hn::Mul(tvz, foy));
            const V lenQ =
                hn::Sqrt(hn::Max(hn::Add(hn::Add(hn::Mul(qx, qx), hn::Mul(qy, qy)), hn::Mul(qz, qz)), minLen2));
            const V hv = hn::Add(hn::Add(hn::Mul(hx, vx), hn::Mul(hy, vy)), hn::Mul(hz, vz));
            const V qv = hn::Add(hn::Add(hn::Mul(qx, vx), hn::Mul(qy, vy)), hn::Mul(qz, vz));
            const V cf = hn::Add(hn::Div(hn::Sub(hn::Mul(hv, lenQ), hn::Mul(qv, lenH)), hn::Mul(lenH, lenQ)), cLim);
            const auto valid = hn::And(hn::And(hn::And(hn::Gt(sd, zero), hn::Gt(h2, zero)), hn::Lt(fk, nSteps)),
                                       hn::And(hn::Le(h2, radius2), hn::Gt(cf, threshold)));
            const V cFront = hn::Min(cf, one);
            if (!kBitmask) {
              cm = hn::IfThenElse(hn::And(valid, hn::Gt(cFront, cm)), cFront, cm);
              continue;
            }
            if (hn::AllFalse(d, valid)) continue;
            V wx = zero, wy = zero, wz = hn::Set(d, -1.0f);
            if (kPerspective) {
              const V sx = hn::Add(rx, hn::Mul(kx, fox)), sy = hn::Add(ry, hn::Mul(ky, foy));
              const V iw = hn::Div(one, hn::Sqrt(hn::Add(hn::Add(hn::Mul(sx, sx), hn::Mul(sy, sy)), one)));
              wx = hn::Mul(sx, iw);
              wy = hn::Mul(sy, iw);
              wz = hn::Sub(zero, iw);
            }
            const V bx = hn::Add(hn::Mul(hx, invThickness), wx);
            const V by = hn::Add(hn::Mul(hy, invThickness), wy);
            const V bz = hn::Add(hn::Mul(hz, invThickness), wz);
            const V lenB =
                hn::Sqrt(hn::Max(hn::Add(hn::Add(hn::Mul(bx, bx), hn::Mul(by, by)), hn::Mul(bz, bz)), minLen2));
            const V bv = hn::Add(hn::Add(hn::Mul(bx, vx), hn::Mul(by, vy)), hn::Mul(bz, vz));
            const V cb = hn::Add(hn::Div(hn::Sub(hn::Mul(bv, lenQ), hn::Mul(qv, lenB)), hn::Mul(lenB, lenQ)), cLim);
            const V cBack = hn::Min(hn::Max(cb, cLim), one);
            V fFront, fBack;
            if (minus) {
              fFront = hn::Sub(baseM, SideMeasure<true>(d, nu, nv, cFront));
              fBack = hn::Sub(baseM, SideMeasure<true>(d, nu, nv, cBack));
            } else {
              fFront = hn::Add(baseM, SideMeasure<false>(d, nu, nv, cFront));
              fBack = hn::Add(baseM, SideMeasure<false>(d, nu, nv, cBack));
            }
            const V lo = hn::Ceil(hn::Sub(hn::Mul(hn::Min(fFront, fBack), scale), half));
            const V hi = hn::Floor(hn::Sub(hn::Mul(hn::Max(fFront, fBack), scale), half));
            const auto any = hn::And(hn::And(valid, hn::Le(lo, hi)), hn::And(hn::Ge(hi, zero), hn::Le(lo, lastSector)));
            // Invalid lanes may hold anything: their shift counts are forced into [0, 31].
            const V kLo = hn::IfThenElseZero(any, hn::Min(hn::Max(lo, zero), lastSector));
            const V kHi = hn::IfThenElseZero(any, hn::Min(hn::Max(hi, zero), lastSector));
            const VU kLoU = hn::BitCast(du, hn::ConvertTo(di, kLo));
            const VU kHiU = hn::BitCast(du, hn::ConvertTo(di, kHi));
            const VU mask = hn::And(allOnes >> hn::Sub(thirtyOne, kHiU), allOnes << kLoU);
            bits = hn::Or(bits, hn::IfThenElseZero(hn::RebindMask(du, any), mask));
          }
          cMax[side] = cm;
        }
        V vW;
        if (kBitmask) {
          const V pop = hn::ConvertTo(d, hn::BitCast(di, hn::PopulationCount(bits)));
          vW = hn::Mul(uW, hn::Div(hn::Sub(sectorsF, pop), sectorsF));
        } else {
          vW = SliceWeight(d, nu, nv, cMax[1], cMax[0]);
        }
        sumV = hn::Add(sumV, vW);
        sumU = hn::Add(sumU, uW);
      }
      const V acc = hn::IfThenElse(hn::Gt(sumU, zero), hn::Div(sumV, sumU), one);
      const V clamped = hn::Min(hn::Max(acc, zero), one);
      hn::StoreU(hn::IfThenElse(active, clamped, one), d, out + x);
    }
    if (a.rowSteps != nullptr) a.rowSteps[y] = rowSamples;
  }
}

}  // namespace gtao_simd

void GtaoRows(const AoKernelArgs& a, const GtaoParams& g, int y0, int y1) {
  if (a.perspective) {
    if (g.bitmask) return gtao_simd::GtaoRowsT<true, true>(a, g, y0, y1);
    return gtao_simd::GtaoRowsT<true, false>(a, g, y0, y1);
  }
  if (g.bitmask) return gtao_simd::GtaoRowsT<false, true>(a, g, y0, y1);
  return gtao_simd::GtaoRowsT<false, false>(a, g, y0, y1);
}

}  // namespace HWY_NAMESPACE
}  // namespace ao::hbao_detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ao::hbao_detail {

HWY_EXPORT(GtaoRows);

void GtaoRowsSimd(const AoKernelArgs& a, const GtaoParams& g, int y0, int y1) {
  HWY_DYNAMIC_DISPATCH(GtaoRows)(a, g, y0, y1);
}

}  // namespace ao::hbao_detail
#endif  // HWY_ONCE
