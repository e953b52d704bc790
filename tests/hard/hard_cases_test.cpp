// The hard-case suite of scenes/hard (DESIGN.md §6) through the reference and HBAO: outputs finite
// and in [0,1]; unchanged within noise under translation by 1e5 and scaling by 1e-3 and 1e4;
// converging as samples, directions and steps grow; halos, thin occluders and borders measured
// by the region metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "ao/core/manifest.h"
#include "ao/hbao/hbao.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "ao/report/compare.h"
#include "settings.h"
#include "support.h"

namespace ao {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  GBuffer gbuffer;
  ReferenceResult reference;
  HbaoResult hbao;
  HbaoSettings hbaoSettings;
};

// Both sides on one manifest; `spp` reference samples per pixel (fixed, seed 1).
Outcome RunBoth(const Manifest& manifest, std::int64_t spp, const HbaoSettings* hbaoOverride = nullptr) {
  const ResolvedScene scene = ResolveScene(manifest, std::nullopt);
  const RayScene rays(scene.scene, manifest.effects, ViewFrameCentre(scene.scene, scene.camera));
  Outcome o;
  PrimaryHits hits;
  o.gbuffer = RenderGBuffer(rays, scene.camera, GBufferOptions{}, &hits);
  AoDefinition def = cli::DefinitionFromManifest(manifest, "hbao", scene.defaultRadiusWorld);
  ReferenceSettings rs;
  rs.definition = def;
  rs.spp = spp;
  rs.batchSpp = int(std::min<std::int64_t>(64, spp));
  rs.seed = 1;
  o.reference = ComputeReference(rays, hits, scene.camera, rs);
  o.hbaoSettings = hbaoOverride ? *hbaoOverride : cli::HbaoSettingsFromManifest(manifest, scene.defaultRadiusWorld);
  o.hbao = RunHbao(o.gbuffer, o.hbaoSettings);
  return o;
}

void ExpectFiniteUnitInterval(const Plane& p, const std::string& what) {
  int bad = 0;
  for (float v : p.data) bad += !(std::isfinite(v) && v >= 0.0f && v <= 1.0f);
  EXPECT_EQ(bad, 0) << what << ": values outside [0,1] or not finite";
}

std::vector<fs::path> HardManifests() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(test::SourceDir() + "/scenes/hard"))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(HardCases, EveryManifestStaysFiniteAndInRangeOnBothSides) {
  const auto files = HardManifests();
  ASSERT_GE(files.size(), 14u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.filename().string());
    const Manifest m = LoadManifest(f.string());
    EXPECT_FALSE(m.description.empty()) << "each hard case says what it demonstrates";
    const Outcome o = RunBoth(m, 32);
    ExpectFiniteUnitInterval(o.reference.image.accessibility, "reference");
    ExpectFiniteUnitInterval(o.hbao.accessibility, "hbao");
    for (float e : o.reference.image.stdError.data) ASSERT_TRUE(std::isfinite(e) && e >= 0.0f);
    for (int y = 0; y < o.gbuffer.Height(); ++y)
      for (int x = 0; x < o.gbuffer.Width(); ++x)
        if (o.gbuffer.IsSky(x, y)) {
          ASSERT_EQ(o.reference.image.accessibility(x, y), 1.0f);
          ASSERT_EQ(o.hbao.accessibility(x, y), 1.0f);
        }
  }
}

TEST(HardCases, GrazingPlaneIsOpenOnBothSides) {
  const Manifest m = LoadManifest(test::SourceDir() + "/scenes/hard/grazing.json");
  const Outcome o = RunBoth(m, 64);
  // An open plane has no occluder, so any reference occlusion is self-intersection acne: exact 1.
  for (std::size_t i = 0; i < o.gbuffer.id.data.size(); ++i)
    if (o.gbuffer.id.data[i] >= 0) {
      ASSERT_EQ(o.reference.image.accessibility.data[i], 1.0f) << "pixel " << i;
    }
  // HBAO without bias sees false horizons on a grazing plane: a sample snapped to a texel centre
  // one row nearer lies on the plane but far closer to the eye, so its view-space elevation is
  // large though its elevation above the plane is zero. That is HBAO's error, which aoval
  // measures, and what the angle bias exists for: with the SDK's 30 degrees the false occlusion
  // must fall by at least an order of magnitude (only horizons more than 30 degrees above the
  // biased tangent survive, and snapping rarely makes those).
  auto deficit = [&](double biasDeg) {
    HbaoSettings s = o.hbaoSettings;
    s.angleBiasRad = biasDeg * 3.14159265358979323846 / 180.0;
    const HbaoResult r = RunHbao(o.gbuffer, s);
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < o.gbuffer.id.data.size(); ++i)
      if (o.gbuffer.id.data[i] >= 0) sum += 1.0 - r.accessibility.data[i], ++n;
    return sum / n;
  };
  const double unbiased = deficit(0.0), biased = deficit(30.0);
  EXPECT_LT(biased, 0.1 * unbiased + 1e-7) << "unbiased " << unbiased;
}

