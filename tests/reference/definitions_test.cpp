// The AO definitions closed_form_test.cpp does not reach: the `power:p` falloff, the `mentalray`
// cone (and a uniform cone), and shading normals, each against a closed form at a fixed seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "ao/core/constants.h"
#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

using test::Compare;
using test::ExpectMatches;
using test::LookCamera;
using test::RunReference;
using test::Truth;

using test::kH;
using test::kHeight;
using test::kW;
using test::OnFloorNearCentre;
constexpr std::uint64_t kSeed = 20240611;  // fixed before the first run

// O for the parallel plane at height h, k = h/R < 1, a cone of half-angle alpha around the normal
// (cosCone = cos alpha; 0 is the hemisphere) and W = 1 - s^p (p = inf: no falloff). A ray at angle
// theta (c = cos theta) meets the plane at t = h/c, within R iff c >= k, with s = k/c, so with
// lo = max(k, cos alpha):
//   uniform: O = 1/(1 - cos alpha)   int_lo^1 (1 - k^p c^-p) dc
//            = [c - k^p c^(1-p)/(1-p)]_lo^1                  / (1 - cos alpha)     (p != 1)
//   cosine:  O = 1/sin^2 alpha       int_lo^1 (1 - k^p c^-p) 2c dc
//            = [c^2 - 2 k^p c^(2-p)/(2-p)]_lo^1              / (1 - cos^2 alpha)   (p != 2)
// (cosine weighting normalised over the cone: its projected area is pi sin^2 alpha).
double PlaneOcclusion(Weighting w, double k, double p, double cosCone) {
  const double lo = std::max(k, cosCone);
  if (lo >= 1.0) return 0.0;
  const bool none = std::isinf(p);
  if (w == Weighting::kUniform) {
    auto f = [&](double c) { return none ? c : c - std::pow(k, p) * std::pow(c, 1.0 - p) / (1.0 - p); };
    return (f(1.0) - f(lo)) / (1.0 - cosCone);
  }
  auto f = [&](double c) { return none ? c * c : c * c - 2.0 * std::pow(k, p) * std::pow(c, 2.0 - p) / (2.0 - p); };
  return (f(1.0) - f(lo)) / (1.0 - cosCone * cosCone);
}

