// Thread-count independence: G-buffer and reference bit-identical for 1, 3 and 8 threads
// (ao::RunWithThreads sets both global_control and the arena, so 8 threads run on 2 cores).
#include <gtest/gtest.h>

#include <cstring>

#include "ao/core/builtin.h"
#include "ao/core/parallel.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"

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

TEST(Determinism, ReferenceIsBitIdenticalFor1And3And8Threads) {
  BuiltinScene demo = MakeBuiltinFromSpec("builtin:demo");
  demo.camera.width = 64;
  demo.camera.height = 48;
  for (bool adaptive : {false, true}) {
    ReferenceSettings s;
    s.definition = PresetHbao(demo.radiusWorld, 0.1);
    s.spp = adaptive ? 2048 : 128;
    s.stderrTarget = adaptive ? 0.02 : 0.0;  // adaptive: the active set shrinks differently per round
    s.seed = 99;
    AoImage ref;
    ReferenceStats refStats;
    for (int threads : {1, 3, 8}) {
      ReferenceResult r;
      RunWithThreads(threads, [&] {
        RayScene rs(demo.scene, EffectsSpec{});
        PrimaryHits hits;
        RenderGBuffer(rs, demo.camera, GBufferOptions{}, &hits);
        r = ComputeReference(rs, hits, demo.camera, s);
      });
      if (threads == 1) {
        ref = r.image;
        refStats = r.stats;
        continue;
      }
      EXPECT_TRUE(SameBits(r.image.accessibility, ref.accessibility)) << threads << " adaptive " << adaptive;
      EXPECT_TRUE(SameBits(r.image.stdError, ref.stdError)) << threads;
      EXPECT_TRUE(SameBits(r.image.spp, ref.spp)) << threads;
      EXPECT_EQ(r.stats.raysTraced, refStats.raysTraced);
      EXPECT_EQ(r.stats.rounds, refStats.rounds);
    }
  }
}

TEST(Determinism, DebugPixelReproducesTheImage) {
  BuiltinScene demo = MakeBuiltinFromSpec("builtin:demo");
  demo.camera.width = 32;
  demo.camera.height = 24;
  ReferenceSettings s;
  s.definition = PresetCosine(demo.radiusWorld);
  s.spp = 1024;
  s.stderrTarget = 0.03;
  RayScene rs(demo.scene, EffectsSpec{});
  PrimaryHits hits;
  RenderGBuffer(rs, demo.camera, GBufferOptions{}, &hits);
  const ReferenceResult r = ComputeReference(rs, hits, demo.camera, s);
  int checked = 0;
  for (int y = 1; y < 24; y += 5) {
    for (int x = 2; x < 32; x += 7) {
      const PixelEstimate e = ComputeReferencePixel(rs, hits, x, y, s);
      EXPECT_EQ(float(e.accessibility), r.image.accessibility(x, y)) << x << "," << y;
      EXPECT_EQ(float(e.stdError), r.image.stdError(x, y));
      EXPECT_EQ(float(e.spp), r.image.spp(x, y));
      // The same primary hit traced alone.
      const PrimaryHit p = TracePrimary(rs, demo.camera, x, y);
      EXPECT_EQ(std::memcmp(&p.aoOrigin, &hits.At(x, y).aoOrigin, sizeof(p.aoOrigin)), 0);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 25);
}

}  // namespace
}  // namespace ao
