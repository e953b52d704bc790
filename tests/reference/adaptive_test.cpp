// Adaptive stopping: pixels that claim convergence meet the standard-error target (their true
// standard error, measured by independent re-runs against the closed form) on >= 99% of them.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "ao/core/parallel.h"
#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Adaptive, ClaimedPixelsMeetTheTarget) {
  // The wall scene (R = 1, cosine): per-pixel truth (acos k - k sqrt(1-k^2))/pi, k = x/R, and a
  // standard error that varies from pixel to pixel with the distance to the wall.
  Scene s;
  s.source = "test:wall";
  Mesh floor;
  test::AddQuad(floor, {0, 0, 3}, {3, 0, 3}, {3, 0, -3}, {0, 0, -3}, 6);
  test::AddMesh(s, std::move(floor));
  Mesh wall;
  test::AddQuad(wall, {0, 0, 3}, {0, 0, -3}, {0, 3, -3}, {0, 3, 3}, 6);
  test::AddMesh(s, std::move(wall));
  const Camera cam = test::LookCamera({2.2, 2.4, 0.3}, {0.7, 0.0, 0.0}, 20, 15, 60.0);
  ReferenceSettings rs;
  rs.definition.weighting = Weighting::kCosine;
  rs.definition.radiusWorld = 1.0;
  rs.spp = 1 << 14;
  rs.stderrTarget = 0.01;
  rs.seed = 4242;
  RayScene scene(s, EffectsSpec{});
  PrimaryHits hits;
  RenderGBuffer(scene, cam, GBufferOptions{}, &hits);
  const ReferenceResult ref = ComputeReference(scene, hits, cam, rs);
  auto truth = [](const PrimaryHit& h) {
    const double k = std::min(std::max(h.position.x, 0.0), 1.0);
    return 1.0 - (std::acos(k) - k * std::sqrt(1 - k * k)) / kPi;
  };
  // Re-run each claimed pixel with M independent seeds at its stopping sample count, fixed (no
  // adaptivity), and measure its true standard error as the RMS deviation from the truth.
  constexpr int kM = 200;
  std::int64_t claimedAll = 0;
  std::vector<std::size_t> claimedFloor;
  for (std::size_t i = 0; i < hits.hits.size(); ++i) {
    const PrimaryHit& h = hits.hits[i];
    if (h.IsSky() || ref.image.spp.data[i] >= float(rs.spp)) continue;  // sky, or stopped by the cap: no claim
    ++claimedAll;
    // Floor pixels whose R-ball stays on the meshes (|z| + R <= 3, x + R <= 3): the closed form holds.
    if (h.instance == 0 && std::abs(h.position.z) <= 2.0 && h.position.x <= 2.0) claimedFloor.push_back(i);
  }
  EXPECT_EQ(ref.stats.pixelsConverged, claimedAll);
  std::vector<int> fails(claimedFloor.size(), 0);
  ParallelFor(0, std::int64_t(claimedFloor.size()), 1, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t c = b; c < e; ++c) {
      const std::size_t i = claimedFloor[std::size_t(c)];
      const PrimaryHit& h = hits.hits[i];
      const int x = int(i % std::size_t(cam.width)), y = int(i / std::size_t(cam.width));
      const auto n = std::int64_t(ref.image.spp.data[i]);
      ReferenceSettings fixed = rs;
      fixed.stderrTarget = 0.0;
      fixed.spp = n;
      double sq = 0.0;
      for (int m = 0; m < kM; ++m) {
        fixed.seed = 1000003ull * std::uint64_t(m + 1);
        const PixelEstimate est = ComputeReferencePixel(scene, hits, x, y, fixed);
        sq += (est.accessibility - truth(h)) * (est.accessibility - truth(h));
      }
      const double sigma = std::sqrt(sq / kM);
      // The RMS of kM = 200 draws estimates sigma to ~5% (sd 1/sqrt(2 kM)); 1.12 = its 99th
      // percentile, so a pixel exactly at the target is counted as failing only 1% of the time.
      fails[std::size_t(c)] = sigma > 1.12 * rs.stderrTarget;
      if (fails[std::size_t(c)]) std::printf("pixel (%d,%d) x=%.4f spp %lld sigma %.4f\n", x, y, h.position.x, static_cast<long long>(n), sigma);
    }
  });
  int failed = 0, adaptiveUsed = 0;
  const int claimed = int(claimedFloor.size());
  for (std::size_t c = 0; c < claimedFloor.size(); ++c) {
    failed += fails[c];
    adaptiveUsed += ref.image.spp.data[claimedFloor[c]] > float(rs.EffectiveMinSpp());
  }
  std::printf("claimed %d, failed %d, needed more than the minimum %d, rounds %d, mean spp %.0f\n", claimed, failed,
              adaptiveUsed, ref.stats.rounds, ref.stats.meanSpp);
  ASSERT_GT(claimed, 80);
  EXPECT_GT(adaptiveUsed, claimed / 4);  // the target, not the minimum, decided for many pixels
  EXPECT_LE(failed, claimed / 100);
}

}  // namespace
}  // namespace ao
