// Comparison of a test AO image with a reference: every metric per region, error maps, the
// metrics JSON and the idiff-style summary (`aoval compare`; `aoval run` and `aoval sweep` call it).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/report/error_maps.h"
#include "ao/report/metrics.h"
#include "ao/report/regions.h"

namespace ao::report {

struct CompareSettings {
  RegionSettings regions;                    // region definitions (radius for the border band)
  SsimSettings ssim;                         // Wang et al. 2004 defaults
  double signedScale = kDefaultSignedScale;  // default 0.25: signed map spans [-s, +s]; > 0
  double absScale = kDefaultAbsScale;        // default 0.25: absolute map spans [0, s]; > 0
};

// Names that end up in the JSON and the report; all optional except for readable messages.
struct CompareLabels {
  std::string scene;              // e.g. "crease" or "sponza"; baselines are keyed by scene/label
  std::string label;              // e.g. "hbao-vs-reference_hbao"
  std::string testName = "test";  // shown in tables and messages
  std::string referenceName = "reference";
  std::string testPath;  // source files, recorded in the JSON when known
  std::string referencePath;
  std::string gbufferPath;
};

struct RegionMetrics {
  std::string name;
  std::string description;
  bool available = false;
  double depthMin = 0, depthMax = 0;  // depth bins only
  ErrorStats stats;
};

struct Comparison {
  int width = 0, height = 0;
  std::vector<RegionMetrics> regions;  // order of ComputeRegions: all first
  Plane signedError;                   // test - reference, 0 where invalid
  Plane absError;                      // |test - reference|, 0 where invalid
  Mask valid;
  const RegionMetrics& All() const { return regions.front(); }
};

// Computes everything. The reference's stdError (and the test's, when it is a Monte Carlo image
// too) feed the noise-aware MSE. Throws ao::Error when sizes differ (naming both images) or a
// value is not finite. Deterministic for any thread count.
Comparison Compare(const AoImage& test, const AoImage& reference, const GBuffer* gbuffer,
                   const CompareSettings& settings, const CompareLabels& labels);

// One region's metrics as JSON: {"pixels": n, "mae", "rmse", ...}; pixels == 0 -> {"pixels": 0}.
nlohmann::json StatsJson(const ErrorStats& stats);

// The metrics JSON (format in docs/report.md): run-record header, labels, settings, error-map
// scales, "region_order" and "regions" keyed by name. No inf/NaN anywhere.
nlohmann::json ComparisonJson(const Comparison& c, const CompareSettings& settings, const CompareLabels& labels);

// idiff-style lines for stdout: size, valid pixels, mean/RMS error, PSNR, max error @ (x, y),
// percentiles, SSIM, noise-aware MSE, then one table row per region.
std::string FormatSummary(const Comparison& c, const CompareLabels& labels);

// Writes the comparison folder of layout.h into outDir (created if missing): metrics.json, the
// previews, error PNGs and error EXRs, each atomically. Returns the metrics JSON written.
nlohmann::json WriteComparison(const std::string& outDir, const AoImage& test, const AoImage& reference,
                               const GBuffer* gbuffer, const CompareSettings& settings, const CompareLabels& labels,
                               Comparison* result = nullptr);

}  // namespace ao::report
