// SAO-family estimator (hbao.h, SsaoMethod::kSao) unit tests: an open plane is exactly open, the
// kernel equals an independent double-precision evaluation of the formula and a crease's closed
// form, O scales exactly with the intensity and never grows with the bias.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

#include "ao/core/constants.h"
#include "ao/core/error.h"
#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

constexpr double kU = 0x1.0p-24;  // float unit roundoff

using test::Orthographic;
using test::Perspective;

HbaoSettings SaoSettingsFor(int samples) {
  HbaoSettings s;
  s.method = SsaoMethod::kSao;
  s.falloff = Falloff{};  // kNone: SAO has its own falloff (Validate refuses another)
  s.sao.samples = samples;
  s.blurRadius = 0;
  return s;
}

using test::MinValue;

bool Geometry(const GBuffer& g, int x, int y) {
  const float z = g.depth(x, y);
  return z > 0.0f && std::isfinite(z) && g.id(x, y) >= 0;
}

using test::PlaneWithSphere;
using test::TiltedPlane;

// On an exact plane n.v^ is float noise (<= ~20u (D/F + 1), sao_scalar.cpp), below the default
// bias 0.1 and below the kernel's bias floor 32u (D/F + 1), so A is exactly 1 for every bias,
// both implementations, perspective (frontal, oblique, grazing down to 1 deg, 1600x1200) and
// orthographic (oblique, and 60 units away: D/F = 2400), half and full resolution, the 4x4
// pattern. Each case also runs with a sphere sunk into the plane at the view's target and must
// find occlusion there, so the settings are not trivially open (radius under a pixel, samples
// off-screen).
TEST(SaoOpenPlane, ExactlyOneEverywhere) {
  struct View {
    Camera cam;
    glm::dvec3 target;
  };
  const View views[] = {{Perspective({0.4, 5.0, 3.0}, {0.0, 0.0, 0.0}, 160, 120), {0.0, 0.0, 0.0}},
                        {Perspective({2.3, 1.7, 6.1}, {-1.0, 0.0, -2.0}, 123, 77), {-1.0, 0.0, -2.0}},
                        {Perspective({0.0, 0.17, 6.0}, {0.0, 0.0, -14.0}, 160, 120), {0.0, 0.0, -4.0}},
                        {Perspective({0.0, 0.23, 6.0}, {0.0, -0.11, -14.0}, 1600, 1200), {0.0, 0.0, -4.0}},
                        {Orthographic({1.1, 4.0, 2.9}, {0.0, 0.0, 0.0}, 131, 97, 3.3), {0.0, 0.0, 0.0}},
                        {Orthographic({0.7, 50.0, 33.0}, {0.0, 0.0, 0.0}, 120, 90, 2.5), {0.0, 0.0, 0.0}}};
  int runs = 0;
  for (const auto& [cam, target] : views) {
    const GBuffer plane = test::MakeGBuffer(cam, TiltedPlane());
    const GBuffer control = test::MakeGBuffer(cam, PlaneWithSphere(target, 0.37));
    for (double bias : {0.1, 0.0, 0.013}) {
      for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
        for (HbaoTangent tangent : {HbaoTangent::kGradient, HbaoTangent::kNormal}) {
          for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
            if (cam.width > 500 && (res == HbaoResolution::kFull || bias > 0.0)) continue;  // keep it fast
            HbaoSettings s = SaoSettingsFor(16);
            s.sao.bias = bias;
            s.resolution = res;
            s.tangent = tangent;
            s.implementation = impl;
            s.radiusWorld = 1.3;
            s.offscreen = HbaoOffscreen::kUnoccluded;
            const std::string what = std::to_string(cam.width) + "x" + std::to_string(cam.height) + " bias " +
                                     std::to_string(bias) + " " + Name(res) + " " + Name(tangent) +
                                     (impl == HbaoImplementation::kSimd ? " simd" : " twin");
            const HbaoResult r = RunHbao(plane, s);
            EXPECT_EQ(MinValue(r.rawAccessibility), 1.0f) << what;
            EXPECT_EQ(MinValue(r.accessibility), 1.0f) << what;
            EXPECT_GT(r.samples, 0) << what;
            EXPECT_LT(MinValue(RunHbao(control, s).rawAccessibility), 0.99f) << what << " with the sphere";
            ++runs;
          }
        }
      }
    }
  }
  EXPECT_EQ(runs, 5 * 3 * 2 * 2 * 2 + 2 * 2);
}

// --- brute force ---------------------------------------------------------------------------------

