// Thread determinism of the SAO kernel: RunHbao with SsaoMethod::kSao gives bit-identical results
// and sample counts with 1, 2, 3 and 8 threads (fixed-grain ParallelFor, one writer per row).
#include <gtest/gtest.h>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

TEST(SaoDeterminism, SameResultForAnyThreadCount) {
  for (bool ortho : {false, true}) {
    const GBuffer g = test::HoledWallScene(131, 77, ortho);
    for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
      for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
        HbaoSettings s;
        s.method = SsaoMethod::kSao;
        s.falloff = Falloff{};
        s.implementation = impl;
        s.resolution = res;
        s.radiusWorld = 1.7;
        const HbaoResult r = test::ExpectSameForThreadCounts(g, s, {1, 2, 3, 8}, ortho ? "ortho" : "persp");
        EXPECT_LT(test::MinValue(r.rawAccessibility), 0.95f)
            << "the scene must have occlusion for the comparison to mean anything";
      }
    }
  }
}

}  // namespace
}  // namespace ao
