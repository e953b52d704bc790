// HBAO unit tests: closed forms (open plane, crease), hard cases of DESIGN.md §6 that apply to a
// G-buffer, blur and upsampling invariants, settings and SIMD-target selection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ao/core/error.h"
#include "ao/hbao/hbao.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

constexpr double kPi = 3.14159265358979323846;

Camera Perspective(glm::dvec3 eye, glm::dvec3 target, int w, int h, double fovDeg = 60.0) {
  Camera c = Camera::LookAt(eye, target, {0.0, 1.0, 0.0});
  c.width = w;
  c.height = h;
  c.yfovRad = fovDeg * kPi / 180.0;
  return c;
}

void ExpectFiniteUnit(const Plane& p, const char* what) {
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const float v = p(x, y);
      ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f) << what << " at (" << x << ", " << y << ") = " << v;
    }
}

float MinValue(const Plane& p) { return *std::min_element(p.data.begin(), p.data.end()); }

// A tilted plane through the origin, normal (0.3, 1, 0.2) normalised: no dyadic angles.
test::Intersector TiltedPlane() {
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, 0.2));
  return [n](const Ray& r) { return test::HitPlane(r, n, 0.0, 0); };
}

TEST(HbaoOpenPlane, ExactlyOneEverywhere) {
  // Frontal-ish, oblique and grazing (the eye 0.17 above the plane, looking 20 units away) views.
  const Camera cams[] = {Perspective({0.4, 5.0, 3.0}, {0.0, 0.0, 0.0}, 160, 120),
                         Perspective({2.3, 1.7, 6.1}, {-1.0, 0.0, -2.0}, 123, 77),
                         Perspective({0.0, 0.17, 6.0}, {0.0, 0.0, -14.0}, 160, 120),
                         Perspective({0.0, 0.23, 6.0}, {0.0, -0.11, -14.0}, 1600, 1200)};
  for (const Camera& cam : cams) {
    const GBuffer g = test::MakeGBuffer(cam, TiltedPlane());
    for (double biasDeg : {0.0, 10.0, 30.0}) {
      for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
        for (HbaoTangent tangent : {HbaoTangent::kGradient, HbaoTangent::kNormal}) {
          if (cam.width > 500 && (res == HbaoResolution::kFull || biasDeg > 0.0)) continue;  // keep it fast
          HbaoSettings s;
          s.angleBiasRad = biasDeg * kPi / 180.0;
          s.resolution = res;
          s.tangent = tangent;
          s.radiusWorld = 3.1;
          s.offscreen = HbaoOffscreen::kUnoccluded;
          const HbaoResult r = RunHbao(g, s);
          EXPECT_EQ(MinValue(r.rawAccessibility), 1.0f)
              << cam.width << "x" << cam.height << " bias " << biasDeg << " " << Name(res) << " " << Name(tangent);
          EXPECT_EQ(MinValue(r.accessibility), 1.0f);
        }
      }
    }
  }
}

