// Highway 1.0.3 dynamic-dispatch kernels of the HBAO pipeline (prepare,
// tangents, AO, joint bilateral upsampling, cross-bilateral blur): one lane per
// pixel, the same operations in the same order as the scalar twins in
// hbao_scalar.cpp (declared exact: no MulAdd, no Approximate*,
// -ffp-contract=off), so every target gives bit-identical floats.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "hbao_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "ao_pixel-inl.h"
#include "hbao_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace ao::hbao_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// --- shared helpers (twins in hbao_kernels.h)
// ----------------------------------------------

// RangeWeightScalar: Schraudolph's exp as integer bit arithmetic, 0 beyond the
// cutoff.
template <class D, class V>
HWY_INLINE V RangeWeight(D d, V t) {
  const hn::RebindToUnsigned<D> du;
  const V e = hn::Sub(hn::Set(d, kRangeOne), t);
  const auto bits = hn::Sub(hn::ShiftLeft<6>(hn::BitCast(du, e)), hn::Set(du, kRangeBitsOffset));
  return hn::IfThenElseZero(hn::Le(t, hn::Set(d, kRangeCutoff)), hn::BitCast(d, bits));
}

// LnScalar, lane by lane (garbage but no trap on non-geometry lanes, which
// callers discard).
template <class D, class V>
HWY_INLINE V Ln(D d, V z) {
  const hn::RebindToUnsigned<D> du;
  const hn::RebindToSigned<D> di;
  const auto bits = hn::BitCast(du, z);
  auto e = hn::Sub(hn::BitCast(di, hn::ShiftRight<23>(bits)), hn::Set(di, 127));
  V m = hn::BitCast(d, hn::Or(hn::And(bits, hn::Set(du, 0x007FFFFFu)), hn::Set(du, 0x3F800000u)));
  const auto big = hn::Gt(m, hn::Set(d, kSqrt2));
  m = hn::IfThenElse(big, hn::Mul(m, hn::Set(d, 0.5f)), m);
  e = hn::IfThenElse(hn::RebindMask(di, big), hn::Add(e, hn::Set(di, 1)), e);
  const V one = hn::Set(d, 1.0f);
  const V u = hn::Div(hn::Sub(m, one), hn::Add(m, one));
  const V u2 = hn::Mul(u, u);
  V p = hn::Add(hn::Mul(u2, hn::Set(d, 1.0f / 9.0f)), hn::Set(d, 1.0f / 7.0f));
  p = hn::Add(hn::Mul(p, u2), hn::Set(d, 1.0f / 5.0f));
  p = hn::Add(hn::Mul(p, u2), hn::Set(d, 1.0f / 3.0f));
  p = hn::Add(hn::Mul(p, u2), one);
  return hn::Add(hn::Mul(hn::ConvertTo(d, e), hn::Set(d, kLn2)), hn::Mul(hn::Add(u, u), p));
}

// --- prepare
// ----------------------------------------------------------------------------------

template <class D, class V, class VI>
HWY_INLINE auto Geometry(D d, V z, VI id, bool haveId) {
  const hn::RebindToSigned<D> di;
  auto m = hn::And(hn::Gt(z, hn::Zero(d)), hn::Lt(z, hn::Set(d, INFINITY)));
  if (haveId) m = hn::And(m, hn::RebindMask(d, hn::Gt(id, hn::Set(di, -1))));
  return m;
}

// Guide values of `count` pixels (a multiple of Lanes(d)) at depth/id, into g.
template <class D>
HWY_INLINE void GuideSpan(D d, const PrepareArgs& a, const float* depth, const std::int32_t* id, float* g, int x0,
                          int x1) {
  const hn::RebindToSigned<D> di;
  const int n = int(hn::Lanes(d));
  const auto s = hn::Set(d, a.guideScale), sky = hn::Set(d, kGuideSky);
  for (int x = x0; x + n <= x1; x += n) {
    const auto z = hn::LoadU(d, depth + x);
    const auto ids = id != nullptr ? hn::LoadU(di, id + x) : hn::Zero(di);
    const auto hit = Geometry(d, z, ids, id != nullptr);
    hn::StoreU(hn::IfThenElse(hit, hn::Mul(s, Ln(d, z)), sky), d, g + x);
  }
}

