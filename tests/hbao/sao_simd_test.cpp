// The SAO kernel on every compiled and supported Highway target against its scalar twin: declared
// exact, so raw AO, final AO and the sample count must be bit-identical, on widths that leave row
// remainders, 1-pixel images, sky holes of every kind and depth edges.
#include <hwy/highway.h>
#include <hwy/tests/hwy_gtest.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

class SaoSimdTest : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(SaoSimdTest);

TEST_P(SaoSimdTest, BitIdenticalToScalarTwin) {
  // Widths 1, 7, 17, 33 and 50 leave every remainder class for 4-, 8- and 16-lane vectors.
  const int sizes[][2] = {{1, 1}, {7, 5}, {17, 9}, {33, 12}, {50, 31}, {131, 77}};
  int variant = 0, occluded = 0;
  float minA = 1.0f;
  for (auto [w, h] : sizes) {
    for (int kind = 0; kind < 4; ++kind) {
      const bool ortho = kind % 2 == 1, holes = kind >= 2;
      const GBuffer g = holes ? test::HoledWallScene(w, h, ortho) : test::WallScene(w, h, ortho);
      for (int v = 0; v < 4; ++v, ++variant) {
        HbaoSettings s;
        s.method = SsaoMethod::kSao;
        s.falloff = Falloff{};
        s.sao.samples = 1 + (variant * 7) % 37;
        s.sao.spiralTurns = 0.7 + 1.3 * (variant % 6);
        s.sao.bias = (variant % 4) * 0.07;  // 0 runs on the kernel's noise floor
        s.sao.intensity = 0.6 + 0.5 * (variant % 5);
        s.radiusWorld = 0.41 + 0.37 * (variant % 4);
        s.maxRadiusPx = 9.0 + variant % 11;
        test::SetPipelineVariant(s, variant);
        s.blurRadius = variant % 8;
        const std::string what = std::to_string(w) + "x" + std::to_string(h) + (ortho ? " ortho" : " persp") +
                                 (holes ? " holes" : "") + " variant " + std::to_string(variant);
        const HbaoResult simd = test::ExpectSimdEqualsTwin(g, s, hwy::TargetName(GetParam()), what);
        for (float a : simd.rawAccessibility.data) {
          minA = std::min(minA, a);
          occluded += a < 0.99f ? 1 : 0;
        }
      }
    }
  }
  EXPECT_LT(minA, 0.8f) << "the scenes must be occluded, or the comparison compares nothing";
  EXPECT_GT(occluded, 1000);
}

// Offsets of more than 2^22 floats (a 1500-pixel-wide strip with a radius of the whole width):
// the kernel's integer index path instead of the float one.
TEST_P(SaoSimdTest, BitIdenticalWithLargeOffsets) {
  for (bool ortho : {false, true}) {
    const GBuffer g = test::HoledWallScene(1500, 3, ortho);
    HbaoSettings s;
    s.method = SsaoMethod::kSao;
    s.falloff = Falloff{};
    s.sao.samples = 23;
    s.radiusWorld = 3000.0;
    s.maxRadiusPx = 4096.0;
    s.resolution = HbaoResolution::kFull;
    s.blurRadius = 0;
    const HbaoResult simd =
        test::ExpectSimdEqualsTwin(g, s, hwy::TargetName(GetParam()), ortho ? "ortho strip" : "persp strip");
    EXPECT_GT(simd.samples, 0);
  }
}

}  // namespace
}  // namespace ao
