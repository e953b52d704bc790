// Scalar twins of the HBAO kernels: the plain C++ statement of the algorithm, in the same
// operation order as hbao_simd.cpp so both give bit-identical floats (built with -ffp-contract=off).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "hbao_kernels.h"

namespace ao::hbao_detail {

float ExpNegScalar(float x) {
  const float xc = std::max(x, kExpMinArg);
  const float y = xc * kLog2e;
  const float n = std::floor(y);
  const float f = y - n;
  float p = kExp2C5;
  p = p * f + kExp2C4;
  p = p * f + kExp2C3;
  p = p * f + kExp2C2;
  p = p * f + kExp2C1;
  p = p * f + 1.0f;
  const std::int32_t bits = (static_cast<std::int32_t>(n) + 127) << 23;  // 2^n, n in [-126, 0]
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

namespace {

float Falloff(const AoKernelArgs& a, float h2) {
  switch (a.falloff) {
    case kFalloffQuadratic: return 1.0f - h2 * a.invRadius2;  // NVIDIA's HBAO shader: 1 - s^2
    case kFalloffLinear: return 1.0f - std::sqrt(h2) * a.invRadius;
    case kFalloffTable: {
      // Piecewise-linear table of 1 - s^p (no pow in the kernels, so SIMD == scalar). Only called
      // for valid samples (0 < h2 <= R^2), so i is in [0, n - 2]; the SIMD kernel gathers index 0
      // on its invalid lanes instead, and discards them.
      const float s = std::min(std::sqrt(h2) * a.invRadius, 1.0f);
      const float fi = s * float(a.falloffTableSize - 1);
      const float i0 = std::min(std::floor(fi), float(a.falloffTableSize - 2));
      const float frac = fi - i0;
      const int i = static_cast<int>(i0);
      const float w0 = a.falloffTable[i];
      const float w1 = a.falloffTable[i + 1];
      return w0 + (w1 - w0) * frac;
    }
    default: return 1.0f;
  }
}

}  // namespace

// Bavoil, Sainz, Dimitrov 2008 (ShaderX7 "Image-Space Horizon-Based Ambient Occlusion"):
// A = 1 - (1/2pi) Int_theta [sin h(theta) - sin t(theta)] W dtheta  (eq. 3 with the per-sample
// attenuation of section 3.3), evaluated per direction by the incremental sum
// WAO += W(r_k) (sin h_k - sin h_{k-1}) starting from h_0 = t + bias.
// Texel snapping puts sample k in the slice of its own azimuth theta_k, not theta; its elevation
// is compared with that slice's tangent, i.e. transported as sin h_k - sin t(theta_k) + sin t(theta).
// This is exact for planes (an open plane gives exactly A = 1 at bias 0), where the original
// relies on the angle bias to hide the snapping error.
void AoRowsScalar(const AoKernelArgs& a, int y0, int y1) {
  const std::ptrdiff_t stride = a.stride;
  const int nd = a.directions;
  for (int y = y0; y < y1; ++y) {
    const int patternRow = y % a.patternSize;
    const std::ptrdiff_t row = std::ptrdiff_t(y) * stride;
    for (int x = 0; x < a.width; ++x) {
      const std::ptrdiff_t c = row + x;
      const float step = a.stepPx[c];
      if (!(step > 0.0f)) {
        a.out[c] = 1.0f;
        continue;
      }
      const float depth = a.depth[c];
      const float rx = a.perspective ? a.kx * float(x) + a.cx : 0.0f;  // ray slope x/depth of P
      const float ry = a.perspective ? a.ky * float(y) + a.cy : 0.0f;
      const float tux = a.tux[c], tuy = a.tuy[c], tuz = a.tuz[c];
      const float tvx = a.tvx[c], tvy = a.tvy[c], tvz = a.tvz[c];
      const float jit = a.jitter[std::ptrdiff_t(patternRow) * a.tableRowLen + x];
      const float sinEps =
          std::min(std::max(depth * a.sinEpsilonPerDepth + a.sinEpsilonBase, kSinEpsilonMin), kSinEpsilonMax);
      float occlusion = 0.0f;
      for (int d = 0; d < nd; ++d) {
        const std::ptrdiff_t t = (std::ptrdiff_t(patternRow) * nd + d) * a.tableRowLen + x;
        const float dc = a.dirCos[t], ds = a.dirSin[t];
        // Tangent T = dP/du du + dP/dv dv (the tangent angle of eq. 3; Schueler 2005 for the
        // depth-gradient variant); sin t = T.z / |T| in view space (z towards the eye).
        const float tx = tux * dc + tvx * ds;
        const float ty = tuy * dc + tvy * ds;
        const float tz = tuz * dc + tvz * ds;
        const float t2 = std::max(tx * tx + ty * ty + tz * tz, kMinLength2);
        const float sinT = tz / std::sqrt(t2);
        const float cosT = std::sqrt(std::max(1.0f - sinT * sinT, 0.0f));
        // sin(t + bias) without trigonometry; h0 = t + bias is capped at pi/2.
        float sinH = sinT >= a.cosBias ? 1.0f : sinT * a.cosBias + cosT * a.sinBias;
        sinH = std::min(sinH + sinEps, 1.0f);
        float wao = 0.0f;
        for (int k = 0; k < a.steps; ++k) {
          const float r = (float(k) + jit) * step;  // jittered first step, then Ns equal steps
          // Snap to the texel whose centre is nearest to the sample (texel-centre snapping).
          const int ox = static_cast<int>(std::floor(0.5f + r * dc));
          const int oy = static_cast<int>(std::floor(0.5f + r * ds));
          const std::ptrdiff_t s = c + std::ptrdiff_t(oy) * stride + ox;
          const float sd = a.depth[s];
          const float sg = a.perspective ? sd : 1.0f;
          // H = S - P rearranged so no large terms cancel: kx (i+o) sg + cx sg - (kx i + cx) g
          // = kx o sg + (kx i + cx)(sg - g) (perspective; the second term vanishes for ortho).
          const float dz = sd - depth;
          const float hx = (a.kx * float(ox)) * sg + rx * dz;
          const float hy = (a.ky * float(oy)) * sg + ry * dz;
          const float hz = -dz;
          const float h2 = hx * hx + hy * hy + hz * hz;
          const float lenH = std::sqrt(std::max(h2, kMinLength2));
          const float fox = float(ox), foy = float(oy);
          const float kx = tux * fox + tvx * foy;
          const float ky = tuy * fox + tvy * foy;
          const float kz = tuz * fox + tvz * foy;
          const float lenK = std::sqrt(std::max(kx * kx + ky * ky + kz * kz, kMinLength2));
          // sin h_k - sin t_k = H.z/|H| - K.z/|K| over one division, then transported to theta.
          const float elevation = (hz * lenK - kz * lenH) / (lenH * lenK) + sinT;
          const bool valid = sd > 0.0f && h2 > 0.0f && h2 <= a.radius2 && elevation > sinH;
          if (valid) {
            const float w = Falloff(a, h2);
            wao = wao + w * (elevation - sinH);
            sinH = elevation;
          }
        }
        occlusion = occlusion + wao;
      }
      const float acc = 1.0f - occlusion / float(nd);
      a.out[c] = std::min(std::max(acc, 0.0f), 1.0f);
    }
  }
}

// Cross-bilateral blur, one axis: out = a0 + sum_o w_o (a_o - a0) / (1 + sum_o w_o), with
// w_o = exp(-o^2/(2 sigma^2) - (k (z_o - z0) / z0)^2) (the depth-aware Gaussian of the HBAO
// paper's section 4; relative depth so it is scale invariant). Written as a0 + weighted
// differences so a constant image stays exactly constant.
void BlurRowsScalar(const BlurKernelArgs& a, int y0, int y1) {
  const std::ptrdiff_t stride = a.stride;
  const std::ptrdiff_t step = a.vertical ? stride : 1;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const std::ptrdiff_t c = std::ptrdiff_t(y) * stride + x;
      const float a0 = a.src[c];
      const float z0 = a.depth[c];
      if (!(z0 > 0.0f)) {
        a.dst[c] = 1.0f;  // sky is open (hbao.h), whatever the input held there
        continue;
      }
      const float kz = a.sharpness * (1.0f / z0);
      float sumW = 1.0f;
      float sumWa = 0.0f;
      for (int o = -a.radius; o <= a.radius; ++o) {
        if (o == 0) continue;
        const std::ptrdiff_t s = c + std::ptrdiff_t(o) * step;
        const float z = a.depth[s];
        const float dd = (z - z0) * kz;
        const float e = -(a.spatial[o < 0 ? -o : o] + dd * dd);
        const float w = (z > 0.0f && e >= kWeightCutoffArg) ? ExpNegScalar(e) : 0.0f;
        sumW = sumW + w;
        sumWa = sumWa + w * (a.src[s] - a0);
      }
      a.dst[c] = a0 + sumWa / sumW;
    }
  }
}

}  // namespace ao::hbao_detail
