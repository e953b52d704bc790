// The error budget (DESIGN.md §8, issue 10): its six components telescope to the total error on
// every shipped scene, and on scenes where one cause is known to be absent or dominant, the
// matching component says so. Linked directly (tools/aoval/budget_run.h, ao/report/budget.h): no
// process started.
#include "ao/report/budget.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ao/core/manifest.h"
#include "ao/core/run_record.h"
#include "budget_run.h"
#include "settings.h"
#include "support.h"

namespace ao {
namespace {

namespace fs = std::filesystem;
using report::BudgetComponents;

std::size_t ComponentIndex(const std::string& key) {
  for (std::size_t c = 0; c < BudgetComponents().size(); ++c)
    if (key == BudgetComponents()[c].key) return c;
  ADD_FAILURE() << "no component " << key;
  return 0;
}

const report::BudgetRegion& RegionNamed(const report::Budget& b, const std::string& name) {
  for (const report::BudgetRegion& r : b.regions)
    if (r.name == name) return r;
  ADD_FAILURE() << "no region " << name;
  return b.regions.front();
}

struct Pipeline {
  ResolvedScene scene;
  GBuffer gbuffer;
  HbaoSettings hbao;
  ReferenceSettings reference;
  ReferenceResult sceneRef;
  HbaoResult final;
  cli::BudgetRun run;
  report::Budget budget;
};

// The budget as `aoval run` computes it, at a small size. `tweak` edits HBAO's settings (the
// hbao definition follows them: uniform, the same radius, falloff and bias).
Pipeline RunPipeline(const std::string& argument, std::array<int, 2> resolution, std::int64_t spp,
                     const std::function<void(HbaoSettings&)>& tweak = {}, cli::BudgetRunSettings bs = {}) {
  Pipeline p;
  p.scene = ResolveScene(ManifestFromArgument(argument), resolution);
  p.hbao = cli::HbaoSettingsFromManifest(p.scene.manifest, p.scene.defaultRadiusWorld);
  if (tweak) tweak(p.hbao);
  AoDefinition def = PresetHbao(p.hbao.radiusWorld, p.hbao.angleBiasRad);
  def.falloff = p.hbao.falloff;
  p.reference.definition = def;
  p.reference.spp = spp;
  p.reference.seed = 5;
  const RayScene rays(p.scene.scene, p.scene.manifest.effects, ViewFrameCentre(p.scene.scene, p.scene.camera));
  GBufferOptions gopt;
  PrimaryHits hits;
  p.gbuffer = RenderGBuffer(rays, p.scene.camera, gopt, &hits);
  p.sceneRef = ComputeReference(rays, hits, p.scene.camera, p.reference);
  p.final = RunHbao(p.gbuffer, p.hbao);
  p.run = cli::RunBudget(rays, p.gbuffer, gopt, p.hbao, p.reference, 0.0, bs);
  report::BudgetInputs in;
  in.sceneRef = &p.sceneRef.image;
  in.guardRef = &p.run.guard.image;
  in.layerRef = &p.run.layer.image;
  in.converged = &p.run.converged.accessibility;
  in.raw = &p.run.raw.accessibility;
  in.resolution = &p.run.resolution.accessibility;
  in.final = &p.final.accessibility;
  report::RegionSettings rs;
  rs.radiusWorld = p.hbao.radiusWorld;
  rs.maxRadiusPx = p.hbao.maxRadiusPx;
  p.budget = report::ComputeBudget(in, p.gbuffer, rs);
  return p;
}

// Cheap budget settings for the scene walk: sampling converges to 12 x 12 at most.
cli::BudgetRunSettings Cheap() {
  cli::BudgetRunSettings bs;
  bs.maxDirections = 12;
  bs.maxSteps = 12;
  return bs;
}

std::vector<std::string> ShippedScenes() {
  std::vector<std::string> out;
  for (const char* dir : {"/scenes", "/scenes/hard"})
    for (const auto& e : fs::directory_iterator(test::SourceDir() + dir))
      if (e.path().extension() == ".json") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Budget, ComponentsSumToTheTotalOnEveryShippedScene) {
  const std::vector<std::string> scenes = ShippedScenes();
  ASSERT_GE(scenes.size(), 20u);
  for (const std::string& path : scenes) {
    SCOPED_TRACE(path);
    const Pipeline p = RunPipeline(path, {48, 32}, 64, {}, Cheap());
    // Each component is a double difference rounded to float (<= 2^-24 relative, |c| <= 1), the
    // total too: seven roundings of at most 6e-8 each bound the telescoping sum's error by 4.2e-7.
    double worst = 0.0;
    std::int64_t geometry = 0;
    for (std::size_t i = 0; i < p.budget.total.data.size(); ++i) {
      double sum = 0.0;
      for (const Plane& c : p.budget.components) sum += c.data[i];
      worst = std::max(worst, std::abs(sum - double(p.budget.total.data[i])));
      geometry += p.budget.valid.data[i];
      if (!p.budget.valid.data[i]) {
        for (const Plane& c : p.budget.components) ASSERT_EQ(c.data[i], 0.0f) << "sky must carry no error";
      }
    }
    EXPECT_LE(worst, 4.2e-7);
    // The total is what `aoval compare` calls the error: HBAO minus the scene reference.
    for (std::size_t i = 0; i < p.budget.total.data.size(); ++i) {
      if (!p.budget.valid.data[i]) continue;
      ASSERT_EQ(p.budget.total.data[i],
                float(double(p.final.accessibility.data[i]) - double(p.sceneRef.image.accessibility.data[i])));
    }
    std::printf("%-40s %5lld px, guard %3d px, worst sum error %.1e\n", fs::path(path).filename().c_str(),
                static_cast<long long>(geometry), p.run.guardBandPx, worst);
  }
}

TEST(Budget, HeightfieldHasNoThicknessAndHbaoIntegratesItsLayer) {
  // scenes/heightfield.json: orthographic, straight down, every occluder visible; W = 1, no bias,
  // full resolution, no pattern, no blur. The terrain ends where the screen does, so HBAO's
  // samples beyond it count as unoccluded, as for the layer.
  // The layer references at the scene reference's full 1024 spp (divisor 1): the model bound below
  // has the layer's noise in it.
  cli::BudgetRunSettings bs;
  bs.referenceDivisor = 1;
  const Pipeline p = RunPipeline(
      test::SourceDir() + "/scenes/heightfield.json", {160, 160}, 512,
      [](HbaoSettings& s) { s.offscreen = HbaoOffscreen::kUnoccluded; }, bs);
  const report::BudgetRegion& all = RegionNamed(p.budget, "all");
  const report::ErrorStats& thick = all.components[ComponentIndex("thickness")];
  const report::ErrorStats& model = all.components[ComponentIndex("model")];
  std::printf(
      "thickness bias %.2e (se <= %.1e), RMS %.2e (noise RMS <= %.1e); model mean |e| %.4f, RMS %.4f; "
      "converged at %dx%d\n",
      thick.bias, thick.biasSe, thick.rmse, thick.referenceNoiseRms, model.mae, model.rmse,
      p.run.convergedSettings.directions, p.run.convergedSettings.steps);
  // Thickness: R_guard - R_scene. Nothing is hidden and nothing lies off-screen (the camera frames
  // the terrain), so it is noise: its mean within 4 of its (upper-bound) standard errors and its
  // RMS no more than the independent-noise bound.
  EXPECT_LE(std::abs(thick.bias), 4.0 * thick.biasSe);
  EXPECT_LE(thick.rmse, thick.referenceNoiseRms);
  // Model: converged HBAO against the depth layer's truth. hbao_convergence_test bounds HBAO at
  // 32 x 64 against a dense horizon search by a mean |dA| of 0.01; the layer's own noise adds at
  // most its mean absolute value, sqrt(2/pi) = 0.8 of its standard error.
  const double layerNoise = 0.8 * p.run.layer.stats.meanStderr;
  EXPECT_LE(model.mae, 0.01 + layerNoise);
  EXPECT_GE(p.run.convergedSettings.directions, 32);
}

// A floor with a tall wall just past the left edge of the frame: the layer has no wall.
TEST(Budget, OffScreenWallDominatesTheBorder) {
  const Pipeline p = RunPipeline(test::SourceDir() + "/scenes/hard/border.json", {160, 120}, 256);
  const report::BudgetRegion& border = RegionNamed(p.budget, "border");
  ASSERT_GT(border.total.pixels, 100);
  const std::size_t off = ComponentIndex("off_screen");
  for (std::size_t c = 0; c < border.components.size(); ++c)
    std::printf("border %-10s RMS %.4f bias %+.4f\n", BudgetComponents()[c].key, border.components[c].rmse,
                border.components[c].bias);
  EXPECT_GT(p.run.guardBandPx, 0);
  // The wall darkens the floor next to it; the layer lacks it, so off-screen = R_layer - R_guard
  // is positive (too open) and the largest of the six in the border band.
  EXPECT_GT(border.components[off].bias, 10.0 * border.components[off].biasSe);
  for (std::size_t c = 0; c < border.components.size(); ++c)
    if (c != off) {
      EXPECT_GT(border.components[off].rmse, border.components[c].rmse) << BudgetComponents()[c].key;
    }
}

TEST(Budget, ObjectInsideTheFrameWithSkyAroundHasNoOffScreenTerm) {
  // A sphere over a small floor patch, all of it inside the frame with sky around: the guard band
  // holds only sky, so R_guard traces the same layer as R_layer with the same sample sequences.
  const std::string dir = test::ScratchDir("budget_inside");
  const std::string manifest = dir + "/inside.json";
  WriteJson(manifest, nlohmann::json::parse(R"({
    "builtin": {"name": "sphere", "size": 1.6},
    "camera": {"eye": [0, 5, 4], "target": [0, 0.3, 0], "yfov_deg": 40},
    "ao": {"radius": 0.5}})"));
  const Pipeline p = RunPipeline(manifest, {96, 64}, 128);
  for (int x = 0; x < p.budget.width; ++x)
    ASSERT_TRUE(p.gbuffer.IsSky(x, 0) && p.gbuffer.IsSky(x, p.budget.height - 1)) << "the object must be inside";
  for (int y = 0; y < p.budget.height; ++y)
    ASSERT_TRUE(p.gbuffer.IsSky(0, y) && p.gbuffer.IsSky(p.budget.width - 1, y)) << "the object must be inside";
  const Plane& off = p.budget.components[ComponentIndex("off_screen")];
  std::int64_t geometry = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < off.data.size(); ++i) {
    geometry += p.budget.valid.data[i];
    worst = std::max(worst, double(std::abs(off.data[i])));
  }
  std::printf("%lld geometry pixels, guard %d px, max |off-screen| %.2e\n", static_cast<long long>(geometry),
              p.run.guardBandPx, worst);
  ASSERT_GT(geometry, 200);
  EXPECT_EQ(worst, 0.0);
}

TEST(Budget, ThinSlabMakesThicknessNegativeAndDominantInItsHalo) {
  const Pipeline p = RunPipeline(test::SourceDir() + "/scenes/hard/halo.json", {160, 120}, 256);
  const std::size_t th = ComponentIndex("thickness");
  // The halo band: geometry pixels where the layer is significantly darker than the scene
  // (R_layer - R_scene < -5 sigma), the region a user sees as the halo's footprint.
  report::Mask halo(p.budget.width, p.budget.height, 0);
  std::int64_t n = 0;
  for (std::size_t i = 0; i < halo.data.size(); ++i) {
    if (!p.budget.valid.data[i]) continue;
    const double d = double(p.run.layer.image.accessibility.data[i]) - p.sceneRef.image.accessibility.data[i];
    const double se = std::hypot(p.run.layer.image.stdError.data[i], p.sceneRef.image.stdError.data[i]);
    if (d < -5.0 * se - 1e-3) halo.data[i] = 1, ++n;
  }
  ASSERT_GT(n, 50);
  std::vector<double> ms(BudgetComponents().size(), 0.0), mean(BudgetComponents().size(), 0.0);
  for (std::size_t i = 0; i < halo.data.size(); ++i) {
    if (!halo.data[i]) continue;
    for (std::size_t c = 0; c < ms.size(); ++c) {
      ms[c] += double(p.budget.components[c].data[i]) * p.budget.components[c].data[i] / double(n);
      mean[c] += double(p.budget.components[c].data[i]) / double(n);
    }
  }
  for (std::size_t c = 0; c < ms.size(); ++c)
    std::printf("halo band (%lld px) %-10s RMS %.4f mean %+.4f\n", static_cast<long long>(n), BudgetComponents()[c].key,
                std::sqrt(ms[c]), mean[c]);
  EXPECT_LT(mean[th], 0.0);
  for (std::size_t c = 0; c < ms.size(); ++c)
    if (c != th) {
      EXPECT_GT(ms[th], ms[c]) << BudgetComponents()[c].key;
    }
}

TEST(Budget, InsideACreaseTheLayerIsTheScene) {
  // scenes/crease_60.json with R = 0.2: away from the border by the projected radius, every
  // occluder is the visible layer, so thickness + off-screen = R_layer - R_scene is noise.
  const Pipeline p = RunPipeline(test::SourceDir() + "/scenes/crease_60.json", {128, 96}, 256,
                                 [](HbaoSettings& s) { s.radiusWorld = 0.2; });
  const Plane& t = p.budget.components[ComponentIndex("thickness")];
  const Plane& o = p.budget.components[ComponentIndex("off_screen")];
  const int w = p.budget.width, h = p.budget.height;
  double minDepth = 1e30;
  for (std::size_t i = 0; i < t.data.size(); ++i)
    if (p.budget.valid.data[i]) minDepth = std::min(minDepth, double(p.gbuffer.depth.data[i]));
  const int margin = int(std::ceil(p.hbao.radiusWorld * p.scene.camera.PixelsPerUnit(minDepth))) + 1;
  ASSERT_LT(2 * margin, std::min(w, h)) << "no interior";
  int n = 0, outside = 0;
  double sum = 0.0, se2 = 0.0;
  for (int y = margin; y < h - margin; ++y)
    for (int x = margin; x < w - margin; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      if (!p.budget.valid.data[i]) continue;
      // The layer's triangles that straddle the crease line cut it off (a chamfer one pixel wide),
      // which the pixels next to it see at a large solid angle: skip those within 2 px of a normal
      // change (the layer's discretisation, not its single-layer assumption).
      bool nearEdge = false;
      for (int dy = -2; dy <= 2 && !nearEdge; ++dy)
        for (int dx = -2; dx <= 2 && !nearEdge; ++dx)
          nearEdge = std::abs(p.gbuffer.nx(x + dx, y + dy) - p.gbuffer.nx(x, y)) > 1e-3f ||
                     std::abs(p.gbuffer.ny(x + dx, y + dy) - p.gbuffer.ny(x, y)) > 1e-3f;
      if (nearEdge) continue;
      const double d = double(t.data[i]) + o.data[i];
      const double se = std::hypot(p.run.layer.image.stdError.data[i], p.sceneRef.image.stdError.data[i]);
      ++n;
      sum += d;
      se2 += se * se;
      outside += std::abs(d) > 4.0 * se + 1e-6;
    }
  std::printf("crease interior %d px: mean R_layer - R_scene %.2e (se %.1e), %d beyond 4 sigma\n", n, sum / n,
              std::sqrt(se2) / n, outside);
  ASSERT_GT(n, 500);
  // 4 sigma: independent-noise bounds, conservative for estimates that share their sequences;
  // two unbiased estimates exceed 4 sigma on ~6e-5 of pixels (allow 1%).
  EXPECT_LE(std::abs(sum / n), 4.0 * std::sqrt(se2) / n);
  EXPECT_LE(outside, n / 100);
}

TEST(Budget, GuardIsTracedOnlyWhereTheBandCanBeReached) {
  // R_guard takes R_layer's values where a pixel's projected radius does not reach the screen's
  // edge. Traced there too, it must agree: the same rays on the same layer (up to the float
  // rounding of the two cameras' pixel rays, which may turn a grazing ray on a few pixels).
  const std::string scene = test::SourceDir() + "/scenes/hard/halo.json";
  cli::BudgetRunSettings whole = Cheap();
  whole.traceWholeGuard = true;
  const Pipeline a = RunPipeline(scene, {96, 72}, 128, {}, Cheap());
  const Pipeline b = RunPipeline(scene, {96, 72}, 128, {}, whole);
  ASSERT_GT(a.run.guardTracedPixels, 0);
  ASSERT_LT(a.run.guardTracedPixels, b.run.guardTracedPixels);
  std::size_t differ = 0, geometry = 0;
  for (std::size_t i = 0; i < a.budget.valid.data.size(); ++i) {
    if (!a.budget.valid.data[i]) continue;
    ++geometry;
    differ += std::abs(a.run.guard.image.accessibility.data[i] - b.run.guard.image.accessibility.data[i]) > 1e-5f;
  }
  std::printf("guard traced on %lld of %zu px; %zu differ from the whole trace\n",
              static_cast<long long>(a.run.guardTracedPixels), geometry, differ);
  EXPECT_LE(differ, geometry / 100);
}

TEST(Budget, RmseWithoutIsTheTotalMinusTheComponent) {
  // Synthetic images: each stage adds a known constant, so every component is that constant and
  // RMSE(total - component) is the sum of the others.
  GBuffer g;
  Camera cam;
  cam.width = 8;
  cam.height = 6;
  g.Allocate(cam, false);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      g.id(x, y) = x == 0 && y == 0 ? -1 : 0;
      g.depth(x, y) = g.id(x, y) < 0 ? 0.0f : 2.0f;
      g.nz(x, y) = 1.0f;
    }
  const double step[6] = {-0.125, 0.0625, 0.25, -0.03125, 0.015625, -0.0078125};
  std::vector<Plane> chain(7, Plane(8, 6, 0.25f));
  for (int k = 1; k < 7; ++k)
    for (std::size_t i = 0; i < chain[std::size_t(k)].data.size(); ++i)
      chain[std::size_t(k)].data[i] = float(chain[std::size_t(k - 1)].data[i] + step[k - 1]);
  AoImage scene, guard, layer;
  scene.accessibility = chain[0];
  guard.accessibility = chain[1];
  layer.accessibility = chain[2];
  report::BudgetInputs in{&scene, &guard, &layer, &chain[3], &chain[4], &chain[5], &chain[6]};
  const report::Budget b = report::ComputeBudget(in, g, report::RegionSettings{});
  const report::BudgetRegion& all = b.regions.front();
  double total = 0.0;
  for (double s : step) total += s;
  EXPECT_EQ(all.total.pixels, 47);
  EXPECT_DOUBLE_EQ(all.total.bias, total);
  for (std::size_t c = 0; c < 6; ++c) {
    EXPECT_DOUBLE_EQ(all.components[c].bias, step[c]);
    EXPECT_DOUBLE_EQ(all.rmseWithout[c], std::abs(total - step[c]));
  }
  EXPECT_EQ(b.components[0](0, 0), 0.0f);  // sky
  const nlohmann::json j = report::BudgetJson(b);
  EXPECT_DOUBLE_EQ(j["regions"]["all"]["components"]["model"]["rmse_without"].get<double>(), std::abs(total - 0.25));
  // The chart draws one segment per non-zero component in the region, in the component's colour.
  const std::string svg = report::BudgetBarsSvg(j);
  for (const report::BudgetComponentInfo& c : BudgetComponents())
    EXPECT_NE(svg.find(std::string("fill=\"") + c.colour + "\"><title>" + c.name), std::string::npos) << c.key;
}

}  // namespace
}  // namespace ao
