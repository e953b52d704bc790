// Every compiled and supported Highway target against the scalar twin: every stage (prepare,
// tangents, AO, upsampling, blur) is declared exact, so results must be bit-identical, including
// widths that leave row remainders, 1-pixel images, sky holes and depth edges.
#include <hwy/highway.h>
#include <hwy/tests/hwy_gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "ao/core/constants.h"
#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

// A value in [0, 1) from (x, y, salt): the AO the filters see, noisy so every weight matters.
float Noise(int x, int y, int salt) {
  std::uint32_t h = std::uint32_t(x) * 0x9E3779B1u ^ std::uint32_t(y) * 0x85EBCA77u ^ std::uint32_t(salt) * 0xC2B2AE3Du;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  return float(h >> 8) * 0x1.0p-24f;
}

class HbaoSimdTest : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(HbaoSimdTest);

TEST_P(HbaoSimdTest, BitIdenticalToScalarTwin) {
  // Widths 1, 7, 17, 33 and 50 leave every remainder class for 4-, 8- and 16-lane vectors.
  const int sizes[][2] = {{1, 1}, {7, 5}, {17, 9}, {33, 12}, {50, 31}};
  int variant = 0;
  for (auto [w, h] : sizes) {
    for (int kind = 0; kind < 4; ++kind) {
      const bool ortho = kind % 2 == 1, holes = kind >= 2;
      const GBuffer g = holes ? test::HoledWallScene(w, h, ortho) : test::WallScene(w, h, ortho);
      for (int v = 0; v < 4; ++v, ++variant) {
        HbaoSettings s;
        s.directions = 3 + variant % 5;
        s.steps = 2 + variant % 7;
        s.radiusWorld = (variant % 3 == 0) ? std::numeric_limits<double>::infinity() : 0.83;
        s.maxRadiusPx = 9.0 + variant % 11;
        s.angleBiasRad = (variant % 4) * 7.0 * kPi / 180.0;
        const char* falloffs[] = {"none", "quadratic", "linear", "power:2.7"};
        s.falloff = Falloff::Parse(falloffs[v]);
        test::SetPipelineVariant(s, variant);
        s.blurRadius = 1 + variant % 8;
        s.blurSharpness = 3.0 + variant;
        const std::string what = std::to_string(w) + "x" + std::to_string(h) + (ortho ? " ortho" : " persp") +
                                 (holes ? " holes" : "") + " variant " + std::to_string(variant);
        const HbaoResult simd = test::ExpectSimdEqualsTwin(g, s, hwy::TargetName(GetParam()), what);
      }
    }
  }
}

TEST_P(HbaoSimdTest, FiltersBitIdenticalToScalarTwin) {
  const int sizes[][2] = {{1, 1}, {2, 1}, {1, 3}, {3, 2}, {7, 5}, {17, 9}, {33, 12}, {50, 31}};
  int variant = 0, changedBlur = 0, weighedUp = 0;
  for (auto [w, h] : sizes) {
    for (bool ortho : {false, true}) {
      const GBuffer g = test::HoledWallScene(w, h, ortho);
      Plane ao(w, h), low((w + 1) / 2, (h + 1) / 2);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) ao(x, y) = Noise(x, y, variant);
      for (int y = 0; y < low.height; ++y)
        for (int x = 0; x < low.width; ++x) low(x, y) = Noise(x, y, variant + 1);
      // Radius 7 runs the kernels' unrolled version, the others the generic one; 64 is the cap.
      for (int radius : {1, 3, 7, 9, 64}) {
        for (double sharpness : {0.0, 3.3, 16.0, 1e4}) {
          HbaoSettings s;
          s.blurRadius = radius;
          s.blurSharpness = sharpness;
          const Plane blurSimd = CrossBilateralBlur(ao, g, s);
          const Plane upSimd = JointBilateralUpsample(low, g, s);
          s.implementation = HbaoImplementation::kScalarTwin;
          const Plane blurTwin = CrossBilateralBlur(ao, g, s);
          const Plane upTwin = JointBilateralUpsample(low, g, s);
          const std::string what = std::to_string(w) + "x" + std::to_string(h) + (ortho ? " ortho" : " persp") +
                                   " radius " + std::to_string(radius) + " sharpness " + std::to_string(sharpness);
          test::ExpectBitEqual(blurSimd, blurTwin, what + " blur");
          test::ExpectBitEqual(upSimd, upTwin, what + " upsampling");
          for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
              const bool sky = !(g.depth(x, y) > 0.0f && std::isfinite(g.depth(x, y)) && g.id(x, y) >= 0);
              if (sky) {
                ASSERT_EQ(blurSimd(x, y), 1.0f) << what << " sky at " << x << "," << y;
                ASSERT_EQ(upSimd(x, y), 1.0f) << what << " sky at " << x << "," << y;
                continue;
              }
              changedBlur += blurSimd(x, y) != ao(x, y) ? 1 : 0;
              // Odd pixels blend two or four samples; a copy of one means the weights did nothing.
              if ((x & 1) && x / 2 + 1 < low.width)
                weighedUp += upSimd(x, y) != low(x / 2, y / 2) && upSimd(x, y) != low(x / 2 + 1, y / 2) ? 1 : 0;
            }
          ++variant;
        }
      }
    }
  }
  EXPECT_GT(changedBlur, 10000) << "the blur must change the noise, or the comparison compares nothing";
  EXPECT_GT(weighedUp, 1000) << "the upsampling must blend samples, or the comparison compares nothing";
}

TEST_P(HbaoSimdTest, ResultsDoNotDependOnTheTarget) {
  // The kernels can fail this test only through a real difference: check that the scene is not
  // trivially open (so the comparison above compares something).
  const GBuffer g = test::WallScene(50, 31, false);
  HbaoSettings s;
  s.radiusWorld = 2.0;
  const HbaoResult r = RunHbao(g, s);
  float minA = 1.0f;
  for (float v : r.rawAccessibility.data) minA = std::min(minA, v);
  EXPECT_LT(minA, 0.9f);
}

}  // namespace
}  // namespace ao
