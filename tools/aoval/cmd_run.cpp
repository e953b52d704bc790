// `aoval run SCENE --out DIR`: the main job. G-buffer -> reference under the `hbao` definition and
// under `cosine` -> HBAO on the same G-buffer -> comparisons against both (their difference is the
// definition error) -> report, all in DIR. DIR is assembled under a temporary name beside it and
// renamed into place at the end, so a failed run leaves no partial results folder.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/manifest.h"
#include "ao/core/memory.h"
#include "ao/core/parallel.h"
#include "ao/core/progress.h"
#include "ao/core/run_record.h"
#include "ao/hbao/hbao.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "ao/report/budget.h"
#include "ao/report/compare.h"
#include "ao/report/layout.h"
#include "ao/report/report.h"
#include "ao/report/sweep.h"
#include "budget_run.h"
#include "cli.h"
#include "commands.h"
#include "settings.h"

namespace ao::cli {

namespace {

namespace fs = std::filesystem;

struct RunArgs {
  std::string scene, out, resolution, simd = "auto", baseline, radius;
  std::int64_t spp = 0;
  double stderrTarget = -1.0, timeBudgetS = -1.0;
  std::uint64_t seed = 0;
  int repeats = 5;
  bool seedSet = false;
  bool noBudget = false;
};

// Refuses to replace a folder that is not an earlier aoval results folder.
void CheckReplaceable(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw Error(fmt::format("{}: exists and is not a folder", dir.string()));
  if (fs::is_empty(dir, ec)) return;
  if (!fs::exists(dir / report::kRunRecordFile, ec))
    throw Error(fmt::format("{}: exists, is not empty and holds no {}; refusing to replace it", dir.string(),
                            report::kRunRecordFile));
}

// Removes the temporary folders of earlier runs into the same DIR that were killed before they
// could clean up (".DIR.tmpPID" whose process no longer exists).
void RemoveStaleTemporaries(const fs::path& parent, const std::string& name) {
  const std::string prefix = "." + name + ".tmp";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string pid = n.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (fs::exists(fs::path("/proc") / pid, ec)) continue;  // still running (or a live process reuses it)
    fs::remove_all(e.path(), ec);
  }
}

struct RefRun {
  std::string name;  // definition name
  AoDefinition definition;
  ReferenceSettings settings;
  ReferenceResult result;
  double timeMs = 0.0;
};

}  // namespace

void AddRunCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand(
      "run", "The main job: G-buffer, references (hbao and cosine definitions), HBAO, comparisons and report in DIR");
  sub->add_option("SCENE", a->scene, "Manifest (.json), model (.gltf/.glb/.obj) or builtin:NAME?k=v")->required();
  sub->add_option("--out", a->out, "Results folder (created; an earlier aoval results folder is replaced)")->required();
  sub->add_option("--resolution", a->resolution, "WxH, overriding the manifest");
  auto* oRadius = sub->add_option("--radius", a->radius, "AO radius for both sides, world units or inf (overrides the manifest)");
  auto* oSpp = sub->add_option("--spp", a->spp, "Reference samples per pixel (cap when adaptive; default: manifest, else 1024)");
  auto* oTarget = sub->add_option("--stderr-target", a->stderrTarget, "Reference per-pixel standard-error target (0 = fixed spp)");
  auto* oBudget = sub->add_option("--time-budget", a->timeBudgetS, "Seconds per reference definition (0 = none)");
  auto* oSeed = sub->add_option("--seed", a->seed, "Reference seed (default: manifest, else 1)");
  sub->add_option("--simd", a->simd, "HBAO SIMD target: auto | scalar | sse4 | avx2 | avx3");
  sub->add_option("--repeats", a->repeats, "Timed HBAO runs after one warm-up (median and spread recorded)")
      ->check(CLI::Range(1, 1000));
  sub->add_flag("--no-budget", a->noBudget,
               "Skip the error budget (depth-layer references and HBAO variants; on by default)");
  sub->add_option("--baseline", a->baseline, "Baseline JSON: adds the regression gate (exit 3 on a regression)");
  sub->callback([a, &global, &run, oRadius, oSpp, oTarget, oBudget, oSeed] {
    run = [=, &global]() -> int {
      const double t0 = NowMs();
      if (!a->baseline.empty()) RequireInput(a->baseline);
      std::optional<std::array<int, 2>> res;
      if (!a->resolution.empty()) res = ParseOption("--resolution", [&] { return ParseResolution(a->resolution); });
      ResolvedScene scene = ResolveScene(ManifestFromArgument(a->scene), res);
      Manifest& m = scene.manifest;
      if (oRadius->count()) {
        const double r = ParseOption("--radius", [&] { return ParseRadiusText(a->radius, "--radius"); });
        m.ao.radius = r;
        m.hbao.radius = r;
      }
      if (oSpp->count()) m.reference.spp = a->spp;
      if (oTarget->count()) m.reference.stderrTarget = a->stderrTarget;
      if (oBudget->count()) m.reference.timeBudgetS = a->timeBudgetS;
      if (oSeed->count()) m.reference.seed = a->seed;
      // The default demo keeps its reference affordable on two cores without a manifest.
      if (!m.reference.spp) m.reference.spp = 1024;

      HbaoSettings hs = HbaoSettingsFromManifest(m, scene.defaultRadiusWorld);
      hs.Validate();
      ParseOption("--simd", [&] { SelectSimdTarget(a->simd); });
      // The hbao and cosine definitions always; the manifest's own definition too when it is
      // another (custom, mentalray), so none of its ao keys is dropped.
      const std::string ownName = ManifestDefinitionName(m);
      std::vector<RefRun> refs(2);
      refs[0].name = "hbao";
      refs[1].name = "cosine";
      if (ownName != "hbao" && ownName != "cosine") refs.emplace_back().name = ownName;
      for (RefRun& r : refs) {
        r.definition = r.name == ownName ? DefinitionFromManifest(m, r.name, scene.defaultRadiusWorld)
                                         : PresetFromManifest(m, r.name, scene.defaultRadiusWorld);
        r.settings = ReferenceSettingsFromManifest(m, r.definition);
        r.settings.Validate();
      }
      const Camera& cam = scene.camera;
      // Planes held at once: the G-buffer (11), hits (~12 floats), three AO images with error bars,
      // comparison planes; 64 floats a pixel bounds them.
      CheckMemory(64.0 * 4.0 * double(cam.width) * double(cam.height), fmt::format("{}: {}x{} run", a->scene, cam.width, cam.height));

      const fs::path outDir = fs::path(a->out).lexically_normal();
      CheckReplaceable(outDir);
      const fs::path parent = outDir.has_parent_path() ? outDir.parent_path() : fs::path(".");
      std::error_code ec;
      fs::create_directories(parent, ec);
      const fs::path tmp = parent / fmt::format(".{}.tmp{}", outDir.filename().string(), int(getpid()));
      RemoveStaleTemporaries(parent, outDir.filename().string());
      fs::remove_all(tmp, ec);
      fs::create_directories(tmp, ec);
      if (!fs::is_directory(tmp)) throw Error(fmt::format("{}: cannot create the results folder", outDir.string()));
      struct Cleanup {
        fs::path path;
        bool keep = false;
        ~Cleanup() {
          std::error_code e;
          if (!keep) fs::remove_all(path, e);
        }
      } cleanup{tmp};
      auto file = [&](const std::string& name) { return (tmp / name).string(); };

      nlohmann::json rec = NewRunRecord("run");
      const int threads = global.threads > 0 ? global.threads : DefaultThreadCount();
      rec["scene"] = a->scene;
      rec["source"] = scene.scene.source;
      rec["description"] = m.description;
      rec["threads"] = threads;
      rec["resolution"] = {cam.width, cam.height};
      rec["triangles"] = scene.scene.TriangleCount();
      // The report derives the model's credit line from its path (LICENSE.md beside it).
      if (!m.model.empty()) rec["model"] = m.model;

      // 1. Primary visibility.
      const double tLoad = NowMs();
      const RayScene rays(scene.scene, m.effects, ViewFrameCentre(scene.scene, scene.camera));
      EffectsUsed effects = rays.Effects();
      const bool shading = std::any_of(refs.begin(), refs.end(), [](const RefRun& r) {
        return r.definition.normals == NormalSource::kShading;
      });
      effects.shadingNormals = shading;
      const double tBvh = NowMs();
      PrimaryHits hits;
      GBufferOptions gopt;
      gopt.shadingNormals = shading;
      GBuffer gbuffer = RenderGBuffer(rays, cam, gopt, &hits);
      gbuffer.aoRadiusWorld = hs.radiusWorld;  // so `aoval hbao` on results/gbuffer.exr uses the same R
      const double tPrimary = NowMs();
      WriteGBuffer(file(report::kGBufferFile), gbuffer);
      rec["effects"] = effects.ToJson();
      std::int64_t lit = 0;
      for (const PrimaryHit& h : hits.hits) lit += !h.IsSky();

      // 2. HBAO: one warm-up, then `repeats` timed runs; the result is the same every time.
      HbaoTimingSeries times;
      const HbaoResult hb = RunHbaoTimed(gbuffer, hs, 1, a->repeats, times);
      AoImage hbImage;
      hbImage.accessibility = hb.accessibility;
      hbImage.attributes["producer"] = "hbao";
      WriteAoExr(file("hbao.exr"), hbImage);
      auto timing = [](const std::vector<double>& v) {
        const auto [med, spread] = report::MedianAndSpread(v);
        return nlohmann::json{{"median_ms", med}, {"spread_ms", spread}};
      };
      rec["hbao"] = {{"settings", HbaoSettingsJson(hs)},
                     {"simd_target", hb.target},
                     {"samples", hb.samples},
                     {"ns_per_sample", hb.samples > 0 ? 1e6 * report::MedianAndSpread(times.ao).first / double(hb.samples) : 0.0},
                     {"repeats", a->repeats},
                     {"timings", {{"prepare", timing(times.prepare)},
                                  {"ao", timing(times.ao)},
                                  {"upsample", timing(times.upsample)},
                                  {"blur", timing(times.blur)},
                                  {"total", timing(times.total)}}}};

      // 3. References.
      nlohmann::json refRecords = nlohmann::json::array();
      for (RefRun& r : refs) {
        // At most this many rounds a pixel: the cap's, twice when adaptive (pilot, then as many fresh samples).
        const std::int64_t rounds = (r.settings.spp + r.settings.batchSpp - 1) / r.settings.batchSpp *
                                    (r.settings.stderrTarget > 0.0 ? 2 : 1);
        const double ts = NowMs();
        {
          Progress progress(fmt::format("reference ({})", r.name), lit * rounds);
          r.result = ComputeReference(rays, hits, cam, r.settings, &progress);
        }
        r.timeMs = NowMs() - ts;
        r.result.image.attributes["definition_name"] = r.name;
        r.result.image.attributes["scene"] = scene.scene.source;
        WriteAoExr(file("reference_" + r.name + ".exr"), r.result.image);
        const ReferenceStats& st = r.result.stats;
        refRecords.push_back({{"definition", DefinitionJson(r.name, r.definition)},
                              {"file", "reference_" + r.name + ".exr"},
                              {"settings", {{"spp", r.settings.spp},
                                            {"stderr_target", r.settings.stderrTarget},
                                            {"time_budget_s", r.settings.timeBudgetS},
                                            {"seed", r.settings.seed},
                                            {"replicates", r.settings.replicates}}},
                              {"rays_traced", st.raysTraced},
                              {"rays_per_second", st.raysPerSecond},
                              {"mean_spp", st.meanSpp},
                              {"mean_stderr", st.meanStderr},
                              {"max_stderr", st.maxStderr},
                              {"pixels_converged", st.pixelsConverged},
                              {"pixels_within_target", st.pixelsWithinTarget},
                              {"pilot_samples", st.pilotSamples},
                              {"rounds", st.rounds},
                              {"time_budget_reached", st.timeBudgetReached},
                              {"time_ms", r.timeMs}});
      }
      rec["references"] = refRecords;

      // 4. Comparisons: HBAO against both definitions, and the definition error itself.
      report::CompareSettings cs;
      cs.regions.radiusWorld = hs.radiusWorld;
      cs.regions.maxRadiusPx = hs.maxRadiusPx;
      struct Pair {
        std::string label, testName, refName;
        const AoImage* test;
        const AoImage* ref;
      };
      std::vector<Pair> pairs = {
          {"hbao-vs-reference_hbao", "hbao", "reference_hbao", &hbImage, &refs[0].result.image},
          {"hbao-vs-reference_cosine", "hbao", "reference_cosine", &hbImage, &refs[1].result.image},
          {"reference_cosine-vs-reference_hbao", "reference_cosine", "reference_hbao", &refs[1].result.image,
           &refs[0].result.image}};
      if (refs.size() > 2)
        pairs.push_back(
            {"hbao-vs-reference_" + ownName, "hbao", "reference_" + ownName, &hbImage, &refs[2].result.image});
      const std::string sceneName = !m.path.empty() && m.path.rfind("builtin:", 0) != 0
                                        ? fs::path(m.path).stem().string()
                                        : (!m.builtinName.empty() ? m.builtinName : fs::path(m.model).stem().string());
      nlohmann::json comparisons = nlohmann::json::object();
      std::vector<std::string> summary;
      for (const Pair& p : pairs) {
        report::CompareLabels labels;
        labels.scene = sceneName;
        labels.label = p.label;
        labels.testName = p.testName;
        labels.referenceName = p.refName;
        labels.testPath = p.testName + ".exr";
        labels.referencePath = p.refName + ".exr";
        labels.gbufferPath = report::kGBufferFile;
        const fs::path dir = tmp / report::kCompareDir / p.label;
        report::Comparison c;
        report::WriteComparison(dir.string(), *p.test, *p.ref, &gbuffer, cs, labels, &c);
        const report::ErrorStats& all = c.All().stats;
        comparisons[p.label] = {{"rmse", all.rmse}, {"mae", all.mae}, {"bias", all.bias}};
        summary.push_back(fmt::format("  {:<36} RMSE {:.4f}  MAE {:.4f}  bias {:+.4f}  SSIM {:.4f}", p.label, all.rmse,
                                      all.mae, all.bias, all.ssim));
      }
      rec["comparisons"] = comparisons;

      // 5. The error budget (DESIGN.md §8): why HBAO differs from R_scene(hbao).
      double budgetMs = 0.0;
      if (!a->noBudget) {
        const double tb = NowMs();
        double se2 = 0.0;
        std::int64_t litPx = 0;
        for (std::size_t i = 0; i < gbuffer.id.data.size(); ++i)
          if (gbuffer.id.data[i] >= 0) se2 += double(refs[0].result.image.stdError.data[i]) * refs[0].result.image.stdError.data[i], ++litPx;
        const double rmsSe = litPx > 0 ? std::sqrt(se2 / double(litPx)) : 0.0;
        const BudgetRun br = RunBudget(rays, gbuffer, gopt, hs, refs[0].settings, rmsSe);
        report::BudgetInputs bi;
        bi.sceneRef = &refs[0].result.image;
        bi.guardRef = &br.guard.image;
        bi.layerRef = &br.layer.image;
        bi.converged = &br.converged.accessibility;
        bi.raw = &br.raw.accessibility;
        bi.resolution = &br.resolution.accessibility;
        bi.final = &hbImage.accessibility;
        bi.cosineRef = &refs[1].result.image;
        const report::Budget budget = report::ComputeBudget(bi, gbuffer, cs.regions);
        nlohmann::json levels = nlohmann::json::array();
        for (const ConvergenceLevel& l : br.levels)
          levels.push_back({{"directions", l.directions}, {"steps", l.steps}, {"rms_change", l.rmsChange}});
        WriteAoExr(file("budget_reference_layer.exr"), br.layer.image);
        WriteAoExr(file("budget_reference_guard.exr"), br.guard.image);
        budgetMs = NowMs() - tb;
        const nlohmann::json extra = {
            {"method", "hbao"},
            {"guard_band_px", br.guardBandPx},
            {"converged", {{"levels", levels},
                           {"tolerance", br.tolerance},
                           {"within_tolerance", br.convergedWithinTolerance},
                           {"directions", br.convergedSettings.directions},
                           {"steps", br.convergedSettings.steps}}},
            {"references", {{"spp", br.layerSettings.spp},
                            {"stderr_target", br.layerSettings.stderrTarget},
                            {"layer", {{"file", "budget_reference_layer.exr"},
                                       {"rays_traced", br.layer.stats.raysTraced},
                                       {"mean_stderr", br.layer.stats.meanStderr}}},
                            {"guard", {{"file", "budget_reference_guard.exr"},
                                       {"traced_pixels", br.guardTracedPixels},
                                       {"rays_traced", br.guard.stats.raysTraced},
                                       {"mean_stderr", br.guard.stats.meanStderr}}}}},
            {"timings_ms", {{"layer_reference", br.layerMs}, {"guard_reference", br.guardMs}, {"hbao_variants", br.hbaoMs},
                            {"total", budgetMs}}}};
        const nlohmann::json bj = report::WriteBudget((tmp / report::kBudgetDir).string(), budget, extra, cs.signedScale);
        rec["budget"] = bj;
        // The comparison the budget decomposes carries it too.
        const fs::path mpath = tmp / report::kCompareDir / "hbao-vs-reference_hbao" / report::kMetricsFile;
        nlohmann::json mj = ReadJson(mpath.string());
        mj["budget"] = bj;
        WriteJson(mpath.string(), mj);
        const report::BudgetRegion& all = budget.regions.front();
        std::string line = "  budget (all):";
        for (std::size_t c = 0; c < all.components.size(); ++c)
          line += fmt::format(" {} {:.4f}", report::BudgetComponents()[c].key, all.components[c].rmse);
        summary.push_back(line + fmt::format("  (RMS; guard band {} px, converged at {}x{})", br.guardBandPx,
                                             br.convergedSettings.directions, br.convergedSettings.steps));
      }

      // 6. What accuracy costs in time: a small HBAO ladder (directions at the run's steps) and the
      // reference's own rounds, error to the truth (noise-aware), as sweep.json.
      {
        report::SweepConfig sc;
        sc.scene = a->scene;
        sc.definition = "hbao";
        sc.metric = "noise_aware_rmse";
        sc.source = {{"source", "aoval run: its HBAO direction ladder and the reference's rounds"}};
        std::vector<int> ladder = {2, 4, 6, 8, 16};
        if (std::find(ladder.begin(), ladder.end(), hs.directions) == ladder.end()) ladder.push_back(hs.directions);
        std::sort(ladder.begin(), ladder.end());
        std::vector<nlohmann::json> records;
        int index = 0;
        for (int d : ladder) {
          HbaoSettings ls = hs;
          ls.directions = d;
          HbaoTimingSeries lt;
          const HbaoResult lr = RunHbaoTimed(gbuffer, ls, 1, a->repeats, lt);
          AoImage li;
          li.accessibility = lr.accessibility;
          report::CompareLabels ll;
          const report::Comparison lc = report::Compare(li, refs[0].result.image, &gbuffer, cs, ll);
          report::SweepPoint p;
          p.index = index++;
          p.kind = "hbao";
          p.radius = std::isfinite(hs.radiusWorld) ? hs.radiusWorld : 0.0;  // 0: the scene's (JSON has no inf)
          p.angleBiasDeg = hs.angleBiasRad * 180.0 / std::numbers::pi;
          p.directions = d;
          p.steps = hs.steps;
          p.resolution = Name(hs.resolution);
          p.blur = hs.blurRadius > 0;
          nlohmann::json r = report::PointJson(p);
          const auto [med, spread] = report::MedianAndSpread(lt.total);
          const report::ErrorStats& st = lc.All().stats;
          r["time_ms"] = med;
          r["time_ms_spread"] = spread;
          r["rmse"] = st.rmse;
          r["noise_aware_mse"] = st.noiseAwareMse;
          r["noise_aware_rmse"] = std::sqrt(std::max(0.0, st.noiseAwareMse));
          records.push_back(r);
        }
        // The reference's rounds: unbiased, so its RMS standard error is its RMS error to the truth.
        for (const ReferenceStats::Round& round : refs[0].result.stats.roundLog) {
          report::SweepPoint p;
          p.index = index++;
          p.kind = "reference";
          p.radius = std::isfinite(hs.radiusWorld) ? hs.radiusWorld : 0.0;  // 0: the scene's (JSON has no inf)
          p.angleBiasDeg = hs.angleBiasRad * 180.0 / std::numbers::pi;
          p.spp = std::int64_t(std::llround(round.meanSpp));
          nlohmann::json r = report::PointJson(p);
          r["time_ms"] = (tPrimary - tLoad) + round.timeMs;  // BVH and primary rays included
          r["time_ms_spread"] = 0.0;
          r["noise_aware_rmse"] = round.rmsStderr;
          r["noise_aware_mse"] = round.rmsStderr * round.rmsStderr;
          r["rays_traced"] = round.raysTraced;
          records.push_back(r);
        }
        const nlohmann::json sweep = report::AssembleSweep(sc, records, nlohmann::json::object(), {0, 1}, index);
        WriteJson(file(report::kSweepFile), sweep);
      }
      rec["comparison_order"] = nlohmann::json::array();
      for (const Pair& p : pairs) rec["comparison_order"].push_back(std::string(report::kCompareDir) + "/" + p.label);
      rec["timings_ms"] = {{"load", tLoad - t0},
                           {"build_bvh", tBvh - tLoad},
                           {"primary_rays", tPrimary - tBvh},
                           {"reference_hbao", refs[0].timeMs},
                           {"reference_cosine", refs[1].timeMs},
                           {"hbao_total_median", report::MedianAndSpread(times.total).first},
                           {"budget", budgetMs},
                           {"total", NowMs() - t0}};
      if (refs.size() > 2) rec["timings_ms"]["reference_" + ownName] = refs[2].timeMs;
      WriteJson(file(report::kRunRecordFile), rec);

      // 7. Report.
      report::ReportOptions ro;
      ro.htmlPath = file(report::kReportHtml);
      ro.markdownPath = file(report::kReportMarkdown);
      if (!a->baseline.empty()) {
        ro.baselinePath = a->baseline;
        ro.junitPath = file(report::kReportJUnit);
      }
      const report::LoadedResults loaded = report::WriteReport(tmp.string(), ro);
      int regressions = 0;
      for (const report::CheckResult& c : loaded.checks) regressions += c.Regressions();

      // Move into place: the old results folder (checked above) goes only now.
      fs::remove_all(outDir, ec);
      fs::rename(tmp, outDir, ec);
      if (ec) throw Error(fmt::format("{}: cannot move the results into place: {}", outDir.string(), ec.message()));
      cleanup.keep = true;
      if (!global.jsonPath.empty()) WriteJson(global.jsonPath, rec);

      fmt::print(Out(), "aoval run: {} ({}x{}, {} triangles) -> {}\n", a->scene, cam.width, cam.height,
                 scene.scene.TriangleCount(), outDir.string());
      fmt::print(Out(), "  HBAO {}x{} {} res: {:.2f} ms median ({}), reference hbao {:.1f} s, cosine {:.1f} s\n", hs.directions,
                 hs.steps, Name(hs.resolution), report::MedianAndSpread(times.total).first, hb.target, refs[0].timeMs / 1000.0,
                 refs[1].timeMs / 1000.0);
      for (const std::string& line : summary) fmt::print(Out(), "{}\n", line);
      fmt::print(Out(), "  report: {}\n", (outDir / report::kReportHtml).string());
      if (regressions > 0) {
        fmt::print(Out(), "aoval run: {} regression(s) against {}\n", regressions, a->baseline);
        return kExitRegression;
      }
      return kExitOk;
    };
  });
}

}  // namespace ao::cli