// hbao.cpp's pattern hash (counter-based, documented there): uniform in [0, 1) from (seed, entry, dim).
std::uint64_t SplitMix64(std::uint64_t v) {
  v += 0x9E3779B97F4A7C15ull;
  v = (v ^ (v >> 30)) * 0xBF58476D1CE4E5B9ull;
  v = (v ^ (v >> 27)) * 0x94D049BB133111EBull;
  return v ^ (v >> 31);
}
double PatternUniform(std::uint64_t seed, int entry, int dim) {
  const std::uint64_t h = SplitMix64(SplitMix64(seed ^ 0x48424130ull) + std::uint64_t(entry) * 2 + std::uint64_t(dim));
  return double(h >> 11) * 0x1.0p-53;
}

struct BruteForceResult {
  Plane a, tol;
  std::int64_t samples = 0;
};

// McGuire, Mara, Luebke 2012 in double precision at full resolution, from the G-buffer's own view
// positions P and normals N: O = I/N sum max(0, n.v/|v| - bias) max(0, 1 - |v|^2/R^2). Only the
// choice of texels is reproduced in float, as hbao.cpp and the kernel make it (the radius in
// pixels, the spiral angles and pattern, floor(0.5 + offset)): a texel chosen differently would be
// another estimator, not a rounding error. The bias is floored at the kernel's noise guard
// 4 x clamp(8u (D/F + 1), 1e-6, 1e-2) (hbao_kernels.h).
//
// Tolerance, per sample: the kernel rebuilds S and P from the float depth with float camera
// constants, the test reads float-rounded positions: both within ~2u (|P| + |S|) of the exact
// points, plus ~4u |v| of arithmetic in v and a ray-slope rounding 3u |2 ex| |dz|; taken as
// dv = 8u (|P| + |S| + |v|) (about 2x). Then |d cos| <= 2 dv/|v| + dn, dn = 16u (1 + 2|r|/|n.r|)
// (the kernel's normal comes from slopes zu = -(n.a_u)/(n.r) rounded to float, whose relative
// error grows as n.r -> 0), |d falloff| <= 3 dv / R (|v| <= R wherever it is > 0), and 16u for the
// float evaluation of the term, the float bias and 1/R^2; the sum of N terms adds N u (partials
// <= N), the intensity and 1 - O 4u. The kinks of max() are 1-Lipschitz, so they add nothing.
// Measured: max |err| 1.2e-7 (one or two ulps of A) against tolerances up to 1.9e-4: the bound
// aligns every rounding; a wrong texel, normal, falloff or bias moves A by 1e-3 or more.
BruteForceResult BruteForce(const GBuffer& g, const HbaoSettings& s) {
  const Camera& cam = g.camera;
  const int W = g.Width(), H = g.Height();
  const bool persp = cam.projection == Projection::kPerspective;
  const double ey = persp ? std::tan(0.5 * cam.yfovRad) : 0.5 * cam.orthoHeight;
  const double ppu = persp ? double(H) / (2.0 * std::tan(0.5 * cam.yfovRad)) : double(H) / cam.orthoHeight;
  const float radiusScale = float(s.radiusWorld * ppu);
  const float maxRadiusPx = float(std::min(s.maxRadiusPx, std::sqrt(double(W) * W + double(H) * H) + 1.0));
  const double R = s.radiusWorld;
  const int ns = s.sao.samples;
  const int n = s.patternSize > 0 ? s.patternSize : 1;
  const double ulps8 = 8.0 * kU, footprintsPerDepth = double(H) / (2.0 * ey);
  BruteForceResult out;
  out.a = Plane(W, H, 1.0f);
  out.tol = Plane(W, H, 0.0f);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      if (!Geometry(g, x, y)) continue;
      const float depth = g.depth(x, y);
      const float radiusPx = std::min(persp ? radiusScale / depth : radiusScale, maxRadiusPx);
      if (!(radiusPx >= 1.0f)) continue;
      out.samples += ns;
      const int entry = (y % n) * n + x % n;
      const double rot = s.patternSize > 0 ? PatternUniform(s.patternSeed, entry, 0) * (2.0 * kPi) : 0.0;
      const float jit = float(s.patternSize > 0 ? 1.0 - PatternUniform(s.patternSeed, entry, 1) : 1.0);
      const float stepPx = radiusPx / float(ns);
      const glm::dvec3 P(g.px(x, y), g.py(x, y), g.pz(x, y));
      const glm::dvec3 nrm = glm::normalize(glm::dvec3(g.nx(x, y), g.ny(x, y), g.nz(x, y)));
      const glm::dvec3 ray = persp ? glm::dvec3(P.x / depth, P.y / depth, -1.0) : glm::dvec3(0.0, 0.0, -1.0);
      const double eps = std::clamp(
          persp ? ulps8 * (footprintsPerDepth + 1.0) : depth * ulps8 * footprintsPerDepth + ulps8, 1e-6, 1e-2);
      const double bias = std::max(s.sao.bias, 4.0 * eps);
      const double dn = 16.0 * kU * (1.0 + 2.0 * glm::length(ray) / std::abs(glm::dot(nrm, ray)));
      double sum = 0.0, tol = 0.0;
      for (int i = 0; i < ns; ++i) {
        const double theta = 2.0 * kPi * s.sao.spiralTurns * (i + 0.5) / ns + rot;
        const float dc = float(std::cos(theta)), ds = float(std::sin(theta));
        const float r = (float(i) + jit) * stepPx;
        const int ox = int(std::floor(0.5f + r * dc)), oy = int(std::floor(0.5f + r * ds));
        if (ox == 0 && oy == 0) continue;  // the sample is P itself
        const int sx = x + ox, sy = y + oy;
        glm::dvec3 S;
        if (sx >= 0 && sx < W && sy >= 0 && sy < H) {
          if (!Geometry(g, sx, sy)) continue;  // sky
          S = glm::dvec3(g.px(sx, sy), g.py(sx, sy), g.pz(sx, sy));
        } else {
          if (s.offscreen == HbaoOffscreen::kUnoccluded) continue;
          // Clamp: the edge texel's depth on the off-screen texel's own ray (the replicated apron).
          const int cx = std::clamp(sx, 0, W - 1), cy = std::clamp(sy, 0, H - 1);
          if (!Geometry(g, cx, cy)) continue;
          S = cam.ViewPosition(sx + 0.5, sy + 0.5, g.depth(cx, cy));
        }
        const glm::dvec3 v = S - P;
        const double len = glm::length(v);
        sum += std::max(0.0, glm::dot(nrm, v) / len - bias) * std::max(0.0, 1.0 - len * len / (R * R));
        const double dv = 8.0 * kU * (glm::length(P) + glm::length(S) + len);
        tol += 2.0 * dv / len + dn + 3.0 * dv / R + 16.0 * kU;
      }
      const double scale = s.sao.intensity / ns;
      out.a(x, y) = float(std::clamp(1.0 - scale * sum, 0.0, 1.0));
      out.tol(x, y) = float(scale * (tol + ns * ns * kU) + 4.0 * kU);
    }
  }
  return out;
}

