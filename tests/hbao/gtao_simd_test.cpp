// GTAO and its visibility bitmask on every compiled and supported Highway target against the
// scalar twin (gtao_scalar.cpp): the kernels are declared exact, so raw and blurred AO must be
// bit-identical, on scenes with sky holes of every kind, depth edges, every row remainder and
// 1-pixel images, perspective and orthographic.
#include <hwy/highway.h>
#include <hwy/tests/hwy_gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

class GtaoSimdTest : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(GtaoSimdTest);

TEST_P(GtaoSimdTest, BitIdenticalToScalarTwin) {
  // Widths 1, 7, 17, 33 and 50 leave every remainder class for 4-, 8- and 16-lane vectors.
  const int sizes[][2] = {{1, 1}, {7, 5}, {17, 9}, {33, 12}, {50, 31}};
  const double thicknesses[] = {0.13, 0.71, std::numeric_limits<double>::infinity()};
  const int sectors[] = {32, 7, 1, 13};
  int variant = 0, occluded = 0;
  for (auto [w, h] : sizes) {
    for (int kind = 0; kind < 4; ++kind) {
      const bool ortho = kind % 2 == 1, holes = kind >= 2;
      const GBuffer g = holes ? test::HoledWallScene(w, h, ortho) : test::WallScene(w, h, ortho);
      for (int v = 0; v < 4; ++v, ++variant) {
        HbaoSettings s;
        s.method = v % 2 ? SsaoMethod::kGtaoBitmask : SsaoMethod::kGtao;
        s.directions = 2 + variant % 5;
        s.steps = 2 + variant % 7;
        s.radiusWorld = (variant % 3 == 0) ? std::numeric_limits<double>::infinity() : 0.83;
        s.maxRadiusPx = 9.0 + variant % 11;
        s.falloff = Falloff{};
        test::SetPipelineVariant(s, variant);
        s.blurRadius = variant % 5;
        s.gtao.thicknessWorld = thicknesses[variant % 3];
        s.gtao.sectors = sectors[(variant / 2) % 4];
        const std::string what = std::to_string(w) + "x" + std::to_string(h) + (ortho ? " ortho" : " persp") +
                                 (holes ? " holes" : "") + " variant " + std::to_string(variant) + " " + Name(s.method);
        const HbaoResult simd = test::ExpectSimdEqualsTwin(g, s, hwy::TargetName(GetParam()), what);
        for (float a : simd.rawAccessibility.data) {
          // Nothing here is enclosed, so exactly 0 (both horizons at V in every slice) would be a
          // NaN clamped away (the transported cosine once passed 1 before acos). Pixels whose
          // tangent frame has no geometry neighbour (holes) take the view-facing normal and may
          // come close: 0.006 on a grazing floor.
          ASSERT_TRUE(std::isfinite(a) && a > 0.0f && a <= 1.0f) << what << ": " << a;
          occluded += a < 0.95f ? 1 : 0;
        }
      }
    }
  }
  EXPECT_GT(occluded, 500) << "the scenes must be occluded, or the comparison compares nothing";
}

// samples = 2 x slices x steps of every working pixel (hbao.h), the same on every target.
TEST_P(GtaoSimdTest, CountsTwoSidesPerSlice) {
  Camera cam = Camera::LookAt({0.1, 10.0, 0.2}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
  cam.projection = Projection::kOrthographic;
  cam.orthoHeight = 3.3;
  cam.width = 37;
  cam.height = 29;
  const GBuffer g = test::MakeGBuffer(cam, [](const Ray& r) { return test::HitPlane(r, {0, 1, 0}, 0.0, 0); });
  for (SsaoMethod m : {SsaoMethod::kGtao, SsaoMethod::kGtaoBitmask}) {
    HbaoSettings s;
    s.method = m;
    s.falloff = Falloff{};
    s.directions = 5;
    s.steps = 7;
    s.radiusWorld = 1.0;  // 8.8 px: 7 steps each
    s.resolution = HbaoResolution::kFull;
    const HbaoResult r = RunHbao(g, s);
    EXPECT_EQ(r.samples, std::int64_t(2) * 5 * 7 * 37 * 29) << Name(m);
  }
}

}  // namespace
}  // namespace ao
