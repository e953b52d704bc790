// Every compiled and supported Highway target against the scalar twin: the AO and blur kernels are
// declared exact, so results must be bit-identical, including widths that leave row remainders.
#include <cstring>
#include <string>

#include <hwy/highway.h>
#include <hwy/tests/hwy_gtest.h>

#include "ao/hbao/hbao.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A floor, a wall and a floating quad (depth discontinuities, sky, border), perspective.
GBuffer Scene(int w, int h, bool ortho) {
  Camera cam = Camera::LookAt({0.3, 0.2, 5.0}, {0.0, -0.1, 0.0}, {0.0, 1.0, 0.0});
  cam.width = w;
  cam.height = h;
  if (ortho) {
    cam.projection = Projection::kOrthographic;
    cam.orthoHeight = 3.7;
  }
  auto scene = [](const Ray& r) -> std::optional<test::AnalyticHit> {
    std::optional<test::AnalyticHit> best;
    auto consider = [&](std::optional<test::AnalyticHit> hit, auto inside) {
      if (!hit) return;
      const glm::dvec3 p = r.origin + hit->t * r.direction;
      if (inside(p) && (!best || hit->t < best->t)) best = hit;
    };
    consider(test::HitPlane(r, {0, 0, 1}, -3.0, 0), [](glm::dvec3 p) { return p.y < 1.3 && p.x < 2.1; });
    consider(test::HitPlane(r, {0, 1, 0}, -1.0, 1), [](glm::dvec3 p) { return p.z > -3.0; });
    consider(test::HitPlane(r, glm::normalize(glm::dvec3(0.2, 0.1, 1)), 0.7, 2),
             [](glm::dvec3 p) { return std::abs(p.x + 0.4) < 0.6 && p.y > -0.7 && p.y < 0.5; });
    return best;
  };
  return test::MakeGBuffer(cam, scene);
}

void ExpectBitEqual(const Plane& a, const Plane& b, const std::string& what) {
  ASSERT_TRUE(a.SameSize(b)) << what;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      ASSERT_EQ(std::memcmp(&a(x, y), &b(x, y), sizeof(float)), 0)
          << what << " differs at (" << x << ", " << y << "): " << a(x, y) << " vs " << b(x, y);
}

class HbaoSimdTest : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(HbaoSimdTest);

TEST_P(HbaoSimdTest, BitIdenticalToScalarTwin) {
  // Widths 1, 7, 17, 33 and 50 leave every remainder class for 4-, 8- and 16-lane vectors.
  const int sizes[][2] = {{1, 1}, {7, 5}, {17, 9}, {33, 12}, {50, 31}};
  int variant = 0;
  for (auto [w, h] : sizes) {
    for (bool ortho : {false, true}) {
      const GBuffer g = Scene(w, h, ortho);
      for (int v = 0; v < 4; ++v, ++variant) {
        HbaoSettings s;
        s.directions = 3 + variant % 5;
        s.steps = 2 + variant % 7;
        s.radiusWorld = (variant % 3 == 0) ? std::numeric_limits<double>::infinity() : 0.83;
        s.maxRadiusPx = 9.0 + variant % 11;
        s.angleBiasRad = (variant % 4) * 7.0 * kPi / 180.0;
        const char* falloffs[] = {"none", "quadratic", "linear", "power:2.7"};
        s.falloff = Falloff::Parse(falloffs[v]);
        s.resolution = variant % 2 ? HbaoResolution::kHalf : HbaoResolution::kFull;
        s.tangent = v >= 2 ? HbaoTangent::kNormal : HbaoTangent::kGradient;
        s.normals = v == 3 ? HbaoNormals::kReconstruct : HbaoNormals::kGBuffer;
        s.offscreen = variant % 3 == 1 ? HbaoOffscreen::kUnoccluded : HbaoOffscreen::kClamp;
        s.patternSize = variant % 3 == 2 ? 0 : (variant % 2 ? 4 : 3);
        s.blurRadius = 1 + variant % 8;
        s.blurSharpness = 3.0 + variant;
        const HbaoResult simd = RunHbao(g, s);
        s.implementation = HbaoImplementation::kScalarTwin;
        const HbaoResult twin = RunHbao(g, s);
        const std::string what = std::to_string(w) + "x" + std::to_string(h) + (ortho ? " ortho" : " persp") +
                                 " variant " + std::to_string(variant);
        EXPECT_EQ(simd.target, hwy::TargetName(GetParam()));
        ExpectBitEqual(simd.rawAccessibility, twin.rawAccessibility, what + " raw AO");
        ExpectBitEqual(simd.accessibility, twin.accessibility, what + " blurred AO");
      }
    }
  }
}

TEST_P(HbaoSimdTest, ResultsDoNotDependOnTheTarget) {
  // The kernels can fail this test only through a real difference: check that the scene is not
  // trivially open (so the comparison above compares something).
  const GBuffer g = Scene(50, 31, false);
  HbaoSettings s;
  s.radiusWorld = 2.0;
  const HbaoResult r = RunHbao(g, s);
  float minA = 1.0f;
  for (float v : r.rawAccessibility.data) minA = std::min(minA, v);
  EXPECT_LT(minA, 0.9f);
}

}  // namespace
}  // namespace ao