TEST(SaoBruteForce, MatchesDoublePrecisionFormula) {
  for (bool ortho : {false, true}) {
    const GBuffer g = test::WallScene(96, 64, ortho);
    for (int variant = 0; variant < 4; ++variant) {
      HbaoSettings s = SaoSettingsFor(variant % 2 ? 7 : 16);
      s.resolution = HbaoResolution::kFull;
      // The kernel's normal is the G-buffer's (through the tangent frame), as the test reads it.
      s.tangent = HbaoTangent::kNormal;
      s.normals = HbaoNormals::kGBuffer;
      s.radiusWorld = 0.9;
      s.sao.spiralTurns = variant % 2 ? 3.3 : 7.0;
      s.sao.bias = variant == 2 ? 0.0 : 0.1 - 0.03 * variant;  // 0.1, 0.07, 0 (the floor), 0.01
      s.sao.intensity = variant == 3 ? 1.7 : 1.0;
      s.patternSize = variant % 2 ? 4 : (variant == 2 ? 3 : 0);
      s.offscreen = variant >= 2 ? HbaoOffscreen::kUnoccluded : HbaoOffscreen::kClamp;
      const BruteForceResult want = BruteForce(g, s);
      for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
        s.implementation = impl;
        const HbaoResult got = RunHbao(g, s);
        const std::string what = std::string(ortho ? "ortho" : "persp") + " variant " + std::to_string(variant) +
                                 (impl == HbaoImplementation::kSimd ? " simd" : " twin");
        EXPECT_EQ(got.samples, want.samples) << what;
        double maxErr = 0.0, maxRatio = 0.0, maxTol = 0.0;
        int occluded = 0;
        for (int y = 0; y < g.Height(); ++y)
          for (int x = 0; x < g.Width(); ++x) {
            const double err = std::abs(double(got.rawAccessibility(x, y)) - want.a(x, y));
            EXPECT_LE(err, want.tol(x, y)) << what << " at (" << x << ", " << y << "): kernel "
                                           << got.rawAccessibility(x, y) << " brute force " << want.a(x, y);
            maxErr = std::max(maxErr, err);
            maxTol = std::max(maxTol, double(want.tol(x, y)));
            if (want.tol(x, y) > 0.0f) maxRatio = std::max(maxRatio, err / want.tol(x, y));
            occluded += want.a(x, y) < 0.95f ? 1 : 0;
          }
        if (std::getenv("AO_HBAO_VERBOSE"))
          std::printf("sao brute force %s: max |err| %.3g, max tolerance %.3g, max err/tol %.3f, %d pixels A < 0.95\n",
                      what.c_str(), maxErr, maxTol, maxRatio, occluded);
        EXPECT_GT(occluded, 30) << what << ": the scene must be occluded somewhere";
      }
    }
  }
}

