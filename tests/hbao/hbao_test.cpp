// HBAO unit tests: closed forms (open plane, crease), hard cases of DESIGN.md §6 that apply to a
// G-buffer, blur and upsampling invariants, settings and SIMD-target selection.
#include "ao/hbao/hbao.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>

#include "ao/core/constants.h"
#include "ao/core/error.h"
#include "hbao_checks.h"
#include "hbao_kernels.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

using test::Perspective;

void ExpectFiniteUnit(const Plane& p, const char* what) {
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const float v = p(x, y);
      ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f) << what << " at (" << x << ", " << y << ") = " << v;
    }
}

using test::MinValue;

using test::TiltedPlane;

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
    const HbaoSettings s =
        test::UnfilteredSettings(SsaoMethod::kHbao, 64, 128, std::numeric_limits<double>::infinity());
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
        const double toEdgeY =
            std::abs(sn) > 1e-12 ? (sn > 0 ? cam.height - (py + 0.5) : py + 0.5) / std::abs(sn) : 1e30;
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
      EXPECT_NEAR(got, exactO, bound) << "phi " << phi << " pixel " << px << " (quadrature " << quad << ", screen "
                                      << screen << ")";
      if (std::getenv("AO_HBAO_VERBOSE"))
        std::printf("crease phi %.2f px %d: HBAO O %.5f exact %.5f err %.5f bound %.5f (quad %.5f screen %.5f)\n", phi,
                    px, got, exactO, got - exactO, bound, quad, screen);
      EXPECT_LT(bound, 0.1);         // the bound is meaningful, not vacuous (measured 0.011 .. 0.058)
      EXPECT_GT(got, exactO - 0.1);  // and HBAO found the occluder at all
    }
  }
}

