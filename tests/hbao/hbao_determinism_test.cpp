// Thread determinism: RunHbao gives bit-identical results with 1, 3 and 8 threads (fixed-grain
// ParallelFor; each output element has exactly one writer).
#include <gtest/gtest.h>

#include <string>

#include "ao/hbao/hbao.h"
#include "hbao_checks.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

TEST(HbaoDeterminism, SameResultForAnyThreadCount) {
  const GBuffer g = test::TopViewHeightfield(97, 61);  // occlusion in the valleys between bumps
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
      HbaoSettings s;
      s.implementation = impl;
      s.resolution = res;
      s.radiusWorld = 0.9;
      const HbaoResult r = test::ExpectSameForThreadCounts(g, s, {1, 3, 8}, "HBAO");
      EXPECT_LT(test::MinValue(r.rawAccessibility), 0.95f)
          << "the scene must have occlusion for the comparison to mean anything";
    }
  }
}

// hbao.h: a workspace reused across runs of other sizes and settings (stale planes, other strides
// and aprons) gives the same bits as fresh buffers, and so does a result whose planes are reused.
TEST(HbaoDeterminism, WorkspaceReuseChangesNothing) {
  const GBuffer gBig = test::TopViewHeightfield(97, 61), gSmall = test::TopViewHeightfield(33, 20);
  HbaoWorkspace workspace;
  HbaoResult reused;
  int run = 0;
  for (int round = 0; round < 2; ++round) {
    for (const GBuffer* g : {&gBig, &gSmall}) {
      for (HbaoResolution res : {HbaoResolution::kHalf, HbaoResolution::kFull}) {
        for (int blur : {7, 0, 3}) {
          HbaoSettings s;
          s.resolution = res;
          s.blurRadius = blur;
          s.radiusWorld = 0.9;
          s.maxRadiusPx = 9.0 + 13.0 * (run % 3);  // other AO aprons
          s.offscreen = run % 2 ? HbaoOffscreen::kUnoccluded : HbaoOffscreen::kClamp;
          s.implementation = run % 4 == 3 ? HbaoImplementation::kScalarTwin : HbaoImplementation::kSimd;
          RunHbao(*g, s, workspace, reused);
          const HbaoResult fresh = RunHbao(*g, s);
          const std::string what = "run " + std::to_string(run);
          test::ExpectBitEqual(reused.accessibility, fresh.accessibility, what);
          test::ExpectBitEqual(reused.rawAccessibility, fresh.rawAccessibility, what + " raw");
          EXPECT_EQ(reused.samples, fresh.samples);
          ++run;
        }
      }
    }
  }
}

}  // namespace
}  // namespace ao
