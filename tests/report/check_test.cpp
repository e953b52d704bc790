// The regression gate: default tolerances, pass, injected regression, improvement, malformed files.
#include "ao/report/check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "ao/core/error.h"

namespace ao::report {
namespace {

nlohmann::json Metrics() {
  return {{"scene", "crease"},
          {"label", "hbao-vs-reference_hbao"},
          {"width", 64},
          {"height", 48},
          {"regions",
           {{"all",
             {{"pixels", 3000},
              {"mae", 0.02},
              {"mse", 0.0009},
              {"rmse", 0.03},
              {"bias", -0.01},
              {"max_abs", 0.3},
              {"p95_abs", 0.06},
              {"p99_abs", 0.1},
              {"psnr_db", 30.46},
              {"ssim", 0.9},
              {"noise_aware_mse", 0.00085},
              {"noise_aware_mse_se", 1e-6},
              {"bias_se", 1e-5}}},
            {"thin", {{"pixels", 0}}}}}};
}

TEST(Check, DefaultTolerancesHandComputed) {
  const nlohmann::json s = Metrics()["regions"]["all"];
  // n = 3 sqrt(2) 1e-6 = 4.243e-6; via RMSE n / (2 * 0.03) = 7.07e-5; rmse: max(1e-4, 2% 0.03 = 6e-4, 7.07e-5)
  EXPECT_NEAR(DefaultTolerance("rmse", s), 6e-4, 1e-15);
  EXPECT_NEAR(DefaultTolerance("mae", s), 4e-4, 1e-15);  // 2% of 0.02
  // bias: max(1e-4, 2% 0.01 = 2e-4, 3 sqrt(2) 1e-5 = 4.24e-5)
  EXPECT_NEAR(DefaultTolerance("bias", s), 2e-4, 1e-15);
  EXPECT_NEAR(DefaultTolerance("max_abs", s), 0.03, 1e-15);             // 10% of 0.3
  EXPECT_NEAR(DefaultTolerance("ssim", s), 0.002, 1e-15);               // 2% of (1 - 0.9)
  EXPECT_NEAR(DefaultTolerance("psnr_db", s), 0.1, 1e-15);              // 10/ln10 * 4.2e-6/9e-4 = 0.02 < 0.1
  EXPECT_NEAR(DefaultTolerance("noise_aware_mse", s), 4.25e-5, 1e-15);  // 5% of 0.00085
  // A noisy reference widens the RMSE tolerance: se = 1e-4 -> 3 sqrt(2) 1e-4 / 0.06 = 7.07e-3
  nlohmann::json noisy = s;
  noisy["noise_aware_mse_se"] = 1e-4;
  EXPECT_NEAR(DefaultTolerance("rmse", noisy), 3.0 * std::sqrt(2.0) * 1e-4 / 0.06, 1e-12);
}

TEST(Check, PassRegressionImprovement) {
  const nlohmann::json m = Metrics();
  const nlohmann::json b = UpdateBaseline(nullptr, m, "m.json");
  ASSERT_TRUE(b["comparisons"].contains("crease/hbao-vs-reference_hbao"));
  // Regions without pixels give no entries.
  EXPECT_FALSE(b["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"].contains("thin.mae"));
  CheckResult same = CheckMetrics(m, "m.json", b, "b.json");
  EXPECT_TRUE(same.Passed());
  EXPECT_EQ(same.checks.size(), CheckedMetrics().size());

  nlohmann::json worse = m;
  worse["regions"]["all"]["rmse"] = 0.03 + 2 * 6e-4;  // over the tolerance
  worse["regions"]["all"]["ssim"] = 0.9 - 0.001;      // within 0.002
  worse["regions"]["all"]["bias"] = +0.0101;          // |bias| grew by 1e-4 < 2e-4: fine
  CheckResult r = CheckMetrics(worse, "m.json", b, "b.json");
  EXPECT_EQ(r.Regressions(), 1);
  for (const MetricCheck& c : r.checks) {
    if (c.key == "all.rmse") {
      EXPECT_TRUE(c.regression);
      EXPECT_NE(c.Describe().find("REGRESSION crease/hbao-vs-reference_hbao all.rmse"), std::string::npos)
          << c.Describe();
    }
  }
  worse["regions"]["all"]["bias"] = -0.0103;  // |bias| grew by 3e-4 > 2e-4
  EXPECT_EQ(CheckMetrics(worse, "m.json", b, "b.json").Regressions(), 2);

  nlohmann::json better = m;
  better["regions"]["all"]["rmse"] = 0.02;
  CheckResult rb = CheckMetrics(better, "m.json", b, "b.json");
  EXPECT_TRUE(rb.Passed());
  bool improved = false;
  for (const MetricCheck& c : rb.checks) improved |= c.key == "all.rmse" && c.improved;
  EXPECT_TRUE(improved);
}

TEST(Check, UpdateKeepsManualTolerancesAndOtherComparisons) {
  nlohmann::json b = UpdateBaseline(nullptr, Metrics(), "m.json");
  b["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"]["all.rmse"]["tolerance"] = 0.5;
  b["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"]["all.rmse"]["manual"] = true;
  b["comparisons"]["other/x"] = {{"metrics", nlohmann::json::object()}};
  const nlohmann::json u = UpdateBaseline(b, Metrics(), "m.json");
  EXPECT_EQ(u["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"]["all.rmse"]["tolerance"], 0.5);
  EXPECT_NEAR(u["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"]["all.mae"]["tolerance"].get<double>(), 4e-4,
              1e-15);
  EXPECT_TRUE(u["comparisons"].contains("other/x"));
}

void ExpectErrorMentions(const std::function<void()>& fn, const std::vector<std::string>& words) {
  try {
    fn();
    ADD_FAILURE() << "no ao::Error thrown";
  } catch (const Error& e) {
    for (const std::string& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
  }
}

TEST(Check, MalformedFilesNameFileAndKey) {
  const nlohmann::json m = Metrics();
  const nlohmann::json b = UpdateBaseline(nullptr, m, "m.json");
  ExpectErrorMentions([&] { CheckMetrics(m, "m.json", nlohmann::json::object(), "base.json"); },
                      {"base.json", "format"});
  nlohmann::json noValue = b;
  noValue["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"]["all.rmse"].erase("value");
  ExpectErrorMentions([&] { CheckMetrics(m, "m.json", noValue, "base.json"); }, {"base.json", "all.rmse", "value"});
  nlohmann::json missingRegion = b;
  missingRegion["comparisons"]["crease/hbao-vs-reference_hbao"]["metrics"]["edges.rmse"] = {{"value", 1},
                                                                                            {"tolerance", 0}};
  ExpectErrorMentions([&] { CheckMetrics(m, "met.json", missingRegion, "base.json"); }, {"met.json", "regions.edges"});
  nlohmann::json noLabel = m;
  noLabel.erase("label");
  ExpectErrorMentions([&] { CheckMetrics(noLabel, "met.json", b, "base.json"); }, {"met.json", "label"});
  nlohmann::json otherScene = m;
  otherScene["scene"] = "sponza";
  ExpectErrorMentions([&] { CheckMetrics(otherScene, "met.json", b, "base.json"); },
                      {"base.json", "sponza/hbao-vs-reference_hbao"});
  nlohmann::json badMetric = m;
  badMetric["regions"]["all"]["rmse"] = "x";
  ExpectErrorMentions([&] { CheckMetrics(badMetric, "met.json", b, "base.json"); }, {"met.json", "regions.all.rmse"});
}

// Keys the baseline format does not define were once ignored: a misspelt "tolerence" left the
// default tolerance in force without a word. Now refused at every level, also in another
// comparison than the one checked, naming the baseline and the key.
TEST(Check, BaselineUnknownKeysAreRefused) {
  const nlohmann::json m = Metrics();
  const nlohmann::json b = UpdateBaseline(nullptr, m, "m.json");
  EXPECT_NO_THROW(ValidateBaseline(b, "base.json"));
  const std::string k = "crease/hbao-vs-reference_hbao";
  nlohmann::json top = b;
  top["comment"] = "x";
  ExpectErrorMentions([&] { CheckMetrics(m, "m.json", top, "base.json"); }, {"base.json: comment: unknown key"});
  nlohmann::json entry = b;
  entry["comparisons"][k]["tolerance"] = 1;
  ExpectErrorMentions([&] { CheckMetrics(m, "m.json", entry, "base.json"); },
                      {"base.json: comparisons." + k + ".tolerance: unknown key"});
  nlohmann::json metric = b;
  metric["comparisons"][k]["metrics"]["all.rmse"]["tolerence"] = 0.5;
  ExpectErrorMentions([&] { CheckMetrics(m, "m.json", metric, "base.json"); },
                      {"base.json: comparisons." + k + ".metrics.all.rmse.tolerence: unknown key",
                       "expected value, tolerance, better, manual"});
  nlohmann::json other = b;
  other["comparisons"]["other/x"] = {{"metrics", {{"all.mae", {{"value", 1}, {"tolerance", 0}, {"manaul", true}}}}}};
  ExpectErrorMentions([&] { CheckMetrics(m, "m.json", other, "base.json"); },
                      {"base.json: comparisons.other/x.metrics.all.mae.manaul: unknown key"});
  nlohmann::json manual = b;
  manual["comparisons"][k]["metrics"]["all.rmse"]["manual"] = "yes";
  ExpectErrorMentions([&] { ValidateBaseline(manual, "base.json"); }, {"base.json", "all.rmse.manual"});
}

TEST(Check, JUnitHasOneCasePerMetricAndFailures) {
  const nlohmann::json m = Metrics();
  const nlohmann::json b = UpdateBaseline(nullptr, m, "m.json");
  nlohmann::json worse = m;
  worse["regions"]["all"]["rmse"] = 0.05;
  const std::string x = JUnitXml({CheckMetrics(worse, "m.json", b, "b.json")});
  std::size_t cases = 0, pos = 0;
  while ((pos = x.find("<testcase ", pos)) != std::string::npos) ++cases, ++pos;
  EXPECT_EQ(cases, CheckedMetrics().size());
  EXPECT_NE(x.find("failures=\"1\""), std::string::npos);
  EXPECT_NE(x.find("<failure message=\"REGRESSION crease/hbao-vs-reference_hbao all.rmse"), std::string::npos);
}

}  // namespace
}  // namespace ao::report