// AO-resolution depth (and low guide) of AO columns [i0, i1) from full-res
// columns scale * i.
template <class D>
HWY_INLINE void AoDepthSpan(D d, const PrepareArgs& a, const float* depth, const std::int32_t* id, float* out,
                            float* lowG, int i0, int i1) {
  const hn::RebindToSigned<D> di;
  const int n = int(hn::Lanes(d));
  const auto s = hn::Set(d, a.guideScale), sky = hn::Set(d, kGuideSky);
  for (int i = i0; i + n <= i1; i += n) {
    hn::Vec<D> z;
    hn::Vec<decltype(di)> ids = hn::Zero(di);
    if (a.scale == 2 && n > 1) {
      hn::Vec<D> odd;
      hn::LoadInterleaved2(d, depth + 2 * i, z, odd);
      if (id != nullptr) {
        hn::Vec<decltype(di)> oddId;
        hn::LoadInterleaved2(di, id + 2 * i, ids, oddId);
      }
    } else {
      z = hn::LoadU(d, depth + a.scale * i);
      if (id != nullptr) ids = hn::LoadU(di, id + a.scale * i);
    }
    const auto hit = Geometry(d, z, ids, id != nullptr);
    if (out != nullptr) hn::StoreU(hn::IfThenElseZero(hit, z), d, out + i);
    if (lowG != nullptr) hn::StoreU(hn::IfThenElse(hit, hn::Mul(s, Ln(d, z)), sky), d, lowG + i);
  }
}

void PrepareRows(const PrepareArgs& a, int y0, int y1) {
  const hn::ScalableTag<float> d;
  const hn::CappedTag<float, 1> d1;
  const int n = int(hn::Lanes(d));
  for (int y = y0; y < y1; ++y) {
    const std::ptrdiff_t rowIn = std::ptrdiff_t(y) * a.width;
    const float* depth = a.depth + rowIn;
    const std::int32_t* id = a.id != nullptr ? a.id + rowIn : nullptr;
    if (a.guide != nullptr) {
      float* g = a.guide + std::ptrdiff_t(y) * a.guideStride;
      const int full = a.width / n * n;
      GuideSpan(d, a, depth, id, g, 0, full);
      GuideSpan(d1, a, depth, id, g, full,
                a.width);  // 1.0.3 has no StoreN: finish lane by lane
    }
    if (y % a.scale != 0 || (a.aoDepth == nullptr && a.lowGuide == nullptr)) continue;
    const std::ptrdiff_t rowAo = std::ptrdiff_t(y / a.scale) * a.aoStride;
    float* aoDepth = a.aoDepth != nullptr ? a.aoDepth + rowAo : nullptr;
    float* lowG = a.lowGuide != nullptr ? a.lowGuide + rowAo : nullptr;
    // Interleaved loads read 2 n full-res floats: stop where they would pass
    // the row's end.
    const int full = a.scale == 2 ? std::max(0, a.width / (2 * n) * n) : a.aoWidth / n * n;
    AoDepthSpan(d, a, depth, id, aoDepth, lowG, 0, full);
    AoDepthSpan(d1, a, depth, id, aoDepth, lowG, full, a.aoWidth);
  }
}

// --- tangents
// -----------------------------------------------------------------------------------

// See TangentRowsScalar: the slope of one axis from its forward (zf) and
// backward (zb) neighbour.
template <bool kPerspective, class V, class M>
HWY_INLINE V Slope(V z0, V zf, M fValid, V zb, M bValid, V k, V along, V across) {
  const V df = hn::Sub(zf, z0), db = hn::Sub(z0, zb);
  V lf, lb;
  if (kPerspective) {
    const V pf = hn::Add(hn::Mul(k, zf), hn::Mul(along, df)), qf = hn::Mul(across, df);
    const V pb = hn::Add(hn::Mul(k, zb), hn::Mul(along, db)), qb = hn::Mul(across, db);
    lf = hn::Add(hn::Add(hn::Mul(pf, pf), hn::Mul(qf, qf)), hn::Mul(df, df));
    lb = hn::Add(hn::Add(hn::Mul(pb, pb), hn::Mul(qb, qb)), hn::Mul(db, db));
  } else {
    const V k2 = hn::Mul(k, k);
    lf = hn::Add(k2, hn::Mul(df, df));
    lb = hn::Add(k2, hn::Mul(db, db));
  }
  const auto useB = hn::And(bValid, hn::Or(hn::Not(fValid), hn::Lt(lb, lf)));
  const V dsel = hn::IfThenElse(useB, db, df);
  V slope = dsel;
  if (kPerspective) slope = hn::Mul(dsel, hn::Div(z0, hn::IfThenElse(useB, zb, zf)));
  return hn::IfThenElseZero(hn::Or(fValid, bValid), slope);
}

