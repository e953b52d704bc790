// The main job (pipeline.h): what `aoval run` does, step by step.
#include "pipeline.h"

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/memory.h"
#include "ao/core/progress.h"
#include "ao/core/run_record.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "ao/report/budget.h"
#include "ao/report/compare.h"
#include "ao/report/layout.h"
#include "ao/report/report.h"
#include "ao/report/sweep.h"
#include "budget_run.h"
#include "cli.h"
#include "settings.h"

namespace ao::cli {

namespace {

namespace fs = std::filesystem;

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

// The results folder under construction: a temporary sibling, removed unless Commit() moved it.
class StagingFolder {
 public:
  explicit StagingFolder(const fs::path& outDir) : out_(outDir) {
    CheckReplaceable(out_);
    const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(parent, ec);
    tmp_ = parent / fmt::format(".{}.tmp{}", out_.filename().string(), int(getpid()));
    RemoveStaleTemporaries(parent, out_.filename().string());
    fs::remove_all(tmp_, ec);
    fs::create_directories(tmp_, ec);
    if (!fs::is_directory(tmp_)) throw Error(fmt::format("{}: cannot create the results folder", out_.string()));
  }
  ~StagingFolder() {
    std::error_code e;
    if (!committed_) fs::remove_all(tmp_, e);
  }
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  const fs::path& Path() const { return tmp_; }
  std::string File(const std::string& name) const { return (tmp_ / name).string(); }
  // Moves into place: the old results folder (checked above) goes only now.
  void Commit() {
    std::error_code ec;
    fs::remove_all(out_, ec);
    fs::rename(tmp_, out_, ec);
    if (ec) throw Error(fmt::format("{}: cannot move the results into place: {}", out_.string(), ec.message()));
    committed_ = true;
  }

