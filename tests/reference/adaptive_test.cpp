// Adaptive stopping (reference.cpp, "Adaptive stopping"): what --stderr-target promises, measured on
// scenes whose truth is known at every pixel. With a fixed seed the outcome is deterministic; each
// bound below is derived from the statistics the rule claims, so it fails only if the rule is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ao/core/constants.h"
#include "ao/core/statistics.h"
#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

constexpr double kTarget = 0.004;
using test::kCreaseAngle;

// A crease of interior angle kCreaseAngle along the z axis with faces of 1e6 units, two triangles
// each: from every point of either face the other one fills the same half-space of directions, so
// with R = inf every pixel has the same closed form (DESIGN.md §5); the faces' finite extent
// changes it by ~(view size)/1e6 = 2e-6.
Scene HugeCrease() {
  constexpr double kL = 1e6;
  Scene s;
  s.source = "test:crease";
  const glm::dvec3 wall(std::cos(kCreaseAngle), std::sin(kCreaseAngle), 0.0);
  Mesh floor, side;
  test::AddQuad(floor, {0, 0, kL}, {kL, 0, kL}, {kL, 0, -kL}, {0, 0, -kL}, 1);
  test::AddQuad(side, {0, 0, -kL}, kL * wall + glm::dvec3(0, 0, -kL), kL * wall + glm::dvec3(0, 0, kL), {0, 0, kL}, 1);
  test::AddMesh(s, std::move(floor));
  test::AddMesh(s, std::move(side));
  return s;
}

Camera CreaseCamera() {
  const glm::dvec3 target(0.5, 0.25, 0.0);
  const glm::dvec3 eye = target + 2.4 * glm::dvec3(std::cos(0.5 * kCreaseAngle), std::sin(0.5 * kCreaseAngle), 0.5);
  return test::LookCamera(eye, target, 48, 40, 60.0);
}

struct Promise {
  int pixels = 0;
  double withinTarget = 0.0;     // fraction with |A - truth| <= target
  double withinTwoTarget = 0.0;  // ... <= 2 target
  double coverage2 = 0.0;        // fraction with |A - truth| <= 2 claimed SE
  double meanError = 0.0;        // image mean of A - truth
  double meanErrorSe = 0.0;      // its standard error, sqrt(sum se^2) / n (pixels are independent)
  double meanClaimedSe = 0.0;
};

Promise Measure(const test::RefRun& run, double truthA) {
  Promise p;
  double se2 = 0.0;
  for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
    if (run.hits.hits[i].IsSky()) continue;
    const double e = run.ref.image.accessibility.data[i] - truthA, se = run.ref.image.stdError.data[i];
    ++p.pixels;
    p.withinTarget += std::abs(e) <= kTarget;
    p.withinTwoTarget += std::abs(e) <= 2.0 * kTarget;
    p.coverage2 += std::abs(e) <= 2.0 * se;
    p.meanError += e;
    se2 += se * se;
    p.meanClaimedSe += se;
  }
  const double n = p.pixels;
  p.withinTarget /= n;
  p.withinTwoTarget /= n;
  p.coverage2 /= n;
  p.meanError /= n;
  p.meanErrorSe = std::sqrt(se2) / n;
  p.meanClaimedSe /= n;
  return p;
}

class AdaptivePromise : public ::testing::TestWithParam<Weighting> {};

TEST_P(AdaptivePromise, CreaseKeepsWhatTheTargetPromises) {
  ReferenceSettings rs;
  rs.definition.weighting = GetParam();  // R = inf, no falloff, no bias
  rs.stderrTarget = kTarget;
  rs.spp = 1 << 16;
  rs.seed = 5151;
  const test::RefRun run = test::RunReference(HugeCrease(), CreaseCamera(), rs);
  const double o = GetParam() == Weighting::kUniform ? 1.0 - kCreaseAngle / kPi : 0.5 * (1.0 + std::cos(kCreaseAngle));
  const Promise p = Measure(run, 1.0 - o);
  std::printf(
      "pixels %d: within target %.3f, within 2 target %.3f, within 2 claimed SE %.3f, mean error %.2e "
      "(se %.1e), mean claimed SE %.2e, mean spp %.0f (pilots %.0f%%)\n",
      p.pixels, p.withinTarget, p.withinTwoTarget, p.coverage2, p.meanError, p.meanErrorSe, p.meanClaimedSe,
      run.ref.stats.meanSpp, 100.0 * double(run.ref.stats.pilotSamples) / double(run.ref.stats.samples));
  ASSERT_GT(p.pixels, 1500);
  const double n = p.pixels;
  // 1. Each pixel's true standard error is <= target (with ~95% confidence per pixel): errors are
  //    then within 2 targets on >= 95% of pixels, as for a normal error of sd = target. (The
  //    stricter "within 1 target on 95%" would need a true SE <= target/1.96 and hence a mean
  //    claimed SE below 0.5 target, which contradicts 4. below.)
  EXPECT_GE(p.withinTwoTarget, 0.95);
  // 2. The error bars are honest: |error| <= 2 claimed SE as often as Student's t with K - 1 = 7
  //    degrees of freedom says (0.9144), within 4 binomial standard errors of that fraction.
  const double pT = 2.0 * StudentTCdf(2.0, rs.replicates - 1) - 1.0;
  EXPECT_NEAR(p.coverage2, pT, 4.0 * std::sqrt(pT * (1.0 - pT) / n));
  // 3. Unbiased: the image mean is within 4 of its standard errors of the truth, a bound that is
  //    itself below 0.1 target (so this bounds any bias of the data-dependent stopping by 0.1 T).
  EXPECT_LE(std::abs(p.meanError), 4.0 * p.meanErrorSe);
  EXPECT_LE(4.0 * p.meanErrorSe, 0.1 * kTarget);
  // 4. No gross over-sampling: the mean claimed SE is >= 0.6 target (and the target holds: <= it).
  EXPECT_GE(p.meanClaimedSe, 0.6 * kTarget);
  EXPECT_LE(p.meanClaimedSe, kTarget);
}

