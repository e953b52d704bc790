// Regression gate: metric-by-metric comparison with a baseline, default tolerances, JUnit output.
#include "ao/report/check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>

#include "ao/core/error.h"
#include "ao/report/layout.h"
#include "xml_util.h"

namespace ao::report {
namespace {

std::string BetterOf(const std::string& metric) {
  if (metric == "psnr_db" || metric == "ssim") return "higher";
  if (metric == "bias") return "zero";
  return "lower";
}

double Num(const nlohmann::json& obj, const std::string& key, const std::string& file, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key) || !obj[key].is_number())
    throw Error(fmt::format("{}: {}.{}: missing or not a number", file, where, key));
  return obj[key].get<double>();
}

double NumOr(const nlohmann::json& obj, const char* key, double fallback) {
  return obj.contains(key) && obj[key].is_number() ? obj[key].get<double>() : fallback;
}

// Refuses a key of `obj` outside `allowed`: a misspelt "tolerence" or "manaul" would otherwise be
// ignored and the default used without a word.
void OnlyKeys(const nlohmann::json& obj, std::initializer_list<const char*> allowed, const std::string& path,
              const std::string& where) {
  for (const auto& item : obj.items()) {
    const std::string& k = item.key();
    if (std::find_if(allowed.begin(), allowed.end(), [&k](const char* a) { return k == a; }) != allowed.end()) continue;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    throw Error(fmt::format("{}: {}{}: unknown key (expected {})", path, where.empty() ? "" : where + ".", k, list));
  }
}

}  // namespace

void ValidateBaseline(const nlohmann::json& baseline, const std::string& baselinePath) {
  if (!baseline.is_object() || !baseline.contains("format") || baseline["format"] != kBaselineFormat)
    throw Error(fmt::format("{}: 'format' is not \"{}\"", baselinePath, kBaselineFormat));
  OnlyKeys(baseline, {"format", "comparisons"}, baselinePath, "");
  if (!baseline.contains("comparisons") || !baseline["comparisons"].is_object())
    throw Error(fmt::format("{}: missing object 'comparisons'", baselinePath));
  for (const auto& [key, entry] : baseline["comparisons"].items()) {
    const std::string where = "comparisons." + key;
    if (!entry.is_object() || !entry.contains("metrics") || !entry["metrics"].is_object())
      throw Error(fmt::format("{}: {}: missing object 'metrics'", baselinePath, where));
    OnlyKeys(entry, {"metrics", "width", "height"}, baselinePath, where);
    for (const auto& [mkey, b] : entry["metrics"].items()) {
      if (!b.is_object()) throw Error(fmt::format("{}: {}.metrics.{}: must be an object", baselinePath, where, mkey));
      OnlyKeys(b, {"value", "tolerance", "better", "manual"}, baselinePath, where + ".metrics." + mkey);
      if (b.contains("manual") && !b["manual"].is_boolean())
        throw Error(fmt::format("{}: {}.metrics.{}.manual: must be true or false", baselinePath, where, mkey));
    }
  }
}

const std::vector<std::string>& CheckedMetrics() {
  static const std::vector<std::string> k{"mae",     "rmse",    "bias", "max_abs",        "p95_abs",
                                          "p99_abs", "psnr_db", "ssim", "noise_aware_mse"};
  return k;
}

double DefaultTolerance(const std::string& metric, const nlohmann::json& s) {
  const double v = NumOr(s, metric.c_str(), 0.0);
  const double noise = 3.0 * std::sqrt(2.0) * NumOr(s, "noise_aware_mse_se", 0.0);
  const double rmse = NumOr(s, "rmse", 0.0);
  const double viaRmse = noise / (2.0 * std::max(rmse, 1e-3));
  if (metric == "noise_aware_mse") return std::max({1e-6, 0.05 * std::abs(v), noise});
  if (metric == "rmse" || metric == "mae") return std::max({1e-4, 0.02 * v, viaRmse});
  if (metric == "p95_abs" || metric == "p99_abs") return std::max({1e-3, 0.05 * v, viaRmse});
  if (metric == "bias") return std::max({1e-4, 0.02 * std::abs(v), 3.0 * std::sqrt(2.0) * NumOr(s, "bias_se", 0.0)});
  if (metric == "max_abs") return std::max(0.02, 0.1 * v);
  if (metric == "psnr_db") return std::max(0.1, 10.0 / std::log(10.0) * noise / std::max(NumOr(s, "mse", 0.0), 1e-12));
  if (metric == "ssim") return std::max(5e-4, 0.02 * (1.0 - v));
  AO_CHECK(false && "unknown metric");
  return 0;
}

