// HBAO against the Embree reference's `uniform` AO on builtin:heightfield (DESIGN.md §5): with
// W = 1, no bias and radius R, HBAO's per-slice horizon within R is exactly the uniform AO of a
// heightfield within R (a ray below that horizon hits the profile at distance <= |S - P| <= R; one
// above it cannot hit within R), so with enough directions and steps the two must agree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "heightfield_reference.h"

namespace ao {
namespace {

TEST(HbaoReference, HeightfieldConvergesToUniformReference) {
  // The terrain spans [-2, 2]^2 and the orthographic camera frames exactly that square, so no
  // geometry lies off-screen and HBAO runs with the `unoccluded` policy (nothing beyond the edge).
  test::HeightfieldReferenceSpec spec;
  spec.pixels = 48;
  spec.weighting = Weighting::kUniform;
  // Per-pixel standard error <= 0.003 (the spec's default), so reference noise adds at most
  // ~0.8 * 0.003 = 0.0024 to the mean |dA| below (E|N(0, s)| = 0.8 s), a quarter of the 0.01
  // tolerance.
  const test::HeightfieldReference h = test::MakeHeightfieldReference(spec);
  const GBuffer& g = h.g;
  const ReferenceResult& ref = h.ref;

  // R = 1 is 12 pixels here, and HBAO takes at most floor(12) steps (hbao.h): 12 is the finest.
  double previous = 1e9;
  for (auto [nd, ns] : {std::pair{8, 4}, std::pair{32, 12}}) {
    const HbaoSettings s = test::UnfilteredSettings(SsaoMethod::kHbao, nd, ns, 1.0);
    const HbaoResult r = RunHbao(g, s);
    const test::ReferenceDistance dist = test::DistanceToReference(r.rawAccessibility, h);
    ASSERT_GT(dist.n, h.cam.width * h.cam.height / 2);
    const double meanAbs = dist.meanAbs, meanRef = dist.meanRef;
    if (std::getenv("AO_HBAO_VERBOSE"))
      std::printf("reference heightfield %2d x %2d: mean |dA| %.5f (mean reference A %.4f, max stderr %.4f)\n", nd, ns,
                  meanAbs, meanRef, ref.stats.maxStderr);
    EXPECT_LT(meanRef, 0.97) << "the terrain must be occluded enough for the test to mean something";
    EXPECT_LT(meanAbs, previous);
    previous = meanAbs;
    if (nd == 32) {
      EXPECT_LE(meanAbs, 0.01) << "32 directions x 12 steps must converge to the uniform reference";
    }
  }
}

}  // namespace
}  // namespace ao
