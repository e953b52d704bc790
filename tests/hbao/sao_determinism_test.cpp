// Thread determinism of the SAO kernel: RunHbao with SsaoMethod::kSao gives bit-identical results
// and sample counts with 1, 2, 3 and 8 threads (fixed-grain ParallelFor, one writer per row).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "ao/core/parallel.h"
#include "ao/hbao/hbao.h"
#include "sao_scenes.h"

namespace ao {
namespace {

TEST(SaoDeterminism, SameResultForAnyThreadCount) {
  for (bool ortho : {false, true}) {
    const GBuffer g = test::SaoHoledScene(131, 77, ortho);
    for (HbaoImplementation impl : {HbaoImplementation::kSimd, HbaoImplementation::kScalarTwin}) {
      for (HbaoResolution res : {HbaoResolution::kFull, HbaoResolution::kHalf}) {
        HbaoSettings s;
        s.method = SsaoMethod::kSao;
        s.falloff = Falloff{};
        s.implementation = impl;
        s.resolution = res;
        s.radiusWorld = 1.7;
        HbaoResult results[4];
        const int threads[4] = {1, 2, 3, 8};
        for (int i = 0; i < 4; ++i) RunWithThreads(threads[i], [&] { results[i] = RunHbao(g, s); });
        for (int i = 1; i < 4; ++i) {
          ASSERT_EQ(results[i].accessibility.data.size(), results[0].accessibility.data.size());
          EXPECT_EQ(std::memcmp(results[i].accessibility.data.data(), results[0].accessibility.data.data(),
                                sizeof(float) * results[0].accessibility.data.size()),
                    0)
              << threads[i] << " threads differ from 1 thread";
          EXPECT_EQ(std::memcmp(results[i].rawAccessibility.data.data(), results[0].rawAccessibility.data.data(),
                                sizeof(float) * results[0].rawAccessibility.data.size()),
                    0)
              << threads[i] << " threads differ from 1 thread (raw)";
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
