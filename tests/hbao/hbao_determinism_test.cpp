// Thread determinism: RunHbao gives bit-identical results with 1, 3 and 8 threads (fixed-grain
// ParallelFor; each output element has exactly one writer).
#include <gtest/gtest.h>

#include <cstring>

#include "ao/core/parallel.h"
#include "ao/hbao/hbao.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

TEST(HbaoDeterminism, SameResultForAnyThreadCount) {
  const std::vector<test::Bump> bumps = test::HeightfieldBumps();
  // The orthographic top view of the bump heightfield (occlusion in the valleys between bumps).
  Camera top = Camera::LookAt({0.0, 0.0, 10.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  top.projection = Projection::kOrthographic;
  top.orthoHeight = 3.1;
  top.width = 97;
  top.height = 61;
  const GBuffer g = test::HeightfieldGBuffer(top, bumps);
  for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
    for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
      HbaoSettings s;
      s.implementation = impl;
      s.resolution = res;
      s.radiusWorld = 0.9;
      HbaoResult results[3];
      const int threads[3] = {1, 3, 8};
      for (int i = 0; i < 3; ++i) RunWithThreads(threads[i], [&] { results[i] = RunHbao(g, s); });
      for (int i = 1; i < 3; ++i) {
        ASSERT_EQ(results[i].accessibility.data.size(), results[0].accessibility.data.size());
        EXPECT_EQ(std::memcmp(results[i].accessibility.data.data(), results[0].accessibility.data.data(),
                              sizeof(float) * results[0].accessibility.data.size()),
                  0)
            << threads[i] << " threads differ from 1 thread";
        EXPECT_EQ(std::memcmp(results[i].rawAccessibility.data.data(), results[0].rawAccessibility.data.data(),
                              sizeof(float) * results[0].rawAccessibility.data.size()),
                  0);
      }
      float minA = 1.0f;
      for (float v : results[0].rawAccessibility.data) minA = std::min(minA, v);
      EXPECT_LT(minA, 0.95f) << "the scene must have occlusion for the comparison to mean anything";
    }
  }
}

// hbao.h: a workspace reused across runs of other sizes and settings (stale planes, other strides
// and aprons) gives the same bits as fresh buffers, and so does a result whose planes are reused.
TEST(HbaoDeterminism, WorkspaceReuseChangesNothing) {
  const std::vector<test::Bump> bumps = test::HeightfieldBumps();
  Camera big = Camera::LookAt({0.0, 0.0, 10.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  big.projection = Projection::kOrthographic;
  big.orthoHeight = 3.1;
  big.width = 97;
  big.height = 61;
  Camera small = big;
  small.width = 33;
  small.height = 20;
  const GBuffer gBig = test::HeightfieldGBuffer(big, bumps), gSmall = test::HeightfieldGBuffer(small, bumps);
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
          ASSERT_TRUE(reused.accessibility.SameSize(fresh.accessibility));
          ASSERT_TRUE(reused.rawAccessibility.SameSize(fresh.rawAccessibility));
          EXPECT_EQ(std::memcmp(reused.accessibility.data.data(), fresh.accessibility.data.data(),
                                sizeof(float) * fresh.accessibility.data.size()),
                    0)
              << "run " << run;
          EXPECT_EQ(std::memcmp(reused.rawAccessibility.data.data(), fresh.rawAccessibility.data.data(),
                                sizeof(float) * fresh.rawAccessibility.data.size()),
                    0)
              << "run " << run;
          EXPECT_EQ(reused.samples, fresh.samples);
          ++run;
        }
      }
    }
  }
}

}  // namespace
}  // namespace ao
