// Highway 1.0.3 dynamic-dispatch HBAO and blur kernels: one lane per pixel of a row, the same
// operations in the same order as the scalar twins in hbao_scalar.cpp (declared exact: no MulAdd,
// no Approximate*, -ffp-contract=off), so every target gives bit-identical floats.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "hbao_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class D, class V>
HWY_INLINE V ExpNeg(D d, V x) {
  const hn::RebindToSigned<D> di;
  const V xc = hn::Max(x, hn::Set(d, kExpMinArg));
  const V y = hn::Mul(xc, hn::Set(d, kLog2e));
  const V n = hn::Floor(y);
  const V f = hn::Sub(y, n);
  V p = hn::Set(d, kExp2C5);
  p = hn::Add(hn::Mul(p, f), hn::Set(d, kExp2C4));
  p = hn::Add(hn::Mul(p, f), hn::Set(d, kExp2C3));
  p = hn::Add(hn::Mul(p, f), hn::Set(d, kExp2C2));
  p = hn::Add(hn::Mul(p, f), hn::Set(d, kExp2C1));
  p = hn::Add(hn::Mul(p, f), hn::Set(d, 1.0f));
  const auto bits = hn::ShiftLeft<23>(hn::Add(hn::ConvertTo(di, n), hn::Set(di, 127)));
  return hn::Mul(p, hn::BitCast(d, bits));
}

// `valid` marks the lanes whose W is used (0 < h2 <= R^2); the table gather reads index 0 on the
// others, so it stays in range whatever h2 holds there (Inf, NaN), on any target.
template <int kFalloff, class D, class V, class M>
HWY_INLINE V Falloff(D d, const AoKernelArgs& a, V h2, M valid) {
  switch (kFalloff) {
    case kFalloffQuadratic: return hn::Sub(hn::Set(d, 1.0f), hn::Mul(h2, hn::Set(d, a.invRadius2)));
    case kFalloffLinear: return hn::Sub(hn::Set(d, 1.0f), hn::Mul(hn::Sqrt(h2), hn::Set(d, a.invRadius)));
    case kFalloffTable: {
      const hn::RebindToSigned<D> di;
      const V s = hn::Min(hn::Mul(hn::Sqrt(h2), hn::Set(d, a.invRadius)), hn::Set(d, 1.0f));
      const V fi = hn::Mul(s, hn::Set(d, float(a.falloffTableSize - 1)));
      const V i0 = hn::Min(hn::Floor(fi), hn::Set(d, float(a.falloffTableSize - 2)));
      const V frac = hn::Sub(fi, i0);
      const auto i = hn::IfThenElseZero(hn::RebindMask(di, valid), hn::ConvertTo(di, i0));
      const V w0 = hn::GatherIndex(d, a.falloffTable, i);
      const V w1 = hn::GatherIndex(d, a.falloffTable + 1, i);
      return hn::Add(w0, hn::Mul(hn::Sub(w1, w0), frac));
    }
    default:
      (void)valid;
      return hn::Set(d, 1.0f);
  }
}

