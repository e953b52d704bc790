// Thread determinism of GTAO and its bitmask: RunHbao gives bit-identical results with 1, 2 and 8
// threads (fixed-grain ParallelFor; each output element has exactly one writer).
#include <gtest/gtest.h>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

TEST(GtaoDeterminism, SameResultForAnyThreadCount) {
  const GBuffer g = test::TopViewHeightfield(97, 61);
  for (SsaoMethod method : {SsaoMethod::kGtao, SsaoMethod::kGtaoBitmask}) {
    for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
      for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
        HbaoSettings s;
        s.method = method;
        s.falloff = Falloff{};
        s.implementation = impl;
        s.resolution = res;
        s.radiusWorld = 0.9;
        s.gtao.thicknessWorld = 0.21;
        const HbaoResult r = test::ExpectSameForThreadCounts(g, s, {1, 2, 8}, Name(method));
        EXPECT_LT(test::MinValue(r.rawAccessibility), 0.95f)
            << "the scene must have occlusion for the comparison to mean anything";
      }
    }
  }
}

}  // namespace
}  // namespace ao