// See NormalSlopes (hbao_scalar.cpp): the normal tangents of n lanes at AO texels (i.., j) over
// the gradient frame su, sv. G-buffer normals past the width (or every other one at half
// resolution) go through a buffer, so no read leaves the dense planes.
template <bool kPerspective, class D, class V>
HWY_INLINE void NormalSlopes(D d, const TangentArgs& a, std::ptrdiff_t i, int j, V z0, V rx, V ry, V& su, V& sv) {
  const V zero = hn::Zero(d);
  const V g = kPerspective ? z0 : hn::Set(d, 1.0f);
  const V ax = hn::Mul(hn::Set(d, a.kx), g), ay = hn::Mul(hn::Set(d, a.ky), g);
  V nx, ny, nz;
  if (a.source == kTangentGBufferNormal) {
    const int n = int(hn::Lanes(d));
    const std::ptrdiff_t row = std::ptrdiff_t(j) * a.normalScale * a.normalStride;
    if (a.normalScale == 1 && i + n <= a.width) {
      nx = hn::LoadU(d, a.nx + row + i);
      ny = hn::LoadU(d, a.ny + row + i);
      nz = hn::LoadU(d, a.nz + row + i);
    } else {
      HWY_ALIGN float buf[3 * HWY_MAX_BYTES / sizeof(float)];
      for (int l = 0; l < n; ++l) {
        const bool in = i + l < a.width;
        const std::ptrdiff_t k = row + (i + l) * a.normalScale;
        buf[l] = in ? a.nx[k] : 0.0f;
        buf[n + l] = in ? a.ny[k] : 0.0f;
        buf[2 * n + l] = in ? a.nz[k] : 0.0f;
      }
      nx = hn::Load(d, buf);
      ny = hn::Load(d, buf + n);
      nz = hn::Load(d, buf + 2 * n);
    }
  } else {
    const V ux = hn::Add(ax, hn::Mul(rx, su)), uy = hn::Mul(ry, su), uz = hn::Neg(su);
    const V vx = hn::Mul(rx, sv), vy = hn::Add(ay, hn::Mul(ry, sv)), vz = hn::Neg(sv);
    nx = hn::Sub(hn::Mul(uy, vz), hn::Mul(uz, vy));
    ny = hn::Sub(hn::Mul(uz, vx), hn::Mul(ux, vz));
    nz = hn::Sub(hn::Mul(ux, vy), hn::Mul(uy, vx));
  }
  const V nr = hn::Sub(hn::Add(hn::Mul(nx, rx), hn::Mul(ny, ry)), nz);
  const V nn = hn::Add(hn::Add(hn::Mul(nx, nx), hn::Mul(ny, ny)), hn::Mul(nz, nz));
  const V rr = hn::Add(hn::Add(hn::Mul(rx, rx), hn::Mul(ry, ry)), hn::Set(d, 1.0f));
  const auto ok = hn::And(hn::And(hn::Gt(nn, zero), hn::Le(nn, hn::Set(d, kFloatMax))),
                          hn::Gt(hn::Mul(nr, nr), hn::Mul(hn::Mul(hn::Set(d, kNormalDegenerate), nn), rr)));
  // Lanes that keep the gradient frame may divide by zero here; IfThenElse drops them.
  su = hn::IfThenElse(ok, hn::Div(hn::Neg(hn::Mul(nx, ax)), nr), su);
  sv = hn::IfThenElse(ok, hn::Div(hn::Neg(hn::Mul(ny, ay)), nr), sv);
}

