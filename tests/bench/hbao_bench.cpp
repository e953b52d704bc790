// CPU HBAO benchmark in the seed talk's configuration (DESIGN.md §7): a 1600x1200 frame, AO at
// 800x600 with 6 directions x 6 steps, 15x15 cross-bilateral blur at 1600x1200; also AO at full
// resolution. SIMD on 1 and 2 threads against the scalar twin on one thread, in the same run.
// Per stage: milliseconds, the bytes it must move (HbaoTraffic), GB/s and the ratio of its time
// to a memcpy of as many bytes on as many threads, measured in the same run (1 = bandwidth-bound).
// G-buffer: $AOVAL_BENCH_GBUFFER (e.g. `aoval gbuffer scenes/sponza.json --resolution 1600x1200`),
// else a synthetic analytic scene; the output says which. R is the G-buffer's aoval:aoRadius (60
// on Sponza, the seed configuration), else 5% of the largest depth.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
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
double WallMs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// memcpy of `bytes` / 2 bytes (so `bytes` are read and written), split like the stages (fixed
// 256 KiB chunks over the current thread count); median of 9, buffers touched beforehand.
double MemcpyMs(double bytes) {
  static std::unique_ptr<char[]> src, dst;
  static std::size_t capacity = 0;
  const std::size_t n = std::size_t(bytes / 2);
  if (n == 0) return 0.0;
  if (n > capacity) {
    src.reset(new char[n]);
    dst.reset(new char[n]);
    std::memset(src.get(), 1, n);
    std::memset(dst.get(), 2, n);
    capacity = n;
  }
  constexpr std::int64_t kChunk = 256 << 10;
  std::vector<double> t;
  for (int rep = 0; rep < 9; ++rep) {
    const double t0 = WallMs();
    ao::ParallelFor(0, std::int64_t(n), kChunk, [&](std::int64_t a, std::int64_t b) {
      std::memcpy(dst.get() + a, src.get() + a, std::size_t(b - a));
    });
    t.push_back(WallMs() - t0);
  }
  return Median(t);
}

struct Stage {
  double ms = 0, bytes = 0, memcpyMs = 0;
  double GBps() const { return ms > 0 ? bytes / (ms * 1e6) : 0.0; }
  double Ratio() const { return memcpyMs > 0 ? ms / memcpyMs : 0.0; }
};
struct Medians {
  Stage prepare, ao, upsample, blur;
  double totalMs = 0, nsPerSample = 0, cpuMs = 0;
  std::string target;
};
std::map<std::string, Medians> gResults;

// args: 0 = threads, 1 = SIMD (1) or scalar twin (0), 2 = half (1) or full (0) resolution,
// 3 = a workspace kept across runs (1, a renderer's frame loop) or fresh buffers every run (0),
// 4 = the method: 0 HBAO, 1 GTAO, 2 GTAO bitmask, 3 SAO (ao/hbao/hbao.h SsaoMethod; each with
// its defaults on the same pipeline: 6 slices x 6 steps per side, 16 spiral samples).
void BM_Hbao(benchmark::State& state) {
  const ao::GBuffer& g = BenchGBuffer();
  const int threads = int(state.range(0));
  const bool keepWorkspace = state.range(3) != 0;
  ao::HbaoSettings s;  // defaults are the seed configuration: 6 x 6, half resolution, radius 7 blur
  s.implementation = state.range(1) ? ao::HbaoImplementation::kSimd : ao::HbaoImplementation::kScalarTwin;
  s.resolution = state.range(2) ? ao::HbaoResolution::kHalf : ao::HbaoResolution::kFull;
  double maxDepth = 0.0;
  for (float z : g.depth.data) maxDepth = std::max(maxDepth, double(z));
  s.radiusWorld = g.aoRadiusWorld ? *g.aoRadiusWorld : 0.05 * maxDepth;
  s.angleBiasRad = 30.0 * 3.14159265358979323846 / 180.0;
  const int method = int(state.range(4));
  if (method != 0) {
    s.method = method == 1 ? ao::SsaoMethod::kGtao : method == 2 ? ao::SsaoMethod::kGtaoBitmask : ao::SsaoMethod::kSao;
    s.angleBiasRad = 0.0;  // only HBAO has an angle bias and a falloff
    s.falloff = ao::Falloff{};
  }
  std::vector<double> ao, up, blur, prep, total, cpu;
  ao::HbaoResult r;
  Medians m;
  ao::RunWithThreads(threads, [&] {
    auto workspace = std::make_unique<ao::HbaoWorkspace>();
    ao::RunHbao(g, s, *workspace, r);  // warm-up, excluded
    for (auto _ : state) {
      if (!keepWorkspace) {
        workspace = std::make_unique<ao::HbaoWorkspace>();
        r = ao::HbaoResult{};
      }
      const double c0 = ProcessCpuMs();
      ao::RunHbao(g, s, *workspace, r);
      cpu.push_back(ProcessCpuMs() - c0);
      state.SetIterationTime(r.timings.totalMs * 1e-3);
      ao.push_back(r.timings.aoMs);
      up.push_back(r.timings.upsampleMs);
      blur.push_back(r.timings.blurMs);
      prep.push_back(r.timings.prepareMs);
      total.push_back(r.timings.totalMs);
    }
    m.prepare = {Median(prep), r.traffic.prepareBytes, MemcpyMs(r.traffic.prepareBytes)};
    m.ao = {Median(ao), r.traffic.aoBytes, MemcpyMs(r.traffic.aoBytes)};
    m.upsample = {Median(up), r.traffic.upsampleBytes, MemcpyMs(r.traffic.upsampleBytes)};
    m.blur = {Median(blur), r.traffic.blurBytes, MemcpyMs(r.traffic.blurBytes)};
  });
  m.totalMs = Median(total);
  m.cpuMs = Median(cpu);
  m.target = r.target;
  m.nsPerSample = r.samples > 0 ? m.ao.ms * 1e6 / double(r.samples) : 0.0;
  for (auto [name, st] : {std::pair{"prepare", &m.prepare}, std::pair{"ao", &m.ao}, std::pair{"upsample", &m.upsample},
                          std::pair{"blur", &m.blur}}) {
    state.counters[std::string(name) + "_ms"] = st->ms;
    if (st->bytes <= 0) continue;
    state.counters[std::string(name) + "_MB"] = st->bytes * 1e-6;
    state.counters[std::string(name) + "_GBps"] = st->GBps();
    state.counters[std::string(name) + "_x_memcpy"] = st->Ratio();
  }
  state.counters["total_ms"] = m.totalMs;
  state.counters["ns_per_sample"] = m.nsPerSample;
  state.counters["samples"] = double(r.samples);
  state.counters["process_cpu_ms"] = m.cpuMs;
  state.SetLabel(r.target);
  gResults["threads:" + std::to_string(threads) + "/simd:" + std::to_string(state.range(1)) +
           "/half:" + std::to_string(state.range(2)) + "/workspace:" + std::to_string(state.range(3)) +
           "/method:" + std::to_string(method)] = m;
}

