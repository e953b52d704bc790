// Thread determinism of GTAO and its bitmask: RunHbao gives bit-identical results with 1, 2 and 8
// threads (fixed-grain ParallelFor; each output element has exactly one writer).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "ao/core/parallel.h"
#include "ao/hbao/hbao.h"
#include "hbao_scenes.h"

namespace ao {
namespace {

TEST(GtaoDeterminism, SameResultForAnyThreadCount) {
  const std::vector<test::Bump> bumps = test::HeightfieldBumps();
  Camera top = Camera::LookAt({0.0, 0.0, 10.0}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0});
  top.projection = Projection::kOrthographic;
  top.orthoHeight = 3.1;
  top.width = 97;
  top.height = 61;
  const GBuffer g = test::HeightfieldGBuffer(top, bumps);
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
        HbaoResult results[3];
        const int threads[3] = {1, 2, 8};
        for (int i = 0; i < 3; ++i) RunWithThreads(threads[i], [&] { results[i] = RunHbao(g, s); });
        for (int i = 1; i < 3; ++i) {
          ASSERT_EQ(results[i].accessibility.data.size(), results[0].accessibility.data.size());
          EXPECT_EQ(std::memcmp(results[i].accessibility.data.data(), results[0].accessibility.data.data(),
                                sizeof(float) * results[0].accessibility.data.size()),
                    0)
              << Name(method) << ": " << threads[i] << " threads differ from 1 thread";
          EXPECT_EQ(std::memcmp(results[i].rawAccessibility.data.data(), results[0].rawAccessibility.data.data(),
                                sizeof(float) * results[0].rawAccessibility.data.size()),
                    0);
          EXPECT_EQ(results[i].samples, results[0].samples);
        }
        float minA = 1.0f;
        for (float v : results[0].rawAccessibility.data) minA = std::min(minA, v);
        EXPECT_LT(minA, 0.95f) << "the scene must have occlusion for the comparison to mean anything";
      }
    }
  }
}

}  // namespace
}  // namespace ao
