// GTAO unit tests (hbao.h, SsaoMethod::kGtao / kGtaoBitmask): the open plane is exactly open, the
// crease's cosine closed form (DESIGN.md §5) within a derived discretisation bound, the bitmask
// with infinite thickness reproduces the horizon method up to its sector quantisation, and a finite
// thickness removes the infinite shadow of a thin slab (against the analytic view factor).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>

#include "ao/core/constants.h"
#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool Verbose() { return std::getenv("AO_HBAO_VERBOSE") != nullptr; }

using test::Perspective;

// The GTAO settings of a closed-form test: W = 1 (GTAO takes no falloff), no blur.
HbaoSettings GtaoSettingsFor(SsaoMethod method) {
  HbaoSettings s;
  s.method = method;
  s.falloff = Falloff{};
  s.blurRadius = 0;
  return s;
}

using test::MinValue;

TEST(GtaoOpenPlane, ExactlyOneEverywhere) {
  // A tilted plane (normal (0.3, 1, 0.2), no dyadic angles) seen frontal-ish, oblique, grazing and
  // orthographically: every sample lies on the tangent plane, so within float rounding of it, and
  // none may register (the epsilon margin); A = sum v / sum u is then exactly 1 for both methods.
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, 1.0, 0.2));
  const test::Intersector plane = [n](const Ray& r) { return test::HitPlane(r, n, 0.0, 0); };
  Camera ortho = Camera::LookAt({1.1, 6.0, 2.3}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  ortho.projection = Projection::kOrthographic;
  ortho.orthoHeight = 3.7;
  ortho.width = 97;
  ortho.height = 71;
  const Camera cams[] = {Perspective({0.4, 5.0, 3.0}, {0.0, 0.0, 0.0}, 160, 120),
                         Perspective({2.3, 1.7, 6.1}, {-1.0, 0.0, -2.0}, 123, 77),
                         Perspective({0.0, 0.17, 6.0}, {0.0, 0.0, -14.0}, 160, 120), ortho};
  int runs = 0;
  for (const Camera& cam : cams) {
    const GBuffer g = test::MakeGBuffer(cam, plane);
    for (SsaoMethod method : {SsaoMethod::kGtao, SsaoMethod::kGtaoBitmask}) {
      for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
        for (HbaoTangent tangent : {HbaoTangent::kGradient, HbaoTangent::kNormal}) {
          for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
            HbaoSettings s = GtaoSettingsFor(method);
            s.resolution = res;
            s.tangent = tangent;
            s.implementation = impl;
            s.radiusWorld = 3.1;
            s.gtao.thicknessWorld = 0.37;
            s.offscreen = HbaoOffscreen::kUnoccluded;
            s.blurRadius = 7;  // the pattern is on (4x4 default); the blur of a constant stays 1
            const HbaoResult r = RunHbao(g, s);
            EXPECT_EQ(MinValue(r.rawAccessibility), 1.0f)
                << cam.width << "x" << cam.height << " " << Name(method) << " " << Name(res) << " " << Name(tangent)
                << " " << r.target;
            EXPECT_EQ(MinValue(r.accessibility), 1.0f);
            EXPECT_GT(r.samples, 0);  // the pixels did search (and found nothing)
            ++runs;
          }
        }
      }
    }
  }
  EXPECT_EQ(runs, 64);
}

// 2 |n_p| (a(h0) + a(h1)) in double, from the horizon cosines (gtao_math.h, SliceWeight).
double SliceWeightD(double nu, double nv, double c0, double c1) {
  auto f = [](double c) { return std::acos(c) - c * std::sqrt(std::max(0.0, 1.0 - c * c)); };
  return nv * (2.0 - c0 * c0 - c1 * c1) + nu * (f(c1) - f(c0));
}