 private:
  fs::path out_, tmp_;
  bool committed_ = false;
};

struct RefRun {
  std::string name;  // definition name
  AoDefinition definition;
  ReferenceSettings settings;
  ReferenceResult result;
  double timeMs = 0.0;
};

struct MethodRun {
  SsaoMethod method = SsaoMethod::kHbao;
  std::string key;   // "hbao", "gtao", "gtao-bitmask", "sao": file and comparison names
  std::string file;  // "<key>.exr"
  HbaoSettings settings;
  HbaoResult result;
  HbaoTimingSeries times;
  AoImage image;
};

nlohmann::json TimingJson(const std::vector<double>& v) {
  const auto [med, spread] = report::MedianAndSpread(v);
  return nlohmann::json{{"median_ms", med}, {"spread_ms", spread}};
}

nlohmann::json MethodRecord(const MethodRun& r, int repeats) {
  const double aoMedian = report::MedianAndSpread(r.times.ao).first;
  return {{"method", r.key},
          {"file", r.file},
          {"matched_definition", MatchedDefinition(r.method)},
          {"settings", HbaoSettingsJson(r.settings)},
          {"simd_target", r.result.target},
          {"samples", r.result.samples},
          {"ns_per_sample", r.result.samples > 0 ? 1e6 * aoMedian / double(r.result.samples) : 0.0},
          {"repeats", repeats},
          {"timings",
           {{"prepare", TimingJson(r.times.prepare)},
            {"ao", TimingJson(r.times.ao)},
            {"upsample", TimingJson(r.times.upsample)},
            {"blur", TimingJson(r.times.blur)},
            {"total", TimingJson(r.times.total)}}}};
}

double RmsStderrOnGeometry(const AoImage& ref, const GBuffer& g) {
  double se2 = 0.0;
  std::int64_t n = 0;
  for (std::size_t i = 0; i < g.id.data.size(); ++i)
    if (g.id.data[i] >= 0) se2 += double(ref.stdError.data[i]) * ref.stdError.data[i], ++n;
  return n > 0 ? std::sqrt(se2 / double(n)) : 0.0;
}

// The ladder of one method for the time-versus-error curves: HBAO and GTAO vary the directions
// (slices) at the run's steps, SAO its spiral samples; the run's own value is always included.
std::vector<int> Ladder(const HbaoSettings& s) {
  const bool sao = s.method == SsaoMethod::kSao;
  const bool gtao = s.method == SsaoMethod::kGtao || s.method == SsaoMethod::kGtaoBitmask;
  std::vector<int> ladder = sao    ? std::vector<int>{4, 8, 16, 32, 64}
                            : gtao ? std::vector<int>{1, 2, 3, 4, 8}
                                   : std::vector<int>{2, 4, 6, 8, 16};
  const int own = sao ? s.sao.samples : s.directions;
  if (std::find(ladder.begin(), ladder.end(), own) == ladder.end()) ladder.push_back(own);
  std::sort(ladder.begin(), ladder.end());
  return ladder;
}

}  // namespace

int RunPipeline(const ResolvedScene& scene, const PipelineOptions& o) {
  const double t0 = NowMs();
  const Manifest& m = scene.manifest;
  if (!o.baseline.empty()) RequireInput(o.baseline);

  // Every method's settings first, so a bad one fails before any work.
  const std::vector<SsaoMethod> methodList = MethodsFromManifest(m);
  std::vector<MethodRun> methods;
  for (SsaoMethod mth : methodList) {
    MethodRun& r = methods.emplace_back();
    r.method = mth;
    r.key = Name(mth);
    r.file = r.key + ".exr";
    r.settings = MethodSettingsFromManifest(m, mth, scene.defaultRadiusWorld);
    r.settings.Validate();
  }
  ParseOption("--simd", [&] { SelectSimdTarget(o.simd); });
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
  auto refIndex = [&](const std::string& name) { return name == "hbao" ? 0 : 1; };
  const Camera& cam = scene.camera;
  // Held at once, each module's share from the module (issue 12): the G-buffer (11 planes), one
  // reference run (hits included) beside the finished references' images (3 planes each), the
  // largest method's workspace beside every method's result (2 planes each), and the comparison's
  // difference, error and region planes (8).
  const double pixels = double(cam.width) * double(cam.height);
  double hbaoBytes = 0.0;
  for (const MethodRun& r : methods)
    hbaoBytes = std::max(hbaoBytes, EstimateHbaoBytes(cam.width, cam.height, r.settings));
  CheckMemory(EstimateReferenceBytes(cam.width, cam.height, refs.front().settings) + hbaoBytes +
                  4.0 * pixels * (11.0 + 3.0 * double(refs.size()) + 2.0 * double(methods.size()) + 8.0),
              fmt::format("{}: {}x{} run", o.sceneArgument, cam.width, cam.height));

  StagingFolder staging(fs::path(o.out).lexically_normal());
  const fs::path outDir = fs::path(o.out).lexically_normal();
  const fs::path& tmp = staging.Path();
  auto file = [&](const std::string& name) { return staging.File(name); };

  nlohmann::json rec = NewRunRecord("run");
  rec["scene"] = o.sceneArgument;
  rec["source"] = scene.scene.source;
  rec["description"] = m.description;
  rec["threads"] = o.threads;
  rec["resolution"] = {cam.width, cam.height};
  rec["triangles"] = scene.scene.TriangleCount();
  // The report derives the model's credit line from its path (LICENSE.md beside it).
  if (!m.model.empty()) rec["model"] = m.model;

  // 1. Primary visibility.
  const double tLoad = NowMs();
  const RayScene rays(scene.scene, m.effects, ViewFrameCentre(scene.scene, scene.camera));
  EffectsUsed effects = rays.Effects();
  const bool shading = std::any_of(refs.begin(), refs.end(),
                                   [](const RefRun& r) { return r.definition.normals == NormalSource::kShading; });
  effects.shadingNormals = shading;
  const double tBvh = NowMs();
  PrimaryHits hits;
  GBufferOptions gopt;
  gopt.shadingNormals = shading;
  GBuffer gbuffer = RenderGBuffer(rays, cam, gopt, &hits);
  // So `aoval hbao` on results/gbuffer.exr uses the same R.
  gbuffer.aoRadiusWorld = MethodSettingsFromManifest(m, SsaoMethod::kHbao, scene.defaultRadiusWorld).radiusWorld;
  const double tPrimary = NowMs();
  WriteGBuffer(file(report::kGBufferFile), gbuffer);
  rec["effects"] = effects.ToJson();
  std::int64_t lit = 0;
  for (const PrimaryHit& h : hits.hits) lit += !h.IsSky();

  // 2. The screen-space methods: one warm-up, then `repeats` timed runs each; the result is the
  // same every time.
  nlohmann::json methodRecords = nlohmann::json::object();
  rec["method_order"] = nlohmann::json::array();
  for (MethodRun& r : methods) {
    r.result = RunHbaoTimed(gbuffer, r.settings, 1, o.repeats, r.times);
    r.image.accessibility = r.result.accessibility;
    r.image.attributes["producer"] = r.key;
    // What `aoval compare` reads back (cmd_compare.cpp): the radius, as the reference writes it, and
    // the settings, as `aoval hbao` writes them.
    r.image.attributes["radius"] =
        std::isfinite(r.settings.radiusWorld) ? fmt::format("{}", r.settings.radiusWorld) : std::string("inf");
    r.image.attributes["settings"] = HbaoSettingsJson(r.settings).dump();
    WriteAoExr(file(r.file), r.image);
    methodRecords[r.key] = MethodRecord(r, o.repeats);
    rec["method_order"].push_back(r.key);
    if (r.method == SsaoMethod::kHbao) rec["hbao"] = methodRecords[r.key];  // the seed's method, where it always was
  }
  rec["methods"] = methodRecords;

  // 3. References.
  nlohmann::json refRecords = nlohmann::json::array();
  for (RefRun& r : refs) {
    // At most this many rounds a pixel: the cap's, twice when adaptive (pilot, then as many fresh samples).
    const std::int64_t rounds =
        (r.settings.spp + r.settings.batchSpp - 1) / r.settings.batchSpp * (r.settings.stderrTarget > 0.0 ? 2 : 1);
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
                          {"settings",
                           {{"spp", r.settings.spp},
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

  // 4. Comparisons: every method against both definitions (and the manifest's own), then the
  // definition error itself.
  report::CompareSettings cs;
  const HbaoSettings& first = methods.front().settings;
  cs.regions.radiusWorld = first.radiusWorld;
  cs.regions.maxRadiusPx = first.maxRadiusPx;
  struct Pair {
    std::string label, testName, refName;
    const AoImage* test;
    const AoImage* ref;
  };
  std::vector<Pair> pairs;
  for (const MethodRun& r : methods) {
    for (const RefRun& ref : refs)
      pairs.push_back(
          {r.key + "-vs-reference_" + ref.name, r.key, "reference_" + ref.name, &r.image, &ref.result.image});
    if (pairs.size() == refs.size())  // the definition error, after the first method's comparisons
      pairs.push_back({"reference_cosine-vs-reference_hbao", "reference_cosine", "reference_hbao",
                       &refs[1].result.image, &refs[0].result.image});
  }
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
    summary.push_back(fmt::format("  {:<40} RMSE {:.4f}  MAE {:.4f}  bias {:+.4f}  SSIM {:.4f}", p.label, all.rmse,
                                  all.mae, all.bias, all.ssim));
  }
  rec["comparisons"] = comparisons;

  // 5. The error budget (DESIGN.md §8) of every method against its matched truth; the depth-layer
  // truths are traced once per definition, with the reach of every method that uses it.
  double budgetMs = 0.0;
  if (o.budget) {
    const double tb = NowMs();
    std::map<std::string, BudgetRun> layers;
    for (const char* def : {"hbao", "cosine"}) {
      std::vector<HbaoSettings> users;
      for (const MethodRun& r : methods)
        if (std::string(MatchedDefinition(r.method)) == def) users.push_back(r.settings);
      if (!users.empty()) layers[def] = RunBudgetReferences(rays, gbuffer, gopt, users, refs[refIndex(def)].settings);
    }
    nlohmann::json budgets = nlohmann::json::object();
    for (std::size_t k = 0; k < methods.size(); ++k) {
      const MethodRun& r = methods[k];
      const std::string def = MatchedDefinition(r.method);
      const RefRun& truth = refs[refIndex(def)];
      BudgetRun br = layers.at(def);
      const double tv = NowMs();
      RunBudgetVariants(gbuffer, r.settings, RmsStderrOnGeometry(truth.result.image, gbuffer), BudgetRunSettings{}, br);
      report::BudgetInputs bi;
      bi.sceneRef = &truth.result.image;
      bi.guardRef = &br.guard.image;
      bi.layerRef = &br.layer.image;
      bi.converged = &br.converged.accessibility;
      bi.raw = &br.raw.accessibility;
      bi.resolution = &br.resolution.accessibility;
      bi.final = &r.image.accessibility;
      bi.cosineRef = &refs[1].result.image;
      const report::Budget budget = report::ComputeBudget(bi, gbuffer, cs.regions);
      nlohmann::json levels = nlohmann::json::array();
      for (const ConvergenceLevel& l : br.levels) {
        if (r.method == SsaoMethod::kSao)
          levels.push_back({{"samples", l.directions}, {"rms_change", l.rmsChange}});
        else
          levels.push_back({{"directions", l.directions}, {"steps", l.steps}, {"rms_change", l.rmsChange}});
      }
      const std::string layerFile = "budget_reference_layer" + (def == "hbao" ? std::string() : "_" + def) + ".exr";
      const std::string guardFile = "budget_reference_guard" + (def == "hbao" ? std::string() : "_" + def) + ".exr";
      if (!fs::exists(tmp / layerFile)) {
        WriteAoExr(file(layerFile), br.layer.image);
        WriteAoExr(file(guardFile), br.guard.image);
      }
      // The bitmask exists to remove the thickness term: at the run's sampling (full resolution, no
      // blur: X_raw's settings), X(t) - X(inf) is what a finite thickness t changes against the
      // height-field assumption, and thickness + that is the thickness error left at t. A ladder
      // of t around the run's shows how much of the term goes.
      nlohmann::json thicknessLadder = nlohmann::json::array();
      if (r.method == SsaoMethod::kGtaoBitmask) {
        HbaoSettings xs = r.settings;
        xs.blurRadius = 0;
        xs.resolution = HbaoResolution::kFull;
        if (r.settings.resolution == HbaoResolution::kHalf)
          xs.maxRadiusPx = std::min(4096.0, 2.0 * r.settings.maxRadiusPx);
        HbaoSettings inf = xs;
        inf.gtao.thicknessWorld = std::numeric_limits<double>::infinity();
        const Plane xInf = RunHbao(gbuffer, inf).accessibility;
        const Plane& thick = budget.components[0];  // BudgetComponents(): thickness first
        double thickSs = 0.0;
        std::int64_t n = 0;
        for (std::size_t i = 0; i < thick.data.size(); ++i)
          if (budget.valid.data[i]) thickSs += double(thick.data[i]) * thick.data[i], ++n;
        const double thickRms = n > 0 ? std::sqrt(thickSs / double(n)) : 0.0;
        std::vector<double> ts;
        const double R = r.settings.radiusWorld;
        if (std::isfinite(R))
          for (double f : {0.125, 0.25, 0.5, 1.0, 2.0}) ts.push_back(f * R);
        ts.push_back(r.settings.EffectiveThickness());
        std::sort(ts.begin(), ts.end());
        ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
        for (double t : ts) {
          HbaoSettings ts1 = xs;
          ts1.gtao.thicknessWorld = t;
          const Plane xt = std::isfinite(t) ? RunHbao(gbuffer, ts1).accessibility : xInf;
          double ss = 0.0;
          for (std::size_t i = 0; i < thick.data.size(); ++i)
            if (budget.valid.data[i]) {
              const double left = double(thick.data[i]) + (double(xt.data[i]) - double(xInf.data[i]));
              ss += left * left;
            }
          const double left = n > 0 ? std::sqrt(ss / double(n)) : 0.0;
          thicknessLadder.push_back({{"thickness", t},
                                     {"run", t == r.settings.EffectiveThickness()},
                                     {"thickness_rms", thickRms},
                                     {"left_rms", left},
                                     {"removed_fraction", thickRms > 0 ? 1.0 - left / thickRms : 0.0}});
        }
      }
      nlohmann::json converged = {
          {"levels", levels}, {"tolerance", br.tolerance}, {"within_tolerance", br.convergedWithinTolerance}};
      if (r.method == SsaoMethod::kSao) {
        converged["samples"] = br.convergedSettings.sao.samples;
      } else {
        converged["directions"] = br.convergedSettings.directions;
        converged["steps"] = br.convergedSettings.steps;
      }
      nlohmann::json extra = {
          {"method", r.key},
          {"definition", def},
          {"guard_band_px", br.guardBandPx},
          {"converged", converged},
          {"references",
           {{"spp", br.layerSettings.spp},
            {"stderr_target", br.layerSettings.stderrTarget},
            {"layer",
             {{"file", layerFile},
              {"rays_traced", br.layer.stats.raysTraced},
              {"mean_stderr", br.layer.stats.meanStderr}}},
            {"guard",
             {{"file", guardFile},
              {"traced_pixels", br.guardTracedPixels},
              {"rays_traced", br.guard.stats.raysTraced},
              {"mean_stderr", br.guard.stats.meanStderr}}}}},
          {"timings_ms",
           {{"layer_reference", br.layerMs}, {"guard_reference", br.guardMs}, {"hbao_variants", NowMs() - tv}}}};
      if (!thicknessLadder.empty()) extra["thickness_ladder"] = thicknessLadder;
      // The first method's budget in budget/, the others in budget/<method>/.
      const fs::path bdir = k == 0 ? tmp / report::kBudgetDir : tmp / report::kBudgetDir / r.key;
      const nlohmann::json bj = report::WriteBudget(bdir.string(), budget, extra, cs.signedScale);
      budgets[r.key] = bj;
      if (k == 0) rec["budget"] = bj;
      // The comparison the budget decomposes carries it too.
      const fs::path mpath = tmp / report::kCompareDir / (r.key + "-vs-reference_" + def) / report::kMetricsFile;
      nlohmann::json mj = ReadJson(mpath.string());
      mj["budget"] = bj;
      WriteJson(mpath.string(), mj);
      const report::BudgetRegion& all = budget.regions.front();
      std::string line = fmt::format("  budget {} (all):", r.key);
      for (std::size_t c = 0; c < all.components.size(); ++c)
        line += fmt::format(" {} {:.4f}", report::BudgetComponents()[c].key, all.components[c].rmse);
      const std::string conv = r.method == SsaoMethod::kSao
                                   ? fmt::format("{} samples", br.convergedSettings.sao.samples)
                                   : fmt::format("{}x{}", br.convergedSettings.directions, br.convergedSettings.steps);
      summary.push_back(line +
                        fmt::format("  (RMS vs {}; guard band {} px, converged at {})", def, br.guardBandPx, conv));
    }
    budgetMs = NowMs() - tb;
    if (methods.size() > 1) rec["budgets"] = budgets;
  }

  // 6. What accuracy costs in time: a small ladder per method and the reference's own rounds,
  // error to the truth (noise-aware), as sweep.json. HBAO alone is measured against its matched
  // `hbao` truth; several methods against the `cosine` truth they share (each point also records
  // its error to both), so the Pareto front runs across methods.
  {
    report::SweepConfig sc;
    sc.scene = o.sceneArgument;
    sc.definition = methods.size() == 1 && methods.front().method == SsaoMethod::kHbao ? "hbao" : "cosine";
    sc.metric = "noise_aware_rmse";
    sc.source = {{"source", "aoval run: each method's ladder and the reference's rounds"}};
    const RefRun& truth = refs[refIndex(sc.definition)];
    std::vector<nlohmann::json> records;
    int index = 0;
    for (const MethodRun& mr : methods) {
      const HbaoSettings& hs = mr.settings;
      for (int v : Ladder(hs)) {
        HbaoSettings ls = hs;
        if (hs.method == SsaoMethod::kSao)
          ls.sao.samples = v;
        else
          ls.directions = v;
        HbaoTimingSeries lt;
        const HbaoResult lr = RunHbaoTimed(gbuffer, ls, 1, o.repeats, lt);
        AoImage li;
        li.accessibility = lr.accessibility;
        report::SweepPoint p;
        p.index = index++;
        p.kind = "hbao";
        p.method = mr.key;
        p.radius = std::isfinite(hs.radiusWorld) ? hs.radiusWorld : 0.0;  // 0: the scene's (JSON has no inf)
        p.angleBiasDeg = hs.angleBiasRad * 180.0 / std::numbers::pi;
        p.directions = ls.directions;
        p.steps = ls.steps;
        p.samples = ls.sao.samples;
        p.thickness = ls.EffectiveThickness();
        p.resolution = Name(hs.resolution);
        p.blur = hs.blurRadius > 0;
        nlohmann::json rj = report::PointJson(p);
        const auto [med, spread] = report::MedianAndSpread(lt.total);
        rj["time_ms"] = med;
        rj["time_ms_spread"] = spread;
        rj["samples_taken"] = lr.samples;
        for (const char* def : {"hbao", "cosine"}) {
          report::CompareLabels ll;
          const report::Comparison lc = report::Compare(li, refs[refIndex(def)].result.image, &gbuffer, cs, ll);
          const report::ErrorStats& st = lc.All().stats;
          const double na = std::sqrt(std::max(0.0, st.noiseAwareMse));
          rj[fmt::format("noise_aware_rmse_{}", def)] = na;
          if (def == sc.definition) {
            rj["rmse"] = st.rmse;
            rj["noise_aware_mse"] = st.noiseAwareMse;
            rj["noise_aware_rmse"] = na;
          }
        }
        records.push_back(rj);
      }
    }
    // The reference's rounds: unbiased, so its RMS standard error is its RMS error to the truth.
    const HbaoSettings& hs = methods.front().settings;
    for (const ReferenceStats::Round& round : truth.result.stats.roundLog) {
      report::SweepPoint p;
      p.index = index++;
      p.kind = "reference";
      p.radius = std::isfinite(hs.radiusWorld) ? hs.radiusWorld : 0.0;
      p.angleBiasDeg = hs.angleBiasRad * 180.0 / std::numbers::pi;
      p.spp = std::int64_t(std::llround(round.meanSpp));
      nlohmann::json rj = report::PointJson(p);
      rj["time_ms"] = (tPrimary - tLoad) + round.timeMs;  // BVH and primary rays included
      rj["time_ms_spread"] = 0.0;
      rj["noise_aware_rmse"] = round.rmsStderr;
      rj["noise_aware_mse"] = round.rmsStderr * round.rmsStderr;
      rj["rays_traced"] = round.raysTraced;
      records.push_back(rj);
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
                       {"budget", budgetMs},
                       {"total", NowMs() - t0}};
  for (const MethodRun& r : methods)
    rec["timings_ms"][r.key + "_total_median"] = report::MedianAndSpread(r.times.total).first;
  if (refs.size() > 2) rec["timings_ms"]["reference_" + ownName] = refs[2].timeMs;
  WriteJson(file(report::kRunRecordFile), rec);

  // 7. Report.
  report::ReportOptions ro;
  ro.htmlPath = file(report::kReportHtml);
  ro.markdownPath = file(report::kReportMarkdown);
  if (!o.baseline.empty()) {
    ro.baselinePath = o.baseline;
    ro.junitPath = file(report::kReportJUnit);
  }
  const report::LoadedResults loaded = report::WriteReport(tmp.string(), ro);
  int regressions = 0;
  for (const report::CheckResult& c : loaded.checks) regressions += c.Regressions();

  staging.Commit();
  if (!o.jsonPath.empty()) WriteJson(o.jsonPath, rec);

  fmt::print(Out(), "aoval run: {} ({}x{}, {} triangles) -> {}\n", o.sceneArgument, cam.width, cam.height,
             scene.scene.TriangleCount(), outDir.string());
  for (const MethodRun& r : methods) {
    const HbaoSettings& s = r.settings;
    const std::string sampling = s.method == SsaoMethod::kSao ? fmt::format("{} samples", s.sao.samples)
                                                              : fmt::format("{}x{}", s.directions, s.steps);
    fmt::print(Out(), "  {} {} {} res: {:.2f} ms median ({})\n", MethodDisplayName(r.method), sampling,
               Name(s.resolution), report::MedianAndSpread(r.times.total).first, r.result.target);
  }
  fmt::print(Out(), "  reference hbao {:.1f} s, cosine {:.1f} s\n", refs[0].timeMs / 1000.0, refs[1].timeMs / 1000.0);
  for (const std::string& line : summary) fmt::print(Out(), "{}\n", line);
  fmt::print(Out(), "  report: {}\n", (outDir / report::kReportHtml).string());
  if (regressions > 0) {
    fmt::print(Out(), "aoval run: {} regression(s) against {}\n", regressions, o.baseline);
    return kExitRegression;
  }
  return kExitOk;
}

}  // namespace ao::cli
