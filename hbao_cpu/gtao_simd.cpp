// Highway 1.0.3 dynamic-dispatch kernels of GTAO and its visibility-bitmask
// variant (hbao_kernels.h, GtaoParams): one lane per pixel, the same operations
// in the same order as the scalar twin in gtao_scalar.cpp (declared exact: no
// MulAdd, no Approximate*, -ffp-contract=off), so every target gives
// bit-identical floats. The equations are stated once, above GtaoRowsScalar.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "gtao_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <cmath>
#include <cstdint>

#include "ao_pixel-inl.h"
#include "gtao_math.h"
#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

namespace gtao_simd {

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
  using DF = hn::ScalableTag<float>;
  const DF d;
  const hn::RebindToSigned<decltype(d)> di;
  const hn::RebindToUnsigned<decltype(d)> du;
  using V = hn::Vec<decltype(d)>;
  using VU = hn::Vec<decltype(du)>;
  const AoConsts<DF> k(d, a);
  const V one = k.one, zero = k.zero, half = k.half, minLen2 = k.minLen2, kx = k.kx, ky = k.ky;
  const int nd = a.directions;
  const V radius2 = hn::Set(d, a.radius2);
  const V sectorsF = hn::Set(d, float(g.sectors)), lastSector = hn::Set(d, float(g.sectors) - 1.0f);
  const V invThickness = hn::Set(d, 1.0f / g.thickness);
  const V minWeight = hn::Set(d, gtao::kMinWeight);
  const VU allOnes = hn::Set(du, 0xFFFFFFFFu), thirtyOne = hn::Set(du, 31u);
  ForEachAoVector<kPerspective>(d, a, k, y0, y1, [&](const AoLanes<DF>& p, std::int64_t& rowSamples) {
    const V rx = p.rx, ry = p.ry;
    const AoStepsV<DF> steps = StepRule(d, k, p);
    rowSamples += std::int64_t(2) * nd * steps.total;
    const TangentFrameV<DF> tf = PixelTangents<kPerspective>(d, a, k, p);
    const V tux = tf.ux, tuy = tf.uy, tuz = tf.uz, tvx = tf.vx, tvy = tf.vy, tvz = tf.vz;
    const V jit = PixelJitter(d, a, p);
    const V eps = PixelEpsilon(k, p.depth);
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
    const float* base = a.depth + p.c;
    V sumV = zero, sumU = zero;
    for (int dir = 0; dir < nd; ++dir) {
      const std::ptrdiff_t t = DirectionIndex(a, p, dir);
      const V dc = hn::LoadU(d, a.dirCos + t), ds = hn::LoadU(d, a.dirSin + t);
      const V px = hn::Mul(kx, dc), py = hn::Mul(ky, ds);
      const V dv = hn::Add(hn::Mul(px, vx), hn::Mul(py, vy));
      V ux = hn::Sub(px, hn::Mul(dv, vx)), uy = hn::Sub(py, hn::Mul(dv, vy)), uz = hn::Sub(zero, hn::Mul(dv, vz));
      const V iu =
          hn::Div(one, hn::Sqrt(hn::Max(hn::Add(hn::Add(hn::Mul(ux, ux), hn::Mul(uy, uy)), hn::Mul(uz, uz)), minLen2)));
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
        for (int st = 0; st < steps.maxSteps; ++st) {
          const V fk = hn::Set(d, float(st));
          const V r = hn::Mul(hn::Add(hn::Min(fk, steps.lastStep), jit), steps.stepPx);
          const V fox = hn::Floor(hn::Add(half, hn::Mul(r, sdc)));
          const V foy = hn::Floor(hn::Add(half, hn::Mul(r, sds)));
          const V sd = hn::GatherIndex(d, base, SampleIndex(d, k, fox, foy));
          const Vec3V<DF> h = SampleOffset<kPerspective>(k, p, fox, foy, sd);
          const V hx = h.x, hy = h.y, hz = h.z;
          const V h2 = Length2(h);
          const V lenH = hn::Sqrt(hn::Max(h2, minLen2));
          const Vec3V<DF> q = TangentPoint(tf, fox, foy);
          const V qx = q.x, qy = q.y, qz = q.z;
          const V lenQ = hn::Sqrt(hn::Max(Length2(q), minLen2));
          const V hv = hn::Add(hn::Add(hn::Mul(hx, vx), hn::Mul(hy, vy)), hn::Mul(hz, vz));
          const V qv = hn::Add(hn::Add(hn::Mul(qx, vx), hn::Mul(qy, vy)), hn::Mul(qz, vz));
          const V cf = hn::Add(hn::Div(hn::Sub(hn::Mul(hv, lenQ), hn::Mul(qv, lenH)), hn::Mul(lenH, lenQ)), cLim);
          const auto valid = hn::And(hn::And(hn::And(hn::Gt(sd, zero), hn::Gt(h2, zero)), hn::Lt(fk, steps.nSteps)),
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
          // Invalid lanes may hold anything: their shift counts are forced
          // into [0, 31].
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
    return hn::IfThenElse(hn::Gt(sumU, zero), hn::Div(sumV, sumU), one);
  });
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
