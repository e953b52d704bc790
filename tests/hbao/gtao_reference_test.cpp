// GTAO against the Embree reference's `cosine` AO on builtin:heightfield (DESIGN.md §1, §5): seen
// orthographically along the height field's axis, every slice's visibility within R is one interval
// around V bounded by the horizons within R (a ray below a horizon hits the profile at distance
// <= |S - P| <= R, one above it cannot hit within R), so GTAO's slice integral is exact and
// GTAO must converge to the cosine-weighted reference as slices and steps grow.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <utility>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "heightfield_reference.h"

namespace ao {
namespace {

TEST(GtaoReference, HeightfieldConvergesToCosineReference) {
  // The terrain spans [-2, 2]^2 and the camera frames exactly that square: nothing off-screen,
  // so GTAO runs with the `unoccluded` policy (nothing beyond the edge). Amplitude 0.83 (the
  // builtin's 0.37 leaves the cosine-weighted A at 0.97: too open to test anything).
  test::HeightfieldReferenceSpec spec;
  spec.pixels = 96;
  spec.amplitude = 0.83;
  spec.weighting = Weighting::kCosine;
  // Per-pixel standard error <= 0.003 (the spec's default): reference noise adds at most
  // ~0.8 * 0.003 = 0.0024 to the mean |dA| below (E|N(0, s)| = 0.8 s).
  const test::HeightfieldReference h = test::MakeHeightfieldReference(spec);
  const GBuffer& g = h.g;
  const ReferenceResult& ref = h.ref;

  // R = 1 is 24 pixels here and GTAO takes at most floor(24) steps per side (hbao.h).
  // Tolerance of the converged run: the reference's noise, 0.8 x its mean standard error (E|N(0,
  // s)| = 0.8 s), plus GTAO's screen-space discretisation that more slices and steps cannot
  // remove: the one-sided-difference normal of the depth and the first step of at least one pixel
  // (the profile between P and its neighbour is never sampled), both O(pixel / R). Measured: the
  // mean signed error (GTAO too open) is 0.0106 at 48 px (R = 12 px) and 0.0049 at 96 px, i.e.
  // ~0.12 px / R, so 0.006 at R = 24 px leaves room for the noise of other seeds. The bitmask
  // (thickness inf: the horizon method up to its sectors) adds its quantisation: each end of a
  // slice's occluded arc rounds to a sector centre, an error uniform in [-0.5, 0.5] / N (standard
  // deviation 0.29 / N); two ends per slice averaged over 64 slices: 0.29 / N sqrt(2) / 8 =
  // 0.051 / N, two standard deviations 0.1 / N.
  double previous = 1e9;
  for (SsaoMethod method : {SsaoMethod::kGtao, SsaoMethod::kGtaoBitmask}) {
    previous = 1e9;
    for (auto [nd, ns] : {std::pair{2, 2}, std::pair{6, 4}, std::pair{32, 12}, std::pair{64, 24}}) {
      HbaoSettings s = test::UnfilteredSettings(method, nd, ns, 1.0);
      s.gtao.thicknessWorld = std::numeric_limits<double>::infinity();
      const HbaoResult r = RunHbao(g, s);
      const test::ReferenceDistance dist = test::DistanceToReference(r.rawAccessibility, h);
      ASSERT_GT(dist.n, h.cam.width * h.cam.height / 2);
      const double meanAbs = dist.meanAbs, meanRef = dist.meanRef;
      if (std::getenv("AO_HBAO_VERBOSE"))
        std::printf(
            "gtao reference heightfield %s %2d x %2d: mean |dA| %.5f (mean reference A %.4f, mean stderr %.4f)\n",
            Name(method), nd, ns, meanAbs, meanRef, ref.stats.meanStderr);
      EXPECT_LT(meanRef, 0.97) << "the terrain must be occluded enough for the test to mean something";
      EXPECT_LT(meanAbs, previous) << Name(method) << " " << nd << " x " << ns;
      previous = meanAbs;
      if (nd == 64) {
        const double quantisation = method == SsaoMethod::kGtaoBitmask ? 0.1 / s.gtao.sectors : 0.0;
        EXPECT_LE(meanAbs, 0.8 * ref.stats.meanStderr + 0.006 + quantisation)
            << Name(method) << ": 64 slices x 24 steps must converge";
      }
    }
  }
}

}  // namespace
}  // namespace ao
