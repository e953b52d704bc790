// `aoval report DIR --out report.html`: self-contained HTML, Markdown summary, JUnit (issue 5 item 4).
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <filesystem>
#include <memory>

#include "ao/core/error.h"
#include "ao/report/layout.h"
#include "ao/report/report.h"
#include "cli.h"
#include "commands.h"

namespace ao::cli {

void AddReportCommand(CLI::App& app, GlobalOptions&, RunFn& run) {
  auto dir = std::make_shared<std::string>();
  auto opt = std::make_shared<report::ReportOptions>();
  CLI::App* sub =
      app.add_subcommand("report", "Write one offline HTML report (and Markdown, JUnit) for a results folder");
  sub->add_option("dir", *dir, "Results folder (layout: docs/report.md)")->required();
  sub->add_option("--out", opt->htmlPath, "HTML file (default DIR/report.html)");
  sub->add_option("--markdown", opt->markdownPath, "Markdown summary for CI job pages");
  sub->add_option("--junit", opt->junitPath, "JUnit XML (needs --baseline)");
  sub->add_option("--baseline", opt->baselinePath, "Baseline JSON: adds the regression gate to the report");
  sub->callback([dir, opt, &run] {
    run = [dir, opt] {
      RequireInput(*dir, true);
      if (!opt->baselinePath.empty()) RequireInput(opt->baselinePath);
      report::ReportOptions o = *opt;
      if (o.htmlPath.empty()) o.htmlPath = (std::filesystem::path(*dir) / report::kReportHtml).string();
      const report::LoadedResults r = report::WriteReport(*dir, o);
      int regressions = 0;
      for (const report::CheckResult& c : r.checks) regressions += c.Regressions();
      fmt::print(Out(), "aoval report: {} ({} comparison(s){})\n", o.htmlPath, r.comparisons.size(),
                 r.sweep.is_null() ? "" : ", sweep curves");
      // The report is written either way; a failed gate is still signalled by the exit code.
      return regressions > 0 ? int(kExitRegression) : int(kExitOk);
    };
  });
}

}  // namespace ao::cli