// See AoRowsScalar for the equations (Bavoil, Sainz, Dimitrov 2008, eq. 3 and section 3.3).
// Instantiated per projection and falloff so the inner loop has no data-independent branches.
template <bool kPerspective, int kFalloff>
void AoRowsT(const AoKernelArgs& a, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  using V = hn::Vec<decltype(d)>;
  const int lanes = int(hn::Lanes(d));
  const std::ptrdiff_t stride = a.stride;
  const int nd = a.directions;
  const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), half = hn::Set(d, 0.5f);
  const V cosB = hn::Set(d, a.cosBias), sinB = hn::Set(d, a.sinBias);
  const V epsBase = hn::Set(d, a.sinEpsilonBase), epsPerDepth = hn::Set(d, a.sinEpsilonPerDepth);
  const V epsMin = hn::Set(d, kSinEpsilonMin), epsMax = hn::Set(d, kSinEpsilonMax);
  const V minLen2 = hn::Set(d, kMinLength2);
  const V radius2 = hn::Set(d, a.radius2);
  const auto strideV = hn::Set(di, std::int32_t(stride));
  const V kx = hn::Set(d, a.kx), kcx = hn::Set(d, a.cx), ky = hn::Set(d, a.ky), kcy = hn::Set(d, a.cy);
  for (int y = y0; y < y1; ++y) {
    const int patternRow = y % a.patternSize;
    const std::ptrdiff_t row = std::ptrdiff_t(y) * stride;
    const auto yi = hn::Set(di, y);
    for (int x = 0; x < a.width; x += lanes) {
      const std::ptrdiff_t c = row + x;
      const V step = hn::LoadU(d, a.stepPx + c);
      const auto active = hn::Gt(step, zero);
      if (hn::AllFalse(d, active)) {
        hn::StoreU(one, d, a.out + c);
        continue;
      }
      const auto xi = hn::Add(hn::Iota(di, 0), hn::Set(di, x));
      const V depth = hn::LoadU(d, a.depth + c);
      const V rx = kPerspective ? hn::Add(hn::Mul(kx, hn::ConvertTo(d, xi)), kcx) : zero;
      const V ry = kPerspective ? hn::Add(hn::Mul(ky, hn::ConvertTo(d, yi)), kcy) : zero;
      const V tux = hn::LoadU(d, a.tux + c), tuy = hn::LoadU(d, a.tuy + c), tuz = hn::LoadU(d, a.tuz + c);
      const V tvx = hn::LoadU(d, a.tvx + c), tvy = hn::LoadU(d, a.tvy + c), tvz = hn::LoadU(d, a.tvz + c);
      const V jit = hn::LoadU(d, a.jitter + std::ptrdiff_t(patternRow) * a.tableRowLen + x);
      const V eps = hn::Min(hn::Max(hn::Add(hn::Mul(depth, epsPerDepth), epsBase), epsMin), epsMax);
      const float* base = a.depth + c;
      V occlusion = zero;
      for (int dir = 0; dir < nd; ++dir) {
        const std::ptrdiff_t t = (std::ptrdiff_t(patternRow) * nd + dir) * a.tableRowLen + x;
        const V dc = hn::LoadU(d, a.dirCos + t), ds = hn::LoadU(d, a.dirSin + t);
        const V tx = hn::Add(hn::Mul(tux, dc), hn::Mul(tvx, ds));
        const V ty = hn::Add(hn::Mul(tuy, dc), hn::Mul(tvy, ds));
        const V tz = hn::Add(hn::Mul(tuz, dc), hn::Mul(tvz, ds));
        const V t2 = hn::Max(hn::Add(hn::Add(hn::Mul(tx, tx), hn::Mul(ty, ty)), hn::Mul(tz, tz)), minLen2);
        const V sinT = hn::Div(tz, hn::Sqrt(t2));
        const V cosT = hn::Sqrt(hn::Max(hn::Sub(one, hn::Mul(sinT, sinT)), zero));
        V sinH = hn::IfThenElse(hn::Ge(sinT, cosB), one, hn::Add(hn::Mul(sinT, cosB), hn::Mul(cosT, sinB)));
        sinH = hn::Min(hn::Add(sinH, eps), one);
        V wao = zero;
        for (int k = 0; k < a.steps; ++k) {
          const V r = hn::Mul(hn::Add(hn::Set(d, float(k)), jit), step);
          const auto ox = hn::ConvertTo(di, hn::Floor(hn::Add(half, hn::Mul(r, dc))));
          const auto oy = hn::ConvertTo(di, hn::Floor(hn::Add(half, hn::Mul(r, ds))));
          const auto idx = hn::Add(hn::Add(hn::Mul(oy, strideV), ox), hn::Iota(di, 0));
          const V sd = hn::GatherIndex(d, base, idx);
          const V sg = kPerspective ? sd : one;
          const V fox = hn::ConvertTo(d, ox), foy = hn::ConvertTo(d, oy);
          const V dz = hn::Sub(sd, depth);
          const V hx = hn::Add(hn::Mul(hn::Mul(kx, fox), sg), hn::Mul(rx, dz));
          const V hy = hn::Add(hn::Mul(hn::Mul(ky, foy), sg), hn::Mul(ry, dz));
          const V hz = hn::Neg(dz);
          const V h2 = hn::Add(hn::Add(hn::Mul(hx, hx), hn::Mul(hy, hy)), hn::Mul(hz, hz));
          const V lenH = hn::Sqrt(hn::Max(h2, minLen2));
          const V qx = hn::Add(hn::Mul(tux, fox), hn::Mul(tvx, foy));
          const V qy = hn::Add(hn::Mul(tuy, fox), hn::Mul(tvy, foy));
          const V qz = hn::Add(hn::Mul(tuz, fox), hn::Mul(tvz, foy));
          const V lenQ = hn::Sqrt(hn::Max(hn::Add(hn::Add(hn::Mul(qx, qx), hn::Mul(qy, qy)), hn::Mul(qz, qz)), minLen2));
          const V elevation =
              hn::Add(hn::Div(hn::Sub(hn::Mul(hz, lenQ), hn::Mul(qz, lenH)), hn::Mul(lenH, lenQ)), sinT);
          const auto valid = hn::And(hn::And(hn::Gt(sd, zero), hn::Gt(h2, zero)),
                                     hn::And(hn::Le(h2, radius2), hn::Gt(elevation, sinH)));
          const V w = Falloff<kFalloff>(d, a, h2, valid);
          wao = hn::IfThenElse(valid, hn::Add(wao, hn::Mul(w, hn::Sub(elevation, sinH))), wao);
          sinH = hn::IfThenElse(valid, elevation, sinH);
        }
        occlusion = hn::Add(occlusion, wao);
      }
      const V acc = hn::Sub(one, hn::Div(occlusion, hn::Set(d, float(nd))));
      const V clamped = hn::Min(hn::Max(acc, zero), one);
      hn::StoreU(hn::IfThenElse(active, clamped, one), d, a.out + c);
    }
  }
}

