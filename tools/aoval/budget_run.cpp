// The error budget's images for an HBAO run (budget_run.h).
#include "budget_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/progress.h"
#include "ao/core/run_record.h"
#include "ao/reference/depth_layer.h"

namespace ao::cli {

int AutoGuardBand(const GBuffer& g, const HbaoSettings& hbao) {
  const double cap = hbao.maxRadiusPx * (hbao.resolution == HbaoResolution::kHalf ? 2.0 : 1.0);
  double band = 0.0;
  for (int y = 0; y < g.Height(); ++y)
    for (int x = 0; x < g.Width(); ++x) {
      if (g.IsSky(x, y)) continue;
      const double z = g.depth(x, y);
      const double px = std::isfinite(hbao.radiusWorld) && z > 0.0 ? hbao.radiusWorld * g.camera.PixelsPerUnit(z) : cap;
      band = std::max(band, std::min(px, cap));
    }
  return int(std::ceil(band));
}

double AutoConvergenceTolerance(double sceneRmsStderr) { return std::max(2e-3, sceneRmsStderr); }

namespace {

// Pixel-rounds bound for the progress bar, as the commands count them.
std::int64_t MaxPixelRounds(const PrimaryHits& hits, const ReferenceSettings& s) {
  std::int64_t lit = 0;
  for (const PrimaryHit& h : hits.hits) lit += !h.IsSky();
  return lit * ((s.spp + s.batchSpp - 1) / s.batchSpp * (s.stderrTarget > 0.0 ? 2 : 1));
}

// The depth-layer reference of G-buffer `g` (camera g.camera); with band > 0 only the pixels
// inside the band are traced, and of those only where `trace` (the unwidened image's size) is set
// (null: all); the image is cropped back to them.
ReferenceResult LayerReference(const GBuffer& g, int band, const ReferenceSettings& s, const char* label,
                               const std::vector<std::uint8_t>* trace = nullptr) {
  const Scene layerScene = DepthLayerScene(g);
  const RayScene layer(layerScene, EffectsSpec{}, ViewFrameCentre(layerScene, g.camera));
  PrimaryHits hits = DepthLayerHits(layer, g);
  const int w = g.Width() - 2 * band, h = g.Height() - 2 * band;
  if (band > 0)
    for (int y = 0; y < g.Height(); ++y)
      for (int x = 0; x < g.Width(); ++x)
        if (x < band || y < band || x >= band + w || y >= band + h ||
            (trace != nullptr && !(*trace)[std::size_t(y - band) * std::size_t(w) + std::size_t(x - band)]))
          hits.hits[std::size_t(y) * std::size_t(g.Width()) + std::size_t(x)] = PrimaryHit{};
  ReferenceSettings ls = s;
  ls.seedGuardBand = band;
  ReferenceResult r;
  {
    Progress progress(label, MaxPixelRounds(hits, ls));
    r = ComputeReference(layer, hits, g.camera, ls, &progress);
  }
  if (band > 0) r.image = CropAoImage(r.image, band, band, w, h);
  r.image.attributes["occluders"] = "depth-layer";
  r.image.attributes["guard_band_px"] = std::to_string(band);
  return r;
}

// Geometry pixels closer to the image's edge than their projected AO radius (in full-resolution
// pixels, clamped as AutoGuardBand clamps it): the ones an occluder in the guard band can reach.
std::vector<std::uint8_t> ReachesBorder(const GBuffer& g, const HbaoSettings& hbao) {
  const double cap = hbao.maxRadiusPx * (hbao.resolution == HbaoResolution::kHalf ? 2.0 : 1.0);
  const int w = g.Width(), h = g.Height();
  std::vector<std::uint8_t> reach(std::size_t(w) * std::size_t(h), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (g.IsSky(x, y)) continue;
      const double z = g.depth(x, y);
      const double r = std::min(
          cap, std::isfinite(hbao.radiusWorld) && z > 0.0 ? hbao.radiusWorld * g.camera.PixelsPerUnit(z) : cap);
      const double toBorder = std::min({x + 0.5, y + 0.5, w - (x + 0.5), h - (y + 0.5)});
      reach[std::size_t(y) * std::size_t(w) + std::size_t(x)] = toBorder < r + 1.0;
    }
  return reach;
}

double RmsChange(const Plane& a, const Plane& b, const GBuffer& g) {
  double ss = 0.0;
  std::int64_t n = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    if (g.id.data[i] < 0) continue;
    const double d = double(a.data[i]) - double(b.data[i]);
    ss += d * d;
    ++n;
  }
  return n > 0 ? std::sqrt(ss / double(n)) : 0.0;
}

}  // namespace

namespace {
void CheckBudgetSettings(const BudgetRunSettings& settings) {
  if (settings.maxDirections < 1 || settings.maxDirections > 256)
    throw Error(fmt::format("error budget: max directions {} must be in [1, 256]", settings.maxDirections));
  if (settings.maxSteps < 1 || settings.maxSteps > 1024)
    throw Error(fmt::format("error budget: max steps {} must be in [1, 1024]", settings.maxSteps));
  if (settings.referenceDivisor < 1 || settings.referenceDivisor > 64)
    throw Error(fmt::format("error budget: reference divisor {} must be in [1, 64]", settings.referenceDivisor));
}
}  // namespace

