// The per-pixel prologue the scalar twins of the AO kernels share (HBAO, GTAO,
// SAO; AoKernelArgs): the loop over a row's pixels with the work rule, the ray
// slope of P, the step rule, the tangent frame and the sample offset H = S - P.
// ao_pixel-inl.h is its Highway twin, in the same order.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "hbao_kernels.h"

namespace ao::hbao_detail {

inline std::ptrdiff_t RoundUp16(std::ptrdiff_t v) { return (v + 15) / 16 * 16; }

// One working pixel: AO texel (x, y) at plane index c, its depth, radiusPx
// (AoKernelArgs) and the ray slopes of P, rx = x/depth and ry = y/depth (0 for
// an orthographic camera).
struct AoPixel {
  int x, y, patternRow;
  std::ptrdiff_t c;
  float depth, radiusPx, rx, ry;
};

// Runs `pixel(const AoPixel&, std::int64_t& rowSamples) -> float` on every
// working pixel of rows [y0, y1) (AoKernelArgs: geometry, within the width,
// radiusPx >= 1) and stores its accessibility clamped to [0, 1]; every other
// column up to RoundUp16(width) gets 1. rowSteps[y] receives the samples
// `pixel` counted on the row.
template <class F>
inline void ForEachAoPixel(const AoKernelArgs& a, int y0, int y1, F&& pixel) {
  const std::ptrdiff_t rowLen = RoundUp16(a.width);
  for (int y = y0; y < y1; ++y) {
    const int patternRow = y % a.patternSize;
    const std::ptrdiff_t row = std::ptrdiff_t(y) * a.stride;
    float* out = a.out + std::ptrdiff_t(y) * a.outStride;
    std::int64_t rowSamples = 0;
    for (int x = 0; x < rowLen; ++x) {
      const std::ptrdiff_t c = row + x;
      const float depth = a.depth[c];
      const float radiusPx = MinF(a.perspective ? a.radiusScale / depth : a.radiusScale, a.maxRadiusPx);
      if (!(x < a.width && depth > 0.0f && radiusPx >= 1.0f)) {
        out[x] = 1.0f;  // sky, past the width, or a radius under one pixel:
                        // nothing to find
        continue;
      }
      const float rx = a.perspective ? a.kx * float(x) + a.cx : 0.0f;  // ray slope x/depth of P
      const float ry = a.perspective ? a.ky * float(y) + a.cy : 0.0f;
      const float acc = pixel(AoPixel{x, y, patternRow, c, depth, radiusPx, rx, ry}, rowSamples);
      out[x] = MinF(MaxF(acc, 0.0f), 1.0f);
    }
    if (a.rowSteps != nullptr) a.rowSteps[y] = rowSamples;
  }
}

// The step rule (AoKernelArgs): n = min(Ns, floor(radiusPx)) steps of radiusPx
// / n pixels.
struct AoSteps {
  float stepPx;
  int n;
};
inline AoSteps StepRule(const AoKernelArgs& a, float radiusPx) {
  const float nSteps = MinF(float(a.steps), std::floor(radiusPx));
  return AoSteps{radiusPx / nSteps, static_cast<int>(nSteps)};
}

// dP/du = a_u + r zu, dP/dv = a_v + r zv (TangentArgs), at P's own depth
// slopes.
struct TangentFrame {
  float ux, uy, uz, vx, vy, vz;
};
inline TangentFrame PixelTangents(const AoKernelArgs& a, const AoPixel& p) {
  const float zu = a.zu[p.c], zv = a.zv[p.c];
  TangentFrame t;
  t.ux = a.perspective ? a.kx * p.depth + p.rx * zu : a.kx;
  t.uy = a.perspective ? p.ry * zu : 0.0f;
  t.uz = -zu;
  t.vx = a.perspective ? p.rx * zv : 0.0f;
  t.vy = a.perspective ? a.ky * p.depth + p.ry * zv : a.ky;
  t.vz = -zv;
  return t;
}

// The per-pixel epsilon (kSinEpsilonUlps) at P's depth, and the pattern's
// jitter and direction table index (AoKernelArgs).
inline float PixelEpsilon(const AoKernelArgs& a, float depth) {
  return MinF(MaxF(depth * a.sinEpsilonPerDepth + a.sinEpsilonBase, kSinEpsilonMin), kSinEpsilonMax);
}
inline float PixelJitter(const AoKernelArgs& a, const AoPixel& p) {
  return a.jitter[std::ptrdiff_t(p.patternRow) * a.tableRowLen + p.x];
}
inline std::ptrdiff_t DirectionIndex(const AoKernelArgs& a, const AoPixel& p, int d) {
  return (std::ptrdiff_t(p.patternRow) * a.directions + d) * a.tableRowLen + p.x;
}

// H = S - P for the sample of depth sd at texel offset (fox, foy), rearranged
// so no large terms cancel: kx (i+o) sg + cx sg - (kx i + cx) g = kx o sg + (kx
// i + cx)(sg - g) (perspective, sg the sample's depth; the second term vanishes
// for ortho, sg = 1).
struct Vec3f {
  float x, y, z;
};
inline Vec3f SampleOffset(const AoKernelArgs& a, const AoPixel& p, float fox, float foy, float sd) {
  const float sg = a.perspective ? sd : 1.0f;
  const float dz = sd - p.depth;
  return Vec3f{(a.kx * fox) * sg + p.rx * dz, (a.ky * foy) * sg + p.ry * dz, -dz};
}
// Q = dP/du ox + dP/dv oy: the tangent-plane point of the same texel.
inline Vec3f TangentPoint(const TangentFrame& t, float fox, float foy) {
  return Vec3f{t.ux * fox + t.vx * foy, t.uy * fox + t.vy * foy, t.uz * fox + t.vz * foy};
}

}  // namespace ao::hbao_detail