// The same integral by composite Simpson over c in [lo, 1]: guards the antiderivatives above
// against a slip (the integrand is smooth on [lo, 1], lo >= 0.28 here, so 2000 panels leave an
// error ~h^4 ~ 1e-13, far below the 1e-9 the check allows).
double PlaneOcclusionQuadrature(Weighting w, double k, double p, double cosCone) {
  const double lo = std::max(k, cosCone);
  if (lo >= 1.0) return 0.0;
  auto g = [&](double c) {
    const double wt = std::isinf(p) ? 1.0 : 1.0 - std::pow(k / c, p);
    return w == Weighting::kUniform ? wt : wt * 2.0 * c;
  };
  constexpr int kPanels = 2000;  // even
  const double step = (1.0 - lo) / kPanels;
  double sum = g(lo) + g(1.0);
  for (int i = 1; i < kPanels; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * g(lo + i * step);
  const double integral = sum * step / 3.0;
  return integral / (w == Weighting::kUniform ? 1.0 - cosCone : 1.0 - cosCone * cosCone);
}

// Camera above the single-sided, downward-facing ceiling: primary rays cull its back and see the
// floor; AO rays are blocked by both sides (default aoRaySides "both"). As closed_form_test.cpp.
Camera AboveCamera() { return LookCamera({0.1, 3.0, 0.7}, {0.0, 0.0, 0.0}, kW, kH, 45.0); }

struct PlaneCase {
  std::string name;
  AoDefinition definition;
  double expectedO;
};

void RunPlaneCases(const std::vector<PlaneCase>& cases) {
  const Scene s = test::ParallelPlanes(kHeight, /*ceilingFacesDown=*/true);
  for (const PlaneCase& c : cases) {
    ReferenceSettings rs;
    rs.definition = c.definition;
    rs.spp = 256;
    rs.seed = kSeed;
    const auto run = RunReference(s, AboveCamera(), rs);
    ExpectMatches(Compare(run, [&](const PrimaryHit& h) { return OnFloorNearCentre(h, 1.0 - c.expectedO); }),
                  c.name.c_str());
  }
}

AoDefinition Definition(Weighting w, double radius, const std::string& falloff, double coneRad = 0.5 * kPi) {
  AoDefinition d;
  d.weighting = w;
  d.radiusWorld = radius;
  d.falloff = Falloff::Parse(falloff);
  d.coneHalfAngleRad = coneRad;
  d.Validate();
  return d;
}

TEST(Definitions, ClosedFormAgreesWithQuadrature) {
  // Includes the no-falloff and quadratic cases closed_form_test.cpp derives by hand, so this also
  // pins PlaneOcclusion to DESIGN.md §5 (O_uni = 1 - k, O_cos = 1 - k^2).
  const double inf = std::numeric_limits<double>::infinity();
  const double k = kHeight;
  EXPECT_NEAR(PlaneOcclusion(Weighting::kUniform, k, inf, 0.0), 1.0 - k, 1e-12);
  EXPECT_NEAR(PlaneOcclusion(Weighting::kCosine, k, inf, 0.0), 1.0 - k * k, 1e-12);
  EXPECT_NEAR(PlaneOcclusion(Weighting::kUniform, k, 2.0, 0.0), (1.0 - k) * (1.0 - k), 1e-12);
  for (Weighting w : {Weighting::kUniform, Weighting::kCosine}) {
    for (double p : {0.6, 1.7, 3.3}) {
      for (double cosCone : {0.0, std::cos(0.6 * 0.5 * kPi), std::cos(0.83 * 0.5 * kPi)}) {
        for (double kk : {kHeight, kHeight / 1.3}) {
          EXPECT_NEAR(PlaneOcclusion(w, kk, p, cosCone), PlaneOcclusionQuadrature(w, kk, p, cosCone), 1e-9)
              << Name(w) << " p " << p << " cos cone " << cosCone << " k " << kk;
        }
      }
    }
  }
}

// --- power:p falloff, W = 1 - (t/R)^p, full hemisphere. Exponents on both sides of 1 and 2 (the
// linear and quadratic falloffs closed_form_test.cpp covers), non-integer so no special-cased code
// path can stand in for the general one; two radii (k = 0.37 and 0.37/1.3).
TEST(Definitions, PowerFalloffParallelPlane) {
  std::vector<PlaneCase> cases;
  for (const auto& [w, radius, p] :
       {std::tuple{Weighting::kUniform, 1.0, 1.7}, std::tuple{Weighting::kCosine, 1.3, 3.3},
        std::tuple{Weighting::kUniform, 1.3, 0.6}, std::tuple{Weighting::kCosine, 1.0, 0.6}}) {
    char name[48];
    std::snprintf(name, sizeof name, "%s power:%.1f R %.1f", Name(w), p, radius);
    cases.push_back(
        {name, Definition(w, radius, "power:" + std::to_string(p)), PlaneOcclusion(w, kHeight / radius, p, 0.0)});
  }
  RunPlaneCases(cases);
}

// --- mentalray: cosine weighting within a cone of half-angle spread*pi/2, normalised over the cone
// (pi sin^2 alpha), W = 1 - s^p. spread 0.6 puts the whole cone inside the reach (cos alpha = 0.588
// > k = 0.37: every ray hits within R); spread 0.83 cuts the reach boundary (cos alpha = 0.264 < k).
// A uniform cone (normalised by its solid angle) checks the other normalisation.
TEST(Definitions, MentalRayConeParallelPlane) {
  const double cos06 = std::cos(0.6 * 0.5 * kPi), cos083 = std::cos(0.83 * 0.5 * kPi);
  RunPlaneCases({
      {"mentalray spread 0.6 p 1.7", PresetMentalRay(1.0, 0.6, 1.7),
       PlaneOcclusion(Weighting::kCosine, kHeight, 1.7, cos06)},
      {"mentalray spread 0.83 p 3.3", PresetMentalRay(1.0, 0.83, 3.3),
       PlaneOcclusion(Weighting::kCosine, kHeight, 3.3, cos083)},
      {"mentalray spread 0.83 R 1.3", PresetMentalRay(1.3, 0.83, 1.7),
       PlaneOcclusion(Weighting::kCosine, kHeight / 1.3, 1.7, cos083)},
      {"uniform cone 0.83 p 1.7", Definition(Weighting::kUniform, 1.0, "power:1.7", 0.83 * 0.5 * kPi),
       PlaneOcclusion(Weighting::kUniform, kHeight, 1.7, cos083)},
  });
}

// --- Shading normals on an open plane. Policy (DESIGN.md §2, being implemented): directions are
// sampled around the shading normal n_s; one with dot(dir, n_g) <= 0 lies below the geometric
// tangent plane and counts as occluded at distance 0 (value W(0) = 1) without a ray, because the
// surface itself blocks it. With n_s tilted by alpha from n_g and nothing else in reach, O is the
// weighted measure of the lune between the two hemispheres' boundaries:
//   uniform: its solid angle 2 alpha over 2 pi: O = alpha/pi;
//   cosine: projected onto the disk around n_s, the boundary great circle (normal n_g, tilted by
//   alpha) becomes a half-ellipse of semi-axes cos alpha and 1, leaving half the disk minus half the
//   ellipse: O = (pi/2 - pi cos alpha/2)/pi = (1 - cos alpha)/2.
// Every sample value is then exactly 0 or 1 (an untraced 1 or a traced miss), so the count of
// untraced samples equals the sum over pixels of O_pixel * spp: samples - raysTraced, exactly
// (up to the float storage of A: < 2^-24 * spp per pixel, < 0.05 samples over the image).
Mesh TiltedNormalPlane(double alphaRad) {
  Mesh m = test::PlaneY(0.0, 50.0, 9);  // 50: no edge within sight of the camera's footprint
  m.normals.assign(m.positions.size(), glm::vec3(float(std::sin(alphaRad)), float(std::cos(alphaRad)), 0.0f));
  return m;
}

TEST(Definitions, ShadingNormalsBelowGeometricPlaneCountAsOccluded) {
  // 0.61 rad (35 deg): non-dyadic, and a tilt large enough that O (0.19 uniform, 0.09 cosine) is far
  // from the 0 a policy that traced those rays through the plane (or dropped them) would give.
  const double alpha = 0.61;
  // The tilt is stored in float normals: the angle the code sees differs by ~1e-7 rad, O by
  // ~1e-7/pi, far below the image-mean stderr (~1e-4): no allowance.
  const glm::dmat4 tilt = glm::rotate(glm::dmat4(1.0), 0.4177, glm::normalize(glm::dvec3(0.3, 0.2, 0.9)));
  struct Case {
    const char* name;
    glm::dmat4 xf;
    Weighting w;
    double radius;
    Falloff::Kind falloff;
  } cases[] = {
      // An object-space tilt, then the same plane rotated (normals through the instance's normal
      // matrix); finite R with quadratic falloff gives the same O because W(0) = 1.
      {"uniform", glm::dmat4(1.0), Weighting::kUniform, std::numeric_limits<double>::infinity(), Falloff::Kind::kNone},
      {"cosine R 2.7 quadratic", glm::dmat4(1.0), Weighting::kCosine, 2.7, Falloff::Kind::kQuadratic},
      {"rotated uniform R 2.7 quadratic", tilt, Weighting::kUniform, 2.7, Falloff::Kind::kQuadratic},
      {"rotated cosine", tilt, Weighting::kCosine, std::numeric_limits<double>::infinity(), Falloff::Kind::kNone},
  };
  for (const Case& c : cases) {
    Scene s;
    s.source = "test:shading-normals";
    test::AddMesh(s, TiltedNormalPlane(alpha), c.xf);
    const glm::dvec3 target(c.xf * glm::dvec4(0.3, 0, -0.2, 1)), eye(c.xf * glm::dvec4(1.1, 2.3, 3.4, 1));
    const Camera cam = LookCamera(eye, target, kW, kH, 70.0);
    ReferenceSettings rs;
    rs.definition.weighting = c.w;
    rs.definition.radiusWorld = c.radius;
    rs.definition.falloff.kind = c.falloff;
    rs.definition.normals = NormalSource::kShading;
    rs.spp = 256;
    rs.seed = kSeed;
    const auto run = RunReference(s, cam, rs);
    const double o = c.w == Weighting::kUniform ? alpha / kPi : 0.5 * (1.0 - std::cos(alpha));
    ExpectMatches(Compare(run, [&](const PrimaryHit&) { return std::optional<Truth>(Truth{1.0 - o}); }), c.name);
    double untracedFromImage = 0.0;
    for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
      if (run.hits.hits[i].IsSky()) continue;
      untracedFromImage += (1.0 - double(run.ref.image.accessibility.data[i])) * double(run.ref.image.spp.data[i]);
    }
    const double untraced = double(run.ref.stats.samples - run.ref.stats.raysTraced);
    std::printf("%-32s samples %lld, rays %lld, untraced %.0f, from the image %.2f\n", c.name,
                static_cast<long long>(run.ref.stats.samples), static_cast<long long>(run.ref.stats.raysTraced),
                untraced, untracedFromImage);
    // 0.5: the counts are integers; the float storage error is < 0.05 (above).
    EXPECT_NEAR(untraced, untracedFromImage, 0.5)
        << c.name << ": directions below the geometric plane must score 1 without a ray";
  }
}

}  // namespace
}  // namespace ao
