// The depth-layer truth (R_layer, DESIGN.md §8): where the depth layer is all the geometry within
// reach, it equals the scene reference; where hidden geometry is thinner than the layer assumes
// (a slab floating in front of a wall), the layer is darker.
#include "ao/reference/depth_layer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ao/core/builtin.h"
#include "ao/core/constants.h"
#include "ao/core/manifest.h"
#include "run_reference.h"
#include "support.h"
#include "test_scenes.h"

namespace ao {
namespace {

struct Both {
  GBuffer gbuffer;
  PrimaryHits hits;
  ReferenceResult scene, layer;
};

Both RunBoth(const Scene& s, const Camera& cam, const ReferenceSettings& rs) {
  Both b;
  const RayScene rays(s, EffectsSpec{}, ViewFrameCentre(s, cam));
  b.gbuffer = RenderGBuffer(rays, cam, GBufferOptions{}, &b.hits);
  b.scene = ComputeReference(rays, b.hits, cam, rs);
  const Scene layerScene = DepthLayerScene(b.gbuffer);
  const RayScene layer(layerScene, EffectsSpec{}, ViewFrameCentre(layerScene, cam));
  b.layer = ComputeReference(layer, DepthLayerHits(layer, b.gbuffer), cam, rs);
  return b;
}

// The AO radius in pixels at the nearest depth, + 1: pixels farther than this from the border
// reach no off-screen geometry.
int BorderMargin(const Both& b, const Camera& cam, double radius) {
  double minDepth = 1e30;
  for (std::size_t i = 0; i < b.hits.hits.size(); ++i)
    if (!b.hits.hits[i].IsSky()) minDepth = std::min(minDepth, double(b.gbuffer.depth.data[i]));
  return int(std::ceil(radius * cam.PixelsPerUnit(minDepth))) + 1;
}

TEST(DepthLayer, MeshHasTwoTrianglesPerBlockOfNonSkyPixels) {
  GBuffer g;
  Camera cam;
  cam.width = 4;
  cam.height = 3;
  g.Allocate(cam, false);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      if (x == 3 && y == 0) continue;  // one sky pixel removes the one block that uses it
      g.id(x, y) = 0;
      g.depth(x, y) = 2.0f;
      g.px(x, y) = float(x), g.py(x, y) = float(-y), g.pz(x, y) = -2.0f;
      g.nz(x, y) = 1.0f;
    }
  const Scene s = DepthLayerScene(g);
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].positions.size(), 11u);
  EXPECT_EQ(s.meshes[0].triangles.size(), 2u * (3 * 2 - 1));
  // Front faces the camera: counter-clockwise seen from +z (view space, the camera at the origin).
  const glm::uvec3 t = s.meshes[0].triangles[0];
  const glm::vec3 n = glm::cross(s.meshes[0].positions[t.y] - s.meshes[0].positions[t.x],
                                 s.meshes[0].positions[t.z] - s.meshes[0].positions[t.x]);
  EXPECT_GT(n.z, 0.0f);
  GBuffer tiny;
  cam.width = 1;
  tiny.Allocate(cam, false);
  EXPECT_THROW(DepthLayerScene(tiny), Error);
}

