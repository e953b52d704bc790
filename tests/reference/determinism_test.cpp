// Thread-count independence: G-buffer and reference bit-identical for 1, 3 and 8 threads
// (ao::RunWithThreads sets both global_control and the arena, so 8 threads run on 2 cores).
#include <cstring>

#include <gtest/gtest.h>

#include "ao/core/builtin.h"
#include "ao/core/parallel.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"

namespace ao {
namespace {

template <class T>
bool SameBits(const Image2D<T>& a, const Image2D<T>& b) {
  return a.SameSize(b) && std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(T)) == 0;
}

TEST(Determinism, GBufferIsBitIdenticalFor1And3And8Threads) {
  BuiltinScene demo = MakeBuiltinFromSpec("builtin:demo");
  demo.camera.width = 96;
  demo.camera.height = 64;
  GBuffer ref;
  for (int threads : {1, 3, 8}) {
    GBuffer g;
    RunWithThreads(threads, [&] {
      RayScene rs(demo.scene, EffectsSpec{});  // the BVH is built under the same thread limit
      g = RenderGBuffer(rs, demo.camera, GBufferOptions{true});
    });
    if (threads == 1) {
      ref = g;
      continue;
    }
    EXPECT_TRUE(SameBits(g.depth, ref.depth)) << threads;
    EXPECT_TRUE(SameBits(g.nx, ref.nx) && SameBits(g.ny, ref.ny) && SameBits(g.nz, ref.nz)) << threads;
    EXPECT_TRUE(SameBits(g.px, ref.px) && SameBits(g.py, ref.py) && SameBits(g.pz, ref.pz)) << threads;
    EXPECT_TRUE(SameBits(g.snx, ref.snx) && SameBits(g.sny, ref.sny) && SameBits(g.snz, ref.snz)) << threads;
    EXPECT_TRUE(SameBits(g.id, ref.id)) << threads;
  }
}

}  // namespace
}  // namespace ao