// --- closed form ----------------------------------------------------------------------------------

// Crease of opening phi (edge on the world z axis, faces y = |x| tan(rise), rise = (pi - phi)/2),
// orthographic view straight down its bisector at 0.02 world units per pixel, the edge on pixel
// column 64. For P = (x_p, -x_p tan(rise), z) on face A and a sample S on the crease at
// x_s: on face A n_A.v = 0 (no term); on face B
//   n_A.v = sin(rise) (x_s - x_p) + cos(rise) tan(rise) (x_s + x_p) = 2 sin(rise) x_s,
//   |v|^2 = (x_s - x_p)^2 + tan^2(rise) (x_s + x_p)^2 + (z_s - z_p)^2,
// so the estimator is known exactly for the spiral's texels (pattern off: rotation 0, u = 1, the
// texels chosen by the kernel's float rule as in BruteForce). The kernel rebuilds positions from
// depth and its normal from the depth gradient (both neighbours of P lie on face A): tolerance as
// in BruteForce, plus the gradient normal's tilt 4u |r| D/F (sao_scalar.cpp), taken twice.
// Measured: |err| <= 4.2e-7 against bounds of 1.6e-5 .. 5.8e-5, at O = 0.012 .. 0.10.
TEST(SaoCrease, ClosedFormForTheSpiralTexels) {
  constexpr double kPx = 0.02;
  for (double phi : {1.37, 2.03}) {  // 78.5 and 116.3 degrees, non-dyadic
    Camera cam = Camera::LookAt({0.0, 3.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});
    cam.projection = Projection::kOrthographic;
    cam.width = 129;
    cam.height = 129;
    cam.orthoHeight = 129 * kPx;
    const GBuffer g = test::MakeGBuffer(cam, test::Crease(phi));
    HbaoSettings s = SaoSettingsFor(16);
    s.resolution = HbaoResolution::kFull;
    s.radiusWorld = 0.37;  // 18.5 pixels
    s.patternSize = 0;
    s.offscreen = HbaoOffscreen::kUnoccluded;
    s.sao.spiralTurns = 3.1;
    const double rise = 0.5 * (kPi - phi), tr = std::tan(rise);
    for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
      s.implementation = impl;
      const HbaoResult r = RunHbao(g, s);
      for (int px : {63, 61, 57}) {  // 1, 3 and 7 pixels left of the edge
        const int py = 64;
        const double xp = (px - 64) * kPx, zp = (py - 64) * kPx;
        const double depthP = 3.0 + xp * tr;  // the eye at y = 3, P at y = -x_p tan(rise)
        const float radiusPx = std::min(float(s.radiusWorld * cam.height / cam.orthoHeight), float(s.maxRadiusPx));
        const float stepPx = radiusPx / 16.0f;
        double sum = 0.0, tol = 0.0;
        const double dn = 16.0 * kU * (1.0 + 2.0 / std::cos(rise)) + 8.0 * kU * depthP / kPx;
        for (int i = 0; i < 16; ++i) {
          const double theta = 2.0 * kPi * s.sao.spiralTurns * (i + 0.5) / 16;
          const float dc = float(std::cos(theta)), ds = float(std::sin(theta));
          const float rr = (float(i) + 1.0f) * stepPx;
          const int ox = int(std::floor(0.5f + rr * dc)), oy = int(std::floor(0.5f + rr * ds));
          const double xs = (px + ox - 64) * kPx, zs = (py + oy - 64) * kPx;
          if (!(xs > 0.0)) continue;  // face A (or the edge): n_A.v = 0
          const double len2 = (xs - xp) * (xs - xp) + tr * tr * (xs + xp) * (xs + xp) + (zs - zp) * (zs - zp);
          const double len = std::sqrt(len2);
          sum += std::max(0.0, 2.0 * std::sin(rise) * xs / len - s.sao.bias) *
                 std::max(0.0, 1.0 - len2 / (s.radiusWorld * s.radiusWorld));
          const double dv = 8.0 * kU * (2.0 * std::sqrt(depthP * depthP + xp * xp) + 2.0 * len + len);
          tol += 2.0 * dv / len + dn + 3.0 * dv / s.radiusWorld + 16.0 * kU;
        }
        const double want = 1.0 - sum / 16.0, bound = (tol + 16.0 * 16.0 * kU) / 16.0 + 4.0 * kU;
        const double got = r.rawAccessibility(px, py);
        EXPECT_NEAR(got, want, bound) << "phi " << phi << " pixel " << px;
        EXPECT_LT(want, 0.99) << "the spiral must reach face B, or the check checks nothing";
        if (std::getenv("AO_HBAO_VERBOSE"))
          std::printf("sao crease phi %.2f px %d: kernel %.7f closed form %.7f err %.2g bound %.2g\n", phi, px, got,
                      want, got - want, bound);
      }
    }
  }
}