// Mean |difference| over pixels that are not sky in both, and the count of pixels compared.
double MeanAbsDiff(const Plane& a, const Plane& b, const IdPlane& ida, const IdPlane& idb, int* count) {
  double s = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    if (ida.data[i] < 0 || idb.data[i] < 0) continue;
    s += std::abs(double(a.data[i]) - double(b.data[i]));
    ++n;
  }
  *count = n;
  return n ? s / n : 0.0;
}

TEST(HardCases, TranslationAndScalingChangeNothingBeyondNoise) {
  Manifest base = LoadManifest(test::SourceDir() + "/scenes/hard/far_translated.json");
  base.builtinParams = {{"angle_deg", 73.0}};
  base.ao.radius = 1.0;
  const Outcome ref = RunBoth(base, 64);
  for (const char* name : {"far_translated.json", "scaled_small.json", "scaled_large.json"}) {
    SCOPED_TRACE(name);
    const Outcome o = RunBoth(LoadManifest(test::SourceDir() + "/scenes/hard/" + name), 64);
    // Every pixel sees the same surface point (camera and scene moved together), and sample i of
    // pixel p is the same direction in both runs, so the two references differ only through
    // float rounding of the geometry. Bound: 4 combined standard errors per pixel, and at most
    // 0.1% of pixels outside (pixels on the crease edge may flip between the faces).
    int outside = 0, n = 0;
    for (std::size_t i = 0; i < o.gbuffer.id.data.size(); ++i) {
      if (o.gbuffer.id.data[i] < 0 || ref.gbuffer.id.data[i] < 0) continue;
      ++n;
      const double se = std::hypot(o.reference.image.stdError.data[i], ref.reference.image.stdError.data[i]);
      outside += std::abs(o.reference.image.accessibility.data[i] - ref.reference.image.accessibility.data[i]) >
                 4.0 * se + 1e-6;
    }
    ASSERT_GT(n, 1000);
    EXPECT_LE(outside, n / 1000 + 1);
    // HBAO is deterministic, so its differences are geometric: float positions at 1e5 carry an
    // ulp of 0.0078, which moves the view-space points by up to ~0.4% of the crease's unit scale;
    // A varies smoothly away from the edge, so a mean change of 2e-3 bounds that shift.
    int m = 0;
    EXPECT_LT(MeanAbsDiff(o.hbao.accessibility, ref.hbao.accessibility, o.gbuffer.id, ref.gbuffer.id, &m), 2e-3);
  }
}

TEST(HardCases, ReversedWindingGivesTheSameAnswer) {
  const Manifest flipped = LoadManifest(test::SourceDir() + "/scenes/hard/reversed_winding.json");
  Manifest plain = flipped;
  plain.builtinParams.erase("flip");
  const Outcome a = RunBoth(plain, 64), b = RunBoth(flipped, 64);
  EXPECT_EQ(a.gbuffer.id.data, b.gbuffer.id.data);
  // Hit points are rebuilt from the same vertices in another order, so depth may differ in the
  // last bits only: 1e-5 relative is ~100 float ulps.
  for (std::size_t i = 0; i < a.gbuffer.depth.data.size(); ++i)
    ASSERT_NEAR(a.gbuffer.depth.data[i], b.gbuffer.depth.data[i], 1e-5f * (1.0f + a.gbuffer.depth.data[i]));
  int n = 0;
  // Same normals (flipped to face the camera), same sample directions: the references agree to
  // far below their noise (1e-3 mean).
  EXPECT_LT(
      MeanAbsDiff(a.reference.image.accessibility, b.reference.image.accessibility, a.gbuffer.id, b.gbuffer.id, &n),
      1e-3);
  EXPECT_LT(MeanAbsDiff(a.hbao.accessibility, b.hbao.accessibility, a.gbuffer.id, b.gbuffer.id, &n), 1e-3);
}