// The self-normalisation A = sum v / sum u (gtao_scalar.cpp): u_d / 2 = |n_p| (cos g + g sin g)
// is not 1 per slice for a tilted normal, but its mean over the slice angles is exactly 1 in the
// continuum (the cosine integral of the whole hemisphere), so the ratio converges to the
// cosine-weighted AO. With V = (0, 0, 1), U = (cos p, sin p, 0) and n at tilt t, azimuth a:
// nu = sin t cos(p - a), nv = cos t. The midpoint rule over p's period integrates this smooth
// periodic function to far below 1e-6 with 64 slices (smooth while the normal is not grazing).
TEST(GtaoNormalisation, UnoccludedSliceWeightsAverageToOne) {
  for (double tilt : {0.0, 0.37, 0.91, 1.43, 1.5707}) {
    for (int slices : {3, 64}) {
      double mean = 0.0, maxDev = 0.0;
      for (int d = 0; d < slices; ++d) {
        const double p = kPi * (d + 0.5) / slices;
        const double nu = std::sin(tilt) * std::cos(p - 0.29), nv = std::cos(tilt);
        const double sinG = nu / std::sqrt(nu * nu + nv * nv);
        const double u = 0.5 * SliceWeightD(nu, nv, sinG, -sinG);
        mean += u / slices;
        maxDev = std::max(maxDev, std::abs(u - 1.0));
      }
      // At grazing (nv -> 0) |n_p| = |nu| has kinks, and the midpoint rule's error is O(1 / N^2):
      // (pi / 64)^2 / 24 * |jump of the derivative, ~2| = 2e-4.
      if (slices == 64) {
        EXPECT_NEAR(mean, 1.0, tilt < 1.5 ? 1e-6 : 2e-4) << "tilt " << tilt;
      }
      if (tilt > 0.9) {
        EXPECT_GT(maxDev, 0.1) << "a tilted normal's slices differ: the ratio is what normalises";
      }
    }
  }
}

