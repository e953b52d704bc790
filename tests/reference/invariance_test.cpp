// Invariance under translation by 1e5 and scaling by 1e-3 and 1e4 (with radius and camera), unpaired
// and paired (same seed), no self-occlusion acne, and the alpha-masked quad occluding only where its
// texture is opaque.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>

#include "run_reference.h"
#include "test_scenes.h"

namespace ao {
namespace {

using test::AddMesh;

// Floor, a wall, and one sphere mesh placed twice (so the instanced path is exercised too).
Scene BaseScene(const glm::dmat4& xf) {
  Scene s;
  s.source = "test:invariance";
  AddMesh(s, test::PlaneY(0.0, 3.0, 9), xf);
  Mesh wall;
  test::AddQuad(wall, {-3, 0, -1.3}, {3, 0, -1.3}, {3, 2, -1.3}, {-3, 2, -1.3}, 7);
  AddMesh(s, std::move(wall), xf);
  s.meshes.push_back(test::Sphere({0, 0, 0}, 0.41, 32, 16));
  const int sphere = int(s.meshes.size()) - 1;
  s.instances.push_back(Instance{sphere, xf * glm::translate(glm::dmat4(1.0), glm::dvec3(-0.6, 0.43, -0.2)), "a"});
  s.instances.push_back(Instance{sphere, xf * glm::translate(glm::dmat4(1.0), glm::dvec3(0.9, 0.47, 0.35)), "b"});
  return s;
}

struct Variant {
  const char* name;
  glm::dvec3 translation;
  double scale;
};

TEST(Invariance, TranslationAndScaleChangeNothingBeyondNoise) {
  const Camera base = test::LookCamera({0.7, 2.1, 2.9}, {0.1, 0.2, -0.3}, 48, 36, 55.0);
  ReferenceSettings s;
  s.definition = PresetHbao(0.8, 0.0);
  s.spp = 128;
  s.seed = 31337;
  const auto ref = test::RunReference(BaseScene(glm::dmat4(1.0)), base, s);
  for (const Variant& v : {Variant{"translated 1e5", {1e5, -1e5, 1e5}, 1.0}, Variant{"scaled 1e-3", {0, 0, 0}, 1e-3},
                           Variant{"scaled 1e4", {0, 0, 0}, 1e4}}) {
    const glm::dmat4 xf =
        glm::translate(glm::dmat4(1.0), v.translation) * glm::scale(glm::dmat4(1.0), glm::dvec3(v.scale));
    Camera cam = base;
    cam.cameraToWorld[3] = glm::dvec4(glm::dvec3(xf * cam.cameraToWorld[3]), 1.0);  // rigid: move the eye only
    ReferenceSettings sv = s;
    sv.definition.radiusWorld = 0.8 * v.scale;
    const auto run = test::RunReference(BaseScene(xf), cam, sv);
    ASSERT_TRUE(run.hits.hits.size() == ref.hits.hits.size());
    int both = 0, outliers = 0, acne = 0, open = 0, skyMismatch = 0;
    double diffSum = 0.0, varSum = 0.0;
    for (std::size_t i = 0; i < ref.hits.hits.size(); ++i) {
      if (ref.hits.hits[i].IsSky() != run.hits.hits[i].IsSky()) {
        ++skyMismatch;
        continue;
      }
      if (ref.hits.hits[i].IsSky()) continue;
      const double a = ref.ref.image.accessibility.data[i], b = run.ref.image.accessibility.data[i];
      const double sa = ref.ref.image.stdError.data[i], sb = run.ref.image.stdError.data[i];
      ++both;
      diffSum += b - a;
      varSum += sa * sa + sb * sb;
      // Independent-noise bound (conservative: with the same seed the two runs are correlated).
      if (std::abs(b - a) > 4.0 * std::sqrt(sa * sa + sb * sb) + 1e-6) ++outliers;
      if (a == 1.0) {
        ++open;
        acne += b < 1.0;
      }
    }
    std::printf("%-15s %d px, mean diff %+.2e, outliers %d, open %d, acne %d, sky mismatch %d\n", v.name, both,
                diffSum / both, outliers, open, acne, skyMismatch);
    ASSERT_GT(both, 1000);
    ASSERT_GT(open, 100);                 // the open floor far from the occluders
    EXPECT_LE(skyMismatch, 2) << v.name;  // a silhouette pixel may flip with float rounding of the geometry
    EXPECT_LE(std::abs(diffSum / both), 4.0 * std::sqrt(varSum) / both) << v.name;
    // Per pixel 4-sigma: with t-distributed errors (7 dof) ~0.5% of pixels exceed it by chance.
    EXPECT_LE(outliers, both / 100) << v.name;
    EXPECT_EQ(acne, 0) << v.name << ": open pixels became occluded (self-intersection)";
  }
}

// Paired: the same seed gives every pixel the same sample points (a counter hash of seed, pixel,
// index), so after an exact similarity transform the AO directions and hits are the same up to float
// rounding; only rays within rounding of an edge, of the R cut-off or of a silhouette change. The
// paired per-pixel difference is then far below Monte Carlo noise, while two seeds differ by the
// whole noise (RMS ~ sqrt(2) x the per-pixel stderr). Bound: paired RMS < 0.1 x independent RMS.
// If a fraction f of the samples changed outcome, the paired RMS would be ~sqrt(f/spp); the
// independent RMS of this scene at 128 spp is ~1e-2 (measured below), so the bound ~1e-3 is crossed
// near f ~ 1e-4: any systematic change (a scale-dependent ray offset, a lost hit, a moved frame) fails
// it, whereas the unpaired test above only sees changes beyond 4 sigma per pixel.
TEST(Invariance, PairedSameSeedAgreesFarBelowNoise) {
  const Camera base = test::LookCamera({0.7, 2.1, 2.9}, {0.1, 0.2, -0.3}, 48, 36, 55.0);
  ReferenceSettings s;
  s.definition = PresetHbao(0.8, 0.0);
  s.spp = 128;
  s.seed = 31337;
  const auto ref = test::RunReference(BaseScene(glm::dmat4(1.0)), base, s);
  ReferenceSettings other = s;
  other.seed = 31338;
  const auto indep = test::RunReference(BaseScene(glm::dmat4(1.0)), base, other);
  // Pixels where the primary hit is the same surface in every run (a silhouette pixel may change
  // surface with the rounding of the geometry: not an AO difference).
  auto rmsDiff = [&](const test::RefRun& a, const test::RefRun& b, int* mismatched) {
    double sq = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < a.hits.hits.size(); ++i) {
      if (a.hits.hits[i].instance != b.hits.hits[i].instance) {
        ++*mismatched;
        continue;
      }
      if (a.hits.hits[i].IsSky()) continue;
      const double d = double(a.ref.image.accessibility.data[i]) - double(b.ref.image.accessibility.data[i]);
      sq += d * d;
      ++n;
    }
    EXPECT_GT(n, 1000);
    return std::sqrt(sq / std::max(n, 1));
  };
  int none = 0;
  const double independent = rmsDiff(ref, indep, &none);
  ASSERT_EQ(none, 0);  // same scene and camera: identical primary hits
  std::printf("independent seeds: RMS diff %.3e\n", independent);
  ASSERT_GT(independent, 1e-3);  // the scene has real noise to compare against
  for (const Variant& v : {Variant{"translated 1e5", {1e5, -1e5, 1e5}, 1.0}, Variant{"scaled 1e-3", {0, 0, 0}, 1e-3},
                           Variant{"scaled 1e4", {0, 0, 0}, 1e4}}) {
    const glm::dmat4 xf =
        glm::translate(glm::dmat4(1.0), v.translation) * glm::scale(glm::dmat4(1.0), glm::dvec3(v.scale));
    Camera cam = base;
    cam.cameraToWorld[3] = glm::dvec4(glm::dvec3(xf * cam.cameraToWorld[3]), 1.0);  // rigid: move the eye only
    ReferenceSettings sv = s;
    sv.definition.radiusWorld = 0.8 * v.scale;
    const auto run = test::RunReference(BaseScene(xf), cam, sv);
    int mismatched = 0;
    const double paired = rmsDiff(ref, run, &mismatched);
    std::printf("%-15s paired RMS diff %.3e (%.4f x independent), surface mismatches %d\n", v.name, paired,
                paired / independent, mismatched);
    EXPECT_LE(mismatched, 2) << v.name;  // as the unpaired test: silhouette pixels only
    EXPECT_LT(paired, 0.1 * independent) << v.name;
  }
}

// A masked quad, opaque for u < 0.5 only (texture alpha 1 1 0 0), 0.3 above the floor, against the
// same scene with only the opaque half as geometry: AO rays sample identical directions (same seed,
// pixels, origins), so the two images agree except for rays grazing the cut line.
Scene MaskedOrHalf(bool masked) {
  Scene s;
  s.source = masked ? "test:masked" : "test:half";
  AddMesh(s, test::PlaneY(0.0, 3.0, 6));
  Mesh q;
  if (masked) {
    AlphaTexture tex;
    tex.name = "half";
    tex.width = 4;
    tex.height = 1;
    tex.alpha = {1.0f, 1.0f, 0.0f, 0.0f};
    tex.wrapRepeat = false;
    s.textures.push_back(tex);
    Material mat;
    mat.alphaMode = AlphaMode::kMask;
    mat.alphaTexture = 0;
    s.materials.push_back(mat);
    test::AddQuad(q, {-1, 0.3, -1}, {1, 0.3, -1}, {1, 0.3, 1}, {-1, 0.3, 1}, 4);
    q.material = 0;
  } else {
    test::AddQuad(q, {-1, 0.3, -1}, {0, 0.3, -1}, {0, 0.3, 1}, {-1, 0.3, 1}, 2);
  }
  AddMesh(s, std::move(q));
  return s;
}

TEST(AlphaMask, MaskedQuadOccludesOnlyWhereOpaque) {
  const Camera cam = test::LookCamera({0.05, 2.6, 0.4}, {0.0, 0.0, 0.0}, 48, 36, 60.0);
  ReferenceSettings s;
  s.definition = PresetCosine(1.0);
  s.spp = 128;
  const Scene maskedScene = MaskedOrHalf(true);
  const auto masked = test::RunReference(maskedScene, cam, s);
  const auto half = test::RunReference(MaskedOrHalf(false), cam, s);
  EffectsSpec off;
  off.alphaMask = Tristate::kOff;
  const auto opaque = test::RunReference(maskedScene, cam, s, off);
  int floorPx = 0, differ = 0, underHole = 0;
  for (std::size_t i = 0; i < masked.hits.hits.size(); ++i) {
    const PrimaryHit& hm = masked.hits.hits[i];
    const PrimaryHit& hh = half.hits.hits[i];
    if (hm.IsSky() || hh.IsSky() || hm.instance != hh.instance) {
      ++differ;
      continue;
    }
    if (hm.instance != 0) continue;
    ++floorPx;
    const double a = masked.ref.image.accessibility.data[i], b = half.ref.image.accessibility.data[i];
    const double se =
        std::sqrt(std::pow(masked.ref.image.stdError.data[i], 2) + std::pow(half.ref.image.stdError.data[i], 2));
    if (std::abs(a - b) > 4.0 * se + 1e-6) ++differ;
    // Floor seen through the transparent half (x in (0.1, 0.9)).
    if (hm.position.x > 0.1 && hm.position.x < 0.9 && std::abs(hm.position.z) < 0.9) {
      ++underHole;
      // With masks off, the primary ray stops at the quad instead.
      EXPECT_EQ(opaque.hits.hits[i].instance, 1) << "pixel " << i;
    }
  }
  std::printf("floor %d px, differ %d, seen through the hole %d\n", floorPx, differ, underHole);
  ASSERT_GT(floorPx, 500);
  EXPECT_LE(differ, floorPx / 200);  // 4-sigma chance outliers and the cut line's grazing rays
  ASSERT_GT(underHole, 100);
}

TEST(AlphaMask, MaskedQuadShadowsFloorBelowOpaqueHalfOnly) {
  // The quad made single-sided (it faces down): the camera above sees the floor through its back
  // (primary rays cull it) everywhere, while AO rays are blocked by both sides (the default policy)
  // -- so the floor under the hole and under the opaque half are both visible, masks on or off.
  ReferenceSettings s;
  s.definition = PresetCosine(1.0);
  s.spp = 256;
  EffectsSpec off;
  off.alphaMask = Tristate::kOff;
  Scene sc = MaskedOrHalf(true);
  sc.materials[0].doubleSided = false;
  const Camera above = test::LookCamera({0.0, 2.6, 0.3}, {0.0, 0.0, 0.0}, 48, 36, 60.0);
  const auto on = test::RunReference(sc, above, s);
  const auto offRun = test::RunReference(sc, above, s, off);
  double holeOn = 0, holeOff = 0, opaqueOn = 0;
  int nh = 0, no = 0;
  for (std::size_t i = 0; i < on.hits.hits.size(); ++i) {
    const PrimaryHit& h = on.hits.hits[i];
    if (h.IsSky() || h.instance != 0 || std::abs(h.position.z) > 0.5) continue;
    if (h.position.x > 0.3 && h.position.x < 0.7) {
      holeOn += on.ref.image.accessibility.data[i];
      holeOff += offRun.ref.image.accessibility.data[i];
      ++nh;
    } else if (h.position.x < -0.3 && h.position.x > -0.7) {
      opaqueOn += on.ref.image.accessibility.data[i];
      ++no;
    }
  }
  ASSERT_GT(nh, 10);
  ASSERT_GT(no, 10);
  holeOn /= nh;
  holeOff /= nh;
  opaqueOn /= no;
  std::printf("floor A: under hole %.3f (masks off %.3f), under opaque half %.3f\n", holeOn, holeOff, opaqueOn);
  // Under the opaque half the quad at 0.3 blocks most of the cosine lobe (O ~ 0.7); under the hole
  // only the opaque half's far edge does. 0.2 is far beyond the noise (stderr ~0.01 per pixel).
  EXPECT_GT(holeOn, opaqueOn + 0.2);
  EXPECT_GT(holeOn, holeOff + 0.2);
}

}  // namespace
}  // namespace ao