TEST(DepthLayer, EqualsTheSceneWhereTheLayerIsAllTheGeometry) {
  // A heightfield seen from straight above by an orthographic camera, meshed with one vertex at
  // every pixel centre and the layer's own diagonals, and ending at the screen's edge: the depth
  // layer is then exactly the scene (no hidden geometry, nothing off-screen, no discretisation),
  // so the two references may differ only by their ray origins' lifts (8 ULPs vs 1% of a pixel).
  constexpr int kN = 64;
  constexpr double kSize = 4.0, kStep = kSize / kN;
  const auto height = [](double x, double z) {  // smooth, non-dyadic bumps up to ~0.34
    return 0.21 * std::sin(2.3 * x + 0.4) * std::cos(1.7 * z) + 0.13 * std::sin(3.1 * z + 1.1 * x);
  };
  Mesh m;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const double x = -0.5 * kSize + (i + 0.5) * kStep, z = -0.5 * kSize + (j + 0.5) * kStep;
      m.positions.emplace_back(x, height(x, z), z);
    }
  for (unsigned j = 0; j + 1 < kN; ++j)
    for (unsigned i = 0; i + 1 < kN; ++i) {
      const unsigned a = j * kN + i, b = a + 1, c = a + kN + 1, d = a + kN;
      m.triangles.emplace_back(a, d, c);
      m.triangles.emplace_back(a, c, b);
    }
  Scene s;
  s.source = "test:pixel-heightfield";
  test::AddMesh(s, std::move(m));
  Camera cam = Camera::LookAt({0.0, 5.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -1.0});  // image x = +x, y = +z
  cam.projection = Projection::kOrthographic;
  cam.orthoHeight = kSize;
  cam.width = cam.height = kN;
  ReferenceSettings rs;
  rs.definition = PresetHbao(0.47, 0.0);  // uniform, quadratic falloff (the budget's definition), R ~ 7.5 px
  rs.spp = 256;
  rs.seed = 77;
  const Both b = RunBoth(s, cam, rs);
  int n = 0, outside = 0, occluded = 0;
  double sum = 0.0, se2 = 0.0;
  for (std::size_t i = 0; i < b.hits.hits.size(); ++i) {
    // The outermost pixels' vertices lie on the mesh's boundary edges (no block beyond them).
    const int x = int(i % kN), y = int(i / kN);
    if (x == 0 || y == 0 || x == kN - 1 || y == kN - 1) continue;
    ASSERT_FALSE(b.hits.hits[i].IsSky());
    const double d = double(b.layer.image.accessibility.data[i]) - b.scene.image.accessibility.data[i];
    const double se = std::hypot(b.layer.image.stdError.data[i], b.scene.image.stdError.data[i]);
    ++n;
    occluded += b.scene.image.accessibility.data[i] < 0.99f;
    sum += d;
    se2 += se * se;
    outside += std::abs(d) > 4.0 * se;
  }
  std::printf("compared %d pixels (%d occluded): mean difference %.2e (se %.1e), %d outside 4 sigma\n", n, occluded,
              sum / n, std::sqrt(se2) / n, outside);
  ASSERT_GT(occluded, n / 4);  // not vacuous: many pixels see the bumps within R
  // Independent-noise bounds (the two share their sample directions, so they agree far better):
  // the mean difference within 4 of its standard errors, and per pixel 4 sigma, which two
  // unbiased estimates exceed on ~6e-5 of pixels (allow 1%).
  EXPECT_LE(std::abs(sum / n), 4.0 * std::sqrt(se2) / n);
  EXPECT_LE(outside, n / 100);
}

TEST(DepthLayer, ThinSlabIsTakenAsSolidAndDarkensBehindIt) {
  // builtin:halo: a slab floating in front of a wall. The layer joins the slab's silhouette to the
  // wall behind it, so the wall around the slab is occluded more than by the real, thin slab.
  const Manifest m = ManifestFromArgument(test::SourceDir() + "/scenes/hard/halo.json");
  ResolvedScene r = ResolveScene(m, std::array<int, 2>{80, 60});
  ReferenceSettings rs;
  rs.definition = PresetHbao(r.manifest.ao.radius.value_or(r.defaultRadiusWorld), 0.0);
  rs.spp = 256;
  rs.seed = 3;
  const Both b = RunBoth(r.scene, r.camera, rs);
  // Away from the border by the projected radius, no occluder is off-screen.
  const int margin = BorderMargin(b, r.camera, rs.definition.radiusWorld);
  int darker = 0, lighter = 0;
  for (std::size_t i = 0; i < b.hits.hits.size(); ++i) {
    const int x = int(i % std::size_t(r.camera.width)), y = int(i / std::size_t(r.camera.width));
    if (b.hits.hits[i].IsSky() || x < margin || y < margin || x >= r.camera.width - margin ||
        y >= r.camera.height - margin)
      continue;
    const double d = double(b.layer.image.accessibility.data[i]) - b.scene.image.accessibility.data[i];
    const double se = std::hypot(b.layer.image.stdError.data[i], b.scene.image.stdError.data[i]);
    darker += d < -5.0 * se - 1e-3;
    lighter += d > 5.0 * se + 1e-3;
  }
  std::printf("layer significantly darker on %d pixels, lighter on %d\n", darker, lighter);
  // The thickness error has one sign: hidden geometry only ever removes occlusion the layer adds
  // (lighter pixels would need off-screen occluders, which the margin excludes).
  EXPECT_GT(darker, 50);
  EXPECT_GT(darker, 10 * lighter);
}

}  // namespace
}  // namespace ao