std::string MetricCheck::Describe() const {
  const char* verdict = regression ? "REGRESSION" : (improved ? "improved" : "ok");
  const double delta = value - baseline;
  std::string rel;
  if (baseline != 0) rel = fmt::format(" ({:+.1f}%)", 100.0 * delta / std::abs(baseline));
  const char* op = better == "higher" ? "-" : "+";
  const std::string base = better == "zero" ? fmt::format("|baseline| {:.6g}", std::abs(baseline))
                                            : fmt::format("baseline {:.6g}", baseline);
  return fmt::format("{} {} {}: {:.6g} vs {} {} tolerance {:.3g}{}", verdict, comparison, key, value, base, op,
                     tolerance, rel);
}

int CheckResult::Regressions() const {
  return int(std::count_if(checks.begin(), checks.end(), [](const MetricCheck& c) { return c.regression; }));
}

std::string ComparisonKey(const nlohmann::json& m, const std::string& path) {
  if (!m.is_object() || !m.contains("label") || !m["label"].is_string())
    throw Error(fmt::format("{}: missing string 'label'", path));
  if (!m.contains("scene") || !m["scene"].is_string()) throw Error(fmt::format("{}: missing string 'scene'", path));
  return m["scene"].get<std::string>() + "/" + m["label"].get<std::string>();
}

CheckResult CheckMetrics(const nlohmann::json& metrics, const std::string& metricsPath, const nlohmann::json& baseline,
                         const std::string& baselinePath) {
  const std::string key = ComparisonKey(metrics, metricsPath);
  if (!metrics.contains("regions") || !metrics["regions"].is_object())
    throw Error(fmt::format("{}: missing object 'regions'", metricsPath));
  ValidateBaseline(baseline, baselinePath);
  const nlohmann::json& comps = baseline["comparisons"];
  if (!comps.contains(key))
    throw Error(fmt::format("{}: comparisons: no entry \"{}\" (for {}); create it with aoval check --update",
                            baselinePath, key, metricsPath));
  const nlohmann::json& entry = comps[key];
  if (!entry.is_object() || !entry.contains("metrics") || !entry["metrics"].is_object())
    throw Error(fmt::format("{}: comparisons.{}: missing object 'metrics'", baselinePath, key));
  CheckResult result;
  for (const auto& [mkey, b] : entry["metrics"].items()) {
    const std::string where = fmt::format("comparisons.{}.metrics.{}", key, mkey);
    const std::size_t dot = mkey.find('.');
    if (dot == std::string::npos) throw Error(fmt::format("{}: {}: key is not <region>.<metric>", baselinePath, where));
    const std::string region = mkey.substr(0, dot);
    const std::string metric = mkey.substr(dot + 1);
    MetricCheck c;
    c.comparison = key;
    c.key = mkey;
    c.baseline = Num(b, "value", baselinePath, where);
    c.tolerance = Num(b, "tolerance", baselinePath, where);
    if (!(c.tolerance >= 0)) throw Error(fmt::format("{}: {}.tolerance: must be >= 0", baselinePath, where));
    c.better = b.contains("better") && b["better"].is_string() ? b["better"].get<std::string>() : BetterOf(metric);
    if (c.better != "lower" && c.better != "higher" && c.better != "zero")
      throw Error(fmt::format("{}: {}.better: \"{}\" is not lower, higher or zero", baselinePath, where, c.better));
    const nlohmann::json& regions = metrics["regions"];
    if (!regions.contains(region))
      throw Error(fmt::format("{}: regions.{}: missing (required by {})", metricsPath, region, baselinePath));
    c.value = Num(regions[region], metric, metricsPath, "regions." + region);
    if (c.better == "lower") {
      c.regression = c.value > c.baseline + c.tolerance;
      c.improved = c.value < c.baseline - c.tolerance;
    } else if (c.better == "higher") {
      c.regression = c.value < c.baseline - c.tolerance;
      c.improved = c.value > c.baseline + c.tolerance;
    } else {
      c.regression = std::abs(c.value) > std::abs(c.baseline) + c.tolerance;
      c.improved = std::abs(c.value) < std::abs(c.baseline) - c.tolerance;
    }
    result.checks.push_back(std::move(c));
  }
  return result;
}