void AoRows(const AoKernelArgs& a, int y0, int y1) {
  switch (a.falloff + (a.perspective ? 0 : 4)) {
    case kFalloffNone: return AoRowsT<true, kFalloffNone>(a, y0, y1);
    case kFalloffQuadratic: return AoRowsT<true, kFalloffQuadratic>(a, y0, y1);
    case kFalloffLinear: return AoRowsT<true, kFalloffLinear>(a, y0, y1);
    case kFalloffTable: return AoRowsT<true, kFalloffTable>(a, y0, y1);
    case 4 + kFalloffNone: return AoRowsT<false, kFalloffNone>(a, y0, y1);
    case 4 + kFalloffQuadratic: return AoRowsT<false, kFalloffQuadratic>(a, y0, y1);
    case 4 + kFalloffLinear: return AoRowsT<false, kFalloffLinear>(a, y0, y1);
    default: return AoRowsT<false, kFalloffTable>(a, y0, y1);
  }
}

// See BlurRowsScalar (cross-bilateral blur, one axis).
void BlurRows(const BlurKernelArgs& a, int y0, int y1) {
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int lanes = int(hn::Lanes(d));
  const std::ptrdiff_t stride = a.stride;
  const std::ptrdiff_t step = a.vertical ? stride : 1;
  const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), k = hn::Set(d, a.sharpness);
  const V cutoff = hn::Set(d, kWeightCutoffArg);
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < a.width; x += lanes) {
      const std::ptrdiff_t c = std::ptrdiff_t(y) * stride + x;
      const V a0 = hn::LoadU(d, a.src + c);
      const V z0raw = hn::LoadU(d, a.depth + c);
      const auto centre = hn::Gt(z0raw, zero);
      const V z0 = hn::IfThenElse(centre, z0raw, one);  // keeps sky lanes finite; discarded below
      const V kz = hn::Mul(k, hn::Div(one, z0));
      V sumW = one, sumWa = zero;
      for (int o = -a.radius; o <= a.radius; ++o) {
        if (o == 0) continue;
        const std::ptrdiff_t s = c + std::ptrdiff_t(o) * step;
        const V z = hn::LoadU(d, a.depth + s);
        const V dd = hn::Mul(hn::Sub(z, z0), kz);
        const V e = hn::Neg(hn::Add(hn::Set(d, a.spatial[o < 0 ? -o : o]), hn::Mul(dd, dd)));
        const V w = hn::IfThenElseZero(hn::And(hn::Gt(z, zero), hn::Ge(e, cutoff)), ExpNeg(d, e));
        sumW = hn::Add(sumW, w);
        sumWa = hn::Add(sumWa, hn::Mul(w, hn::Sub(hn::LoadU(d, a.src + s), a0)));
      }
      const V out = hn::Add(a0, hn::Div(sumWa, sumW));
      hn::StoreU(hn::IfThenElse(centre, out, one), d, a.dst + c);  // sky is open (hbao.h)
    }
  }
}

const char* TargetName() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace ao::hbao_detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ao::hbao_detail {

HWY_EXPORT(AoRows);
HWY_EXPORT(BlurRows);
HWY_EXPORT(TargetName);

void AoRowsSimd(const AoKernelArgs& a, int y0, int y1) { HWY_DYNAMIC_DISPATCH(AoRows)(a, y0, y1); }
void BlurRowsSimd(const BlurKernelArgs& a, int y0, int y1) { HWY_DYNAMIC_DISPATCH(BlurRows)(a, y0, y1); }
const char* SimdTargetName() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }

}  // namespace ao::hbao_detail
#endif  // HWY_ONCE