// Crease with angle bias beta (the bias rule of DESIGN.md §1: only directions more than beta above
// the tangent plane count; uniform weighting, W = 1, R = inf). (An infinite plane parallel to P's
// tangent plane cannot be tested this way: to see P the eye must lie between the planes, and then
// P's screen neighbourhood holds only the floor except across the vanishing line.)
// Orthographic view along face A's normal n_A, so HBAO's slices are the azimuthal slices of A's
// normal frame and sin t = 0 on A: HBAO's (1/2pi) Int (sin h - sin beta)^+ dpsi is then exactly
// the §1 quantity. Face B rises at rho = pi - phi (phi > 90 deg, so it never hides A); in the
// slice of azimuth psi (from the edge normal towards B) its horizon is h = atan(tan rho cos psi),
// so with c0 = tan beta / tan rho and psi0 = acos c0:
//   O_beta = (1/pi) [asin(sin rho sin psi0) - psi0 sin beta]   (beta = 0: rho/pi = 1 - phi/pi).
// Tolerance, from HBAO's discretisation: a double-precision model takes the exact elevation of
// every texel HBAO samples (same directions, steps and snapping), so model - exact is the whole
// discretisation error (directions, steps, texel snapping, the finite screen); HBAO must match the
// model to float rounding: kSinEpsilon (h0 raised by eps), depth rounding 2uD/F at one footprint,
// and ~16 ulps of arithmetic on sin h.
TEST(HbaoCrease, AngleBiasClosedFormWithinDiscretisation) {
  const double phi = 2.03;  // 116.3 deg, non-dyadic
  const double rho = kPi - phi, rise = 0.5 * (kPi - phi);
  const glm::dvec3 nA(std::sin(rise), std::cos(rise), 0.0);       // test::Crease's face A (id 0)
  const glm::dvec3 toEdge(std::cos(rise), -std::sin(rise), 0.0);  // along A, towards the edge
  const test::Intersector crease = test::Crease(phi);
  // Aim 0.65 beyond the edge so that B fills most of the screen (the edge near column 32).
  const glm::dvec3 target = 0.65 * toEdge;
  Camera cam = Camera::LookAt(target + 10.0 * nA, target, {0.0, 0.0, -1.0});
  cam.projection = Projection::kOrthographic;
  cam.width = 129;
  cam.height = 129;
  cam.orthoHeight = 2.58;  // F = 0.02 world units per pixel
  const GBuffer g = test::MakeGBuffer(cam, crease);
  const int py = 64;
  int edge = -1;  // first column of B in row py, with A to its left (or the mirror image)
  for (int x = 1; x < cam.width; ++x)
    if (g.id(x, py) != g.id(x - 1, py)) edge = x;
  ASSERT_GT(edge, 8);
  const bool bOnRight = g.id(edge, py) == 1;
  ASSERT_EQ(g.id(bOnRight ? edge - 1 : edge, py), 0);
  auto world = [&](int x, int y) {
    const Ray r = cam.PrimaryRay(x + 0.5, y + 0.5);
    const std::optional<test::AnalyticHit> hit = crease(r);
    return hit ? std::optional<glm::dvec3>(r.origin + hit->t * r.direction) : std::nullopt;
  };
  for (double biasDeg : {30.0, 0.0}) {
    const double beta = biasDeg * kPi / 180.0;
    HbaoSettings s = test::UnfilteredSettings(SsaoMethod::kHbao, 64, 128, std::numeric_limits<double>::infinity());
    s.angleBiasRad = beta;
    const HbaoResult r = RunHbao(g, s);
    const double c0 = std::tan(beta) / std::tan(rho), psi0 = std::acos(c0);
    const double exact = (std::asin(std::sin(rho) * std::sin(psi0)) - psi0 * std::sin(beta)) / kPi;
    // hbao.cpp: R = inf projects beyond any cap, so the step is the image diagonal (+1) / Ns,
    // rotation 0 and jitter 1 without a pattern.
    const double diag = std::sqrt(double(cam.width) * cam.width + double(cam.height) * cam.height) + 1.0;
    const float step = float(std::min(s.maxRadiusPx, diag) / double(s.steps));
    for (int offset : {1, 3, 7}) {  // P 0.5, 2.5 and 6.5 px from the edge
      const int px = bOnRight ? edge - offset : edge + offset - 1;
      const glm::dvec3 P = *world(px, py);
      double model = 0.0;
      for (int d = 0; d < s.directions; ++d) {
        const double theta = 2.0 * kPi * d / s.directions;
        const float dc = float(std::cos(theta)), ds = float(std::sin(theta));
        double best = std::sin(beta);
        for (int k = 0; k < s.steps; ++k) {
          const float rr = (float(k) + 1.0f) * step;
          const int tx = px + int(std::floor(0.5f + rr * dc)), ty = py + int(std::floor(0.5f + rr * ds));
          if (tx < 0 || ty < 0 || tx >= cam.width || ty >= cam.height || (tx == px && ty == py)) continue;
          const std::optional<glm::dvec3> Q = world(tx, ty);
          if (!Q) continue;
          best = std::max(best, glm::dot(*Q - P, nA) / glm::length(*Q - P));
        }
        model += best - std::sin(beta);
      }
      model /= s.directions;
      const double u = 0x1.0p-24, depth = 10.0, footprint = 0.02;
      const double eps = 8.0 * u * (depth / footprint + 1.0);  // hbao_kernels.h kSinEpsilonUlps
      const double floatTol = eps + 2.0 * u * depth / footprint + 16.0 * u;
      const double got = 1.0 - r.rawAccessibility(px, py);
      if (std::getenv("AO_HBAO_VERBOSE"))
        std::printf("crease bias %.0f deg, %d px from the edge: HBAO O %.6f model %.6f exact %.6f (tol %.2e)\n",
                    biasDeg, offset, got, model, exact, floatTol);
      EXPECT_NEAR(got, model, floatTol) << "bias " << biasDeg << " deg, pixel " << px;
      EXPECT_NEAR(got, exact, std::abs(model - exact) + floatTol) << "bias " << biasDeg << " deg, pixel " << px;
      EXPECT_LT(std::abs(model - exact), 0.05) << "the discretisation bound is meaningful, not vacuous";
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
    consider(test::HitPlane(r, wallN, 0.7, 2),
             [](glm::dvec3 p) { return std::abs(p.x + 1.1) < 0.6 && p.y > -0.4 && p.y < 0.9; });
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

// Face normals (HbaoNormals::kReconstruct) are cross(dP/du, dP/dv) of the gradient frame, whose
// tangent plane is that frame, so `tangent: normal` with them must give the gradient frame's AO up
// to the rounding of the slopes: about ten float operations, 1e-6 relative on slopes below ~10
// here, so ~1e-5 in sin t, and A is Lipschitz in sin t with constant <= 1 (the horizon sum is
// continuous in t). The G-buffer's exact normals on the sphere are another frame: the control
// that the comparison sees a change of frame. Both implementations, both resolutions, perspective
// and orthographic (the kernels' two branches).
TEST(HbaoTangents, FaceNormalsGiveTheGradientFrame) {
  for (const Camera& cam : {test::Perspective({0.4, 5.0, 3.0}, {0.0, 0.0, 0.0}, 133, 101),
                            test::Orthographic({0.4, 5.0, 3.0}, {0.0, 0.0, 0.0}, 131, 97, 3.3)}) {
    const GBuffer g = test::MakeGBuffer(cam, test::PlaneWithSphere({0.0, 0.0, 0.0}, 0.9));
    for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
      for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
        HbaoSettings s;
        s.resolution = res;
        s.implementation = impl;
        s.radiusWorld = 1.1;
        s.blurRadius = 0;
        const HbaoResult gradient = RunHbao(g, s);
        s.tangent = HbaoTangent::kNormal;
        s.normals = HbaoNormals::kReconstruct;
        const HbaoResult face = RunHbao(g, s);
        s.normals = HbaoNormals::kGBuffer;
        const HbaoResult exact = RunHbao(g, s);
        double faceDiff = 0.0, exactDiff = 0.0;
        for (std::size_t k = 0; k < gradient.rawAccessibility.size(); ++k) {
          faceDiff =
              std::max(faceDiff, double(std::abs(face.rawAccessibility.data[k] - gradient.rawAccessibility.data[k])));
          exactDiff =
              std::max(exactDiff, double(std::abs(exact.rawAccessibility.data[k] - gradient.rawAccessibility.data[k])));
        }
        const std::string what = std::string(cam.projection == Projection::kOrthographic ? "ortho " : "perspective ") +
                                 Name(res) + (impl == HbaoImplementation::kSimd ? " simd" : " twin");
        if (std::getenv("AO_HBAO_VERBOSE"))
          std::printf("tangents %s: max |dA| face normals %.3g, G-buffer normals %.3g\n", what.c_str(), faceDiff,
                      exactDiff);
        EXPECT_LE(faceDiff, 1e-5) << what;
        EXPECT_GT(exactDiff, 1e-3) << what << ": the sphere's normals must change the frame somewhere";
      }
    }
  }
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
    for (int x = 0; x < 37; ++x) EXPECT_EQ(blurred(x, 0), 1.0f) << "sky comes out as 1";
  }
}