template <bool kPerspective>
void TangentRowsT(const TangentArgs& a, int j0, int j1) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const int n = int(hn::Lanes(d));
  const std::ptrdiff_t stride = a.stride;
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  const auto zero = hn::Zero(d);
  const auto kx = hn::Set(d, a.kx), ky = hn::Set(d, a.ky);
  const auto widthV = hn::Set(di, a.width);
  for (int j = j0; j < j1; ++j) {
    const auto ry = kPerspective ? hn::Add(hn::Mul(ky, hn::Set(d, float(j))), hn::Set(d, a.cy)) : zero;
    const bool hasDown = j + 1 < a.height, hasUp = j >= 1;
    for (std::ptrdiff_t i = 0; i < rowLen; i += n) {
      const std::ptrdiff_t c = std::ptrdiff_t(j) * stride + i;
      const auto xi = hn::Add(hn::Iota(di, 0), hn::Set(di, std::int32_t(i)));
      const auto z0 = hn::LoadU(d, a.depth + c);
      const auto centre = hn::And(hn::RebindMask(d, hn::Lt(xi, widthV)), hn::Gt(z0, zero));
      const auto rx = kPerspective ? hn::Add(hn::Mul(kx, hn::ConvertTo(d, xi)), hn::Set(d, a.cx)) : zero;
      const auto zr = hn::LoadU(d, a.depth + c + 1), zl = hn::LoadU(d, a.depth + c - 1);
      const auto zd = hn::LoadU(d, a.depth + c + stride), zup = hn::LoadU(d, a.depth + c - stride);
      const auto rValid = hn::And(hn::RebindMask(d, hn::Lt(hn::Add(xi, hn::Set(di, 1)), widthV)), hn::Gt(zr, zero));
      const auto lValid = hn::And(hn::RebindMask(d, hn::Gt(xi, hn::Zero(di))), hn::Gt(zl, zero));
      const auto dValid = hasDown ? hn::Gt(zd, zero) : hn::FirstN(d, 0);
      const auto uValid = hasUp ? hn::Gt(zup, zero) : hn::FirstN(d, 0);
      auto su = Slope<kPerspective>(z0, zr, rValid, zl, lValid, kx, rx, ry);
      auto sv = Slope<kPerspective>(z0, zd, dValid, zup, uValid, ky, ry, rx);
      if (a.source != kTangentGradient) NormalSlopes<kPerspective>(d, a, i, int(j), z0, rx, ry, su, sv);
      hn::StoreU(hn::IfThenElseZero(centre, su), d, a.zu + c);
      hn::StoreU(hn::IfThenElseZero(centre, sv), d, a.zv + c);
    }
  }
}

void TangentRows(const TangentArgs& a, int j0, int j1) {
  if (a.perspective)
    TangentRowsT<true>(a, j0, j1);
  else
    TangentRowsT<false>(a, j0, j1);
}

// --- AO
// -------------------------------------------------------------------------------------------