// --- scaling laws ----------------------------------------------------------------------------------

// O = (I / N) sum(...) is linear in I: doubling I doubles I/N exactly (a power-of-two scaling of
// the same doubles and floats), so O doubles exactly and only the rounding of A = 1 - O (half an
// ulp of 1, 2^-25, on each of A(I) and A(2I)) separates 1 - A(2I) from 2 (1 - A(I)): 3 * 2^-25.
// The bias enters as max(0, c - bias): float subtraction, products with a non-negative falloff
// and sums are monotone, so A never decreases as the bias grows, exactly, pixel by pixel.
TEST(SaoScaling, LinearInIntensityMonotoneInBias) {
  for (bool ortho : {false, true}) {
    const GBuffer g = test::WallScene(80, 56, ortho);
    HbaoSettings s = SaoSettingsFor(16);
    s.resolution = HbaoResolution::kFull;
    s.radiusWorld = 1.7;
    s.sao.intensity = 0.37;
    const HbaoResult base = RunHbao(g, s);
    s.sao.intensity = 0.74;
    const HbaoResult twice = RunHbao(g, s);
    s.sao.intensity = 0.0;
    EXPECT_EQ(MinValue(RunHbao(g, s).rawAccessibility), 1.0f);
    int occluded = 0;
    for (std::size_t k = 0; k < base.rawAccessibility.data.size(); ++k) {
      const double o1 = 1.0 - base.rawAccessibility.data[k], o2 = 1.0 - twice.rawAccessibility.data[k];
      ASSERT_GT(twice.rawAccessibility.data[k], 0.0f) << "clamped: the law holds before clamping only";
      EXPECT_NEAR(o2, 2.0 * o1, 3.0 * 0x1.0p-25) << "pixel " << k;
      occluded += o1 > 0.01 ? 1 : 0;
    }
    EXPECT_GT(occluded, 100);

    s.sao.intensity = 1.0;
    Plane previous;
    int raised = 0;
    for (double bias : {0.0, 0.05, 0.1, 0.2, 0.4, 0.8}) {
      s.sao.bias = bias;
      const HbaoResult r = RunHbao(g, s);
      if (!previous.data.empty()) {
        for (std::size_t k = 0; k < previous.data.size(); ++k) {
          EXPECT_GE(r.rawAccessibility.data[k], previous.data[k]) << "bias " << bias << " pixel " << k;
          raised += r.rawAccessibility.data[k] > previous.data[k] ? 1 : 0;
        }
      }
      previous = r.rawAccessibility;
    }
    EXPECT_GT(raised, 100) << "the bias must change the result";
  }
}

TEST(SaoSettings, RejectsWhatTheEstimatorCannotUse) {
  HbaoSettings s = SaoSettingsFor(16);
  s.Validate();
  s.radiusWorld = std::numeric_limits<double>::infinity();
  EXPECT_THROW(s.Validate(), Error);
  s = SaoSettingsFor(16);
  s.falloff = Falloff{Falloff::Kind::kQuadratic, 1.0};
  EXPECT_THROW(s.Validate(), Error);
}

}  // namespace
}  // namespace ao