// hbao.h: sky is 1 out of every stage, whatever the input holds there. Sky by every rule RunHbao
// uses: id < 0, and depth 0, negative, +Inf or NaN with an id that says hit.
TEST(HbaoFilters, SkyIsOneFromEveryStage) {
  const int w = 37, h = 23;
  GBuffer g = SteppedDepth(w, h, 2.0f, 2.3f);  // row 0 is sky (id -1, depth 0)
  const float odd[] = {0.0f, -1.0f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()};
  for (int k = 0; k < 4; ++k) g.depth(5 + 7 * k, 11) = odd[k];  // id stays >= 0 there
  auto sky = [&](int x, int y) { return y == 0 || (y == 11 && x >= 5 && (x - 5) % 7 == 0 && x < 5 + 7 * 4); };
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    for (int radius : {0, 3, 7}) {
      HbaoSettings s;
      s.implementation = impl;
      s.blurRadius = radius;
      const Plane blurred = CrossBilateralBlur(Plane(w, h, 0.37f), g, s);
      const Plane up = JointBilateralUpsample(Plane((w + 1) / 2, (h + 1) / 2, 0.37f), g, s);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const float want = sky(x, y) ? 1.0f : 0.37f;
          ASSERT_EQ(blurred(x, y), want) << "blur radius " << radius << " at " << x << "," << y;
          ASSERT_EQ(up(x, y), want) << "upsampling at " << x << "," << y;
        }
    }
  }
  // And the whole pipeline, at both resolutions, with and without the blur.
  for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
    for (int radius : {0, 7}) {
      HbaoSettings s;
      s.resolution = res;
      s.blurRadius = radius;
      const HbaoResult r = RunHbao(g, s);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (sky(x, y)) {
            ASSERT_EQ(r.accessibility(x, y), 1.0f) << Name(res) << " blur " << radius << " " << x << "," << y;
          }
    }
  }
}

