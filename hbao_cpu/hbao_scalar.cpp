// Scalar twins of the HBAO kernels: the plain C++ statement of each algorithm,
// in the same operation order as hbao_simd.cpp so both give bit-identical
// floats (built with -ffp-contract=off).
#include <cmath>
#include <cstdint>
#include <cstring>

#include "ao_pixel.h"
#include "hbao_kernels.h"

namespace ao::hbao_detail {

namespace {

bool IsGeometry(float z, const std::int32_t* id, std::ptrdiff_t k) {
  return z > 0.0f && z < INFINITY && (id == nullptr || id[k] >= 0);
}

float Falloff(const AoKernelArgs& a, float h2) {
  switch (a.falloff) {
    case kFalloffQuadratic:
      return 1.0f - h2 * a.invRadius2;  // NVIDIA's HBAO shader: 1 - s^2
    case kFalloffLinear:
      return 1.0f - std::sqrt(h2) * a.invRadius;
    case kFalloffTable: {
      // Piecewise-linear table of 1 - s^p (no pow in the kernels, so SIMD ==
      // scalar). Only called for valid samples (0 < h2 <= R^2), so i is in [0, n
      // - 2]; the SIMD kernel gathers index 0 on its invalid lanes instead, and
      // discards them.
      const float s = MinF(std::sqrt(h2) * a.invRadius, 1.0f);
      const float fi = s * float(a.falloffTableSize - 1);
      const float i0 = MinF(std::floor(fi), float(a.falloffTableSize - 2));
      const float frac = fi - i0;
      const int i = static_cast<int>(i0);
      const float w0 = a.falloffTable[i];
      const float w1 = a.falloffTable[i + 1];
      return w0 + (w1 - w0) * frac;
    }
    default:
      return 1.0f;
  }
}

}  // namespace

void PrepareRowsScalar(const PrepareArgs& a, int y0, int y1) {
  const float s = a.guideScale;
  for (int y = y0; y < y1; ++y) {
    const std::ptrdiff_t rowIn = std::ptrdiff_t(y) * a.width;
    const float* depth = a.depth + rowIn;
    const std::int32_t* id = a.id != nullptr ? a.id + rowIn : nullptr;
    if (a.guide != nullptr) {
      float* g = a.guide + std::ptrdiff_t(y) * a.guideStride;
      for (int x = 0; x < a.width; ++x) g[x] = IsGeometry(depth[x], id, x) ? s * LnScalar(depth[x]) : kGuideSky;
    }
    if (y % a.scale != 0 || (a.aoDepth == nullptr && a.lowGuide == nullptr)) continue;
    const std::ptrdiff_t rowAo = std::ptrdiff_t(y / a.scale) * a.aoStride;
    for (int i = 0; i < a.aoWidth; ++i) {
      const int x = i * a.scale;
      const bool hit = IsGeometry(depth[x], id, x);
      if (a.aoDepth != nullptr) a.aoDepth[rowAo + i] = hit ? depth[x] : 0.0f;
      if (a.lowGuide != nullptr) a.lowGuide[rowAo + i] = hit ? s * LnScalar(depth[x]) : kGuideSky;
    }
  }
}

namespace {

// TangentArgs' normal tangents at AO texel (i, j), over the gradient frame in zu, zv.
void NormalSlopes(const TangentArgs& a, std::ptrdiff_t i, int j, float z0, float rx, float ry, float& zu, float& zv) {
  const float g = a.perspective ? z0 : 1.0f;
  const float ax = a.kx * g, ay = a.ky * g;
  float nx, ny, nz;
  if (a.source == kTangentGBufferNormal) {
    const std::ptrdiff_t k = std::ptrdiff_t(j) * a.normalScale * a.normalStride + i * a.normalScale;
    nx = a.nx[k];
    ny = a.ny[k];
    nz = a.nz[k];
  } else {
    // u = a_u + r zu, v = a_v + r zv; n = u x v.
    const float ux = ax + rx * zu, uy = ry * zu, uz = -zu;
    const float vx = rx * zv, vy = ay + ry * zv, vz = -zv;
    nx = uy * vz - uz * vy;
    ny = uz * vx - ux * vz;
    nz = ux * vy - uy * vx;
  }
  const float nr = (nx * rx + ny * ry) - nz;
  const float nn = (nx * nx + ny * ny) + nz * nz;
  const float rr = (rx * rx + ry * ry) + 1.0f;
  if (nn > 0.0f && nn <= kFloatMax && nr * nr > (kNormalDegenerate * nn) * rr) {
    zu = -(nx * ax) / nr;
    zv = -(ny * ay) / nr;
  }
}

}  // namespace

void TangentRowsScalar(const TangentArgs& a, int j0, int j1) {
  const std::ptrdiff_t stride = a.stride;
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  for (int j = j0; j < j1; ++j) {
    for (std::ptrdiff_t i = 0; i < rowLen; ++i) {
      const std::ptrdiff_t c = std::ptrdiff_t(j) * stride + i;
      const float z0 = a.depth[c];
      if (!(i < a.width && z0 > 0.0f)) {
        a.zu[c] = 0.0f;
        a.zv[c] = 0.0f;
        continue;
      }
      const float rx = a.perspective ? a.kx * float(i) + a.cx : 0.0f;
      const float ry = a.perspective ? a.ky * float(j) + a.cy : 0.0f;
      // One axis: forward neighbour zf, backward zb; |D|^2 of each one-sided
      // difference; the backward one wins only when strictly shorter (as the
      // original's forward-first order).
      auto slope = [&](float zf, bool fValid, float zb, bool bValid, bool horizontal) {
        const float df = zf - z0, db = z0 - zb;
        float lf, lb;
        if (a.perspective) {
          const float k = horizontal ? a.kx : a.ky;
          const float pf = k * zf + (horizontal ? rx : ry) * df, qf = (horizontal ? ry : rx) * df;
          const float pb = k * zb + (horizontal ? rx : ry) * db, qb = (horizontal ? ry : rx) * db;
          lf = (pf * pf + qf * qf) + df * df;
          lb = (pb * pb + qb * qb) + db * db;
        } else {
          const float k = horizontal ? a.kx : a.ky;
          lf = k * k + df * df;
          lb = k * k + db * db;
        }
        if (!fValid && !bValid) return 0.0f;
        const bool useB = bValid && (!fValid || lb < lf);
        const float d = useB ? db : df;
        const float zn = useB ? zb : zf;
        return a.perspective ? d * (z0 / zn) : d;
      };
      const float zr = a.depth[c + 1], zl = a.depth[c - 1];
      const float zd = a.depth[c + stride], zup = a.depth[c - stride];
      float zu = slope(zr, i + 1 < a.width && zr > 0.0f, zl, i >= 1 && zl > 0.0f, true);
      float zv = slope(zd, j + 1 < a.height && zd > 0.0f, zup, j >= 1 && zup > 0.0f, false);
      if (a.source != kTangentGradient) NormalSlopes(a, i, j, z0, rx, ry, zu, zv);
      a.zu[c] = zu;
      a.zv[c] = zv;
    }
  }
}

// Bavoil, Sainz, Dimitrov 2008 (ShaderX7 "Image-Space Horizon-Based Ambient
// Occlusion"): A = 1 - (1/2pi) Int_theta [sin h(theta) - sin t(theta)] W dtheta
// (eq. 3 with the per-sample attenuation of section 3.3), evaluated per
// direction by the incremental sum WAO += W(r_k) (sin h_k - sin h_{k-1})
// starting from h_0 = t + bias. Texel snapping puts sample k in the slice of
// its own azimuth theta_k, not theta; its elevation is compared with that
// slice's tangent, i.e. transported as sin h_k - sin t(theta_k) + sin t(theta).
// This is exact for planes (an open plane gives exactly A = 1 at bias 0), where
// the original relies on the angle bias to hide the snapping error.
void AoRowsScalar(const AoKernelArgs& a, int y0, int y1) {
  const std::ptrdiff_t stride = a.stride;
  const int nd = a.directions;
  ForEachAoPixel(a, y0, y1, [&](const AoPixel& p, std::int64_t& rowSteps) {
    const AoSteps steps = StepRule(a, p.radiusPx);
    rowSteps += steps.n;
    const TangentFrame tf = PixelTangents(a, p);
    const float jit = PixelJitter(a, p);
    const float sinEps = PixelEpsilon(a, p.depth);
    float occlusion = 0.0f;
    for (int d = 0; d < nd; ++d) {
      const std::ptrdiff_t t = DirectionIndex(a, p, d);
      const float dc = a.dirCos[t], ds = a.dirSin[t];
      // Tangent T = dP/du du + dP/dv dv (the tangent angle of eq. 3; Schueler
      // 2005 for the depth-gradient variant); sin t = T.z / |T| in view space
      // (z towards the eye).
      const float tx = tf.ux * dc + tf.vx * ds;
      const float ty = tf.uy * dc + tf.vy * ds;
      const float tz = tf.uz * dc + tf.vz * ds;
      const float t2 = MaxF(tx * tx + ty * ty + tz * tz, kMinLength2);
      const float sinT = tz / std::sqrt(t2);
      const float cosT = std::sqrt(MaxF(1.0f - sinT * sinT, 0.0f));
      // sin(t + bias) without trigonometry; h0 = t + bias is capped at pi/2.
      float sinH = sinT >= a.cosBias ? 1.0f : sinT * a.cosBias + cosT * a.sinBias;
      sinH = MinF(sinH + sinEps, 1.0f);
      float wao = 0.0f;
      for (int k = 0; k < steps.n; ++k) {
        const float r = (float(k) + jit) * steps.stepPx;  // jittered first step, then n equal steps
        // Snap to the texel whose centre is nearest to the sample (texel-centre
        // snapping).
        const int ox = static_cast<int>(std::floor(0.5f + r * dc));
        const int oy = static_cast<int>(std::floor(0.5f + r * ds));
        const float sd = a.depth[p.c + std::ptrdiff_t(oy) * stride + ox];
        const float fox = float(ox), foy = float(oy);
        const Vec3f h = SampleOffset(a, p, fox, foy, sd);
        const float h2 = h.x * h.x + h.y * h.y + h.z * h.z;
        const float lenH = std::sqrt(MaxF(h2, kMinLength2));
        const Vec3f q = TangentPoint(tf, fox, foy);
        const float lenQ = std::sqrt(MaxF(q.x * q.x + q.y * q.y + q.z * q.z, kMinLength2));
        // sin h_k - sin t_k = H.z/|H| - Q.z/|Q| over one division, then
        // transported to theta.
        const float elevation = (h.z * lenQ - q.z * lenH) / (lenH * lenQ) + sinT;
        const bool valid = sd > 0.0f && h2 > 0.0f && h2 <= a.radius2 && elevation > sinH;
        if (valid) {
          const float w = Falloff(a, h2);
          wao = wao + w * (elevation - sinH);
          sinH = elevation;
        }
      }
      occlusion = occlusion + wao;
    }
    return 1.0f - occlusion / float(nd);
  });
}

// Joint bilateral upsampling (Kopf, Cohen, Lischinski, Uyttendaele 2007, eq.
// 2), see hbao.cpp.
void UpsampleRowsScalar(const UpsampleArgs& a, int y0, int y1) {
  const std::ptrdiff_t outLen = 2 * RoundUp16(a.lowWidth);
  for (int y = y0; y < y1; ++y) {
    const int j0 = y / 2;
    const int j1 = j0 + 1 < a.lowHeight ? j0 + 1 : a.lowHeight - 1;
    const float fy = (y & 1) ? 0.5f : 0.0f;  // low-res sample (i, j) sits at full-res (2i, 2j)
    const float* lowA[2] = {a.lowAo + std::ptrdiff_t(j0) * a.lowStride, a.lowAo + std::ptrdiff_t(j1) * a.lowStride};
    const float* lowL[2] = {a.lowGuide + std::ptrdiff_t(j0) * a.lowStride,
                            a.lowGuide + std::ptrdiff_t(j1) * a.lowStride};
    const float* guide = a.guide + std::ptrdiff_t(y) * a.stride;
    float* out = a.out + std::ptrdiff_t(y) * a.stride;
    for (std::ptrdiff_t x = 0; x < outLen; ++x) {
      const float lp = guide[x];
      if (!(x < a.width && lp < kGuideSky)) {
        out[x] = 1.0f;  // sky (and past the width) is open
        continue;
      }
      const std::ptrdiff_t i0 = x / 2;
      const float fx = (x & 1) ? 0.5f : 0.0f;
      const float wx[2] = {1.0f - fx, fx}, wy[2] = {1.0f - fy, fy};
      float sumW = 0.0f, sumWa = 0.0f, ref = 0.0f, bestD = INFINITY, nearest = 1.0f;
      bool haveRef = false;
      for (int b = 0; b < 2; ++b) {
        for (int c = 0; c < 2; ++c) {
          const float lq = lowL[b][i0 + c], aq = lowA[b][i0 + c];
          const float dd = lq - lp;
          const float ad = std::fabs(dd);
          if (ad < bestD) {  // the sample closest in log depth, for when every
                             // weight vanishes
            bestD = ad;
            nearest = aq;
          }
          const float w = (wx[c] * wy[b]) * RangeWeightScalar(dd * dd);
          // The reference is the first sample that carries weight, so samples
          // cut off to 0 (across a depth edge) change nothing, not even the
          // rounding of ref + sum / sumW.
          if (!haveRef && w > 0.0f) {
            ref = aq;
            haveRef = true;
          }
          sumW = sumW + w;
          sumWa = sumWa + w * (aq - ref);
        }
      }
      float v = nearest + 0.0f;                              // + 0 turns a -0 input into +0, so Max(v, 0)
                                                             // has no signed-zero tie
      if (haveRef && sumW > 1e-20f) v = ref + sumWa / sumW;  // 1e-20: far above denormals
      out[x] = MinF(MaxF(v, 0.0f), 1.0f);
    }
  }
}

// Cross-bilateral blur, one axis: out = a0 + sum_o w_o (a_o - a0) / (1 + sum_o
// w_o), o = -r..-1, 1..r in this order, with w_o = spatial(o) range(L_o, L_0)
// (the depth-aware Gaussian of the HBAO paper's section 4, RangeWeightScalar).
// Written as a0 + weighted differences so a constant image stays exactly
// constant.
namespace {
float BlurPixel(const BlurKernelArgs& a, std::ptrdiff_t c, std::ptrdiff_t step) {
  const float lp = a.guide[c];
  const float a0 = a.src[c];
  float sumW = 1.0f;
  float sumWa = 0.0f;
  for (int o = -a.radius; o <= a.radius; ++o) {
    if (o == 0) continue;
    const std::ptrdiff_t s = c + std::ptrdiff_t(o) * step;
    const float dd = a.guide[s] - lp;
    const float w = a.spatial[o < 0 ? -o : o] * RangeWeightScalar(dd * dd);
    sumW = sumW + w;
    sumWa = sumWa + w * (a.src[s] - a0);
  }
  return a0 + sumWa / sumW;
}
}  // namespace

void BlurXRowsScalar(const BlurKernelArgs& a, int y0, int y1) {
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  for (int y = y0; y < y1; ++y)
    for (std::ptrdiff_t x = 0; x < rowLen; ++x) {
      const std::ptrdiff_t c = std::ptrdiff_t(y) * a.stride + x;
      a.dst[c] = a.guide[c] < kGuideSky ? BlurPixel(a, c, 1) : 1.0f;  // sky is open (hbao.h)
    }
}

void BlurYRowsScalar(const BlurKernelArgs& a, int y0, int y1) {
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < a.width; ++x) {
      const std::ptrdiff_t c = std::ptrdiff_t(y) * a.stride + x;
      const float v = a.guide[c] < kGuideSky ? BlurPixel(a, c, a.stride) : 1.0f;
      a.out[std::ptrdiff_t(y) * a.width + x] = MinF(MaxF(v, 0.0f), 1.0f);
    }
}

}  // namespace ao::hbao_detail