// The crease of interior angle phi seen orthographically along its bisector (world +y, which is
// view +z), R = inf, no pattern, off-screen samples ignored: O_cos = (1 + cos phi) / 2 at any
// distance from the edge (DESIGN.md §5; a height field seen along its axis, so every slice's
// visibility is one interval around V and GTAO's slice integral is exact). The camera maps screen
// direction (dc, ds) to world (dc, 0, ds) and view U = (dc, -ds, 0); face A's normal is (sin r, 0,
// cos r) in view space, r = (pi - phi) / 2, so nu = sin r dc, nv = cos r (V = (0, 0, 1)).
// Discretisation, derived by a double-precision model of the kernel's sampling: the same slice
// angles, step rule (radius = min(4096, diagonal + 1) px, 128 steps, jitter 1) and texel snapping
// (the float expressions of the kernel, so the same texels), then the exact crease point of each
// texel, the transported cosine cos h - cos q + c_lim with the exact tangent plane of A, the
// registration rule c > c_lim + epsilon, the largest c per side and SliceWeight: A_model - exact
// is the whole discretisation (slices, steps, snapping, the finite screen), and GTAO must match
// the model to float rounding: depth rounding moves a cosine one footprint away by <= 2uD/F = 6e-5
// (D = 10, F = 0.02), |dw/dc| <= 4 against u >= ~1.5, so < 2e-4 per slice; a sample within
// epsilon (2.4e-4 in cos) of the limit may register in one and not the other: < 1e-3 with both.
// As a check of the model itself, it must lie in a looser interval derived by hand: the horizon
// cosine lies between c*(last on-screen sample - 0.71 px) - s / t and max_k c*(r_k + 0.71) + s / t
// (c*(t) = sin atan((|dc| - 2x/t) tan r), B's elevation at horizontal distance t; s = 1.42 sec r
// px bounds the turn of H and Q by 0.71 px of snapping). The bitmask with thickness inf occludes
// [F(c_max), 1] of each slice: one occluded side per slice, so its sector quantisation moves A by
// <= 0.5 / N.
struct CreaseModel {
  double a = 0.0, lo = 0.0, hi = 0.0, ideal = 0.0;
};
CreaseModel ModelCrease(double phi, int px, int py, int slices, float eps) {
  const double rise = 0.5 * (kPi - phi), tanR = std::tan(rise);
  const float radiusPx = float(std::min(4096.0, std::sqrt(129.0 * 129.0 * 2.0) + 1.0));
  const float nSteps = std::min(128.0f, std::floor(radiusPx));
  const float step = radiusPx / nSteps;
  const int n = int(nSteps);
  auto worldX = [](int i) { return -1.29 + 0.02 * (i + 0.5); };
  const double xP = worldX(px), yP = std::abs(xP) * tanR;
  const double xPx = 64.5 - (px + 0.5);
  double sumU = 0.0, sumV = 0.0, sumLo = 0.0, sumHi = 0.0, sumIdeal = 0.0;
  for (int d = 0; d < slices; ++d) {
    const double th = kPi * d / slices;
    const float dcF = float(std::cos(th)), dsF = float(std::sin(th));
    const double dl = std::hypot(double(dcF), double(dsF));
    const double dc = dcF / dl, ds = dsF / dl;
    const double nu = std::sin(rise) * dc, nv = std::cos(rise);
    const double sinG = nu / std::sqrt(nu * nu + nv * nv);
    const double u = SliceWeightD(nu, nv, sinG, -sinG);
    double cMax[2] = {-sinG, sinG};
    for (int side = 0; side < 2; ++side) {
      const float sdc = side ? -dcF : dcF, sds = side ? -dsF : dsF;
      const double cLim = side ? sinG : -sinG;
      for (int k = 0; k < n; ++k) {
        const float r = (float(k) + 1.0f) * step;
        const int ox = int(std::floor(0.5f + r * sdc)), oy = int(std::floor(0.5f + r * sds));
        if (px + ox < 0 || px + ox >= 129 || py + oy < 0 || py + oy >= 129 || (ox == 0 && oy == 0)) continue;
        const double xs = worldX(px + ox);
        const glm::dvec3 h(xs - xP, -0.02 * oy, std::abs(xs) * tanR - yP);  // view space
        const glm::dvec3 q(xs - xP, -0.02 * oy, -(xs - xP) * tanR);         // A's tangent plane
        const double c = h.z / glm::length(h) - q.z / glm::length(q) + cLim;
        if (c > cLim + eps) cMax[side] = std::max(cMax[side], std::min(c, 1.0));
      }
    }
    sumU += u;
    sumV += SliceWeightD(nu, nv, cMax[1], cMax[0]);
    // The hand-derived interval and the ideal (infinite screen) horizon, on B's side.
    const double dcB = std::abs(dc);
    const bool plusIsB = dc > 0.0;
    auto weight = [&](double cB) {
      return plusIsB ? SliceWeightD(nu, nv, sinG, std::max(cB, -sinG))
                     : SliceWeightD(nu, nv, std::max(cB, sinG), -sinG);
    };
    if (dcB < 1e-6) {
      sumLo += u;
      sumHi += u;
      sumIdeal += u;
      continue;
    }
    auto cStar = [&](double tPx) { return std::sin(std::atan((dcB - 2.0 * xPx / tPx) * tanR)); };
    const double snap = 1.42 / std::cos(rise);
    const double toEdge = std::min((129.0 - (px + 0.5)) / dcB, ds > 1e-12 ? 64.5 / ds : 1e30);
    const double cLimB = plusIsB ? -sinG : sinG;
    double cHi = cLimB, rLast = 0.0;
    for (int k = 1; k <= n; ++k) {
      const double r = k * double(step);
      if (r * dcB + 0.71 <= xPx || r - 0.71 > toEdge) continue;  // surely on A, or surely off-screen
      cHi = std::max(cHi, cStar(std::max(r + 0.71, 2.0 * xPx / dcB)) + snap / std::max(r - 0.71, 0.5));
      if (r * dcB - 0.71 > xPx && r + 0.71 <= toEdge) rLast = r;  // surely on B and on screen
    }
    const double cLo = rLast > 0.0 ? std::max(cLimB, cStar(rLast - 0.71) - snap / (rLast - 0.71)) : cLimB;
    sumLo += weight(std::min(cHi, 1.0));
    sumHi += weight(cLo);
    sumIdeal += weight(cStar(1e30));
  }
  return {sumV / sumU, sumLo / sumU, sumHi / sumU, sumIdeal / sumU};
}