// Crease of interior opening angle phi, orthographic view along the bisector, no falloff, no
// bias, R = inf, off-screen samples ignored: O_uni = 1 - phi/pi (DESIGN.md §5) at any distance
// from the edge. In the slice of screen direction theta (cos theta > 0, towards face B) the ideal
// HBAO term is c(theta) = sin h_inf - sin t = 2 sin(atan(tan(rise) cos theta)), and its mean over
// all theta is exactly 1 - phi/pi. Discretisation error, derived term by term:
// (1) directions: the Nd-point rule's error |mean_d c(theta_d) - (1 - phi/pi)|, computed here;
// (2) finite screen: the highest sample on B lies at horizontal distance rho(theta) (the last
//     on-screen texel); a point of the line L = B ∩ slice at distance >= rho from P is below L's
//     asymptotic elevation by at most asin(dist(P, L) / rho), dist(P, L) = d_B / sqrt(1 -
//     sin^2(rise) sin^2(theta)); directions whose slice leaves the screen before reaching B miss
//     all of c(theta);
// (3) texel snapping moves a sample at distance rho off the slice by <= 0.71 px, i.e. by an
//     azimuth of 0.71/rho_px, changing the asymptote by <= |dc/dtheta| 0.71/rho_px <= tan(rise) 0.71/rho_px;
// (4) kSinEpsilon and float rounding of positions: < 2e-4.
TEST(HbaoCrease, ClosedFormWithinDerivedBound) {
  for (double phi : {2.03, 1.37}) {  // 116.3 and 78.5 degrees, non-dyadic
    Camera cam = Camera::LookAt({0.0, 10.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
    cam.projection = Projection::kOrthographic;
    cam.width = 129;
    cam.height = 129;
    cam.orthoHeight = 2.58;  // 0.02 world units per pixel; the edge at pixel column 64
    const GBuffer g = test::MakeGBuffer(cam, test::Crease(phi));
    HbaoSettings s;
    s.directions = 64;
    s.steps = 128;
    s.radiusWorld = std::numeric_limits<double>::infinity();
    s.maxRadiusPx = 4096;
    s.falloff = Falloff{};
    s.patternSize = 0;
    s.offscreen = HbaoOffscreen::kUnoccluded;
    s.resolution = HbaoResolution::kFull;
    s.blurRadius = 0;
    const HbaoResult r = RunHbao(g, s);
    const double rise = 0.5 * (kPi - phi);
    const double exactO = 1.0 - phi / kPi;
    for (int px : {63, 62, 60}) {  // 1, 2 and 4 pixels left of the edge
      const int py = 64;
      const double xPx = std::abs(px + 0.5 - 64.5);
      const double dB = 2.0 * xPx * 0.02 * std::sin(rise);  // distance of P (on A) from plane B
      double quad = 0.0, screen = 0.0;
      for (int d = 0; d < s.directions; ++d) {
        const double th = 2.0 * kPi * d / s.directions;
        const double c = std::cos(th), sn = std::sin(th);
        if (c <= 0.0) continue;
        const double ideal = 2.0 * std::sin(std::atan(std::tan(rise) * c));
        quad += ideal;
        const double toEdgeX = (cam.width - (px + 0.5)) / c;
        const double toEdgeY = std::abs(sn) > 1e-12 ? (sn > 0 ? cam.height - (py + 0.5) : py + 0.5) / std::abs(sn) : 1e30;
        const double rhoPx = std::min(toEdgeX, toEdgeY) - 1.0;
        if (rhoPx <= xPx / c + 1.0) {
          screen += ideal;
          continue;
        }
        const double distL = dB / std::sqrt(1.0 - std::sin(rise) * std::sin(rise) * sn * sn);
        screen += std::min(ideal, std::asin(std::min(1.0, distL / (rhoPx * 0.02))) + std::tan(rise) * 0.71 / rhoPx);
      }
      quad = std::abs(quad / s.directions - exactO);
      screen /= s.directions;
      const double bound = quad + screen + 2e-4;
      const double got = 1.0 - r.rawAccessibility(px, py);
      EXPECT_NEAR(got, exactO, bound) << "phi " << phi << " pixel " << px << " (quadrature " << quad
                                      << ", screen " << screen << ")";
      if (std::getenv("AO_HBAO_VERBOSE")) std::printf("crease phi %.2f px %d: HBAO O %.5f exact %.5f err %.5f bound %.5f (quad %.5f screen %.5f)\n", phi, px, got, exactO, got - exactO, bound, quad, screen);
      EXPECT_LT(bound, 0.1);  // the bound is meaningful, not vacuous (measured 0.011 .. 0.058)
      EXPECT_GT(got, exactO - 0.1);  // and HBAO found the occluder at all
    }
  }
}

TEST(HbaoHardCases, FiniteAndInUnitRange) {
  // A floating quad in front of a wall (depth discontinuity, halo case), touching the border,
  // with sky around, a grazing floor, seen in perspective.
  const glm::dvec3 wallN(0.0, 0.0, 1.0), floorN(0.0, 1.0, 0.0);
  auto scene = [&](const Ray& r) -> std::optional<test::AnalyticHit> {
    std::optional<test::AnalyticHit> best;
    auto consider = [&](std::optional<test::AnalyticHit> h, auto inside) {
      if (!h) return;
      const glm::dvec3 p = r.origin + h->t * r.direction;
      if (!inside(p)) return;
      if (!best || h->t < best->t) best = h;
    };
    consider(test::HitPlane(r, wallN, -3.0, 0), [](glm::dvec3 p) { return p.y < 2.1 && p.x < 3.3; });
    consider(test::HitPlane(r, floorN, -1.0, 1), [](glm::dvec3 p) { return p.z > -3.0; });
    consider(test::HitPlane(r, wallN, 0.7, 2), [](glm::dvec3 p) { return std::abs(p.x + 1.1) < 0.6 && p.y > -0.4 && p.y < 0.9; });
    return best;
  };
  const Camera cams[] = {Perspective({0.3, 0.2, 5.0}, {0.0, 0.0, 0.0}, 96, 64),
                         Perspective({0.0, -0.93, 5.0}, {0.0, -0.99, -5.0}, 64, 48),  // grazing floor
                         Perspective({0.3, 0.2, 5.0}, {0.0, 0.0, 0.0}, 1, 1)};
  for (const Camera& cam : cams) {
    const GBuffer g = test::MakeGBuffer(cam, scene);
    for (double radius : {1e-9, 0.37, 1e9, std::numeric_limits<double>::infinity()}) {
      for (int variant = 0; variant < 4; ++variant) {
        HbaoSettings s;
        s.radiusWorld = radius;
        s.resolution = variant % 2 ? HbaoResolution::kHalf : HbaoResolution::kFull;
        s.tangent = variant >= 2 ? HbaoTangent::kNormal : HbaoTangent::kGradient;
        s.normals = variant == 3 ? HbaoNormals::kReconstruct : HbaoNormals::kGBuffer;
        s.offscreen = variant >= 2 ? HbaoOffscreen::kUnoccluded : HbaoOffscreen::kClamp;
        s.falloff = variant == 1 ? Falloff::Parse("power:0.7") : Falloff{Falloff::Kind::kQuadratic, 1.0};
        const HbaoResult r = RunHbao(g, s);
        ExpectFiniteUnit(r.rawAccessibility, "raw");
        ExpectFiniteUnit(r.accessibility, "final");
        for (int y = 0; y < cam.height; ++y)
          for (int x = 0; x < cam.width; ++x)
            if (g.IsSky(x, y)) {
              ASSERT_EQ(r.accessibility(x, y), 1.0f) << "sky must be open";
            }
        if (radius < 1e-6) {
          EXPECT_EQ(MinValue(r.accessibility), 1.0f) << "radius -> 0 sees nothing";
        }
      }
    }
    // 1 direction x 1 step and 64 x 256.
    for (auto [nd, ns] : {std::pair{1, 1}, std::pair{64, 256}}) {
      HbaoSettings s;
      s.directions = nd;
      s.steps = ns;
      s.radiusWorld = 2.0;
      const HbaoResult r = RunHbao(g, s);
      ExpectFiniteUnit(r.accessibility, "dirs x steps");
    }
  }
}

TEST(HbaoHardCases, HaloIsOcclusionOnTheWallNotTheQuad) {
  // The wall right next to the floating quad's silhouette is occluded by it (the known halo),
  // and with a radius smaller than the gap (3.7) the quad does not occlude the wall at all.
  auto scene = [](const Ray& r) -> std::optional<test::AnalyticHit> {
    auto quad = test::HitPlane(r, {0, 0, 1}, 0.7, 2);
    if (quad) {
      const glm::dvec3 p = r.origin + quad->t * r.direction;
      if (std::abs(p.x) < 0.6 && std::abs(p.y) < 0.6) return quad;
    }
    return test::HitPlane(r, {0, 0, 1}, -3.0, 0);
  };
  const Camera cam = Perspective({0.0, 0.0, 5.0}, {0.0, 0.0, 0.0}, 120, 120);
  const GBuffer g = test::MakeGBuffer(cam, scene);
  HbaoSettings s;
  s.falloff = Falloff{};
  s.patternSize = 0;
  s.blurRadius = 0;
  s.resolution = HbaoResolution::kFull;
  s.radiusWorld = 2.9;  // < 3.7: nothing can occlude the wall
  EXPECT_EQ(MinValue(RunHbao(g, s).rawAccessibility), 1.0f);
  s.radiusWorld = 40.0;  // large: the wall beside the quad sees it as an occluder
  const HbaoResult r = RunHbao(g, s);
  // Wall pixel 5.6 px above the quad's top edge (row 45.6): the directions at 60 and 120 degrees
  // (screen y down) reach the quad within 7 px, so it is strongly occluded.
  EXPECT_LT(r.rawAccessibility(60, 40), 0.9f) << "wall pixel next to the quad should be occluded";
  EXPECT_EQ(r.rawAccessibility(60, 60), 1.0f) << "the quad itself is open";
}

GBuffer SteppedDepth(int w, int h, float left, float right) {
  Camera cam = Perspective({0.0, 0.0, 5.0}, {0.0, 0.0, 0.0}, w, h);
  GBuffer g;
  g.Allocate(cam, false);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // A gently varying depth with a step at x = w/2 (and one sky pixel row at the top).
      if (y == 0) continue;
      g.depth(x, y) = (x < w / 2 ? left : right) * (1.0f + 0.002f * float(y % 7) + 0.001f * float(x % 5));
      g.id(x, y) = x < w / 2 ? 0 : 1;
    }
  return g;
}

TEST(HbaoFilters, ConstantStaysExactlyConstant) {
  const GBuffer g = SteppedDepth(37, 23, 2.0f, 2.3f);
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    HbaoSettings s;
    s.implementation = impl;
    Plane ao(37, 23, 0.37f);
    const Plane blurred = CrossBilateralBlur(ao, g, s);
    Plane low((37 + 1) / 2, (23 + 1) / 2, 0.37f);
    const Plane up = JointBilateralUpsample(low, g, s);
    for (int y = 1; y < 23; ++y)
      for (int x = 0; x < 37; ++x) {
        ASSERT_EQ(blurred(x, y), 0.37f) << x << "," << y;  // a0 + sum w * 0 / sum w: exact
        ASSERT_EQ(up(x, y), 0.37f) << x << "," << y;
      }
    for (int x = 0; x < 37; ++x) EXPECT_EQ(blurred(x, 0), 0.37f) << "sky keeps its input value";
  }
}