// The h0 epsilon (hbao_kernels.h) comes from each pixel's own depth: filling the sky with an object
// far away (10^4 x the scene's depth, so its samples fail |S - P| <= R) must leave every other
// pixel's AO bit-identical, for both projections. Before, epsilon followed the image's largest
// depth: orthographic AO moved by up to 1e-2 (the epsilon cap) when the far object appeared.
// The object keeps 3 px away from the scene, so no tangent (one-sided differences), blur tap
// (weight cut off either way) or upsampling footprint (2 px) can tell it from sky.
TEST(HbaoEpsilon, FarObjectDoesNotChangeOtherPixels) {
  // A crease of 78.5 deg (non-dyadic) cut to |z| < 0.47: the rest of the screen is sky.
  const test::Intersector crease = test::Crease(1.37);
  auto scene = [&](const Ray& r) -> std::optional<test::AnalyticHit> {
    std::optional<test::AnalyticHit> hit = crease(r);
    if (hit && std::abs((r.origin + hit->t * r.direction).z) < 0.47) return hit;
    return std::nullopt;
  };
  Camera ortho = Camera::LookAt({0.0, 10.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
  ortho.projection = Projection::kOrthographic;
  ortho.width = 97;
  ortho.height = 81;
  ortho.orthoHeight = 1.9;
  const Camera persp = Perspective({0.4, 3.1, 1.3}, {0.0, 0.0, 0.0}, 97, 81);
  for (const Camera& cam : {ortho, persp}) {
    const bool isOrtho = cam.projection == Projection::kOrthographic;
    const GBuffer near = test::MakeGBuffer(cam, scene);
    GBuffer withFar = near;
    const int w = cam.width, h = cam.height;
    float maxDepth = 0.0f;
    for (float z : near.depth.data) maxDepth = std::max(maxDepth, z);
    int farPixels = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        bool clear = true;
        for (int dy = -3; dy <= 3; ++dy)
          for (int dx = -3; dx <= 3; ++dx) {
            const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
            clear = clear && near.IsSky(xx, yy);
          }
        if (!clear) continue;
        withFar.depth(x, y) = 1e4f * maxDepth;
        withFar.id(x, y) = 9;
        ++farPixels;
      }
    ASSERT_GT(farPixels, w * h / 4) << "the far object must be there";
    for (int variant = 0; variant < 4; ++variant) {
      HbaoSettings s;
      s.radiusWorld = 0.71;
      s.resolution = variant % 2 ? HbaoResolution::kHalf : HbaoResolution::kFull;
      s.implementation = variant >= 2 ? HbaoImplementation::kScalarTwin : HbaoImplementation::kSimd;
      s.offscreen = variant == 1 ? HbaoOffscreen::kUnoccluded : HbaoOffscreen::kClamp;
      const HbaoResult a = RunHbao(near, s), b = RunHbao(withFar, s);
      const int scale = s.resolution == HbaoResolution::kHalf ? 2 : 1;
      float minRaw = 1.0f;
      for (int y = 0; y < a.rawAccessibility.height; ++y)
        for (int x = 0; x < a.rawAccessibility.width; ++x) {
          if (near.IsSky(x * scale, y * scale)) continue;
          minRaw = std::min(minRaw, a.rawAccessibility(x, y));
          ASSERT_EQ(a.rawAccessibility(x, y), b.rawAccessibility(x, y))
              << (isOrtho ? "ortho" : "persp") << " variant " << variant << " raw AO at " << x << "," << y;
        }
      EXPECT_LT(minRaw, 0.9f) << "the crease must be occluded, or the comparison compares nothing";
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          if (!near.IsSky(x, y)) {
            ASSERT_EQ(a.accessibility(x, y), b.accessibility(x, y))
                << (isOrtho ? "ortho" : "persp") << " variant " << variant << " final AO at " << x << "," << y;
          }
    }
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

// hbao.h: a pixel whose projected radius is r < Ns pixels takes floor(r) steps, none below one
// pixel, and `samples` counts exactly the steps taken. An orthographic camera gives every pixel
// the same r = R * H / orthoHeight / scale, so the count has a closed form.
TEST(HbaoSteps, CappedByTheRadiusInPixels) {
  Camera cam = Camera::LookAt({0.1, 10.0, 0.2}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
  cam.projection = Projection::kOrthographic;
  cam.width = 45;
  cam.height = 37;
  cam.orthoHeight = 3.7;  // 10 pixels per world unit
  const GBuffer g = test::MakeGBuffer(cam, TiltedPlane());
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
      const int scale = res == HbaoResolution::kHalf ? 2 : 1;
      const int w = (45 + scale - 1) / scale, h = (37 + scale - 1) / scale;
      // radius in AO pixels: 0.7 (no work), 3.7 (3 steps), 5.99 (5 steps), 23 (all 6 steps)
      for (auto [radiusPx, stepsTaken] :
           {std::pair{0.7, 0}, std::pair{3.7, 3}, std::pair{5.99, 5}, std::pair{23.0, 6}}) {
        HbaoSettings s;
        s.implementation = impl;
        s.resolution = res;
        s.directions = 5;
        s.steps = 6;
        s.radiusWorld = radiusPx * scale / 10.0;
        const HbaoResult r = RunHbao(g, s);
        EXPECT_EQ(r.samples, std::int64_t(w) * h * 5 * stepsTaken)
            << Name(res) << " radius " << radiusPx << " px " << (impl == HbaoImplementation::kSimd ? "SIMD" : "twin");
        if (stepsTaken == 0) {
          EXPECT_EQ(MinValue(r.rawAccessibility), 1.0f) << "under one pixel of radius a pixel finds nothing";
          EXPECT_EQ(MinValue(r.accessibility), 1.0f);
        }
      }
    }
  }
}

// The filters' range weight (hbao_kernels.h): Schraudolph's 2^(-t / 2^23) is within [1, 1.0615]
// of the exact value (its maximum relative error is 2 / (e ln 2) - 1 = 6.15%, at a fraction
// 1/ln2 - 1 = 0.443 between powers of two), exact at integer exponents, 1 at t = 0, monotone,
// and exactly 0 from the cutoff exp(-40) on: never a denormal.
TEST(HbaoFilters, RangeWeightIsSchraudolphsExp) {
  using namespace hbao_detail;
  EXPECT_EQ(RangeWeightScalar(0.0f), 1.0f);
  EXPECT_EQ(RangeWeightScalar(float(3 << 23)), 0.125f);
  float previous = 2.0f;
  for (int i = 0; i <= 200000; ++i) {
    const float t = kRangeCutoff * float(i) / 200000.0f;
    const float w = RangeWeightScalar(t);
    const double exact = std::exp2(-double(t) / double(1 << 23));
    ASSERT_GE(w / exact, 1.0 - 1e-5) << t;  // 1e-5: the float rounding of 127 * 2^23 - t (ulp 64)
    ASSERT_LE(w / exact, 1.0615) << t;
    ASSERT_LE(w, previous) << t;
    ASSERT_TRUE(std::isnormal(w)) << t;
    previous = w;
  }
  EXPECT_EQ(RangeWeightScalar(std::nextafter(kRangeCutoff, INFINITY)), 0.0f);
  EXPECT_EQ(RangeWeightScalar(INFINITY), 0.0f);
  EXPECT_EQ(RangeWeightScalar(std::numeric_limits<float>::quiet_NaN()), 0.0f);
  // In the units the guide gives (s = k sqrt(log2 e 2^23)): weight(k ln ratio) ~ exp(-(k ln ratio)^2).
  const float s = kGuideScalePerSharpness;
  for (double x : {0.1, 0.37, 1.0, 2.3, 6.1}) {
    const float dd = float(x) * s;
    const double exact = std::exp(-x * x);
    EXPECT_NEAR(RangeWeightScalar(dd * dd) / exact, 1.03, 0.0315) << x;
  }
}

// The guide's ln (hbao_kernels.h): within 2e-7 relative (a few float ulps) of std::log over the
// depths a scene can have, continuous across powers of two and the sqrt(2) split.
TEST(HbaoFilters, GuideLogMatchesLog) {
  using namespace hbao_detail;
  for (double z = 1e-30; z < 1e30; z *= 1.0137) {
    const float zf = float(z);
    const double exact = std::log(double(zf));
    ASSERT_NEAR(LnScalar(zf), exact, 2e-7 * std::max(1.0, std::abs(exact)) + 1e-7) << zf;
  }
  for (float z : {1.0f, 2.0f, 0.5f, kSqrt2, 1024.0f}) {
    EXPECT_NEAR(LnScalar(std::nextafter(z, 0.0f)), LnScalar(z), 1e-6f) << z;
  }
  EXPECT_EQ(LnScalar(1.0f), 0.0f);
}

// EstimateHbaoBytes (hbao.h) is what the CLI checks against the memory limit: it must match what
// a run holds (the workspace's planes plus the result's two planes) within 1%, for every
// resolution, blur and cap (it repeats the planes' sizing rules; 1%: a plane's 16-float tail).
TEST(HbaoMemory, EstimateMatchesWhatARunHolds) {
  for (auto [w, h] : {std::pair{97, 61}, std::pair{320, 240}, std::pair{1, 1}}) {
    const Camera cam = Perspective({0.3, 0.2, 5.0}, {0.0, 0.0, 0.0}, w, h);
    const GBuffer g = test::MakeGBuffer(cam, TiltedPlane());
    for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf})
      for (int blur : {0, 7})
        for (double cap : {8.0, 64.0}) {
          HbaoSettings s;
          s.resolution = res;
          s.blurRadius = blur;
          s.maxRadiusPx = cap;
          HbaoWorkspace ws;
          HbaoResult r;
          RunHbao(g, s, ws, r);
          const double held =
              ws.BytesHeld() + 4.0 * (double(r.accessibility.data.size()) + r.rawAccessibility.data.size());
          const double est = EstimateHbaoBytes(w, h, s);
          EXPECT_NEAR(est / held, 1.0, 0.01) << w << "x" << h << " " << Name(res) << " blur " << blur << " cap " << cap;
        }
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
      {"avx3", "AVX3"},
      {"avx2", "AVX2"},
      {"sse4", "SSE4"},
      {"scalar", "SCALAR"}};  // Debian builds 1.0.3 with HWY_BASELINE_SCALAR = HWY_SCALAR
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
