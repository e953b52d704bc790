// G-buffer from Embree primary rays: analytic depth/normal/position at chosen pixels, sky, ids over
// instances, single-sided culling, alpha masks, and "no masks => no filter".
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "ao/core/loaders.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "run_reference.h"
#include "support.h"
#include "test_scenes.h"

namespace ao {
namespace {

using test::AddMesh;
using test::LookCamera;

// Float G-buffer values from double math: depth ~ 1..10, float rounding ~1e-7 relative; the hit
// point comes from Embree's float barycentrics on a triangle of size ~10 (error ~1e-6).
constexpr double kTol = 2e-5;

TEST(GBuffer, PlaneDepthNormalPositionMatchAnalytic) {
  Scene s;
  s.source = "test:plane";
  AddMesh(s, test::PlaneY(0.0, 20.0, 4));
  const Camera cam = LookCamera({0.3, 2.17, 3.1}, {0.0, 0.0, -1.0}, 64, 48);
  RayScene rs(s, EffectsSpec{});
  EXPECT_EQ(rs.FilterGeometryCount(), 0);
  const GBuffer g = RenderGBuffer(rs, cam, GBufferOptions{true});
  const glm::dmat4 w2c = cam.WorldToCamera();
  int hits = 0, sky = 0;
  for (int y = 0; y < g.Height(); y += 5) {
    for (int x = 0; x < g.Width(); x += 7) {
      const Ray r = cam.PrimaryRay(x + 0.5, y + 0.5);
      const double t = -r.origin.y / r.direction.y;
      const glm::dvec3 p = r.origin + t * r.direction;
      if (!(t > 0) || std::abs(p.x) > 20 || std::abs(p.z) > 20) {
        EXPECT_TRUE(g.IsSky(x, y)) << x << "," << y;
        EXPECT_EQ(g.depth(x, y), 0.0f);
        ++sky;
        continue;
      }
      ++hits;
      ASSERT_FALSE(g.IsSky(x, y)) << x << "," << y;
      const glm::dvec3 pv(w2c * glm::dvec4(p, 1.0));
      EXPECT_NEAR(g.depth(x, y), -pv.z, kTol * -pv.z);
      EXPECT_NEAR(g.px(x, y), pv.x, kTol * -pv.z);
      EXPECT_NEAR(g.py(x, y), pv.y, kTol * -pv.z);
      EXPECT_NEAR(g.pz(x, y), pv.z, kTol * -pv.z);
      const glm::dvec3 nv = glm::dmat3(w2c) * glm::dvec3(0, 1, 0);
      EXPECT_NEAR(g.nx(x, y), nv.x, 1e-6);
      EXPECT_NEAR(g.ny(x, y), nv.y, 1e-6);
      EXPECT_NEAR(g.nz(x, y), nv.z, 1e-6);
      EXPECT_NEAR(g.snx(x, y), nv.x, 1e-6);  // no vertex normals: shading = geometric
      EXPECT_GE(g.id(x, y), 0);
      EXPECT_LT(g.id(x, y), 32);
    }
  }
  EXPECT_GT(hits, 20);
  EXPECT_GT(sky, 5);  // the upper rows see the sky
}

TEST(GBuffer, NormalFacesCameraFromBelowToo) {
  Scene s;
  s.source = "test:plane";
  AddMesh(s, test::PlaneY(0.0, 20.0, 1));
  const Camera cam = LookCamera({0.3, -2.0, 0.0}, {0.0, 0.0, -2.0}, 16, 12);
  const GBuffer g = RenderGBuffer(RayScene(s, EffectsSpec{}), cam, GBufferOptions{});
  const glm::dvec3 nv = glm::dmat3(cam.WorldToCamera()) * glm::dvec3(0, -1, 0);
  ASSERT_FALSE(g.IsSky(8, 2));
  EXPECT_NEAR(g.nx(8, 2), nv.x, 1e-6);
  EXPECT_NEAR(g.ny(8, 2), nv.y, 1e-6);
  EXPECT_NEAR(g.nz(8, 2), nv.z, 1e-6);
}

TEST(GBuffer, OrthographicDepthOfTiltedQuad) {
  // Quad z = -3 - 0.25 x seen by an orthographic camera looking down -z: depth = 3 + 0.25 x + 5.
  Scene s;
  s.source = "test:tilted";
  Mesh m;
  test::AddQuad(m, {-4, -4, -2}, {4, -4, -4}, {4, 4, -4}, {-4, 4, -2}, 3);
  AddMesh(s, std::move(m));
  Camera cam = LookCamera({0, 0, 5}, {0, 0, 0}, 32, 32);
  cam.projection = Projection::kOrthographic;
  cam.orthoHeight = 6.0;
  const GBuffer g = RenderGBuffer(RayScene(s, EffectsSpec{}), cam, GBufferOptions{});
  for (int x : {0, 5, 16, 31}) {
    const glm::dvec3 v = cam.ViewPosition(x + 0.5, 10.5, 1.0);
    const double expected = 5.0 + 3.0 + 0.25 * v.x;
    EXPECT_NEAR(g.depth(x, 10), expected, kTol * expected) << x;
    EXPECT_NEAR(g.px(x, 10), v.x, kTol * expected);
  }
  const double len = std::sqrt(1.0 + 0.0625);
  EXPECT_NEAR(g.nx(16, 16), 0.25 / len, 1e-6);
  EXPECT_NEAR(g.nz(16, 16), 1.0 / len, 1e-6);
}

TEST(GBuffer, IdsAreUniqueOverInstances) {
  Scene s;
  s.source = "test:instances";
  Mesh quad;
  test::AddQuad(quad, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 2);  // 8 triangles
  Mesh first;
  test::AddQuad(first, {-9, -9, -5}, {9, -9, -5}, {9, 9, -5}, {-9, 9, -5}, 1);  // 2 triangles: background
  AddMesh(s, std::move(first));
  s.meshes.push_back(std::move(quad));
  const int q = int(s.meshes.size()) - 1;
  s.instances.push_back(Instance{q, glm::translate(glm::dmat4(1.0), glm::dvec3(-1.5, 0, 0)), "left"});
  s.instances.push_back(Instance{q, glm::translate(glm::dmat4(1.0), glm::dvec3(1.5, 0, 0)), "right"});
  RayScene rs(s, EffectsSpec{});
  EXPECT_TRUE(rs.Effects().instancing);
  EXPECT_EQ(rs.PrimitiveOffset(1), 2);
  EXPECT_EQ(rs.PrimitiveOffset(2), 10);
  const Camera cam = LookCamera({0, 0, 6}, {0, 0, 0}, 64, 32);
  const GBuffer g = RenderGBuffer(rs, cam, GBufferOptions{});
  // Pixel columns over the left quad, the gap and the right quad, on the middle row.
  auto column = [&](double worldX) {
    return int(cam.ViewToPixel(glm::dvec3(cam.WorldToCamera() * glm::dvec4(worldX, 0.1, 0, 1))).x);
  };
  const int yl = 15;
  EXPECT_GE(g.id(column(-1.5), yl), 2);
  EXPECT_LT(g.id(column(-1.5), yl), 10);
  EXPECT_GE(g.id(column(1.5), yl), 10);
  EXPECT_LT(g.id(column(1.5), yl), 18);
  EXPECT_LT(g.id(column(0.0), yl), 2);  // background through the gap
  EXPECT_NEAR(g.depth(column(1.5), yl), 6.0, 1e-4);
  EXPECT_NEAR(g.depth(column(0.0), yl), 11.0, 1e-4);
}

// A single-sided quad facing +z at z = 0, seen from the front or the back; optionally mirrored by
// its transform (x -> -x), baked or instanced (two instances).
GBuffer SeenQuad(bool fromFront, bool mirrored, bool instanced, int* filters) {
  Scene s;
  s.source = "test:single-sided";
  Material mat;
  mat.doubleSided = false;
  s.materials.push_back(mat);
  Mesh m;
  test::AddQuad(m, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 1);
  m.material = 0;
  s.meshes.push_back(std::move(m));
  glm::dmat4 xf(1.0);
  if (mirrored) xf[0][0] = -1.0;
  s.instances.push_back(Instance{0, xf, "quad"});
  if (instanced) s.instances.push_back(Instance{0, glm::translate(glm::dmat4(1.0), glm::dvec3(0, 50, 0)) * xf, "far"});
  RayScene rs(s, EffectsSpec{});
  *filters = rs.FilterGeometryCount();
  EXPECT_TRUE(rs.Effects().backfaceCullingPrimary);
  const Camera cam = LookCamera({0.1, 0.2, fromFront ? 4.0 : -4.0}, {0, 0, 0}, 8, 8);
  return RenderGBuffer(rs, cam, GBufferOptions{});
}

TEST(GBuffer, SingleSidedCullsBackFacesOfPrimaryRays) {
  for (bool instanced : {false, true}) {
    for (bool mirrored : {false, true}) {
      int filters = 0;
      const GBuffer front = SeenQuad(true, mirrored, instanced, &filters);
      EXPECT_EQ(filters, 1);
      EXPECT_FALSE(front.IsSky(4, 4)) << "instanced " << instanced << " mirrored " << mirrored;
      const GBuffer back = SeenQuad(false, mirrored, instanced, &filters);
      EXPECT_TRUE(back.IsSky(4, 4)) << "instanced " << instanced << " mirrored " << mirrored;
    }
  }
}

TEST(GBuffer, DoubleSidedOverrideInstallsNoFilter) {
  Scene s;
  s.source = "test:single-sided";
  Material mat;
  mat.doubleSided = false;
  s.materials.push_back(mat);
  Mesh m;
  test::AddQuad(m, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 1);
  m.material = 0;
  AddMesh(s, std::move(m));
  EffectsSpec fx;
  fx.doubleSided = Tristate::kOn;
  RayScene rs(s, fx);
  EXPECT_EQ(rs.FilterGeometryCount(), 0);
  EXPECT_FALSE(rs.Effects().backfaceCullingPrimary);
  const GBuffer back = RenderGBuffer(rs, LookCamera({0.1, 0.2, -4.0}, {0, 0, 0}, 8, 8), GBufferOptions{});
  EXPECT_FALSE(back.IsSky(4, 4));
}

// A masked quad whose texture is opaque in its left half only (u < 0.5), in front of a wall.
Scene MaskedQuadScene() {
  Scene s;
  s.source = "test:masked";
  AlphaTexture tex;
  tex.name = "half";
  tex.width = 4;
  tex.height = 1;
  tex.alpha = {1.0f, 1.0f, 0.0f, 0.0f};
  tex.wrapRepeat = false;
  s.textures.push_back(tex);
  Material mat;
  mat.alphaMode = AlphaMode::kMask;
  mat.alphaCutoff = 0.5f;
  mat.alphaTexture = 0;
  s.materials.push_back(mat);
  Mesh q;
  test::AddQuad(q, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 3);
  q.material = 0;
  AddMesh(s, std::move(q));
  Mesh wall;
  test::AddQuad(wall, {-5, -5, -2}, {5, -5, -2}, {5, 5, -2}, {-5, 5, -2}, 1);
  AddMesh(s, std::move(wall));
  return s;
}

TEST(GBuffer, AlphaMaskedQuadIsSeenOnlyWhereOpaque) {
  const Scene s = MaskedQuadScene();
  RayScene rs(s, EffectsSpec{});
  EXPECT_EQ(rs.FilterGeometryCount(), 1);  // only the masked quad
  EXPECT_TRUE(rs.Effects().alphaMask);
  const Camera cam = LookCamera({0, 0, 4}, {0, 0, 0}, 64, 64, 30.0);
  const GBuffer g = RenderGBuffer(rs, cam, GBufferOptions{});
  auto pixelOf = [&](double x, double y) {
    return cam.ViewToPixel(glm::dvec3(cam.WorldToCamera() * glm::dvec4(x, y, 0, 1)));
  };
  const glm::dvec2 left = pixelOf(-0.5, 0.2), right = pixelOf(0.5, 0.2);
  EXPECT_NEAR(g.depth(int(left.x), int(left.y)), 4.0, 1e-4);    // opaque half: the quad
  EXPECT_NEAR(g.depth(int(right.x), int(right.y)), 6.0, 1e-4);  // transparent half: the wall
  EffectsSpec off;
  off.alphaMask = Tristate::kOff;
  RayScene noMask(s, off);
  EXPECT_EQ(noMask.FilterGeometryCount(), 0);
  const GBuffer g2 = RenderGBuffer(noMask, cam, GBufferOptions{});
  EXPECT_NEAR(g2.depth(int(right.x), int(right.y)), 4.0, 1e-4);
}

TEST(GBuffer, SponzaLeavesChangeWhatPrimaryRaysSee) {
  const std::string path = test::SharedScenes() + "/crytek-sponza/sponza.obj";
  Scene s;
  try {
    s = LoadObj(path);
  } catch (const Error& e) {
    GTEST_SKIP() << "Sponza not loadable here: " << e.what();
  }
  ASSERT_TRUE(s.HasAlphaMasks());
  EffectsSpec off;
  off.alphaMask = Tristate::kOff;
  RayScene masked(s, EffectsSpec{});
  RayScene opaque(s, off);
  EXPECT_GT(masked.FilterGeometryCount(), 0);
  EXPECT_EQ(opaque.FilterGeometryCount(), 0);
  // Looking along the gallery at the hanging plants (Sponza units are ~cm).
  const Bounds b = s.WorldBounds();
  const glm::dvec3 c = b.Centre();
  const Camera cam = LookCamera(
      c + glm::dvec3(-0.35 * (b.hi.x - b.lo.x), 0.0, 0.0),
      c + glm::dvec3(0.2 * (b.hi.x - b.lo.x), -0.05 * (b.hi.y - b.lo.y), 0.25 * (b.hi.z - b.lo.z)), 96, 64, 70.0);
  const GBuffer g1 = RenderGBuffer(masked, cam, GBufferOptions{});
  const GBuffer g2 = RenderGBuffer(opaque, cam, GBufferOptions{});
  int differ = 0;
  for (std::size_t i = 0; i < g1.id.data.size(); ++i) differ += g1.id.data[i] != g2.id.data[i];
  EXPECT_GT(differ, 0) << "alpha masks changed no primary hit";
}

// The estimate the commands check memory with (reference.h) bounds what a run holds, and is
// within 6% of it when every pixel is lit: the two lists of active pixels it counts and the
// output planes it also counts are never held together (16 + 12 of 244 bytes a pixel).
TEST(ReferenceMemory, EstimateBoundsWhatARunHolds) {
  Scene s;
  s.source = "test:floor";
  AddMesh(s, test::PlaneY(0.0, 50.0, 2));
  ReferenceSettings settings;
  settings.spp = 16;
  settings.batchSpp = 16;
  struct Case {
    const char* name;
    Camera cam;
    bool allLit;
  } cases[] = {{"floor filling the view", LookCamera({0.0, 3.0, 0.0}, {0.0, 0.0, 0.01}, 40, 30), true},
               {"floor and sky", LookCamera({0.0, 1.0, 0.0}, {0.0, 1.0, -5.0}, 40, 30), false}};
  for (const Case& c : cases) {
    const test::RefRun run = test::RunReference(s, c.cam, settings);
    const double held = run.ref.stats.bytesHeld;
    const double estimate = EstimateReferenceBytes(c.cam.width, c.cam.height, settings);
    ASSERT_GT(held, 0.0) << c.name;
    EXPECT_GE(estimate, held) << c.name;
    EXPECT_EQ(run.ref.stats.skyPixels == 0, c.allLit) << c.name;
    if (c.allLit) {
      EXPECT_LE(estimate, 1.06 * held) << c.name;
    }
  }
}

}  // namespace
}  // namespace ao