TEST(HbaoFilters, DepthEdgeIsNotBlurredAcross) {
  const int w = 40, h = 20;
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    HbaoSettings s;
    s.implementation = impl;
    Plane ao(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) ao(x, y) = x < w / 2 ? 0.2f : 0.9f;
    // Depth step 2 -> 10 at the AO edge: the blur must keep both sides (weights exp(-(16*4)^2)).
    const Plane kept = CrossBilateralBlur(ao, SteppedDepth(w, h, 2.0f, 10.0f), s);
    // Control: the same AO edge on a continuous surface is smoothed (so the test can fail).
    const Plane smoothed = CrossBilateralBlur(ao, SteppedDepth(w, h, 2.0f, 2.0f), s);
    for (int y = 1; y < h; ++y) {
      EXPECT_NEAR(kept(w / 2 - 1, y), 0.2f, 1e-6f);
      EXPECT_NEAR(kept(w / 2, y), 0.9f, 1e-6f);
      EXPECT_GT(smoothed(w / 2 - 1, y), 0.3f);
      EXPECT_LT(smoothed(w / 2, y), 0.8f);
    }
    // Upsampling: the half-res AO has 0.2 on the near side, 0.9 on the far side.
    const GBuffer g = SteppedDepth(w + 1, h, 2.0f, 10.0f);  // odd width: the edge between samples
    Plane low((w + 2) / 2, (h + 1) / 2);
    for (int j = 0; j < low.height; ++j)
      for (int i = 0; i < low.width; ++i) low(i, j) = 2 * i < (w + 1) / 2 ? 0.2f : 0.9f;
    const Plane up = JointBilateralUpsample(low, g, s);
    for (int y = 1; y < h; ++y)
      for (int x = 0; x < w + 1; ++x) EXPECT_NEAR(up(x, y), x < (w + 1) / 2 ? 0.2f : 0.9f, 1e-6f) << x << "," << y;
  }
}

