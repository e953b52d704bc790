// Comparison pipeline: validity mask, regions, per-region statistics, JSON, summary, output files.
#include "ao/report/compare.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "ao/core/run_record.h"
#include "ao/report/layout.h"

namespace ao::report {
namespace {

void RequireFinite(const Plane& p, const std::string& what) {
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      if (!std::isfinite(p(x, y))) throw Error(fmt::format("{}: value at pixel ({}, {}) is not finite", what, x, y));
}

void RequireSize(const Plane& p, const Plane& like, const std::string& what, const std::string& likeWhat) {
  if (!p.SameSize(like))
    throw Error(fmt::format("{} is {}x{} but {} is {}x{}", what, p.width, p.height, likeWhat, like.width, like.height));
}

// JSON numbers must be finite (WriteJson refuses the rest); metrics are finite by construction.
double J(double v) {
  AO_CHECK(std::isfinite(v));
  return v;
}

}  // namespace

Comparison Compare(const AoImage& test, const AoImage& ref, const GBuffer* gbuffer, const CompareSettings& settings,
                   const CompareLabels& labels) {
  const std::string tn = labels.testPath.empty() ? labels.testName : labels.testPath;
  const std::string rn = labels.referencePath.empty() ? labels.referenceName : labels.referencePath;
  if (test.accessibility.empty()) throw Error(fmt::format("{}: empty accessibility image", tn));
  RequireSize(test.accessibility, ref.accessibility, tn, rn);
  RequireFinite(test.accessibility, tn + " channel Y");
  RequireFinite(ref.accessibility, rn + " channel Y");
  const Plane* refSe = ref.stdError.empty() ? nullptr : &ref.stdError;
  const Plane* testSe = test.stdError.empty() ? nullptr : &test.stdError;
  if (refSe) {
    RequireSize(*refSe, ref.accessibility, rn + " channel stderr", rn + " channel Y");
    RequireFinite(*refSe, rn + " channel stderr");
  }
  if (testSe) {
    RequireSize(*testSe, test.accessibility, tn + " channel stderr", tn + " channel Y");
    RequireFinite(*testSe, tn + " channel stderr");
  }
  const Plane* spp = ref.spp.empty() ? nullptr : &ref.spp;
  if (spp) RequireSize(*spp, ref.accessibility, rn + " channel spp", rn + " channel Y");
  if (gbuffer) {
    const std::string gn = labels.gbufferPath.empty() ? "G-buffer" : labels.gbufferPath;
    RequireSize(gbuffer->depth, test.accessibility, gn, tn);
  }
  if (!(settings.signedScale > 0) || !(settings.absScale > 0)) throw Error("error-map scales must be > 0");

  Comparison c;
  c.width = test.accessibility.width;
  c.height = test.accessibility.height;
  c.valid = ValidMask(test.accessibility, ref.accessibility, spp, gbuffer);
  c.signedError = Plane(c.width, c.height, 0.0f);
  c.absError = Plane(c.width, c.height, 0.0f);
  for (std::size_t i = 0; i < c.valid.data.size(); ++i) {
    if (!c.valid.data[i]) continue;
    const float e = test.accessibility.data[i] - ref.accessibility.data[i];
    c.signedError.data[i] = e;
    c.absError.data[i] = std::abs(e);
  }
  const SsimMap ssim = ComputeSsimMap(test.accessibility, ref.accessibility, settings.ssim);
  MetricInputs in;
  in.test = &test.accessibility;
  in.reference = &ref.accessibility;
  in.referenceStdError = refSe;
  in.testStdError = testSe;
  for (const Region& r : ComputeRegions(c.valid, gbuffer, settings.regions)) {
    RegionMetrics m;
    m.name = r.name;
    m.description = r.description;
    m.available = r.available;
    m.depthMin = r.depthMin;
    m.depthMax = r.depthMax;
    if (r.available) m.stats = ComputeStats(in, r.mask, &ssim);
    c.regions.push_back(std::move(m));
  }
  return c;
}

nlohmann::json StatsJson(const ErrorStats& s) {
  nlohmann::json j;
  j["pixels"] = s.pixels;
  if (s.pixels == 0) return j;
  j["mae"] = J(s.mae);
  j["mse"] = J(s.mse);
  j["rmse"] = J(s.rmse);
  j["bias"] = J(s.bias);
  j["max_abs"] = J(s.maxAbs);
  j["max_x"] = s.maxX;
  j["max_y"] = s.maxY;
  j["p95_abs"] = J(s.p95Abs);
  j["p99_abs"] = J(s.p99Abs);
  j["psnr_db"] = J(s.psnrDb);
  j["ssim_windows"] = s.ssimWindows;
  if (s.hasSsim) j["ssim"] = J(s.ssim);
  if (s.hasNoise) {
    j["noise_aware_mse"] = J(s.noiseAwareMse);
    j["noise_aware_mse_se"] = J(s.noiseAwareMseSe);
    j["reference_noise_rms"] = J(s.referenceNoiseRms);
    j["bias_se"] = J(s.biasSe);
  }
  return j;
}

nlohmann::json ComparisonJson(const Comparison& c, const CompareSettings& s, const CompareLabels& labels) {
  nlohmann::json j = NewRunRecord("compare");
  j["scene"] = labels.scene;
  j["label"] = labels.label;
  j["test_name"] = labels.testName;
  j["reference_name"] = labels.referenceName;
  nlohmann::json inputs = nlohmann::json::object();
  if (!labels.testPath.empty()) inputs["test"] = labels.testPath;
  if (!labels.referencePath.empty()) inputs["reference"] = labels.referencePath;
  if (!labels.gbufferPath.empty()) inputs["gbuffer"] = labels.gbufferPath;
  j["inputs"] = inputs;
  j["width"] = c.width;
  j["height"] = c.height;
  const RegionSettings& r = s.regions;
  j["settings"] = {
      {"edge_relative_jump", J(r.edgeRelativeJump)},
      {"edge_band_px", r.edgeBandPx},
      {"radius", std::isfinite(r.radiusWorld) ? nlohmann::json(r.radiusWorld) : nlohmann::json("inf")},
      {"max_radius_px", J(r.maxRadiusPx)},
      {"thin_max_px", r.thinMaxPx},
      {"depth_bins", r.depthBins},
      {"ssim",
       {{"window", 2 * s.ssim.windowRadius + 1},
        {"sigma", J(s.ssim.sigma)},
        {"k1", J(s.ssim.k1)},
        {"k2", J(s.ssim.k2)},
        {"L", J(s.ssim.dynamicRange)},
        {"borders", "valid windows only"}}},
      {"percentiles", "nearest rank"},
      {"psnr_cap_db", kPsnrCapDb},
  };
  j["error_maps"] = {{"signed_scale", J(s.signedScale)},
                     {"abs_scale", J(s.absScale)},
                     {"signed_colormap", kSignedColorMap},
                     {"abs_colormap", kAbsColorMap},
                     {"signed_meaning", "test - reference: red = test too open, blue = too occluded"}};
  j["images"] = {{"test", kTestPng},          {"reference", kReferencePng},          {"error_signed", kSignedErrorPng},
                 {"error_abs", kAbsErrorPng}, {"error_signed_exr", kSignedErrorExr}, {"error_abs_exr", kAbsErrorExr}};
  nlohmann::json order = nlohmann::json::array();
  nlohmann::json regions = nlohmann::json::object();
  for (const RegionMetrics& m : c.regions) {
    order.push_back(m.name);
    nlohmann::json rj = StatsJson(m.stats);
    rj["description"] = m.description;
    rj["available"] = m.available;
    if (m.name.rfind("depth_bin_", 0) == 0 && m.available) {
      rj["depth_min"] = J(m.depthMin);
      rj["depth_max"] = J(m.depthMax);
    }
    regions[m.name] = rj;
  }
  j["region_order"] = order;
  j["regions"] = regions;
  return j;
}

std::string FormatSummary(const Comparison& c, const CompareLabels& labels) {
  const ErrorStats& a = c.All().stats;
  std::string out =
      fmt::format("Comparing \"{}\" and \"{}\"\n", labels.testPath.empty() ? labels.testName : labels.testPath,
                  labels.referencePath.empty() ? labels.referenceName : labels.referencePath);
  out += fmt::format("  {}x{}, {} valid pixels (sky excluded)\n", c.width, c.height, a.pixels);
  if (a.pixels == 0) return out + "  no valid pixels: nothing to compare\n";
  out += fmt::format("  Mean error = {:.6g} (bias {:+.6g})\n", a.mae, a.bias);
  out += fmt::format("  RMS error = {:.6g}\n", a.rmse);
  if (a.psnrDb >= kPsnrCapDb)
    out += "  Peak SNR = inf (identical)\n";
  else
    out += fmt::format("  Peak SNR = {:.2f} dB\n", a.psnrDb);
  out += fmt::format("  Max error  = {:.6g} @ ({}, {})\n", a.maxAbs, a.maxX, a.maxY);
  out += fmt::format("  p95 / p99 |error| = {:.6g} / {:.6g}\n", a.p95Abs, a.p99Abs);
  if (a.hasSsim)
    out += fmt::format("  SSIM = {:.6f}\n", a.ssim);
  else
    out += "  SSIM = n/a (image smaller than the 11x11 window)\n";
  if (a.hasNoise)
    out += fmt::format("  Noise-aware MSE = {:.4g} +- {:.2g} (reference noise RMS {:.4g})\n", a.noiseAwareMse,
                       a.noiseAwareMseSe, a.referenceNoiseRms);
  out += fmt::format("  {:<13} {:>9} {:>10} {:>10} {:>11} {:>10} {:>8} {:>8}\n", "region", "pixels", "MAE", "RMSE",
                     "bias", "p99", "PSNR", "SSIM");
  for (const RegionMetrics& m : c.regions) {
    if (!m.available) {
      out += fmt::format("  {:<13} {:>9}\n", m.name, "n/a");
      continue;
    }
    const ErrorStats& s = m.stats;
    if (s.pixels == 0) {
      out += fmt::format("  {:<13} {:>9}\n", m.name, 0);
      continue;
    }
    out += fmt::format("  {:<13} {:>9} {:>10.5f} {:>10.5f} {:>+11.5f} {:>10.5f} {:>8.2f} {:>8}\n", m.name, s.pixels,
                       s.mae, s.rmse, s.bias, s.p99Abs, s.psnrDb, s.hasSsim ? fmt::format("{:.4f}", s.ssim) : "n/a");
  }
  return out;
}

nlohmann::json WriteComparison(const std::string& outDir, const AoImage& test, const AoImage& ref,
                               const GBuffer* gbuffer, const CompareSettings& settings, const CompareLabels& labels,
                               Comparison* result) {
  namespace fs = std::filesystem;
  Comparison c = Compare(test, ref, gbuffer, settings, labels);
  std::error_code ec;
  fs::create_directories(outDir, ec);
  if (!fs::is_directory(outDir))
    throw Error(fmt::format("{}: cannot create the output folder: {}", outDir, ec.message()));
  const fs::path dir(outDir);
  WriteBinaryFile((dir / kTestPng).string(), AccessibilityPng(test.accessibility));
  WriteBinaryFile((dir / kReferencePng).string(), AccessibilityPng(ref.accessibility));
  WriteBinaryFile((dir / kSignedErrorPng).string(), SignedErrorPng(c.signedError, c.valid, settings.signedScale));
  WriteBinaryFile((dir / kAbsErrorPng).string(), AbsErrorPng(c.absError, c.valid, settings.absScale));
  for (const auto& [file, plane] : {std::pair{kSignedErrorExr, &c.signedError}, std::pair{kAbsErrorExr, &c.absError}}) {
    ChannelImage img;
    img.width = c.width;
    img.height = c.height;
    img.Add("Y", *plane);
    img.stringAttributes["aoval:quantity"] =
        std::string(file) == kSignedErrorExr ? "test - reference" : "|test - reference|";
    WriteExr((dir / file).string(), img);
  }
  nlohmann::json j = ComparisonJson(c, settings, labels);
  WriteJson((dir / kMetricsFile).string(), j);
  if (result) *result = std::move(c);
  return j;
}

}  // namespace ao::report
