// HBAO convergence on an orthographic heightfield (DESIGN.md §5): with W = 1, no bias and an
// unlimited radius HBAO integrates exactly the uniform occlusion of a heightfield, so as the
// directions and steps grow it must approach an independent ground truth. The ground truth here
// is analytic-numeric: per direction, the highest elevation angle of the height profile by a
// dense double-precision search, O = (1/2pi) Int (sin h - sin t) dtheta.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ao/core/constants.h"
#include "ao/core/parallel.h"
#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

// The terrain exists over the image rectangle only (a finite terrain mesh framed by the camera,
// as builtin:heightfield is), so HBAO's samples run off the screen exactly where the terrain ends:
// HBAO runs with the `unoccluded` off-screen policy.
struct Domain {
  double x0, x1, y0, y1;
};

// Ground-truth accessibility of the terrain point above (px, py). In each of `nDirs` directions the
// elevation tan h = max(slope at P, max_s (f(P + s e) - f(P)) / s) over 0 < s <= exit distance, by
// steps of `ds` (an eighth of a pixel) with a quadratic refinement around the best step; a profile
// can only beat the current maximum where (fMax - f(P)) / s exceeds it, which ends the search.
double TruthAccessibility(const std::vector<test::Bump>& bumps, const Domain& dom, double px, double py, int nDirs,
                          double ds, double fMax) {
  const double f0 = test::HeightAt(bumps, px, py);
  const glm::dvec2 grad = test::HeightGradient(bumps, px, py);
  double occ = 0.0;
  for (int d = 0; d < nDirs; ++d) {
    const double th = 2.0 * kPi * (d + 0.5) / nDirs;
    const double ex = std::cos(th), ey = std::sin(th);
    const double slope = grad.x * ex + grad.y * ey;
    double sExit = 1e30;
    if (ex > 1e-12) sExit = std::min(sExit, (dom.x1 - px) / ex);
    if (ex < -1e-12) sExit = std::min(sExit, (dom.x0 - px) / ex);
    if (ey > 1e-12) sExit = std::min(sExit, (dom.y1 - py) / ey);
    if (ey < -1e-12) sExit = std::min(sExit, (dom.y0 - py) / ey);
    double best = slope, bestS = 0.0;
    for (double s = ds; s <= sExit; s += ds) {
      if ((fMax - f0) / s <= best) break;
      const double e = (test::HeightAt(bumps, px + s * ex, py + s * ey) - f0) / s;
      if (e > best) {
        best = e;
        bestS = s;
      }
    }
    if (bestS > 0.0) {  // refine the maximum within +-ds by golden-section search
      double a = std::max(bestS - ds, 1e-9), b = std::min(bestS + ds, sExit);
      for (int it = 0; it < 40; ++it) {
        const double m1 = b - (b - a) * 0.6180339887498949, m2 = a + (b - a) * 0.6180339887498949;
        const double e1 = (test::HeightAt(bumps, px + m1 * ex, py + m1 * ey) - f0) / m1;
        const double e2 = (test::HeightAt(bumps, px + m2 * ex, py + m2 * ey) - f0) / m2;
        if (e1 > e2)
          b = m2;
        else
          a = m1;
        best = std::max(best, std::max(e1, e2));
      }
    }
    const double sinH = best / std::sqrt(1.0 + best * best);
    const double sinT = slope / std::sqrt(1.0 + slope * slope);
    occ += sinH - sinT;
  }
  return 1.0 - occ / nDirs;
}

TEST(HbaoConvergence, HeightfieldApproachesUniformTruth) {
  const std::vector<test::Bump> bumps = test::HeightfieldBumps();
  Camera cam = Camera::LookAt({0.0, 0.0, 10.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  cam.projection = Projection::kOrthographic;
  cam.width = 32;
  cam.height = 64;
  cam.orthoHeight = 5.6;  // 0.0875 world units per pixel; all bumps inside the frame
  const double pix = cam.orthoHeight / cam.height;
  const Domain dom{-0.5 * pix * cam.width, 0.5 * pix * cam.width, -0.5 * cam.orthoHeight, 0.5 * cam.orthoHeight};
  const GBuffer g = test::HeightfieldGBuffer(cam, bumps);
  double fMax = 0.0;
  for (const test::Bump& b : bumps) fMax += b.a;  // bumps may overlap: their sum bounds f

  // 256 directions and a search step of pix/8: both far below the 1e-2 the comparison needs
  // (checked once: 512 directions change the image mean by 5e-6; a step of pix/16 with 512
  // directions changes no pixel by more than 4e-4).
  Plane truth(cam.width, cam.height);
  ParallelFor(0, cam.height, 1, [&](std::int64_t y0, std::int64_t y1) {
    for (int y = int(y0); y < int(y1); ++y)
      for (int x = 0; x < cam.width; ++x) {
        const glm::dvec3 p = glm::dvec3(cam.cameraToWorld * glm::dvec4(cam.ViewPosition(x + 0.5, y + 0.5, 1.0), 1.0));
        truth(x, y) = float(TruthAccessibility(bumps, dom, p.x, p.y, 256, pix / 8.0, fMax));
      }
  });

  const int configs[][2] = {{4, 8}, {8, 16}, {16, 32}, {32, 64}};
  double previous = 1e9;
  for (auto [nd, ns] : configs) {
    HbaoSettings s = test::UnfilteredSettings(SsaoMethod::kHbao, nd, ns, std::numeric_limits<double>::infinity());
    s.angleBiasRad = 0.0;
    const HbaoResult r = RunHbao(g, s);
    double sumAbs = 0.0, meanTruth = 0.0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        sumAbs += std::abs(double(r.rawAccessibility(x, y)) - truth(x, y));
        meanTruth += truth(x, y);
      }
    const double meanAbs = sumAbs / (cam.width * cam.height);
    meanTruth /= cam.width * cam.height;
    if (std::getenv("AO_HBAO_VERBOSE"))
      std::printf("heightfield %2d dirs x %2d steps: mean |dA| %.5f (mean truth A %.4f)\n", nd, ns, meanAbs, meanTruth);
    EXPECT_LT(meanTruth, 0.97) << "the terrain must be occluded enough for the test to mean something";
    EXPECT_LT(meanAbs, previous) << nd << " x " << ns << " is not closer to the truth than the coarser setting";
    previous = meanAbs;
    if (nd == 32) {
      EXPECT_LE(meanAbs, 0.01) << "32 x 64 must converge to the uniform ground truth";
    }
  }
}

}  // namespace
}  // namespace ao