// `valid` marks the lanes whose W is used (0 < h2 <= R^2); the table gather
// reads index 0 on the others, so it stays in range whatever h2 holds there
// (Inf, NaN), on any target.
template <int kFalloff, class D, class V, class M>
HWY_INLINE V Falloff(D d, const AoKernelArgs& a, V h2, M valid) {
  switch (kFalloff) {
    case kFalloffQuadratic:
      return hn::Sub(hn::Set(d, 1.0f), hn::Mul(h2, hn::Set(d, a.invRadius2)));
    case kFalloffLinear:
      return hn::Sub(hn::Set(d, 1.0f), hn::Mul(hn::Sqrt(h2), hn::Set(d, a.invRadius)));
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

// See AoRowsScalar for the equations (Bavoil, Sainz, Dimitrov 2008, eq. 3 and
// section 3.3). Instantiated per projection and falloff so the inner loop has
// no data-independent branches.
template <bool kPerspective, int kFalloff>
void AoRowsT(const AoKernelArgs& a, int y0, int y1) {
  using DF = hn::ScalableTag<float>;
  const DF d;
  using V = hn::Vec<decltype(d)>;
  const AoConsts<DF> k(d, a);
  const V one = k.one, zero = k.zero, half = k.half, minLen2 = k.minLen2;
  const V cosB = hn::Set(d, a.cosBias), sinB = hn::Set(d, a.sinBias);
  const V radius2 = hn::Set(d, a.radius2);
  const int nd = a.directions;
  ForEachAoVector<kPerspective>(d, a, k, y0, y1, [&](const AoLanes<DF>& p, std::int64_t& rowSteps) {
    const AoStepsV<DF> steps = StepRule(d, k, p);
    rowSteps += steps.total;
    const TangentFrameV<DF> tf = PixelTangents<kPerspective>(d, a, k, p);
    const V jit = PixelJitter(d, a, p);
    const V eps = PixelEpsilon(k, p.depth);
    const float* base = a.depth + p.c;
    V occlusion = zero;
    for (int dir = 0; dir < nd; ++dir) {
      const std::ptrdiff_t t = DirectionIndex(a, p, dir);
      const V dc = hn::LoadU(d, a.dirCos + t), ds = hn::LoadU(d, a.dirSin + t);
      const V tx = hn::Add(hn::Mul(tf.ux, dc), hn::Mul(tf.vx, ds));
      const V ty = hn::Add(hn::Mul(tf.uy, dc), hn::Mul(tf.vy, ds));
      const V tz = hn::Add(hn::Mul(tf.uz, dc), hn::Mul(tf.vz, ds));
      const V t2 = hn::Max(hn::Add(hn::Add(hn::Mul(tx, tx), hn::Mul(ty, ty)), hn::Mul(tz, tz)), minLen2);
      const V sinT = hn::Div(tz, hn::Sqrt(t2));
      const V cosT = hn::Sqrt(hn::Max(hn::Sub(one, hn::Mul(sinT, sinT)), zero));
      V sinH = hn::IfThenElse(hn::Ge(sinT, cosB), one, hn::Add(hn::Mul(sinT, cosB), hn::Mul(cosT, sinB)));
      sinH = hn::Min(hn::Add(sinH, eps), one);
      V wao = zero;
      for (int s = 0; s < steps.maxSteps; ++s) {
        const V fk = hn::Set(d, float(s));
        const V r = hn::Mul(hn::Add(hn::Min(fk, steps.lastStep), jit),
                            steps.stepPx);  // within the apron
        // The twin's float(int(floor(.))): Floor gives the integer as a
        // float already.
        const V fox = hn::Floor(hn::Add(half, hn::Mul(r, dc)));
        const V foy = hn::Floor(hn::Add(half, hn::Mul(r, ds)));
        const V sd = hn::GatherIndex(d, base, SampleIndex(d, k, fox, foy));
        const Vec3V<DF> h = SampleOffset<kPerspective>(k, p, fox, foy, sd);
        const V h2 = Length2(h);
        const V lenH = hn::Sqrt(hn::Max(h2, minLen2));
        const Vec3V<DF> q = TangentPoint(tf, fox, foy);
        const V lenQ = hn::Sqrt(hn::Max(Length2(q), minLen2));
        const V elevation =
            hn::Add(hn::Div(hn::Sub(hn::Mul(h.z, lenQ), hn::Mul(q.z, lenH)), hn::Mul(lenH, lenQ)), sinT);
        const auto valid = hn::And(hn::And(hn::And(hn::Gt(sd, zero), hn::Gt(h2, zero)), hn::Lt(fk, steps.nSteps)),
                                   hn::And(hn::Le(h2, radius2), hn::Gt(elevation, sinH)));
        const V w = Falloff<kFalloff>(d, a, h2, valid);
        wao = hn::IfThenElse(valid, hn::Add(wao, hn::Mul(w, hn::Sub(elevation, sinH))), wao);
        sinH = hn::IfThenElse(valid, elevation, sinH);
      }
      occlusion = hn::Add(occlusion, wao);
    }
    return hn::Sub(one, hn::Div(occlusion, hn::Set(d, float(nd))));
  });
}

void AoRows(const AoKernelArgs& a, int y0, int y1) {
  switch (a.falloff + (a.perspective ? 0 : 4)) {
    case kFalloffNone:
      return AoRowsT<true, kFalloffNone>(a, y0, y1);
    case kFalloffQuadratic:
      return AoRowsT<true, kFalloffQuadratic>(a, y0, y1);
    case kFalloffLinear:
      return AoRowsT<true, kFalloffLinear>(a, y0, y1);
    case kFalloffTable:
      return AoRowsT<true, kFalloffTable>(a, y0, y1);
    case 4 + kFalloffNone:
      return AoRowsT<false, kFalloffNone>(a, y0, y1);
    case 4 + kFalloffQuadratic:
      return AoRowsT<false, kFalloffQuadratic>(a, y0, y1);
    case 4 + kFalloffLinear:
      return AoRowsT<false, kFalloffLinear>(a, y0, y1);
    default:
      return AoRowsT<false, kFalloffTable>(a, y0, y1);
  }
}

// --- joint bilateral upsampling
// -------------------------------------------------------------------

// One output lane set of UpsampleRowsScalar: samples q00, q10, q01, q11 in that
// order. Samples whose spatial weight is 0 (kRight / kBottom false) only take
// part in the nearest-depth fallback: adding their weight 0 and 0 * (a - ref)
// changes no bit of the sums (which are never -0).
template <bool kRight, bool kBottom, class D, class V>
HWY_INLINE V Jbu(D d, V lp, const V* aq, const V* lq, const V* spatial) {
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0f);
  V sumW = zero, sumWa = zero, ref = zero, bestD = hn::Set(d, INFINITY), nearest = one;
  auto haveRef = hn::FirstN(d, 0);
  for (int q = 0; q < 4; ++q) {
    const V dd = hn::Sub(lq[q], lp);
    const V ad = hn::Abs(dd);
    const auto closer = hn::Lt(ad, bestD);
    bestD = hn::IfThenElse(closer, ad, bestD);
    nearest = hn::IfThenElse(closer, aq[q], nearest);
    const bool weighted = q == 0 || (q == 1 && kRight) || (q == 2 && kBottom) || (q == 3 && kRight && kBottom);
    if (!weighted) continue;
    const V w = hn::Mul(spatial[q], RangeWeight(d, hn::Mul(dd, dd)));
    const auto take = hn::AndNot(haveRef, hn::Gt(w, zero));
    ref = hn::IfThenElse(take, aq[q], ref);
    haveRef = hn::Or(haveRef, take);
    sumW = hn::Add(sumW, w);
    sumWa = hn::Add(sumWa, hn::Mul(w, hn::Sub(aq[q], ref)));
  }
  const V fallback = hn::Add(nearest, zero);
  const auto weightedOk = hn::And(haveRef, hn::Gt(sumW, hn::Set(d, 1e-20f)));
  const V v = hn::IfThenElse(weightedOk, hn::Add(ref, hn::Div(sumWa, sumW)), fallback);
  return hn::Min(hn::Max(v, zero), one);
}

template <bool kBottom>
void UpsampleRow(const UpsampleArgs& a, int y) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  using V = hn::Vec<decltype(d)>;
  const int n = int(hn::Lanes(d));
  const int j0 = y / 2;
  const int j1 = j0 + 1 < a.lowHeight ? j0 + 1 : a.lowHeight - 1;
  const float fy = (y & 1) ? 0.5f : 0.0f;
  const float* a0 = a.lowAo + std::ptrdiff_t(j0) * a.lowStride;
  const float* a1 = a.lowAo + std::ptrdiff_t(j1) * a.lowStride;
  const float* l0 = a.lowGuide + std::ptrdiff_t(j0) * a.lowStride;
  const float* l1 = a.lowGuide + std::ptrdiff_t(j1) * a.lowStride;
  const float* guide = a.guide + std::ptrdiff_t(y) * a.stride;
  float* out = a.out + std::ptrdiff_t(y) * a.stride;
  // Spatial weights wx * wy of the twin, as it rounds them: even columns wx =
  // (1, 0), odd (0.5, 0.5).
  const V spEven[4] = {hn::Set(d, 1.0f * (1.0f - fy)), hn::Zero(d), hn::Set(d, 1.0f * fy), hn::Zero(d)};
  const V spOdd[4] = {hn::Set(d, 0.5f * (1.0f - fy)), hn::Set(d, 0.5f * (1.0f - fy)), hn::Set(d, 0.5f * fy),
                      hn::Set(d, 0.5f * fy)};
  const V one = hn::Set(d, 1.0f), sky = hn::Set(d, kGuideSky);
  const auto widthV = hn::Set(di, a.width);
  const std::ptrdiff_t lowLen = RoundUp16(a.lowWidth);
  for (std::ptrdiff_t i = 0; i < lowLen; i += n) {
    V le, lo;
    hn::LoadInterleaved2(d, guide + 2 * i, le, lo);
    const V aq[4] = {hn::LoadU(d, a0 + i), hn::LoadU(d, a0 + i + 1), hn::LoadU(d, a1 + i), hn::LoadU(d, a1 + i + 1)};
    const V lq[4] = {hn::LoadU(d, l0 + i), hn::LoadU(d, l0 + i + 1), hn::LoadU(d, l1 + i), hn::LoadU(d, l1 + i + 1)};
    const auto xe = hn::Add(hn::Iota(di, 0), hn::Set(di, std::int32_t(i)));
    const auto xEven = hn::Add(xe, xe);
    const auto inE = hn::And(hn::RebindMask(d, hn::Lt(xEven, widthV)), hn::Lt(le, sky));
    const auto inO = hn::And(hn::RebindMask(d, hn::Lt(hn::Add(xEven, hn::Set(di, 1)), widthV)), hn::Lt(lo, sky));
    const V ve = hn::IfThenElse(inE, Jbu<false, kBottom>(d, le, aq, lq, spEven), one);
    const V vo = hn::IfThenElse(inO, Jbu<true, kBottom>(d, lo, aq, lq, spOdd), one);
    hn::StoreInterleaved2(ve, vo, d, out + 2 * i);
  }
}

