// effects.ao_ray_sides ("both" / "front") on single-sided occluders, and the time budget: an early
// stop still gives a valid estimate, at a fixed seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
constexpr double kRadius = 1.0;

ReferenceSettings UniformSettings(std::int64_t spp) {
  ReferenceSettings s;
  s.definition.weighting = Weighting::kUniform;
  s.definition.radiusWorld = kRadius;
  s.spp = spp;
  s.seed = 20240612;
  return s;
}

// The camera between the planes (eye at y = 0.29 < h), looking straight down at the floor: primary
// rays never meet the ceiling, whichever way it faces. With a 90 deg field of view the floor seen
// lies within |x|, |z| < 0.5, so every AO ray reaching the ceiling within R = 1 stays on it
// (half-size 3): the closed form holds for every floor pixel, no allowance.
Camera BetweenCamera() { return LookCamera({0.03, 0.29, 0.01}, {0.0, 0.0, 0.0}, kW, kH, 90.0); }

std::optional<Truth> OnFloor(const PrimaryHit& h, double value) {
  if (h.instance != 0) return std::nullopt;
  return Truth{value};
}

TEST(AoRaySides, FrontIgnoresBackFacesOfSingleSidedOccluders) {
  EffectsSpec both, front;
  front.aoRaySides = "front";
  const double k = kHeight / kRadius;
  const double plane = k;  // A = 1 - O_uni = h/R (DESIGN.md §5)
  const Camera cam = BetweenCamera();
  const ReferenceSettings s = UniformSettings(256);

  // Ceiling facing away from the floor: AO rays from the floor meet its back face.
  const Scene up = test::ParallelPlanes(kHeight, /*ceilingFacesDown=*/false);
  {
    const auto run = RunReference(up, cam, s, both);
    EXPECT_EQ(run.hits.hits.size(), std::size_t(kW * kH));
    ExpectMatches(Compare(run, [&](const PrimaryHit& h) { return OnFloor(h, plane); }), "both, back face", 1000);
  }
  {
    // "front": the back face is no occluder and nothing else is in reach: A = 1 and stderr 0 exactly
    // (any ray counted as a hit would lower a pixel by >= 1/spp).
    const auto run = RunReference(up, cam, s, front);
    EXPECT_EQ(run.hits.hits.size(), std::size_t(kW * kH));
    int floorPx = 0;
    for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
      if (run.hits.hits[i].instance != 0) continue;
      ++floorPx;
      ASSERT_EQ(run.ref.image.accessibility.data[i], 1.0f) << "front: pixel " << i << " occluded by a back face";
      ASSERT_EQ(run.ref.image.stdError.data[i], 0.0f);
    }
    EXPECT_GE(floorPx, 1000);  // the camera sees only floor
  }
  // Ceiling facing the floor: "front" must still let its front face occlude (the closed form), so
  // the "front" result above is not just AO switched off.
  const auto run = RunReference(test::ParallelPlanes(kHeight, /*ceilingFacesDown=*/true), cam, s, front);
  ExpectMatches(Compare(run, [&](const PrimaryHit& h) { return OnFloor(h, plane); }), "front, front face", 1000);
}

// --- Time budget. A budget of 1 microsecond runs out during the first round (64 samples for each of
// ~1700 pixels: ~1e5 rays, a millisecond or more on any machine), so the run stops after it with
// the budget flag set, every pixel at the same sample count below the cap, and the output a valid
// (if noisier) estimate: it still matches the closed form within its own standard errors. Nothing
// is asserted about the time itself.
TEST(TimeBudget, TinyBudgetStopsEarlyWithAValidEstimate) {
  const Scene s = test::ParallelPlanes(kHeight, /*ceilingFacesDown=*/true);
  const Camera cam = LookCamera({0.1, 3.0, 0.7}, {0.0, 0.0, 0.0}, kW, kH, 45.0);  // as closed_form_test.cpp
  ReferenceSettings rs = UniformSettings(4096);
  rs.batchSpp = 64;
  rs.timeBudgetS = 1e-6;
  const auto run = RunReference(s, cam, rs);
  const ReferenceStats& st = run.ref.stats;
  std::printf("budget: rounds %d, mean spp %.1f, samples %lld, reached %d\n", st.rounds, st.meanSpp,
              static_cast<long long>(st.samples), int(st.timeBudgetReached));
  EXPECT_TRUE(st.timeBudgetReached);
  EXPECT_GE(st.rounds, 1);
  const std::int64_t lit = st.pixels - st.skyPixels;
  ASSERT_GT(lit, 1000);
  EXPECT_LT(st.samples, rs.spp * lit) << "the budget must stop the run before the cap";
  // Fixed spp (no stderr target): all pixels advance together, so all stop at the same count.
  const float sppPerPixel = float(st.rounds * rs.batchSpp);
  for (std::size_t i = 0; i < run.hits.hits.size(); ++i) {
    const float a = run.ref.image.accessibility.data[i], se = run.ref.image.stdError.data[i];
    ASSERT_TRUE(std::isfinite(a) && a >= 0.0f && a <= 1.0f) << "pixel " << i << " A " << a;
    ASSERT_TRUE(std::isfinite(se) && se >= 0.0f) << "pixel " << i << " stderr " << se;
    if (!run.hits.hits[i].IsSky()) {
      ASSERT_EQ(run.ref.image.spp.data[i], sppPerPixel) << "pixel " << i;
    }
  }
  const double k = kHeight / kRadius;
  ExpectMatches(Compare(run,
                        [&](const PrimaryHit& h) -> std::optional<Truth> {
                          if (h.instance != 0 || std::abs(h.position.x) > 1.5 || std::abs(h.position.z) > 1.5)
                            return std::nullopt;
                          return Truth{k};  // A = 1 - O_uni = h/R (DESIGN.md §5)
                        }),
                "stopped by the budget");

  // Control: a budget the run cannot exhaust (1e4 s) leaves the flag clear and every pixel at the cap.
  ReferenceSettings ample = UniformSettings(256);
  ample.timeBudgetS = 1e4;
  const auto full = RunReference(s, cam, ample);
  EXPECT_FALSE(full.ref.stats.timeBudgetReached);
  EXPECT_EQ(full.ref.stats.samples, ample.spp * lit);
}

}  // namespace
}  // namespace ao