BudgetRun RunBudgetReferences(const RayScene& scene, const GBuffer& gbuffer, const GBufferOptions& gopt,
                              const std::vector<HbaoSettings>& methods, const ReferenceSettings& reference,
                              const BudgetRunSettings& settings) {
  CheckBudgetSettings(settings);
  AO_CHECK(!methods.empty());
  BudgetRun out;
  ReferenceSettings rs = reference;
  if (rs.stderrTarget > 0.0) {
    rs.stderrTarget *= std::sqrt(double(settings.referenceDivisor));
  } else {
    const std::int64_t batches = std::max<std::int64_t>(1, rs.spp / rs.batchSpp / settings.referenceDivisor);
    rs.spp = std::min(rs.spp, batches * rs.batchSpp);
  }
  out.layerSettings = rs;
  out.guardBandPx = settings.guardBandPx;
  if (out.guardBandPx < 0) {
    out.guardBandPx = 0;
    for (const HbaoSettings& m : methods) out.guardBandPx = std::max(out.guardBandPx, AutoGuardBand(gbuffer, m));
  }

  double t = NowMs();
  out.layer = LayerReference(gbuffer, 0, rs, "budget: depth-layer reference");
  out.layerMs = NowMs() - t;
  t = NowMs();
  if (out.guardBandPx > 0) {
    // Only pixels whose projected radius reaches the screen's edge can see the band (the rule that
    // sizes the band); elsewhere R_guard traces the same rays on the same layer as R_layer, with
    // the same sample sequences, so it takes R_layer's values instead of tracing them again.
    std::vector<std::uint8_t> reach = ReachesBorder(gbuffer, methods.front());
    for (std::size_t k = 1; k < methods.size(); ++k) {
      const std::vector<std::uint8_t> more = ReachesBorder(gbuffer, methods[k]);
      for (std::size_t i = 0; i < reach.size(); ++i) reach[i] = reach[i] | more[i];
    }
    if (settings.traceWholeGuard) std::fill(reach.begin(), reach.end(), std::uint8_t(1));
    const GBuffer wide = RenderGBuffer(scene, gbuffer.camera.WithGuardBand(out.guardBandPx), gopt);
    out.guard = LayerReference(wide, out.guardBandPx, rs, "budget: guard-band reference", &reach);
    AoImage& gi = out.guard.image;
    const AoImage& li = out.layer.image;
    for (std::size_t i = 0; i < reach.size(); ++i) {
      if (reach[i] || gbuffer.id.data[i] < 0) continue;
      gi.accessibility.data[i] = li.accessibility.data[i];
      gi.stdError.data[i] = li.stdError.data[i];
      gi.spp.data[i] = li.spp.data[i];
    }
    out.guardTracedPixels = 0;
    for (std::uint8_t v : reach) out.guardTracedPixels += v;
  } else {
    out.guard = out.layer;
  }
  out.guardMs = NowMs() - t;
  return out;
}

void RunBudgetVariants(const GBuffer& gbuffer, const HbaoSettings& method, double sceneRmsStderr,
                       const BudgetRunSettings& settings, BudgetRun& out) {
  CheckBudgetSettings(settings);
  out.tolerance =
      settings.convergenceTolerance > 0.0 ? settings.convergenceTolerance : AutoConvergenceTolerance(sceneRmsStderr);
  out.levels.clear();
  out.convergedWithinTolerance = false;
  // The method: the run's resolution without blur; full resolution without blur; then doubled sampling.
  const double t = NowMs();
  const bool sao = method.method == SsaoMethod::kSao;
  HbaoSettings s = method;
  s.blurRadius = 0;
  out.resolution = RunHbao(gbuffer, s);
  // Full resolution keeps the run's reach in world space: its radius cap is in AO pixels.
  s.resolution = HbaoResolution::kFull;
  if (method.resolution == HbaoResolution::kHalf) s.maxRadiusPx = std::min(4096.0, 2.0 * method.maxRadiusPx);
  out.raw = method.resolution == HbaoResolution::kFull ? out.resolution : RunHbao(gbuffer, s);
  auto level = [&](double change) {
    return sao ? ConvergenceLevel{s.sao.samples, 0, change} : ConvergenceLevel{s.directions, s.steps, change};
  };
  out.levels.push_back(level(0.0));
  Plane previous = out.raw.accessibility;
  out.converged = out.raw;
  out.convergedSettings = s;
  constexpr int kMaxSaoSamples = 1024;  // SaoSettings' cap
  auto more = [&] {
    return sao ? s.sao.samples < kMaxSaoSamples
               : (s.directions < settings.maxDirections || s.steps < settings.maxSteps);
  };
  while (more()) {
    if (sao) {
      s.sao.samples = std::min(kMaxSaoSamples, s.sao.samples * 2);
    } else {
      s.directions = std::min(settings.maxDirections, s.directions * 2);
      s.steps = std::min(settings.maxSteps, s.steps * 2);
    }
    HbaoResult r = RunHbao(gbuffer, s);
    const double change = RmsChange(r.accessibility, previous, gbuffer);
    out.levels.push_back(level(change));
    previous = r.accessibility;
    out.converged = std::move(r);
    out.convergedSettings = s;
    if (change < out.tolerance) {
      out.convergedWithinTolerance = true;
      break;
    }
  }
  out.hbaoMs = NowMs() - t;
}

BudgetRun RunBudget(const RayScene& scene, const GBuffer& gbuffer, const GBufferOptions& gopt, const HbaoSettings& hbao,
                    const ReferenceSettings& reference, double sceneRmsStderr, const BudgetRunSettings& settings) {
  BudgetRun out = RunBudgetReferences(scene, gbuffer, gopt, {hbao}, reference, settings);
  RunBudgetVariants(gbuffer, hbao, sceneRmsStderr, settings, out);
  return out;
}

}  // namespace ao::cli
