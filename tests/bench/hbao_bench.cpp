// CPU HBAO benchmark in the seed talk's configuration (DESIGN.md §7): a 1600x1200 frame, AO at
// 800x600 with 6 directions x 6 steps, 15x15 cross-bilateral blur at 1600x1200; also AO at full
// resolution. SIMD on 1 and 2 threads against the scalar twin on one thread, in the same run.
// G-buffer: $AOVAL_BENCH_GBUFFER (e.g. `aoval gbuffer scenes/sponza.json --resolution 1600x1200`),
// else a synthetic analytic scene; the output says which.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "ao/core/gbuffer.h"
#include "ao/core/parallel.h"
#include "ao/hbao/hbao.h"
#include "hbao_scenes.h"

namespace {

std::string gSource;

const ao::GBuffer& BenchGBuffer() {
  static const ao::GBuffer g = [] {
    if (const char* path = std::getenv("AOVAL_BENCH_GBUFFER"); path != nullptr && *path) {
      gSource = std::string("G-buffer EXR ") + path;
      return ao::ReadGBuffer(path);
    }
    gSource = "synthetic analytic scene (floor, wall, floating quads); set AOVAL_BENCH_GBUFFER for Sponza";
    ao::Camera cam = ao::Camera::LookAt({0.3, 0.4, 5.0}, {0.0, -0.2, 0.0}, {0.0, 1.0, 0.0});
    cam.width = 1600;
    cam.height = 1200;
    auto scene = [](const ao::Ray& r) -> std::optional<ao::test::AnalyticHit> {
      std::optional<ao::test::AnalyticHit> best;
      auto consider = [&](std::optional<ao::test::AnalyticHit> hit, auto inside) {
        if (!hit) return;
        const glm::dvec3 p = r.origin + hit->t * r.direction;
        if (inside(p) && (!best || hit->t < best->t)) best = hit;
      };
      consider(ao::test::HitPlane(r, {0, 0, 1}, -3.0, 0), [](glm::dvec3) { return true; });
      consider(ao::test::HitPlane(r, {0, 1, 0}, -1.0, 1), [](glm::dvec3 p) { return p.z > -3.0; });
      for (int i = 0; i < 5; ++i)
        consider(ao::test::HitPlane(r, glm::normalize(glm::dvec3(0.3 * (i - 2), 0.2, 1.0)), 0.4 - 0.5 * i, 2 + i),
                 [i](glm::dvec3 p) { return std::abs(p.x - 1.1 * (i - 2)) < 0.45 && p.y > -1.0 && p.y < 0.7; });
      return best;
    };
    return ao::test::MakeGBuffer(cam, scene);
  }();
  return g;
}

// Process CPU time: on a shared, loaded machine wall times include preemption; CPU time of a
// 1-thread run does not (for 2 threads it is the sum over both).
double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

struct Medians {
  double aoMs = 0, upsampleMs = 0, blurMs = 0, prepareMs = 0, totalMs = 0, nsPerSample = 0, cpuMs = 0;
  std::string target;
};
std::map<std::string, Medians> gResults;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// args: 0 = threads, 1 = SIMD (1) or scalar twin (0), 2 = half (1) or full (0) resolution.
void BM_Hbao(benchmark::State& state) {
  const ao::GBuffer& g = BenchGBuffer();
  const int threads = int(state.range(0));
  ao::HbaoSettings s;  // defaults are the seed configuration: 6 x 6, half resolution, radius 7 blur
  s.implementation = state.range(1) ? ao::HbaoImplementation::kSimd : ao::HbaoImplementation::kScalarTwin;
  s.resolution = state.range(2) ? ao::HbaoResolution::kHalf : ao::HbaoResolution::kFull;
  // Radius: 5% of the scene depth range so the projected radius is tens of pixels, clamped at 64.
  double maxDepth = 0.0;
  for (float z : g.depth.data) maxDepth = std::max(maxDepth, double(z));
  s.radiusWorld = 0.05 * maxDepth;
  s.angleBiasRad = 30.0 * 3.14159265358979323846 / 180.0;
  std::vector<double> ao, up, blur, prep, total, cpu;
  ao::HbaoResult r;
  ao::RunWithThreads(threads, [&] {
    r = ao::RunHbao(g, s);  // warm-up, excluded
    for (auto _ : state) {
      const double c0 = ProcessCpuMs();
      r = ao::RunHbao(g, s);
      cpu.push_back(ProcessCpuMs() - c0);
      state.SetIterationTime(r.timings.totalMs * 1e-3);
      ao.push_back(r.timings.aoMs);
      up.push_back(r.timings.upsampleMs);
      blur.push_back(r.timings.blurMs);
      prep.push_back(r.timings.prepareMs);
      total.push_back(r.timings.totalMs);
    }
  });
  Medians m{Median(ao), Median(up), Median(blur), Median(prep), Median(total), 0.0, Median(cpu), r.target};
  m.nsPerSample = r.samples > 0 ? m.aoMs * 1e6 / double(r.samples) : 0.0;
  state.counters["ao_ms"] = m.aoMs;
  state.counters["upsample_ms"] = m.upsampleMs;
  state.counters["blur_ms"] = m.blurMs;
  state.counters["prepare_ms"] = m.prepareMs;
  state.counters["total_ms"] = m.totalMs;
  state.counters["ns_per_sample"] = m.nsPerSample;
  state.counters["process_cpu_ms"] = m.cpuMs;
  state.SetLabel(r.target);
  gResults["threads:" + std::to_string(threads) + "/simd:" + std::to_string(state.range(1)) + "/half:" +
           std::to_string(state.range(2))] = m;
}

BENCHMARK(BM_Hbao)
    ->ArgNames({"threads", "simd", "half"})
    ->Args({1, 0, 1})
    ->Args({1, 1, 1})
    ->Args({2, 1, 1})
    ->Args({1, 0, 0})
    ->Args({1, 1, 0})
    ->Args({2, 1, 0})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  BenchGBuffer();
  std::printf("hbao_bench input: %s (%dx%d); SIMD target %s; available %zu targets\n", gSource.c_str(),
              BenchGBuffer().Width(), BenchGBuffer().Height(), ao::ActiveSimdTarget().c_str(),
              ao::AvailableSimdTargets().size());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  auto find = [](const char* key) -> const Medians* {
    for (const auto& [name, m] : gResults)
      if (name.find(key) != std::string::npos) return &m;
    return nullptr;
  };
  std::printf("\nSummary (medians, ms; warm-up excluded)\n");
  for (const char* res : {"half:1", "half:0"}) {
    const std::string k = res;
    const Medians* twin = find(("threads:1/simd:0/" + k).c_str());
    const Medians* s1 = find(("threads:1/simd:1/" + k).c_str());
    const Medians* s2 = find(("threads:2/simd:1/" + k).c_str());
    if (!twin || !s1 || !s2) continue;
    std::printf("%s-resolution AO:\n", k == "half:1" ? "half" : "full");
    for (auto [label, m] : {std::pair{"scalar twin, 1 thread", twin}, std::pair{"SIMD, 1 thread", s1},
                            std::pair{"SIMD, 2 threads", s2}})
      std::printf("  %-22s %-11s AO %8.2f  upsample %6.2f  blur %7.2f  prepare %6.2f  total %8.2f  %.3f ns/sample"
                  "  (process CPU %.1f ms)\n",
                  label, m->target.c_str(), m->aoMs, m->upsampleMs, m->blurMs, m->prepareMs, m->totalMs,
                  m->nsPerSample, m->cpuMs);
    std::printf("  speed-up over the scalar twin on 1 thread: AO x%.1f (1 thread x%.1f), blur x%.1f, total x%.1f\n",
                twin->aoMs / s2->aoMs, twin->aoMs / s1->aoMs, twin->blurMs / s2->blurMs, twin->totalMs / s2->totalMs);
  }
  return 0;
}
