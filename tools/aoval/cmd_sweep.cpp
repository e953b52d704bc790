// `aoval sweep CONFIG --out DIR [--shard k/N]` and `aoval sweep merge SHARD_DIR... --out DIR`:
// HBAO parameter grid and reference spp ladder against a converged reference (issue 5 item 3).
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "ao/core/ao_definition.h"
#include "ao/core/constants.h"
#include "ao/core/exr_io.h"
#include "ao/core/manifest.h"
#include "ao/core/run_record.h"
#include "ao/hbao/hbao.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "ao/report/compare.h"
#include "ao/report/layout.h"
#include "ao/report/sweep.h"
#include "cli.h"
#include "commands.h"
#include "overlay.h"
#include "settings.h"

namespace ao::cli {
namespace {

struct SweepOptions {
  std::string config;
  std::string out;
  std::string shard = "0/1";
  std::vector<std::string> mergeDirs;
  std::string mergeOut;
};

// The manifest with a grid point's values in it: the radius (0 in the grid: HBAO's) for both
// sides, the angle bias in HBAO's section (the hbao preset's too); for a method's point its
// directions, steps, resolution and blur in every method's section, SAO's samples and the
// bitmask's thickness (0 in the grid: the manifest's).
Manifest PointManifest(const Manifest& base, const report::SweepPoint& p, double radius) {
  Manifest m = base;
  m.ao.radius = radius;
  for (HbaoSpec* h : MethodSections(m)) h->radius = radius;
  m.hbao.angleBiasDeg = p.angleBiasDeg;
  if (p.kind != "hbao") return m;
  for (HbaoSpec* h : MethodSections(m)) {
    h->directions = p.directions;
    h->steps = p.steps;
    h->resolution = p.resolution;
    if (!p.blur) h->blurRadius = 0;
  }
  if (p.samples > 0) m.sao.samples = p.samples;
  if (p.thickness > 0) m.gtaoBitmask.thickness = p.thickness;
  return m;
}

void WriteSweepOutputs(const std::string& dir, const nlohmann::json& sweep) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw Error(fmt::format("{}: cannot create the output folder", dir));
  WriteJson((std::filesystem::path(dir) / report::kSweepFile).string(), sweep);
  WriteTextFile((std::filesystem::path(dir) / "sweep.csv").string(), report::SweepCsv(sweep));
}

template <class T>
std::uint64_t HashVector(const std::vector<T>& v, std::uint64_t h) {
  const std::uint64_t n = v.size();
  h = report::Fnv1a64(&n, sizeof n, h);
  return v.empty() ? h : report::Fnv1a64(v.data(), v.size() * sizeof(T), h);
}

// The scene as loaded: geometry, instances, alpha materials and textures, the camera, the default
// radius and the manifest file's bytes (its ao, hbao and effects keys). Two shards of one sweep
// hash the same on any machine: it hashes inputs, not rendered floats.
std::string SceneHash(const ResolvedScene& r) {
  std::uint64_t h = report::kFnvOffset;
  for (const Mesh& m : r.scene.meshes) {
    h = HashVector(m.positions, h);
    h = HashVector(m.normals, h);
    h = HashVector(m.uvs, h);
    h = HashVector(m.triangles, h);
    h = report::Fnv1a64(&m.material, sizeof m.material, h);
  }
  for (const Instance& in : r.scene.instances) {
    h = report::Fnv1a64(&in.mesh, sizeof in.mesh, h);
    h = report::Fnv1a64(&in.objectToWorld[0][0], 16 * sizeof(double), h);
  }
  for (const Material& m : r.scene.materials) {
    const int fields[] = {m.doubleSided, int(m.alphaMode), m.alphaTexture, m.texCoordSet};
    const float values[] = {m.alphaCutoff, m.baseAlpha};
    h = report::Fnv1a64(fields, sizeof fields, h);
    h = report::Fnv1a64(values, sizeof values, h);
  }
  for (const AlphaTexture& t : r.scene.textures) {
    const int fields[] = {t.width, t.height, t.wrapRepeat};
    h = report::Fnv1a64(fields, sizeof fields, h);
    h = HashVector(t.alpha, h);
  }
  const Camera& c = r.camera;
  const double cam[] = {double(int(c.projection)), c.yfovRad,        c.orthoHeight,
                        double(c.width),           double(c.height), r.defaultRadiusWorld};
  h = report::Fnv1a64(cam, sizeof cam, h);
  h = report::Fnv1a64(&c.cameraToWorld[0][0], 16 * sizeof(double), h);
  std::error_code ec;
  if (!r.manifest.path.empty() && std::filesystem::is_regular_file(r.manifest.path, ec)) {
    const std::string text = ReadTextFile(r.manifest.path);
    h = report::Fnv1a64(text.data(), text.size(), h);
  }
  return report::HashHex(h);
}

std::string Absolute(const std::string& path) { return std::filesystem::absolute(path).lexically_normal().string(); }

ReferenceSettings RefSettings(const AoDefinition& def, std::int64_t spp, std::uint64_t seed) {
  ReferenceSettings s;
  s.definition = def;
  s.spp = spp;
  s.seed = seed;
  // A round may not exceed the sample count; both stay multiples of the 8 replicates.
  s.batchSpp = int(std::min<std::int64_t>(64, (spp + 7) / 8 * 8));
  return s;
}

int RunSweep(const SweepOptions& o, int threads) {
  const double startMs = NowMs();
  const report::SweepConfig c = report::ParseSweepConfig(ReadJson(o.config), o.config);
  const auto [shardIndex, shardCount] = report::ParseShard(o.shard);
  std::optional<std::array<int, 2>> res;
  if (!c.resolution.empty()) res = std::array<int, 2>{c.resolution[0], c.resolution[1]};
  // The config's scene and resolution: a refusal (no such file, too large an image) names the
  // config too, as ParseSweepConfig's own messages do.
  const ResolvedScene scene = [&] {
    try {
      return ResolveScene(ManifestFromArgument(c.scene), res);
    } catch (const UsageError&) {
      throw;
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", o.config, e.what()));
    }
  }();
  const RayScene rays(scene.scene, scene.manifest.effects, ViewFrameCentre(scene.scene, scene.camera));
  PrimaryHits hits;
  const GBuffer gbuffer = RenderGBuffer(rays, scene.camera, GBufferOptions{}, &hits);
  // Wall times of the fixed per-shard costs, for the cost model in docs/cluster.md.
  fmt::print(Out(), "sweep: scene, BVH and G-buffer ({}x{}) in {:.0f} ms\n", scene.camera.width, scene.camera.height,
             NowMs() - startMs);
  // Grid values override the scene's own settings, which come from its manifest as in `aoval run`.
  const HbaoSettings sceneHbao = HbaoSettingsFromManifest(scene.manifest, scene.defaultRadiusWorld);
  const double defaultRadius = sceneHbao.radiusWorld;

  const std::vector<report::SweepPoint> grid = report::EnumerateGrid(c);
  std::map<std::string, AoImage> converged;
  nlohmann::json floors = nlohmann::json::object();
  std::vector<nlohmann::json> records;
  for (const report::SweepPoint& p : grid) {
    if (p.index % shardCount != shardIndex) continue;
    const double radius = p.radius > 0 ? p.radius : defaultRadius;
    // The grid point lays over the manifest as command-line options do (overlay.h): the settings
    // of both sides then come from it through settings.h.
    const Manifest pointManifest = PointManifest(scene.manifest, p, radius);
    // The config's preset (hbao or cosine), as `aoval run` computes them: the ao keys shaping the
    // manifest's own definition are honoured by `aoval run` and `aoval reference`, not here.
    const AoDefinition def = PresetFromManifest(pointManifest, c.definition, scene.defaultRadiusWorld);
    const std::string key = report::NoiseFloorKey(radius, p.angleBiasDeg);
    if (!converged.count(key)) {
      fmt::print(Out(), "sweep: converged reference ({}, {} spp)\n", key, c.convergedSpp);
      Out().flush();
      const double convergedStartMs = NowMs();
      ReferenceResult r = ComputeReference(rays, hits, scene.camera, RefSettings(def, c.convergedSpp, c.seed));
      fmt::print(Out(), "sweep: converged reference in {:.0f} ms\n", NowMs() - convergedStartMs);
      double sum = 0;
      std::int64_t n = 0;
      for (std::size_t i = 0; i < r.image.stdError.data.size(); ++i)
        if (gbuffer.id.data[i] >= 0) sum += double(r.image.stdError.data[i]) * r.image.stdError.data[i], ++n;
      floors[key] = n ? std::sqrt(sum / double(n)) : 0.0;
      converged[key] = std::move(r.image);
    }
    std::vector<double> times;
    AoImage test;
    if (p.kind == "hbao") {
      // The method's own section of the manifest, with the grid's values in it.
      HbaoSettings s = MethodSettingsFromManifest(pointManifest, ParseSsaoMethod(p.method), scene.defaultRadiusWorld);
      s.Validate();
      // One workspace across the runs (settings.h, RunHbaoTimed): the timed runs measure the
      // method, not page faults of fresh buffers.
      HbaoTimingSeries series;
      HbaoResult r = RunHbaoTimed(gbuffer, s, c.warmup, c.repeats, series);
      times = series.total;
      test.accessibility = std::move(r.accessibility);
    } else {
      // The ladder uses another seed than the converged reference, so their noise is independent.
      for (int i = 0; i < c.referenceRepeats; ++i) {
        ReferenceResult r = ComputeReference(rays, hits, scene.camera, RefSettings(def, p.spp, c.seed + 1));
        times.push_back(r.stats.timeMs);
        if (i == 0) test = std::move(r.image);
      }
    }
    report::CompareSettings cs;
    cs.regions.radiusWorld = radius;
    report::CompareLabels labels;
    labels.scene = c.scene;
    labels.testName = p.kind;
    labels.referenceName = "converged reference";
    const report::Comparison cmp = report::Compare(test, converged[key], &gbuffer, cs, labels);
    nlohmann::json rec = report::PointJson(p);
    rec["radius"] = radius;
    const auto [median, spread] = report::MedianAndSpread(times);
    rec["time_ms"] = median;
    rec["time_ms_spread"] = spread;
    const nlohmann::json all = report::StatsJson(cmp.All().stats);
    for (const char* k : {"rmse", "mae", "bias", "p99_abs", "psnr_db", "ssim", "noise_aware_mse", "noise_aware_mse_se"})
      if (all.contains(k)) rec[k] = all[k];
    for (const report::RegionMetrics& region : cmp.regions)
      if (region.name == "depth_edges" && region.stats.pixels > 0) rec["depth_edges_rmse"] = region.stats.rmse;
    fmt::print(Out(), "sweep: point {} ({}) {:.3f} ms, {} {:.5f}\n", p.index,
               p.kind == "hbao" ? report::SweepPointName(report::PointJson(p)) : fmt::format("{} spp", p.spp), median,
               c.metric, rec.value(c.metric, 0.0));
    Out().flush();
    records.push_back(std::move(rec));
  }
  report::SweepOrigin origin;
  origin.sceneHash = SceneHash(scene);
  origin.executable = ExecutablePath();
  origin.configPath = Absolute(o.config);
  origin.outDir = Absolute(o.out);
  origin.threads = threads;
  nlohmann::json sweep = report::AssembleSweep(c, records, floors, {shardIndex, shardCount}, int(grid.size()), origin);
  // The model path lets the report print the model's credit line (LICENSE.md beside it).
  if (!scene.manifest.model.empty()) sweep["model"] = scene.manifest.model;
  WriteSweepOutputs(o.out, sweep);
  fmt::print(Out(), "sweep: wrote {}/{} ({} of {} points) after {:.0f} ms\n", o.out, report::kSweepFile, records.size(),
             grid.size(), NowMs() - startMs);
  return 0;
}

int RunMerge(const SweepOptions& o) {
  std::vector<nlohmann::json> shards;
  std::vector<std::string> paths, absent;
  for (const std::string& d : o.mergeDirs) {
    std::error_code ec;
    // `merge shards/* --out shards/merged` run twice sees its own output: skip it (idempotent).
    if (std::filesystem::exists(o.mergeOut, ec) && std::filesystem::equivalent(d, o.mergeOut, ec)) {
      fmt::print(Out(), "sweep merge: skipping {} (the --out folder)\n", d);
      continue;
    }
    const bool dir = std::filesystem::is_directory(d, ec);
    const std::string p = dir ? (std::filesystem::path(d) / report::kSweepFile).string() : d;
    // A shard folder without sweep.json is a task that failed or has not finished (outputs are
    // renamed into place only when complete): MergeSweeps names it with its rerun command.
    if (dir && !std::filesystem::exists(p, ec)) {
      absent.push_back(d);
      continue;
    }
    shards.push_back(ReadJson(p));
    paths.push_back(p);
  }
  nlohmann::json merged = report::MergeSweeps(shards, paths, absent);
  for (const std::string& d : absent)
    fmt::print(Out(), "sweep merge: note: {} holds no sweep.json; ignored, every shard is present\n", d);
  if (shards.front().contains("model")) merged["model"] = shards.front()["model"];
  WriteSweepOutputs(o.mergeOut, merged);
  fmt::print(Out(), "sweep merge: wrote {}/{} from {} shard(s)\n", o.mergeOut, report::kSweepFile, shards.size());
  return 0;
}

}  // namespace

void AddSweepCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto opt = std::make_shared<SweepOptions>();
  CLI::App* sub =
      app.add_subcommand("sweep", "Time-versus-error sweep of HBAO parameters and the reference's spp ladder");
  sub->add_option("config", opt->config, "Sweep config JSON (reports/sweeps/*.json; format in docs/report.md)");
  sub->add_option("--out", opt->out, "Output folder: sweep.json and sweep.csv");
  sub->add_option("--shard", opt->shard, "Run only grid points with index mod N == k (k/N, default 0/1)");
  CLI::App* merge = sub->add_subcommand("merge", "Join shard folders into what the unsharded sweep writes");
  merge->add_option("shards", opt->mergeDirs, "Shard output folders (or their sweep.json files)")->required();
  merge->add_option("--out", opt->mergeOut, "Output folder")->required();
  merge->callback([opt, &run] { run = [opt] { return RunMerge(*opt); }; });
  sub->callback([opt, sub, &run, &global] {
    if (sub->got_subcommand("merge")) return;
    if (opt->config.empty() || opt->out.empty()) throw CLI::ValidationError("sweep", "needs CONFIG and --out DIR");
    run = [opt, &global] { return RunSweep(*opt, global.threads); };
  });
}

}  // namespace ao::cli