void UpsampleRows(const UpsampleArgs& a, int y0, int y1) {
  for (int y = y0; y < y1; ++y) {
    if (y & 1)
      UpsampleRow<true>(a, y);
    else
      UpsampleRow<false>(a, y);
  }
}

// --- cross-bilateral blur
// ----------------------------------------------------------------------- Each
// pair (p, p + o) has one weight spatial(o) range(L_p, L_{p+o}) (symmetric: the
// square of L_q - L_p and of L_p - L_q is the same float), computed once into
// `scratch` and read by both pixels; the sums then run in the twin's order o =
// -r..-1, 1..r.

template <class D, class V>
HWY_INLINE V PairWeight(D d, V lNear, V lFar, V spatial) {
  const V dd = hn::Sub(lFar, lNear);
  return hn::Mul(spatial, RangeWeight(d, hn::Mul(dd, dd)));
}

// kR > 0: the radius as a constant (the seed's 7), so the tap loops unroll; 0:
// a.radius.
template <int kR>
void BlurXRowsT(const BlurKernelArgs& a, int y0, int y1, float* scratch) {
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int n = int(hn::Lanes(d));
  const int r = kR > 0 ? kR : a.radius;
  const std::ptrdiff_t rPad = (r + n - 1) / n * n;
  const std::ptrdiff_t span = rPad + kBlurBlock;  // floats per offset in scratch
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), sky = hn::Set(d, kGuideSky);
  for (int y = y0; y < y1; ++y) {
    const float* g = a.guide + std::ptrdiff_t(y) * a.stride;
    const float* s = a.src + std::ptrdiff_t(y) * a.stride;
    float* dst = a.dst + std::ptrdiff_t(y) * a.stride;
    for (std::ptrdiff_t xb = 0; xb < rowLen; xb += kBlurBlock) {
      const std::ptrdiff_t xe = std::min<std::ptrdiff_t>(xb + kBlurBlock, rowLen);
      const std::ptrdiff_t base = xb - rPad;
      for (int o = 1; o <= r; ++o) {  // R_o[x] = weight of the pair (x, x + o)
        float* w = scratch + std::ptrdiff_t(o - 1) * span;
        const V sp = hn::Set(d, a.spatial[o]);
        for (std::ptrdiff_t x = base; x < xe; x += n)
          hn::StoreU(PairWeight(d, hn::LoadU(d, g + x), hn::LoadU(d, g + x + o), sp), d, w + (x - base));
      }
      for (std::ptrdiff_t x = xb; x < xe; x += n) {
        const V a0 = hn::LoadU(d, s + x);
        V sumW = one, sumWa = zero;
        for (int o = r; o >= 1; --o) {
          const V w = hn::LoadU(d, scratch + std::ptrdiff_t(o - 1) * span + (x - o - base));
          sumW = hn::Add(sumW, w);
          sumWa = hn::Add(sumWa, hn::Mul(w, hn::Sub(hn::LoadU(d, s + x - o), a0)));
        }
        for (int o = 1; o <= r; ++o) {
          const V w = hn::LoadU(d, scratch + std::ptrdiff_t(o - 1) * span + (x - base));
          sumW = hn::Add(sumW, w);
          sumWa = hn::Add(sumWa, hn::Mul(w, hn::Sub(hn::LoadU(d, s + x + o), a0)));
        }
        const V v = hn::Add(a0, hn::Div(sumWa, sumW));
        hn::StoreU(hn::IfThenElse(hn::Lt(hn::LoadU(d, g + x), sky), v, one), d, dst + x);
      }
    }
  }
}