nlohmann::json UpdateBaseline(const nlohmann::json& baseline, const nlohmann::json& metrics,
                              const std::string& metricsPath) {
  const std::string key = ComparisonKey(metrics, metricsPath);
  if (!metrics.contains("regions") || !metrics["regions"].is_object())
    throw Error(fmt::format("{}: missing object 'regions'", metricsPath));
  nlohmann::json out = baseline.is_object() ? baseline : nlohmann::json::object();
  out["format"] = kBaselineFormat;
  if (!out.contains("comparisons") || !out["comparisons"].is_object()) out["comparisons"] = nlohmann::json::object();
  nlohmann::json old = out["comparisons"].contains(key) ? out["comparisons"][key] : nlohmann::json::object();
  nlohmann::json entries = nlohmann::json::object();
  for (const auto& [region, stats] : metrics["regions"].items()) {
    if (!stats.is_object() || NumOr(stats, "pixels", 0.0) <= 0) continue;
    for (const std::string& metric : CheckedMetrics()) {
      if (!stats.contains(metric) || !stats[metric].is_number()) continue;
      const std::string mkey = region + "." + metric;
      nlohmann::json e = {{"value", stats[metric].get<double>()},
                          {"tolerance", DefaultTolerance(metric, stats)},
                          {"better", BetterOf(metric)}};
      if (old.contains("metrics") && old["metrics"].contains(mkey)) {
        const nlohmann::json& prev = old["metrics"][mkey];
        if (prev.contains("manual") && prev["manual"] == true && prev.contains("tolerance")) {
          e["tolerance"] = prev["tolerance"];
          e["manual"] = true;
        }
      }
      entries[mkey] = e;
    }
  }
  out["comparisons"][key] = {
      {"metrics", entries}, {"width", metrics.value("width", 0)}, {"height", metrics.value("height", 0)}};
  return out;
}

std::vector<std::string> FindMetricsFiles(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) throw Error(fmt::format("{}: no such file or folder", path));
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(path, ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file() && it->path().filename() == kMetricsFile) files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error(fmt::format("{}: no {} found", path, kMetricsFile));
  return files;
}

std::string JUnitXml(const std::vector<CheckResult>& results) {
  int tests = 0, failures = 0;
  for (const CheckResult& r : results) {
    tests += int(r.checks.size());
    failures += r.Regressions();
  }
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites name=\"aoval check\" tests=\"{}\" failures=\"{}\">\n", tests, failures);
  for (const CheckResult& r : results) {
    const std::string suite = r.checks.empty() ? "empty" : r.checks.front().comparison;
    x += fmt::format("  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\">\n", XmlEscape(suite), r.checks.size(),
                     r.Regressions());
    for (const MetricCheck& c : r.checks) {
      x += fmt::format("    <testcase classname=\"aoval.{}\" name=\"{}\"", XmlEscape(c.comparison), XmlEscape(c.key));
      if (c.regression)
        x += fmt::format(">\n      <failure message=\"{}\"/>\n    </testcase>\n", XmlEscape(c.Describe()));
      else
        x += fmt::format("><system-out>{}</system-out></testcase>\n", XmlEscape(c.Describe()));
    }
    x += "  </testsuite>\n";
  }
  x += "</testsuites>\n";
  return x;
}

}  // namespace ao::report
