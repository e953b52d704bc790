// GoogleTest checks shared by the HBAO, GTAO and SAO tests: bit equality of two planes, and of
// RunHbao's results across thread counts.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <initializer_list>
#include <string>
#include <utility>

#include "ao/core/parallel.h"
#include "ao/hbao/hbao.h"

namespace ao::test {

// Same size and the same bits in every pixel (memcmp: -0 != +0, and a NaN equals its own bits).
inline void ExpectBitEqual(const Plane& a, const Plane& b, const std::string& what) {
  ASSERT_TRUE(a.SameSize(b)) << what;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      ASSERT_EQ(std::memcmp(&a(x, y), &b(x, y), sizeof(float)), 0)
          << what << " differs at (" << x << ", " << y << "): " << a(x, y) << " vs " << b(x, y);
}

inline float MinValue(const Plane& p) {
  float m = 1.0f;
  for (float v : p.data) m = std::min(m, v);
  return m;
}

// Settings for the convergence and closed-form tests: nd directions (slices) of ns steps within
// radiusWorld (inf allowed; at most 4096 px), no falloff, no pattern (the same angles everywhere),
// no blur, full resolution and the `unoccluded` policy (the scenes put nothing beyond the edge).
// The angle bias is the default; callers that need 0 set it.
inline HbaoSettings UnfilteredSettings(SsaoMethod method, int nd, int ns, double radiusWorld) {
  HbaoSettings s;
  s.method = method;
  s.directions = nd;
  s.steps = ns;
  s.radiusWorld = radiusWorld;
  s.maxRadiusPx = 4096;
  s.falloff = Falloff{};
  s.patternSize = 0;
  s.offscreen = HbaoOffscreen::kUnoccluded;
  s.resolution = HbaoResolution::kFull;
  s.blurRadius = 0;
  return s;
}

// The shared-pipeline axes the SIMD tests sweep with their variant counter (variant % 4 is the
// inner loop's index): resolution, tangent source, normals, off-screen policy and pattern size
// (0: per-pixel random angles). Tangents: the gradient frame (variant % 4 < 2), G-buffer normals
// at full (variant % 8 == 2) and half resolution (7), face normals at half (3) and full (6).
inline void SetPipelineVariant(HbaoSettings& s, int variant) {
  s.resolution = variant % 2 ? HbaoResolution::kHalf : HbaoResolution::kFull;
  s.tangent = variant % 4 >= 2 ? HbaoTangent::kNormal : HbaoTangent::kGradient;
  s.normals = variant % 8 == 3 || variant % 8 == 6 ? HbaoNormals::kReconstruct : HbaoNormals::kGBuffer;
  s.offscreen = variant % 3 == 1 ? HbaoOffscreen::kUnoccluded : HbaoOffscreen::kClamp;
  s.patternSize = variant % 3 == 2 ? 0 : (variant % 2 ? 4 : 3);
}

// RunHbao(g, s) on the SIMD path, whose active target must be `target`, and on the scalar twin
// (HbaoImplementation::kScalarTwin): the sample count, raw and final AO must be bit-identical.
// Returns the SIMD run.
inline HbaoResult ExpectSimdEqualsTwin(const GBuffer& g, HbaoSettings s, const std::string& target,
                                       const std::string& what) {
  s.implementation = HbaoImplementation::kSimd;
  const HbaoResult simd = RunHbao(g, s);
  s.implementation = HbaoImplementation::kScalarTwin;
  const HbaoResult twin = RunHbao(g, s);
  EXPECT_EQ(simd.target, target) << what;
  EXPECT_EQ(simd.samples, twin.samples) << what;
  ExpectBitEqual(simd.rawAccessibility, twin.rawAccessibility, what + " raw AO");
  ExpectBitEqual(simd.accessibility, twin.accessibility, what + " final AO");
  return simd;
}

// RunHbao(g, s) with each thread count (RunWithThreads sets both limits, STYLE.md): final AO, raw
// AO and the sample count must equal the first count's bit for bit. Returns the first run.
inline HbaoResult ExpectSameForThreadCounts(const GBuffer& g, const HbaoSettings& s, std::initializer_list<int> threads,
                                            const std::string& what) {
  HbaoResult first;
  bool haveFirst = false;
  for (int n : threads) {
    HbaoResult r;
    RunWithThreads(n, [&] { r = RunHbao(g, s); });
    if (!haveFirst) {
      first = std::move(r);
      haveFirst = true;
      continue;
    }
    const std::string label =
        what + ": " + std::to_string(n) + " threads differ from " + std::to_string(*threads.begin()) + " thread(s)";
    ExpectBitEqual(r.accessibility, first.accessibility, label);
    ExpectBitEqual(r.rawAccessibility, first.rawAccessibility, label + " (raw)");
    EXPECT_EQ(r.samples, first.samples) << label;
  }
  return first;
}

}  // namespace ao::test
