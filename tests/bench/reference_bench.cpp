// Reference benchmarks (DESIGN.md §7): rays/s of the reference vs raw Embree occlusion queries over
// the same precomputed rays (Sponza, bunny), and rays needed to reach a standard error of 0.005 on
// the default scene, adaptive vs uniform. Run by hand: build/<dir>/tests/bench/reference_bench.
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "ao/core/error.h"
#include "ao/core/manifest.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "raw_rays.h"

namespace ao {
namespace {

constexpr int kSpp = 64;  // per pixel per iteration; 8 replicates x 8

struct Fixture {
  ResolvedScene resolved;
  std::unique_ptr<RayScene> rays;
  PrimaryHits hits;
  ReferenceSettings settings;
  RawAoRays raw;
};

// Scenes are loaded once; nullptr when the model is absent (../shared/scenes missing).
Fixture* Get(const std::string& manifest, int w, int h) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  auto it = cache.find(manifest);
  if (it != cache.end()) return it->second.get();
  std::unique_ptr<Fixture> f;
  try {
    f = std::make_unique<Fixture>();
    f->resolved = ResolveScene(ManifestFromArgument(std::string(AO_SOURCE_DIR) + "/" + manifest), std::array<int, 2>{w, h});
    f->rays = std::make_unique<RayScene>(f->resolved.scene, f->resolved.manifest.effects);
    RenderGBuffer(*f->rays, f->resolved.camera, GBufferOptions{}, &f->hits);
    // Cosine, no falloff: pure occlusion queries, the same query type as the raw baseline.
    f->settings.definition = PresetCosine(f->resolved.manifest.ao.radius.value_or(f->resolved.defaultRadiusWorld));
    f->settings.spp = kSpp;
    f->settings.batchSpp = kSpp;
    f->raw = GenerateAoRays(*f->rays, f->hits, f->settings);
  } catch (const Error& e) {
    std::fprintf(stderr, "skipping %s: %s\n", manifest.c_str(), e.what());
    f.reset();
  }
  Fixture* out = f.get();
  cache[manifest] = std::move(f);
  return out;
}

void BM_Reference(benchmark::State& state, const char* manifest) {
  Fixture* f = Get(manifest, 160, 120);
  if (f == nullptr) {
    state.SkipWithError("scene not available");
    return;
  }
  std::int64_t rays = 0;
  for (auto _ : state) {
    const ReferenceResult r = ComputeReference(*f->rays, f->hits, f->resolved.camera, f->settings);
    rays += r.stats.raysTraced;
    benchmark::DoNotOptimize(r.image.accessibility.data.data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_iter"] = double(rays) / double(state.iterations());
}

void BM_RawOcclusion(benchmark::State& state, const char* manifest) {
  Fixture* f = Get(manifest, 160, 120);
  if (f == nullptr) {
    state.SkipWithError("scene not available");
    return;
  }
  const std::int64_t n = f->raw.Count();
  std::int64_t rays = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(TraceRawOcclusion(*f->rays, f->raw));
    rays += n;
  }
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_iter"] = double(n);
}

BENCHMARK_CAPTURE(BM_Reference, sponza, "scenes/sponza.json")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_RawOcclusion, sponza, "scenes/sponza.json")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Reference, bunny, "scenes/bunny.json")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_RawOcclusion, bunny, "scenes/bunny.json")->Unit(benchmark::kMillisecond)->UseRealTime();

// Rays to reach stderr 0.005 on builtin:demo (its manifest's hbao definition), 120x80 pixels.
// Adaptive: every pixel stops by the rule of reference.h (99% upper bound of its standard error
// <= target). Uniform: the smallest spp on the 64-sample grid at which every pixel satisfies the
// same rule (doubling, then bisection). Both counts are deterministic; time is reported too.
constexpr double kTarget = 0.005;
ReferenceSettings DemoSettings(const Fixture& f) {
  ReferenceSettings s;
  const Manifest& m = f.resolved.manifest;
  s.definition = PresetHbao(m.ao.radius.value_or(f.resolved.defaultRadiusWorld),
                            m.hbao.angleBiasDeg.value_or(0.0) * 3.14159265358979323846 / 180.0);
  s.seed = 7;
  return s;
}

void BM_RaysToTarget_Adaptive(benchmark::State& state) {
  Fixture* f = Get("scenes/demo.json", 120, 80);
  ReferenceSettings s = DemoSettings(*f);
  s.stderrTarget = kTarget;
  s.spp = 1 << 16;
  ReferenceStats st;
  for (auto _ : state) st = ComputeReference(*f->rays, f->hits, f->resolved.camera, s).stats;
  state.counters["rays"] = double(st.raysTraced);
  state.counters["samples"] = double(st.samples);
  state.counters["mean_spp"] = st.meanSpp;
  state.counters["unconverged"] = double(st.pixels - st.skyPixels - st.pixelsConverged);
}

void BM_RaysToTarget_Uniform(benchmark::State& state) {
  Fixture* f = Get("scenes/demo.json", 120, 80);
  ReferenceSettings s = DemoSettings(*f);
  // Uniform sampling at `spp` reaches the target when the adaptive rule, evaluated once at exactly
  // that count (minimum = cap = spp, so every pixel takes the same samples as a fixed-spp run),
  // stops every pixel as converged. Its rays are the uniform run's rays.
  auto allMeet = [&](std::int64_t spp, ReferenceStats* stats) {
    ReferenceSettings u = s;
    u.spp = spp;
    u.batchSpp = 64;
    u.stderrTarget = kTarget;
    u.minSpp = spp;
    *stats = ComputeReference(*f->rays, f->hits, f->resolved.camera, u).stats;
    return stats->pixelsConverged == stats->pixels - stats->skyPixels;
  };
  ReferenceStats st;
  std::int64_t spp = 0;
  for (auto _ : state) {
    std::int64_t lo = 64, hi = 256;
    while (!allMeet(hi, &st)) lo = hi, hi *= 2;
    while (hi - lo > 64) {
      const std::int64_t mid = (lo + hi) / 2 / 64 * 64;
      if (allMeet(mid, &st)) hi = mid;
      else lo = mid;
    }
    allMeet(hi, &st);
    spp = hi;
  }
  state.counters["rays"] = double(st.raysTraced);
  state.counters["samples"] = double(st.samples);
  state.counters["spp"] = double(spp);
}

BENCHMARK(BM_RaysToTarget_Adaptive)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_RaysToTarget_Uniform)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace ao

BENCHMARK_MAIN();
