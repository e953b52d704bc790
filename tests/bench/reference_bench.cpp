// Reference benchmarks (DESIGN.md §7): rays/s of the reference vs raw Embree queries over the same
// precomputed rays (Sponza, bunny), for both query kinds: occlusion (cosine, and the hbao
// definition's falloff as a random distance) and intersection (the falloff from the hit
// distance); and rays needed to reach a standard error of 0.005 on the default scene, adaptive vs
// uniform. Run by hand: build/<dir>/tests/bench/reference_bench.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "ao/core/error.h"
#include "ao/core/manifest.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "raw_rays.h"

namespace ao {
namespace {

constexpr int kSpp = 64;  // per pixel per iteration; 8 replicates x 8

// The three ray sets of a scene: cosine (occlusion, fixed far distance), hbao with the falloff as
// a random distance (occlusion), hbao with the falloff from the hit distance (intersection).
enum Query { kCosine = 0, kHbaoOcclusion = 1, kHbaoIntersect = 2 };

struct Fixture {
  ResolvedScene resolved;
  std::unique_ptr<RayScene> rays;
  PrimaryHits hits;
  ReferenceSettings settings[3];
  RawAoRays raw[3];
};

// Scenes are loaded once; nullptr when the model is absent (../shared/scenes missing).
Fixture* Get(const std::string& manifest, int w, int h) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  auto it = cache.find(manifest);
  if (it != cache.end()) return it->second.get();
  std::unique_ptr<Fixture> f;
  try {
    f = std::make_unique<Fixture>();
    f->resolved =
        ResolveScene(ManifestFromArgument(std::string(AO_SOURCE_DIR) + "/" + manifest), std::array<int, 2>{w, h});
    f->rays = std::make_unique<RayScene>(f->resolved.scene, f->resolved.manifest.effects,
                                         ViewFrameCentre(f->resolved.scene, f->resolved.camera));
    RenderGBuffer(*f->rays, f->resolved.camera, GBufferOptions{}, &f->hits);
    const Manifest& m = f->resolved.manifest;
    const double radius = m.ao.radius.value_or(f->resolved.defaultRadiusWorld);
    f->settings[kCosine].definition = PresetCosine(radius);
    f->settings[kHbaoOcclusion].definition = PresetHbao(radius, 0.0);
    f->settings[kHbaoOcclusion].falloffQuery = FalloffQuery::kOcclusion;
    f->settings[kHbaoIntersect].definition = PresetHbao(radius, 0.0);
    f->settings[kHbaoIntersect].falloffQuery = FalloffQuery::kIntersect;
    for (int q = 0; q < 3; ++q) {
      f->settings[q].spp = kSpp;
      f->settings[q].batchSpp = kSpp;
      f->raw[q] = GenerateAoRays(*f->rays, f->hits, f->settings[q]);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "skipping %s: %s\n", manifest.c_str(), e.what());
    f.reset();
  }
  Fixture* out = f.get();
  cache[manifest] = std::move(f);
  return out;
}

double LitPixels(const Fixture& f) {
  double lit = 0.0;
  for (const PrimaryHit& h : f.hits.hits) lit += !h.IsSky();
  return lit;
}

void BM_Reference(benchmark::State& state, const char* manifest, Query q) {
  Fixture* f = Get(manifest, 160, 120);
  if (f == nullptr) {
    state.SkipWithError("scene not available");
    return;
  }
  std::int64_t rays = 0;
  double occluded = 0.0;
  for (auto _ : state) {
    const ReferenceResult r = ComputeReference(*f->rays, f->hits, f->resolved.camera, f->settings[q]);
    rays += r.stats.raysTraced;
    occluded = 0.0;
    for (std::size_t i = 0; i < f->hits.hits.size(); ++i)
      if (!f->hits.hits[i].IsSky()) occluded += 1.0 - r.image.accessibility.data[i];
    benchmark::DoNotOptimize(r.image.accessibility.data.data());
  }
  // Occluded fraction of the samples (every pixel takes the same count): with BM_Raw's hit
  // fraction on the same rays, the difference is the hits on a ray's own triangle that the
  // reference rejects (cosine and occlusion sets; with a falloff the intersect value is W, not 0/1).
  state.counters["occluded_fraction"] = occluded / LitPixels(*f);
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_iter"] = double(rays) / double(state.iterations());
}

void BM_Raw(benchmark::State& state, const char* manifest, Query q) {
  Fixture* f = Get(manifest, 160, 120);
  if (f == nullptr) {
    state.SkipWithError("scene not available");
    return;
  }
  const std::int64_t n = f->raw[q].Count();
  const RawQuery kind = q == kHbaoIntersect ? RawQuery::kIntersection : RawQuery::kOcclusion;
  std::int64_t rays = 0, hits = 0;
  for (auto _ : state) {
    hits = TraceRaw(*f->rays, f->raw[q], kind);
    rays += n;
  }
  state.counters["hit_fraction"] = double(hits) / double(n);
  state.counters["rays_per_s"] = benchmark::Counter(double(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_iter"] = double(n);
}

#define AO_REF_BENCH(scene, file)                                                                               \
  BENCHMARK_CAPTURE(BM_Reference, scene##_cosine, file, kCosine)->Unit(benchmark::kMillisecond)->UseRealTime(); \
  BENCHMARK_CAPTURE(BM_Raw, scene##_cosine, file, kCosine)->Unit(benchmark::kMillisecond)->UseRealTime();       \
  BENCHMARK_CAPTURE(BM_Reference, scene##_hbao_occlusion, file, kHbaoOcclusion)                                 \
      ->Unit(benchmark::kMillisecond)                                                                           \
      ->UseRealTime();                                                                                          \
  BENCHMARK_CAPTURE(BM_Raw, scene##_hbao_occlusion, file, kHbaoOcclusion)                                       \
      ->Unit(benchmark::kMillisecond)                                                                           \
      ->UseRealTime();                                                                                          \
  BENCHMARK_CAPTURE(BM_Reference, scene##_hbao_intersect, file, kHbaoIntersect)                                 \
      ->Unit(benchmark::kMillisecond)                                                                           \
      ->UseRealTime();                                                                                          \
  BENCHMARK_CAPTURE(BM_Raw, scene##_hbao_intersect, file, kHbaoIntersect)->Unit(benchmark::kMillisecond)->UseRealTime()

AO_REF_BENCH(sponza, "scenes/sponza.json");
AO_REF_BENCH(bunny, "scenes/bunny.json");

// Rays to reach stderr 0.005 on builtin:demo (120x80) and Sponza (160x120), each under its
// manifest's hbao definition.
// Adaptive: the two-stage rule of reference.cpp, pilots included; it reports the fraction of
// pixels whose standard error met the target. Uniform: the smallest spp on the 64-sample grid at
// which the same fraction of pixels meets it (doubling, then bisection). Both counts are
// deterministic; time is reported too.
constexpr double kTarget = 0.005;
ReferenceSettings DemoSettings(const Fixture& f) {
  ReferenceSettings s;
  const Manifest& m = f.resolved.manifest;
  s.definition = PresetHbao(m.ao.radius.value_or(f.resolved.defaultRadiusWorld),
                            m.hbao.angleBiasDeg.value_or(0.0) * 3.14159265358979323846 / 180.0);
  s.seed = 7;
  return s;
}

double FractionWithin(const ReferenceResult& r, const PrimaryHits& hits) {
  std::int64_t within = 0, lit = 0;
  for (std::size_t i = 0; i < hits.hits.size(); ++i) {
    if (hits.hits[i].IsSky()) continue;
    ++lit;
    within += r.image.stdError.data[i] <= kTarget;
  }
  return lit > 0 ? double(within) / double(lit) : 1.0;
}

double AdaptiveWithin(const Fixture& f, const ReferenceSettings& s, ReferenceStats* stats) {
  const ReferenceResult r = ComputeReference(*f.rays, f.hits, f.resolved.camera, s);
  if (stats != nullptr) *stats = r.stats;
  return FractionWithin(r, f.hits);
}

ReferenceSettings AdaptiveSettings(const Fixture& f) {
  ReferenceSettings s = DemoSettings(f);
  s.stderrTarget = kTarget;
  s.spp = 1 << 16;
  return s;
}

void BM_RaysToTarget_Adaptive(benchmark::State& state, const char* manifest, int w, int h) {
  Fixture* f = Get(manifest, w, h);
  if (f == nullptr) {
    state.SkipWithError("scene not available");
    return;
  }
  const ReferenceSettings s = AdaptiveSettings(*f);
  ReferenceStats st;
  double within = 0.0;
  for (auto _ : state) within = AdaptiveWithin(*f, s, &st);
  state.counters["rays"] = double(st.raysTraced);
  state.counters["samples"] = double(st.samples);
  state.counters["pilot_samples"] = double(st.pilotSamples);
  state.counters["mean_spp"] = st.meanSpp;
  state.counters["within_target"] = within;
}

void BM_RaysToTarget_Uniform(benchmark::State& state, const char* manifest, int w, int h) {
  Fixture* f = Get(manifest, w, h);
  if (f == nullptr) {
    state.SkipWithError("scene not available");
    return;
  }
  ReferenceSettings s = DemoSettings(*f);
  const double goal = AdaptiveWithin(*f, AdaptiveSettings(*f), nullptr);
  auto meets = [&](std::int64_t spp, ReferenceStats* stats) {
    ReferenceSettings u = s;
    u.spp = spp;
    u.batchSpp = 64;
    const ReferenceResult r = ComputeReference(*f->rays, f->hits, f->resolved.camera, u);
    *stats = r.stats;
    return FractionWithin(r, f->hits) >= goal;
  };
  ReferenceStats st;
  std::int64_t spp = 0;
  for (auto _ : state) {
    std::int64_t lo = 64, hi = 256;
    while (!meets(hi, &st)) lo = hi, hi *= 2;
    while (hi - lo > 64) {
      const std::int64_t mid = (lo + hi) / 2 / 64 * 64;
      if (meets(mid, &st))
        hi = mid;
      else
        lo = mid;
    }
    meets(hi, &st);
    spp = hi;
  }
  state.counters["rays"] = double(st.raysTraced);
  state.counters["samples"] = double(st.samples);
  state.counters["spp"] = double(spp);
  state.counters["within_target"] = goal;
}

BENCHMARK_CAPTURE(BM_RaysToTarget_Adaptive, demo, "scenes/demo.json", 120, 80)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_RaysToTarget_Uniform, demo, "scenes/demo.json", 120, 80)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
// Sponza's pixels range from open sky-lit floor to cut-out foliage, where adaptivity pays.
BENCHMARK_CAPTURE(BM_RaysToTarget_Adaptive, sponza, "scenes/sponza.json", 160, 120)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_RaysToTarget_Uniform, sponza, "scenes/sponza.json", 160, 120)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace ao

BENCHMARK_MAIN();