BENCHMARK(BM_Hbao)
    ->ArgNames({"threads", "simd", "half", "workspace", "method"})
    ->Args({1, 0, 1, 1, 0})
    ->Args({1, 1, 1, 1, 0})
    ->Args({2, 1, 1, 1, 0})
    ->Args({2, 1, 1, 0, 0})
    ->Args({1, 0, 0, 1, 0})
    ->Args({1, 1, 0, 1, 0})
    ->Args({2, 1, 0, 1, 0})
    ->Args({1, 1, 1, 1, 1})
    ->Args({2, 1, 1, 1, 1})
    ->Args({1, 1, 1, 1, 2})
    ->Args({2, 1, 1, 1, 2})
    ->Args({1, 1, 1, 1, 3})
    ->Args({2, 1, 1, 1, 3})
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
  auto find = [](const std::string& key) -> const Medians* {
    const auto it = gResults.find(key);
    return it == gResults.end() ? nullptr : &it->second;
  };
  std::printf("\nSummary (medians, ms; warm-up excluded; workspace kept unless noted)\n");
  for (const char* res : {"half:1", "half:0"}) {
    const std::string k = res;
    const Medians* twin = find("threads:1/simd:0/" + k + "/workspace:1/method:0");
    const Medians* s1 = find("threads:1/simd:1/" + k + "/workspace:1/method:0");
    const Medians* s2 = find("threads:2/simd:1/" + k + "/workspace:1/method:0");
    const Medians* cold = find("threads:2/simd:1/" + k + "/workspace:0/method:0");
    std::printf("%s-resolution AO:\n", k == "half:1" ? "half" : "full");
    for (auto [label, m] : {std::pair{"scalar twin, 1 thread", twin}, std::pair{"SIMD, 1 thread", s1},
                            std::pair{"SIMD, 2 threads", s2}, std::pair{"SIMD, 2 thr, fresh bufs", cold}}) {
      if (m == nullptr) continue;
      std::printf(
          "  %-24s %-11s prepare %6.2f  AO %8.2f  upsample %6.2f  blur %7.2f  total %8.2f  %.3f ns/sample"
          "  (process CPU %.1f ms)\n",
          label, m->target.c_str(), m->prepare.ms, m->ao.ms, m->upsample.ms, m->blur.ms, m->totalMs, m->nsPerSample,
          m->cpuMs);
    }
    if (s2 != nullptr) {
      std::printf("  bandwidth, SIMD 2 threads (stage time / memcpy of the same bytes, same threads):\n");
      for (auto [label, st] : {std::pair{"prepare", &s2->prepare}, std::pair{"AO", &s2->ao},
                               std::pair{"upsample", &s2->upsample}, std::pair{"blur", &s2->blur}})
        if (st->bytes > 0)
          std::printf("    %-9s %7.1f MB  %6.1f GB/s  memcpy %6.3f ms  x%.1f\n", label, st->bytes * 1e-6, st->GBps(),
                      st->memcpyMs, st->Ratio());
    }
    if (twin != nullptr && s1 != nullptr && s2 != nullptr)
      std::printf("  speed-up over the scalar twin on 1 thread: AO x%.1f (1 thread x%.1f), blur x%.1f, total x%.1f\n",
                  twin->ao.ms / s2->ao.ms, twin->ao.ms / s1->ao.ms, twin->blur.ms / s2->blur.ms,
                  twin->totalMs / s2->totalMs);
  }
  std::printf("The methods on the same pipeline (half resolution, SIMD):\n");
  for (int method = 0; method < 4; ++method)
    for (int threads : {1, 2}) {
      const Medians* m =
          find("threads:" + std::to_string(threads) + "/simd:1/half:1/workspace:1/method:" + std::to_string(method));
      if (m == nullptr) continue;
      std::printf("  %-13s %d thr  prepare %6.2f  AO %8.2f  upsample %6.2f  blur %7.2f  total %8.2f  %.3f ns/sample\n",
                  method == 0   ? "HBAO"
                  : method == 1 ? "GTAO"
                  : method == 2 ? "GTAO bitmask"
                                : "SAO",
                  threads, m->prepare.ms, m->ao.ms, m->upsample.ms, m->blur.ms, m->totalMs, m->nsPerSample);
    }
  return 0;
}