TEST(HardCases, ReferenceErrorBarsShrinkWithSamples) {
  const Manifest m = LoadManifest(test::SourceDir() + "/scenes/hard/halo.json");
  const Outcome lo = RunBoth(m, 64), hi = RunBoth(m, 1024);
  double seLo = 0, seHi = 0;
  int n = 0;
  for (std::size_t i = 0; i < lo.gbuffer.id.data.size(); ++i) {
    if (lo.gbuffer.id.data[i] < 0) continue;
    seLo += lo.reference.image.stdError.data[i];
    seHi += hi.reference.image.stdError.data[i];
    ++n;
  }
  // 16x the samples: at least the Monte Carlo rate 1/sqrt(16) = 1/4, with 20% slack for the
  // scatter of the replicate-based error estimate itself (Owen-scrambled points do better).
  EXPECT_LT(seHi / n, 0.25 * 1.2 * seLo / n);
  // The low-sample estimate lies within its error bars of the high-sample one: mean |diff| of two
  // estimates whose errors are ~N(0, se) is about 0.8 se; 1.5 se is the bound.
  int k = 0;
  EXPECT_LT(
      MeanAbsDiff(lo.reference.image.accessibility, hi.reference.image.accessibility, lo.gbuffer.id, hi.gbuffer.id, &k),
      1.5 * seLo / n);
}

TEST(HardCases, HbaoConvergesAsDirectionsAndStepsGrow) {
  const Manifest m = LoadManifest(test::SourceDir() + "/scenes/hard/halo.json");
  HbaoSettings s = cli::HbaoSettingsFromManifest(m, 0.9);
  s.patternSize = 0;  // no per-pixel randomness, so successive refinements compare point by point
  s.blurRadius = 0;
  s.resolution = HbaoResolution::kFull;
  std::vector<Plane> results;
  GBuffer g;
  for (int level : {2, 8, 32}) {
    s.directions = level;
    s.steps = 2 * level;
    const Outcome o = RunBoth(m, 8, &s);
    g = o.gbuffer;
    ExpectFiniteUnitInterval(o.hbao.accessibility, "hbao");
    results.push_back(o.hbao.accessibility);
  }
  int n = 0;
  const double d1 = MeanAbsDiff(results[0], results[1], g.id, g.id, &n);
  const double d2 = MeanAbsDiff(results[1], results[2], g.id, g.id, &n);
  // Quadrature error of the direction and step sums falls with resolution: each refinement
  // (4x the directions, 4x the steps) must change the result by less than the previous one.
  EXPECT_LT(d2, d1);
  // And 64 x 256, the other extreme of DESIGN.md §6, stays finite and in [0,1].
  s.directions = 64;
  s.steps = 256;
  ExpectFiniteUnitInterval(RunHbao(g, s).accessibility, "hbao 64x256");
}

// HBAO's error in the named region against the reference under the hbao definition.
report::RegionMetrics RegionError(const Outcome& o, const std::string& region) {
  AoImage test, ref = o.reference.image;
  test.accessibility = o.hbao.accessibility;
  report::CompareSettings cs;
  cs.regions.radiusWorld = o.hbaoSettings.radiusWorld;
  cs.regions.maxRadiusPx = o.hbaoSettings.maxRadiusPx;
  const report::Comparison c = report::Compare(test, ref, &o.gbuffer, cs, report::CompareLabels{});
  for (const report::RegionMetrics& r : c.regions)
    if (r.name == region) return r;
  ADD_FAILURE() << "no region " << region;
  return {};
}

TEST(HardCases, RegionMetricsMeasureHalosThinOccludersAndBorders) {
  struct Case {
    const char* file;
    const char* region;
  };
  for (const Case& c : {Case{"halo.json", "depth_edges"}, Case{"thin.json", "thin"}, Case{"border.json", "border"}}) {
    SCOPED_TRACE(c.file);
    const Outcome o = RunBoth(LoadManifest(test::SourceDir() + "/scenes/hard/" + c.file), 64);
    const report::RegionMetrics r = RegionError(o, c.region);
    ASSERT_TRUE(r.available);
    EXPECT_GT(r.stats.pixels, 20) << "the scene must put pixels into its region";
    const report::RegionMetrics all = RegionError(o, "all");
    // Each scene was built so that its hard region is where HBAO goes wrong: the region's MAE
    // exceeds the image's (halos, infinitely thick thin occluders, occluders outside the frame).
    EXPECT_GT(r.stats.mae, all.stats.mae) << c.region;
  }
}

}  // namespace
}  // namespace ao