template <int kR>
void BlurYBlockT(const BlurKernelArgs& a, int y0, int y1, int x0, int x1, float* scratch) {
  const hn::ScalableTag<float> d;
  using V = hn::Vec<decltype(d)>;
  const int n = int(hn::Lanes(d));
  const int r = kR > 0 ? kR : a.radius, slots = r + 1;
  const std::ptrdiff_t stride = a.stride;
  const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), sky = hn::Set(d, kGuideSky);
  // Ring of r + 1 rows of pair weights: slot(y) holds R_o(x, y) = weight of
  // ((x, y), (x, y + o)).
  auto ring = [&](int yy, int o) {
    const int slot = ((yy % slots) + slots) % slots;
    return scratch + (std::ptrdiff_t(slot) * r + (o - 1)) * kBlurStrip;  // indexed by x - x0
  };
  const float* back[64];  // per row: R_o(., y - o) and R_o(., y), o = 1..r (r <=
                          // 64, hbao.h)
  const float* fwd[64];
  for (int yy = y0 - r; yy < y1; ++yy) {
    const float* g = a.guide + std::ptrdiff_t(yy) * stride;
    for (int o = 1; o <= r; ++o) {
      float* w = ring(yy, o);
      const V sp = hn::Set(d, a.spatial[o]);
      const float* gFar = g + std::ptrdiff_t(o) * stride;
      for (int x = x0; x < x1; x += n)
        hn::StoreU(PairWeight(d, hn::LoadU(d, g + x), hn::LoadU(d, gFar + x), sp), d, w + (x - x0));
    }
    if (yy < y0) continue;  // warm-up rows only feed the pairs that reach into the block
    for (int o = 1; o <= r; ++o) {
      back[o - 1] = ring(yy - o, o);
      fwd[o - 1] = ring(yy, o);
    }
    const float* s = a.src + std::ptrdiff_t(yy) * stride;
    float* out = a.out + std::ptrdiff_t(yy) * a.width;
    for (int x = x0; x < x1; x += n) {
      const V a0 = hn::LoadU(d, s + x);
      V sumW = one, sumWa = zero;
      for (int o = r; o >= 1; --o) {
        const V w = hn::LoadU(d, back[o - 1] + (x - x0));
        sumW = hn::Add(sumW, w);
        sumWa = hn::Add(sumWa, hn::Mul(w, hn::Sub(hn::LoadU(d, s - std::ptrdiff_t(o) * stride + x), a0)));
      }
      for (int o = 1; o <= r; ++o) {
        const V w = hn::LoadU(d, fwd[o - 1] + (x - x0));
        sumW = hn::Add(sumW, w);
        sumWa = hn::Add(sumWa, hn::Mul(w, hn::Sub(hn::LoadU(d, s + std::ptrdiff_t(o) * stride + x), a0)));
      }
      const V v = hn::Min(hn::Max(hn::Add(a0, hn::Div(sumWa, sumW)), zero), one);
      const V result = hn::IfThenElse(hn::Lt(hn::LoadU(d, g + x), sky), v, one);
      if (x + n <= a.width) {
        hn::StoreU(result, d, out + x);
      } else if (x < a.width) {  // the dense row ends inside this vector: no
                                 // StoreN in 1.0.3
        float tmp[16];           // at most 16 lanes (AVX-512)
        hn::StoreU(result, d, tmp);
        std::memcpy(out + x, tmp, sizeof(float) * std::size_t(a.width - x));
      }
    }
  }
}