TEST(HbaoSettings, ValidateNamesTheField) {
  HbaoSettings s;
  s.directions = 0;
  try {
    s.Validate();
    FAIL() << "expected ao::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("directions"), std::string::npos);
  }
  s = HbaoSettings{};
  s.angleBiasRad = 1.6;
  EXPECT_THROW(s.Validate(), Error);
  s = HbaoSettings{};
  s.radiusWorld = 0.0;
  EXPECT_THROW(s.Validate(), Error);
  EXPECT_EQ(ParseHbaoPattern("4x4"), 4);
  EXPECT_EQ(ParseHbaoPattern("none"), 0);
  EXPECT_THROW(ParseHbaoPattern("4x3"), Error);
  EXPECT_THROW(ParseHbaoResolution("quarter"), Error);
}

TEST(HbaoSimdSelection, SelectAndReport) {
  const std::vector<std::string> available = AvailableSimdTargets();
  ASSERT_FALSE(available.empty());
  EXPECT_EQ(available.back(), "scalar");
  const std::pair<const char*, const char*> names[] = {
      {"avx3", "AVX3"}, {"avx2", "AVX2"}, {"sse4", "SSE4"}, {"scalar", "SCALAR"}};  // Debian builds 1.0.3 with HWY_BASELINE_SCALAR = HWY_SCALAR
  for (auto [option, hwyName] : names) {
    if (std::find(available.begin(), available.end(), option) == available.end()) continue;
    SelectSimdTarget(option);
    EXPECT_EQ(ActiveSimdTarget(), hwyName);
    // The selection survives another query (the 1.0.3 SupportedTargets() quirk).
    (void)AvailableSimdTargets();
    EXPECT_EQ(ActiveSimdTarget(), hwyName);
  }
  SelectSimdTarget("auto");
  EXPECT_THROW(SelectSimdTarget("neon"), Error);
}

}  // namespace
}  // namespace ao
