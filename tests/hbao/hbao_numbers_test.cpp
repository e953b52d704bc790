// HBAO's numbers beyond the open plane (issue 11's review): the falloff against its integral on a
// crease, the default off-screen policy on a floor that leaves the screen, and the default
// pipeline (half resolution + 4x4 pattern + blur) against the Embree reference within a bound
// derived from the run's own spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <vector>

#include "ao/core/constants.h"
#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"
#include "heightfield_reference.h"

namespace ao {
namespace {

// The crease of HbaoCrease.AngleBiasClosedFormWithinDiscretisation (hbao_test.cpp), with the
// quadratic falloff W(s) = 1 - s^2 (NVIDIA's HBAO shader) and a finite R. Viewed orthographically
// along face A's normal, HBAO's slices are A's azimuthal slices; in the slice of azimuth psi (from
// the edge normal towards B) the screen point at distance s from P (on A, e from the edge) is A
// itself for s cos psi < e and else the point of B at height z = (s cos psi - e) tan rho above
// A, 3D distance d = sqrt(s^2 + z^2); its elevation sin h = z / d rises monotonically with s. So
// the continuous HBAO term of the slice is the Stieltjes integral
//   O_psi = Int_{s0}^{s_R} W(d(s) / R) d(sin h(s)),  s0 = e / cos psi, d(s_R) = R,
// and O = (1 / 2 pi) Int O_psi dpsi, evaluated here by quadrature in double precision (the
// "closed form": no screen, no texels). HBAO must equal a double-precision model that takes the
// exact positions of the texels HBAO samples (same directions, step rule, snapping, falloff
// applied per rise) to float rounding, and the model's distance to the integral is the whole
// discretisation error, which must be small for the test to mean something.
TEST(HbaoFalloff, QuadraticFalloffOnACreaseMatchesItsIntegral) {
  const double phi = 2.03;  // 116.3 deg, non-dyadic
  const double rho = kPi - phi, rise = 0.5 * (kPi - phi);
  const glm::dvec3 nA(std::sin(rise), std::cos(rise), 0.0);       // test::Crease's face A (id 0)
  const glm::dvec3 toEdge(std::cos(rise), -std::sin(rise), 0.0);  // along A, towards the edge
  const test::Intersector crease = test::Crease(phi);
  const glm::dvec3 target = 0.65 * toEdge;
  Camera cam = Camera::LookAt(target + 10.0 * nA, target, {0.0, 0.0, -1.0});
  cam.projection = Projection::kOrthographic;
  cam.width = 129;
  cam.height = 129;
  cam.orthoHeight = 2.58;  // F = 0.02 world units per pixel
  const GBuffer g = test::MakeGBuffer(cam, crease);
  const int py = 64;
  int edge = -1;
  for (int x = 1; x < cam.width; ++x)
    if (g.id(x, py) != g.id(x - 1, py)) edge = x;
  ASSERT_GT(edge, 8);
  const bool bOnRight = g.id(edge, py) == 1;
  auto world = [&](int x, int y) {
    const Ray r = cam.PrimaryRay(x + 0.5, y + 0.5);
    const std::optional<test::AnalyticHit> hit = crease(r);
    return hit ? std::optional<glm::dvec3>(r.origin + hit->t * r.direction) : std::nullopt;
  };
  const double R = 0.6;  // 30 pixels: every step stays on screen from the pixels below
  HbaoSettings s = test::UnfilteredSettings(SsaoMethod::kHbao, 64, 30, R);
  s.angleBiasRad = 0.0;
  s.falloff = Falloff{Falloff::Kind::kQuadratic, 1.0};
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    s.implementation = impl;
    const HbaoResult r = RunHbao(g, s);
    // hbao.cpp: the projected radius R / F pixels, min(Ns, floor(r)) steps of r / n, jitter 1.
    const float radiusPx = float(R / 0.02);
    const float nSteps = std::min(float(s.steps), std::floor(radiusPx));
    const float step = radiusPx / nSteps;
    for (int offset : {2, 6, 15}) {  // P 1.5, 5.5 and 14.5 px from the edge
      const int px = bOnRight ? edge - offset : edge + offset - 1;
      const glm::dvec3 P = *world(px, py);
      const double e = (offset - 0.5) * 0.02;
      double model = 0.0, exact = 0.0;
      for (int d = 0; d < s.directions; ++d) {
        const double theta = 2.0 * kPi * d / s.directions;
        const float dc = float(std::cos(theta)), ds = float(std::sin(theta));
        double best = 0.0, wao = 0.0;
        for (int k = 0; k < int(nSteps); ++k) {
          const float rr = (float(k) + 1.0f) * step;
          const int tx = px + int(std::floor(0.5f + rr * dc)), ty = py + int(std::floor(0.5f + rr * ds));
          if (tx < 0 || ty < 0 || tx >= cam.width || ty >= cam.height) continue;
          const std::optional<glm::dvec3> Q = world(tx, ty);
          if (!Q) continue;
          const double dist = glm::length(*Q - P);
          if (!(dist > 0.0) || dist > R) continue;
          const double elev = glm::dot(*Q - P, nA) / dist;
          if (elev > best) {
            wao += (1.0 - dist * dist / (R * R)) * (elev - best);
            best = elev;
          }
        }
        model += wao;
      }
      model /= s.directions;
      // The integral: psi by the midpoint rule (4096 slices), s by the trapezoid rule on sin h.
      const int kPsi = 4096, kS = 4000;
      for (int i = 0; i < kPsi; ++i) {
        const double psi = -0.5 * kPi + kPi * (i + 0.5) / kPsi;  // cos psi > 0: B is ahead
        const double c = std::cos(psi), s0 = e / c;
        auto at = [&](double sd) {
          const double z = (sd * c - e) * std::tan(rho);
          const double dist = std::sqrt(sd * sd + z * z);
          return std::pair{z / dist, dist};
        };
        // s_R: where the distance reaches R (bisection; d grows with s past s0).
        if (at(s0).second >= R) continue;
        double lo = s0, hi = R;
        for (int it = 0; it < 100; ++it) (at(0.5 * (lo + hi)).second < R ? lo : hi) = 0.5 * (lo + hi);
        double o = 0.0;
        auto [prevSin, prevD] = at(s0);
        for (int k = 1; k <= kS; ++k) {
          const auto [sinH, dist] = at(s0 + (lo - s0) * k / kS);
          const double wMid = 1.0 - 0.25 * (dist + prevD) * (dist + prevD) / (R * R);
          o += wMid * (sinH - prevSin);
          prevSin = sinH, prevD = dist;
        }
        exact += o * (kPi / kPsi);
      }
      exact /= 2.0 * kPi;
      // Float rounding as in the bias test (hbao_test.cpp): epsilon on h0, depth rounding 2uD/F at
      // one footprint, ~16 ulps on sin h, and the float falloff weight (<= 4 ulps of 1) on each of
      // at most 30 rises.
      const double u = 0x1.0p-24, depth = 10.0, footprint = 0.02;
      const double eps = 8.0 * u * (depth / footprint + 1.0);
      const double floatTol = eps + 2.0 * u * depth / footprint + 16.0 * u + 30 * 4.0 * u;
      const double got = 1.0 - r.rawAccessibility(px, py);
      if (std::getenv("AO_HBAO_VERBOSE"))
        std::printf("falloff crease, %d px from the edge: HBAO O %.6f model %.6f integral %.6f (tol %.2e)\n", offset,
                    got, model, exact, floatTol);
      EXPECT_NEAR(got, model, floatTol) << "pixel " << px;
      EXPECT_NEAR(got, exact, std::abs(model - exact) + floatTol) << "pixel " << px;
      EXPECT_LT(std::abs(model - exact), 0.02) << "the discretisation is small: the test means something";
      EXPECT_GT(exact, 0.02) << "the falloff leaves occlusion to measure";
    }
  }
}

// hbao.h's default off-screen policy, `unoccluded`, never invents occlusion: on a floor that
// fills the frame and recedes past its top edge, every pixel is exactly 1 at any bias. `clamp`
// (the original's texture clamp) does not: a sample beyond the top edge is read from the edge
// row, a point of the floor that lies off the slice, at an azimuth whose elevation is above the
// slice's tangent, so the rows within a radius of the top edge darken at 0 deg of bias (and less
// at 30 deg); rows farther from the edge than the radius stay exactly 1 under both policies.
TEST(HbaoOffscreen, DefaultNeverInventsOcclusionOnAFloorLeavingTheScreen) {
  Camera cam = Camera::LookAt({0.0, 2.0, 2.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  cam.width = 160;
  cam.height = 120;
  cam.yfovRad = 60.0 * kPi / 180.0;
  const GBuffer g = test::MakeGBuffer(cam, [](const Ray& r) { return test::HitPlane(r, {0, 1, 0}, 0.0, 0); });
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) ASSERT_FALSE(g.IsSky(x, y)) << "the floor must fill the frame";
  EXPECT_EQ(HbaoSettings{}.offscreen, HbaoOffscreen::kUnoccluded) << "hbao.h documents unoccluded as the default";
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
      for (double biasDeg : {0.0, 30.0}) {
        HbaoSettings s;  // the defaults: pattern, blur, radius cap
        s.implementation = impl;
        s.resolution = res;
        s.radiusWorld = 0.3;
        s.angleBiasRad = biasDeg * kPi / 180.0;
        const HbaoResult def = RunHbao(g, s);
        EXPECT_EQ(*std::min_element(def.accessibility.data.begin(), def.accessibility.data.end()), 1.0f)
            << "unoccluded, bias " << biasDeg;
        s.offscreen = HbaoOffscreen::kClamp;
        const HbaoResult clamp = RunHbao(g, s);
        float topMin = 1.0f, bottomHalfMin = 1.0f;
        for (int y = 0; y < cam.height; ++y)
          for (int x = 0; x < cam.width; ++x) {
            if (y < 8) topMin = std::min(topMin, clamp.accessibility(x, y));
            if (y >= cam.height / 2) bottomHalfMin = std::min(bottomHalfMin, clamp.accessibility(x, y));
          }
        if (std::getenv("AO_HBAO_VERBOSE"))
          std::printf("floor leaving the top edge, bias %.0f: clamp min A %.4f in the top rows\n", biasDeg, topMin);
        // Measured 0.91 here with the default blur (0.67 at 320x240 without it): the failure is
        // large, not rounding.
        if (biasDeg == 0.0) {
          EXPECT_LT(topMin, 0.95f) << "clamp at 0 deg darkens the rows at the top edge";
        }
        // The radius projects to < 20 px at the bottom half's depths: those pixels cannot reach the
        // edge, so clamp must leave them exactly 1 too (the policy acts only at the edge).
        EXPECT_EQ(bottomHalfMin, 1.0f) << "clamp, bias " << biasDeg;
      }
    }
  }
}