void BlurXRows(const BlurKernelArgs& a, int y0, int y1, float* scratch) {
  if (a.radius == 7)
    BlurXRowsT<7>(a, y0, y1, scratch);
  else
    BlurXRowsT<0>(a, y0, y1, scratch);
}
void BlurYBlock(const BlurKernelArgs& a, int y0, int y1, int x0, int x1, float* scratch) {
  if (a.radius == 7)
    BlurYBlockT<7>(a, y0, y1, x0, x1, scratch);
  else
    BlurYBlockT<0>(a, y0, y1, x0, x1, scratch);
}

const char* TargetName() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace ao::hbao_detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace ao::hbao_detail {

HWY_EXPORT(PrepareRows);
HWY_EXPORT(TangentRows);
HWY_EXPORT(AoRows);
HWY_EXPORT(UpsampleRows);
HWY_EXPORT(BlurXRows);
HWY_EXPORT(BlurYBlock);
HWY_EXPORT(TargetName);

void PrepareRowsSimd(const PrepareArgs& a, int y0, int y1) { HWY_DYNAMIC_DISPATCH(PrepareRows)(a, y0, y1); }
void TangentRowsSimd(const TangentArgs& a, int j0, int j1) { HWY_DYNAMIC_DISPATCH(TangentRows)(a, j0, j1); }
void AoRowsSimd(const AoKernelArgs& a, int y0, int y1) { HWY_DYNAMIC_DISPATCH(AoRows)(a, y0, y1); }
void UpsampleRowsSimd(const UpsampleArgs& a, int y0, int y1) { HWY_DYNAMIC_DISPATCH(UpsampleRows)(a, y0, y1); }
void BlurXRowsSimd(const BlurKernelArgs& a, int y0, int y1, float* scratch) {
  HWY_DYNAMIC_DISPATCH(BlurXRows)(a, y0, y1, scratch);
}
void BlurYBlockSimd(const BlurKernelArgs& a, int y0, int y1, int x0, int x1, float* scratch) {
  HWY_DYNAMIC_DISPATCH(BlurYBlock)(a, y0, y1, x0, x1, scratch);
}
const char* SimdTargetName() { return HWY_DYNAMIC_DISPATCH(TargetName)(); }

// 16 lanes at most (AVX-512), whatever the target.
std::size_t BlurXScratchFloats(const BlurKernelArgs& a) {
  return std::size_t(a.radius) * std::size_t((a.radius + 15) / 16 * 16 + kBlurBlock);
}
std::size_t BlurYScratchFloats(const BlurKernelArgs& a) {
  return std::size_t(a.radius + 1) * std::size_t(a.radius) * kBlurStrip;
}

}  // namespace ao::hbao_detail
#endif  // HWY_ONCE
