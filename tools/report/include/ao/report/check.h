// The regression gate (`aoval check`, issue 5 item 5): metrics JSON against a baseline JSON with a
// tolerance per metric; the default tolerance rule accounts for the reference's own noise.
//
// Baseline file (docs/report.md; committed in reports/baselines/):
//   { "format": "aoval-baseline-1",
//     "comparisons": { "<scene>/<label>": { "metrics": {
//         "all.rmse": {"value": 0.031, "tolerance": 0.0006, "better": "lower"},
//         "all.ssim": {"value": 0.93, "tolerance": 0.0014, "better": "higher"},
//         "all.bias": {"value": -0.004, "tolerance": 0.0001, "better": "zero", "manual": true}, ...}}}}
//   "better": lower -> regression when value > baseline + tolerance; higher -> value < baseline -
//   tolerance; zero -> |value| > |baseline| + tolerance. "manual": true keeps the tolerance on --update.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ao::report {

inline constexpr const char* kBaselineFormat = "aoval-baseline-1";

// Metrics the gate looks at, per region (keys of the metrics JSON's region objects).
const std::vector<std::string>& CheckedMetrics();

// Default tolerance for `metric` of one region's stats (a metrics-JSON region object):
//   n = 3 sqrt(2) noise_aware_mse_se   (3 standard errors of the difference of two independent
//                                       noise realisations of the reference; 0 without stderr)
//   noise_aware_mse: max(1e-6, 5% |v|, n)
//   rmse, mae:       max(1e-4, 2% v, n / (2 max(rmse, 1e-3)))       (delta method: dRMSE = dMSE / 2RMSE)
//   p95_abs, p99_abs: max(1e-3, 5% v, n / (2 max(rmse, 1e-3)))
//   bias:            max(1e-4, 2% |v|, 3 sqrt(2) bias_se)
//   max_abs:         max(0.02, 10% v)                                (one pixel: noise dominated)
//   psnr_db:         max(0.1, 10/ln(10) n / max(mse, 1e-12))          (dPSNR = 10/ln10 dMSE/MSE)
//   ssim:            max(5e-4, 2% (1 - v))
double DefaultTolerance(const std::string& metric, const nlohmann::json& regionStats);

struct MetricCheck {
  std::string comparison;  // "<scene>/<label>"
  std::string key;         // "<region>.<metric>"
  std::string better;      // "lower" | "higher" | "zero"
  double value = 0;
  double baseline = 0;
  double tolerance = 0;
  bool regression = false;
  bool improved = false;         // better than baseline by more than the tolerance: consider --update
  std::string Describe() const;  // one readable line
};

struct CheckResult {
  std::vector<MetricCheck> checks;  // in baseline key order
  int Regressions() const;
  bool Passed() const { return Regressions() == 0; }
};

// "<scene>/<label>" of a metrics JSON; throws ao::Error naming `path` when the keys are missing.
std::string ComparisonKey(const nlohmann::json& metrics, const std::string& path);

// Throws ao::Error naming `baselinePath` and the key when `baseline` is not a baseline file of
// kBaselineFormat: wrong format, missing objects, or a key the format does not define (at any
// level: a misspelt "tolerence" is refused, not ignored).
void ValidateBaseline(const nlohmann::json& baseline, const std::string& baselinePath);

// Checks one metrics JSON against the baseline's entry for its comparison, after ValidateBaseline.
// Throws ao::Error naming the file and key when either file is malformed, the baseline has no
// entry for the comparison, or a metric the baseline lists is missing from the metrics.
CheckResult CheckMetrics(const nlohmann::json& metrics, const std::string& metricsPath, const nlohmann::json& baseline,
                         const std::string& baselinePath);

// Returns `baseline` (null or empty: a new one) with the comparison of `metrics` replaced by its
// current values and default tolerances (entries marked "manual" keep their tolerance).
nlohmann::json UpdateBaseline(const nlohmann::json& baseline, const nlohmann::json& metrics,
                              const std::string& metricsPath);

// Metrics files to check: `path` itself if it is a file, else every metrics.json under it
// (sorted). Throws ao::Error when none is found.
std::vector<std::string> FindMetricsFiles(const std::string& path);

// JUnit XML: one <testsuite> per comparison, one <testcase> per checked metric, <failure> on a
// regression.
std::string JUnitXml(const std::vector<CheckResult>& results);

}  // namespace ao::report