TEST(GtaoCrease, ClosedFormWithinDerivedBound) {
  for (double phi : {2.03, 1.37}) {  // 116.3 and 78.5 degrees, non-dyadic
    Camera cam = Camera::LookAt({0.0, 10.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
    cam.projection = Projection::kOrthographic;
    cam.width = 129;
    cam.height = 129;
    cam.orthoHeight = 2.58;  // 0.02 world units per pixel; pixel 64's centre on the edge
    const GBuffer g = test::MakeGBuffer(cam, test::Crease(phi));
    HbaoSettings s = GtaoSettingsFor(SsaoMethod::kGtao);
    s.directions = 48;
    s.steps = 128;
    s.radiusWorld = kInf;
    s.maxRadiusPx = 4096;
    s.patternSize = 0;
    s.offscreen = HbaoOffscreen::kUnoccluded;
    s.resolution = HbaoResolution::kFull;
    const HbaoResult horizon = RunHbao(g, s);
    s.method = SsaoMethod::kGtaoBitmask;
    s.gtao.thicknessWorld = kInf;
    s.gtao.sectors = 32;
    const HbaoResult bitmask = RunHbao(g, s);
    const double exactA = 1.0 - 0.5 * (1.0 + std::cos(phi));
    // The kernel's epsilon (hbao.cpp): 8u (D/F + 1) with D/F = 10 / 0.02.
    const float eps = float(8.0 * 0x1.0p-24 * (10.0 / 0.02 + 1.0));
    const double quantisation = 0.5 / s.gtao.sectors;
    for (int px : {63, 62, 60}) {  // 1, 2 and 4 pixels left of the edge
      const CreaseModel m = ModelCrease(phi, px, 64, s.directions, eps);
      const double got = horizon.rawAccessibility(px, 64), gotBm = bitmask.rawAccessibility(px, 64);
      const double bound = std::abs(m.a - exactA) + 1e-3;
      if (Verbose())
        std::printf(
            "gtao crease phi %.2f px %d: A %.5f bitmask %.5f model %.5f exact %.5f (|err| %.5f, bound %.5f; "
            "hand interval [%.5f, %.5f], ideal slices %.5f)\n",
            phi, px, got, gotBm, m.a, exactA, std::abs(got - exactA), bound, m.lo, m.hi, m.ideal);
      EXPECT_NEAR(got, m.a, 1e-3) << "phi " << phi << " px " << px << ": GTAO = its sampling model";
      EXPECT_NEAR(got, exactA, bound) << "phi " << phi << " px " << px;
      EXPECT_NEAR(gotBm, exactA, bound + quantisation) << "phi " << phi << " px " << px;
      EXPECT_LE(std::abs(gotBm - got), quantisation + 1e-5) << "thickness inf = the horizon method up to sectors";
      // The model against the hand-derived interval, and the slices' quadrature against the closed form.
      EXPECT_GE(m.a, m.lo);
      EXPECT_LE(m.a, m.hi);
      EXPECT_NEAR(m.ideal, exactA, 2e-3) << "48 slices integrate the crease's ideal horizons";
      EXPECT_LT(bound, 0.05) << "the discretisation bound is meaningful (measured 0.007 .. 0.04)";
    }
  }
}

// thickness = inf against the horizon method on the bump height field (orthographic) and a
// floor, wall and floating quad (perspective), with the pattern on: the bitmask occludes [F(c_f), F(c_back)] per
// sample, and with thickness inf the back point is the sample's view ray at infinity: orthographic (0, 0, -1), which
// maps to the hemisphere's end, so the union over a side is [F(c_max), 1], the horizon method's
// occluded arc, quantised to sector centres: each side's end moves by <= 0.5 / N of the slice's
// measure, so |A_bitmask - A_horizon| <= 1 / N (+ float rounding of the two formulas, 1e-5).
// Perspective: the ray at S ends at slice angle pi - delta (delta the angle between P's and S's
// rays), past the hemisphere's end g + pi/2 unless the normal is within delta of perpendicular to
// V; here delta <= the radius' angular size, ~0.9 / 5 rad, and the floor's |n.V| >= 0.11, so the
// bound holds on every pixel (a more grazing view may exceed it by design: thickness inf still
// ends at the ray). This test found the transported cosine passing 1 (NaN in acos) once.
TEST(GtaoBitmask, InfiniteThicknessIsTheHorizonMethodUpToSectors) {
  const GBuffer gTop = test::TopViewHeightfield(97, 61);
  // Perspective: a floor, a wall and a quad floating in front of it (depth edges, halos).
  const Camera persp = Perspective({0.3, 0.2, 5.0}, {0.0, -0.1, 0.0}, 97, 61);
  const GBuffer gPersp = test::MakeGBuffer(persp, [](const Ray& r) -> std::optional<test::AnalyticHit> {
    std::optional<test::AnalyticHit> best;
    auto consider = [&](std::optional<test::AnalyticHit> hit, auto inside) {
      if (!hit) return;
      const glm::dvec3 p = r.origin + hit->t * r.direction;
      if (inside(p) && (!best || hit->t < best->t)) best = hit;
    };
    consider(test::HitPlane(r, {0, 0, 1}, -3.0, 0), [](glm::dvec3) { return true; });
    consider(test::HitPlane(r, {0, 1, 0}, -1.0, 1), [](glm::dvec3 p) { return p.z > -3.0; });
    consider(test::HitPlane(r, glm::normalize(glm::dvec3(0.2, 0.1, 1)), 0.7, 2),
             [](glm::dvec3 p) { return std::abs(p.x + 0.4) < 0.6 && p.y > -0.7 && p.y < 0.5; });
    return best;
  });
  int compared = 0, occluded = 0;
  double minNv = 1.0;
  for (const GBuffer* g : {&gTop, &gPersp}) {
    const bool perspective = g == &gPersp;
    for (int sectors : {32, 11}) {
      HbaoSettings s = GtaoSettingsFor(SsaoMethod::kGtao);
      s.radiusWorld = 0.9;
      s.directions = 8;
      s.steps = 12;
      s.resolution = HbaoResolution::kFull;
      const HbaoResult horizon = RunHbao(*g, s);
      s.method = SsaoMethod::kGtaoBitmask;
      s.gtao.thicknessWorld = kInf;
      s.gtao.sectors = sectors;
      const HbaoResult bitmask = RunHbao(*g, s);
      for (int y = 0; y < g->Height(); ++y)
        for (int x = 0; x < g->Width(); ++x) {
          if (g->IsSky(x, y)) continue;
          if (perspective) {
            const glm::dvec3 n(g->nx(x, y), g->ny(x, y), g->nz(x, y)), p(g->px(x, y), g->py(x, y), g->pz(x, y));
            minNv = std::min(minNv, std::abs(glm::dot(n, glm::normalize(-p))));
          }
          const float a = horizon.rawAccessibility(x, y), b = bitmask.rawAccessibility(x, y);
          ASSERT_LE(std::abs(a - b), 1.0 / sectors + 1e-5)
              << (perspective ? "perspective" : "orthographic") << " sectors " << sectors << " at " << x << "," << y;
          ++compared;
          occluded += a < 0.95f ? 1 : 0;
        }
    }
  }
  EXPECT_GT(compared, 3 * 97 * 61);
  if (Verbose()) std::printf("gtao bitmask vs horizon: smallest perspective |n.V| %.3f\n", minNv);
  EXPECT_GT(occluded, 1000) << "the scenes must be occluded, or the comparison compares nothing";
}

// A thin slab over a wall, orthographic view along the wall's normal: the wall z = 0 and a strip
// x in [x0, x0 + w], z in [b, b + t], infinite along y (the clamp policy replicates the top and
// bottom rows, which continues the strip past the screen exactly). For P on the wall at l = x0 - x
// from the strip, the occluder's cross-section spans the angles a1 = atan(l / (b + t)) (near top
// corner) to a2 = atan((l + w) / b) (far bottom corner) from the normal, and the cosine-weighted
// occlusion of an infinite strip is the view factor O = (sin a2 - sin a1) / 2; R = inf. A height
// field (thickness inf) takes everything from a1 to the horizon instead: O_inf = (1 - sin a1) / 2.
// In orthographic projection the bitmask's back point S + t (0, 0, -1) is the strip's bottom face,
// so thickness = t is the true geometry; its error is the sector quantisation (<= 1/N: both ends
// of the occluded arc round to sector centres), the sampling of the slab's edges (first and last
// samples within one step, 1.43 px, of the edges) and the slices that the radius (183 px) cuts.
TEST(GtaoBitmask, FiniteThicknessRemovesTheInfiniteShadow) {
  const double x0 = 0.31, w = 0.17, b = 0.31, t = 0.11;
  Camera cam = Camera::LookAt({0.0, 0.0, 10.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  cam.projection = Projection::kOrthographic;
  cam.width = 129;
  cam.height = 129;
  cam.orthoHeight = 2.58;
  const GBuffer g = test::MakeGBuffer(cam, [&](const Ray& r) -> std::optional<test::AnalyticHit> {
    const glm::dvec3 top = r.origin + (r.origin.z - (b + t)) * r.direction;  // direction (0, 0, -1)
    if (top.x >= x0 && top.x <= x0 + w) return test::AnalyticHit{r.origin.z - (b + t), {0, 0, 1}, 1};
    return test::AnalyticHit{r.origin.z, {0, 0, 1}, 0};
  });
  HbaoSettings s = GtaoSettingsFor(SsaoMethod::kGtaoBitmask);
  s.directions = 32;
  s.steps = 128;
  s.radiusWorld = kInf;
  s.maxRadiusPx = 4096;
  s.patternSize = 0;
  s.offscreen = HbaoOffscreen::kClamp;
  s.resolution = HbaoResolution::kFull;
  s.gtao.sectors = 32;
  s.gtao.thicknessWorld = t;
  const HbaoResult thin = RunHbao(g, s);
  s.gtao.thicknessWorld = kInf;
  const HbaoResult deep = RunHbao(g, s);
  double sumErrThin = 0.0, sumErrDeep = 0.0;
  int n = 0;
  for (int px = 50; px <= 74; px += 2) {  // l from 0.11 to 0.59 world units
    const double x = -1.29 + 0.02 * (px + 0.5);
    const double l = x0 - x;
    if (l < 0.07) continue;  // keep samples dense enough on the slab to leave no gaps (l >= 0.04)
    const double a1 = std::atan(l / (b + t)), a2 = std::atan((l + w) / b);
    const double exactA = 1.0 - 0.5 * (std::sin(a2) - std::sin(a1));
    const double deepA = 1.0 - 0.5 * (1.0 - std::sin(a1));
    const double gotThin = thin.rawAccessibility(px, 64), gotDeep = deep.rawAccessibility(px, 64);
    if (Verbose())
      std::printf("gtao slab l %.3f: thin %.5f deep %.5f exact %.5f height-field %.5f\n", l, gotThin, gotDeep, exactA,
                  deepA);
    EXPECT_GT(gotThin, gotDeep + 0.5 * (exactA - deepA)) << "l " << l << ": the finite thickness must let light in";
    // 1/N = 0.031 of quantisation plus the edges' sampling (measured 0.002 .. 0.01 here).
    EXPECT_NEAR(gotThin, exactA, 0.045) << "l " << l;
    EXPECT_NEAR(gotDeep, deepA, 0.045) << "l " << l << ": thickness inf is the height-field answer";
    sumErrThin += std::abs(gotThin - exactA);
    sumErrDeep += std::abs(gotDeep - exactA);
    ++n;
  }
  ASSERT_GE(n, 12);
  EXPECT_LT(sumErrThin, 0.25 * sumErrDeep) << "mean |error| " << sumErrThin / n << " vs " << sumErrDeep / n;
}

}  // namespace
}  // namespace ao