INSTANTIATE_TEST_SUITE_P(Weightings, AdaptivePromise, ::testing::Values(Weighting::kUniform, Weighting::kCosine),
                         [](const ::testing::TestParamInfo<Weighting>& param) {
                           return std::string(Name(param.param));
                         });

TEST(Adaptive, WallWithVaryingErrorBarsKeepsThePromise) {
  // The wall scene (R = 1, cosine): per-pixel truth (acos k - k sqrt(1-k^2))/pi, k = x/R, and a
  // per-pixel standard error that varies with the distance to the wall.
  Scene s;
  s.source = "test:wall";
  Mesh floor;
  test::AddQuad(floor, {0, 0, 3}, {3, 0, 3}, {3, 0, -3}, {0, 0, -3}, 6);
  test::AddMesh(s, std::move(floor));
  Mesh wall;
  test::AddQuad(wall, {0, 0, 3}, {0, 0, -3}, {0, 3, -3}, {0, 3, 3}, 6);
  test::AddMesh(s, std::move(wall));
  const Camera cam = test::LookCamera({2.2, 2.4, 0.3}, {0.7, 0.0, 0.0}, 64, 48, 60.0);
  ReferenceSettings rs;
  rs.definition.weighting = Weighting::kCosine;
  rs.definition.radiusWorld = 1.0;
  rs.spp = 1 << 16;
  rs.stderrTarget = kTarget;
  rs.seed = 4242;
  const test::RefRun run = test::RunReference(s, cam, rs);
  int n = 0, within = 0, varying = 0, covered = 0, open = 0, openAtFloor = 0, belowFloor = 0;
  for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
    const PrimaryHit& h = run.hits.hits[i];
    const float spp = run.ref.image.spp.data[i];
    if (h.IsSky()) continue;
    // Floor pixels whose R-ball stays on the meshes (|z| + R <= 3, x + R <= 3): the closed form holds.
    if (h.instance != 0 || std::abs(h.position.z) > 2.0 || h.position.x > 2.0) continue;
    const double k = std::clamp(h.position.x, 0.0, 1.0);
    const double truth = 1.0 - (std::acos(k) - k * std::sqrt(1 - k * k)) / kPi;
    const double e = run.ref.image.accessibility.data[i] - truth, se = run.ref.image.stdError.data[i];
    ++n;
    within += std::abs(e) <= 2.0 * kTarget;
    if (se > 0.0) ++varying, covered += std::abs(e) <= 2.0 * se;  // no variation: exact, no claim to test
    if (h.position.x > 1.0 + 1e-6) {                              // the wall is beyond R: fully open, no variation
      ++open;
      openAtFloor += spp == float(rs.FloorSpp()) && se == 0.0;
    } else if (se > 0.0 && spp < 2.0f * float(rs.FloorSpp())) {
      ++belowFloor;  // its pilot (half its samples) stopped before the floor
    }
  }
  std::printf(
      "floor pixels %d: within 2 target %d, within 2 claimed SE %d of %d, open %d (at the floor %d), below the "
      "floor %d, mean spp %.0f\n",
      n, within, covered, varying, open, openAtFloor, belowFloor, run.ref.stats.meanSpp);
  ASSERT_GT(n, 300);
  EXPECT_GE(within, 0.95 * n);  // as promise 1 above
  const double pT = 2.0 * StudentTCdf(2.0, rs.replicates - 1) - 1.0;
  ASSERT_GT(varying, 200);
  EXPECT_NEAR(double(covered) / varying, pT, 4.0 * std::sqrt(pT * (1.0 - pT) / varying));  // as promise 2 above
  // The no-variation floor (2.15/target) applies to the open pixels, and only to them: pixels
  // whose replicates vary stop by their spread, some of them (their pilots) before the floor.
  ASSERT_GT(open, 20);
  EXPECT_EQ(openAtFloor, open);
  EXPECT_GT(belowFloor, 0);
}

}  // namespace
}  // namespace ao
