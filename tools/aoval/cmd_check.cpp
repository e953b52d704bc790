// `aoval check METRICS.json --baseline BASELINE.json`: the regression gate (issue 5 item 5).
// Exit 0 when every metric is within its tolerance, 3 (kExitRegression) otherwise.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/run_record.h"
#include "ao/report/check.h"
#include "cli.h"
#include "commands.h"

namespace ao::cli {
namespace {

struct CheckOptions {
  std::vector<std::string> metrics;
  std::string baseline;
  std::string junit;
  bool update = false;
  bool verbose = false;
};

}  // namespace

void AddCheckCommand(CLI::App& app, GlobalOptions&, RunFn& run) {
  auto opt = std::make_shared<CheckOptions>();
  CLI::App* sub = app.add_subcommand(
      "check", "Regression gate: exit 3 when a metric is worse than BASELINE by more than its tolerance");
  sub->add_option("metrics", opt->metrics, "metrics.json files, or folders searched for metrics.json")->required();
  sub->add_option("--baseline", opt->baseline, "Baseline JSON (reports/baselines/...)")->required();
  sub->add_option("--junit", opt->junit, "Also write JUnit XML: one test case per comparison and metric");
  sub->add_flag("--update", opt->update,
                "Write the current metrics into BASELINE (default tolerances) instead of checking");
  sub->add_flag("--verbose", opt->verbose, "Print every checked metric, not only regressions");
  sub->callback([opt, &run] {
    run = [opt] {
      std::vector<std::string> files;
      for (const std::string& p : opt->metrics)
        for (const std::string& f : report::FindMetricsFiles(p)) files.push_back(f);
      if (opt->update) {
        nlohmann::json baseline;
        std::error_code ec;
        if (std::filesystem::exists(opt->baseline, ec)) {
          baseline = ReadJson(opt->baseline);
          report::ValidateBaseline(baseline, opt->baseline);  // an unknown key would be dropped on rewrite
        }
        for (const std::string& f : files) baseline = report::UpdateBaseline(baseline, ReadJson(f), f);
        WriteJson(opt->baseline, baseline);
        fmt::print(Out(), "aoval check: wrote {} comparison(s) into {}\n", files.size(), opt->baseline);
        return int(kExitOk);
      }
      const nlohmann::json baseline = ReadJson(opt->baseline);
      std::vector<report::CheckResult> results;
      int regressions = 0, total = 0;
      for (const std::string& f : files) {
        results.push_back(report::CheckMetrics(ReadJson(f), f, baseline, opt->baseline));
        for (const report::MetricCheck& c : results.back().checks) {
          ++total;
          if (c.regression) ++regressions;
          if (c.regression || c.improved || opt->verbose) fmt::print(Out(), "{}\n", c.Describe());
        }
      }
      if (!opt->junit.empty()) WriteTextFile(opt->junit, report::JUnitXml(results));
      if (regressions > 0) {
        fmt::print(Out(), "aoval check: FAIL: {} of {} metrics worse than {} beyond tolerance\n", regressions, total,
                   opt->baseline);
        return int(kExitRegression);
      }
      fmt::print(Out(), "aoval check: PASS: {} metrics within tolerance of {}\n", total, opt->baseline);
      return int(kExitOk);
    };
  });
}

}  // namespace ao::cli