// The default pipeline (half resolution, 4x4 rotation/jitter pattern, 15x15 blur; 6 x 6) on the
// orthographic heightfield, against the Embree `uniform` reference within R. HBAO's horizon within
// R is exactly the heightfield's uniform AO (hbao_reference_test.cpp), so its error is sampling
// and filtering only. Bound on the image mean, derived from the run's own spread:
//   |mean X - mean R| <= |mean Xc - mean R|          the converged quadrature's bias (Xc: full
//                                                      resolution, 64 directions, 12 steps)
//                      + 3 sigma_seed                  the pattern's randomness: the spread of
//                                                      mean X over 8 pattern seeds
//                      + 3 sqrt(sum se^2) / N         the reference's noise in its mean
//                      + 3 std(Xc) / sqrt(N / 4)       half resolution averages a quarter of the
//                                                      pixels (a subsample of the field)
// (The blur does not lower the per-pixel RMSE here: 0.0141 against 0.0100 without it, because the
// 15x15 kernel smooths the terrain's own detail at 96x96: the budget's filtering term.)
TEST(HbaoPipeline, DefaultPipelineWithinDerivedBoundOfReference) {
  test::HeightfieldReferenceSpec spec;
  spec.pixels = 96;
  spec.weighting = Weighting::kUniform;
  spec.radiusWorld = 0.5;  // 12 px at 96 px / 4 units: HBAO's 6 half-res steps are 1 px apart
  spec.stderrTarget = 0.01;
  spec.spp = 1 << 14;
  spec.seed = 3;
  const test::HeightfieldReference h = test::MakeHeightfieldReference(spec);
  const Camera& cam = h.cam;
  const GBuffer& g = h.g;
  const ReferenceResult& ref = h.ref;

  HbaoSettings s;  // the defaults: 6 x 6, half resolution, 4x4 pattern, blur radius 7
  s.radiusWorld = 0.5;
  s.falloff = Falloff{};
  auto meanOf = [&](const Plane& p) {
    double sum = 0.0;
    int n = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        if (!g.IsSky(x, y)) sum += p(x, y), ++n;
    return sum / n;
  };
  auto rmse = [&](const Plane& p) {
    double ss = 0.0;
    int n = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        if (!g.IsSky(x, y)) ss += std::pow(double(p(x, y)) - ref.image.accessibility(x, y), 2), ++n;
    return std::sqrt(ss / n);
  };
  const double meanRef = meanOf(ref.image.accessibility);
  double se2 = 0.0;
  int n = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      if (!g.IsSky(x, y)) se2 += std::pow(double(ref.image.stdError(x, y)), 2), ++n;
  ASSERT_GT(n, cam.width * cam.height / 2);
  HbaoSettings c = s;
  c.directions = 64;
  c.steps = 12;
  c.resolution = HbaoResolution::kFull;
  c.patternSize = 0;
  c.blurRadius = 0;
  const HbaoResult conv = RunHbao(g, c);
  const double meanConv = meanOf(conv.accessibility);
  double var = 0.0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      if (!g.IsSky(x, y)) var += std::pow(double(conv.accessibility(x, y)) - meanConv, 2);
  const double stdConv = std::sqrt(var / n);
  std::vector<double> means;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    s.patternSeed = seed;
    means.push_back(meanOf(RunHbao(g, s).accessibility));
  }
  double mm = 0.0, sv = 0.0;
  for (double m : means) mm += m / means.size();
  for (double m : means) sv += (m - mm) * (m - mm) / (means.size() - 1);
  s.patternSeed = 1;
  const HbaoResult def = RunHbao(g, s);
  const double bound = std::abs(meanConv - meanRef) + 3.0 * std::sqrt(sv) + 3.0 * std::sqrt(se2) / n +
                       3.0 * stdConv / std::sqrt(n / 4.0);
  const double err = std::abs(meanOf(def.accessibility) - meanRef);
  HbaoSettings noBlur = s;
  noBlur.blurRadius = 0;
  const double rmseDefault = rmse(def.accessibility), rmseNoBlur = rmse(RunHbao(g, noBlur).accessibility);
  const double meanNoBlur = meanOf(RunHbao(g, noBlur).accessibility);
  if (std::getenv("AO_HBAO_VERBOSE"))
    std::printf(
        "default pipeline on the heightfield: |mean error| %.5f (bound %.5f: converged %.5f, seeds %.5f), "
        "RMSE %.4f (no blur %.4f), mean A %.4f, blur moves the mean by %.5f\n",
        err, bound, std::abs(meanConv - meanRef), std::sqrt(sv), rmseDefault, rmseNoBlur, meanRef,
        std::abs(meanOf(def.accessibility) - meanNoBlur));
  EXPECT_LT(meanRef, 0.95) << "the terrain must be occluded enough for the test to mean something";
  EXPECT_LE(err, bound);
  EXPECT_LT(bound, 0.03) << "the bound is meaningful, not vacuous";
  // The blur is a normalised weighted average: it moves the image mean by far less than the
  // pattern's own spread allows (3 sigma_seed), or it has a bug in its weights.
  EXPECT_LE(std::abs(meanOf(def.accessibility) - meanNoBlur), 3.0 * std::sqrt(sv));  // measured 0.00019
}

}  // namespace
}  // namespace ao
