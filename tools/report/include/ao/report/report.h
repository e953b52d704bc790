// Report writers (issue 5 item 4): one self-contained offline HTML file (images as base64 PNG data
// URIs, inline SVG curves, a few lines of inline JS), a Markdown summary and JUnit XML, all read
// from a results folder laid out as layout.h says.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "ao/report/check.h"

namespace ao::report {

// A log-log line chart as inline SVG: axes with decade (and 2, 5) ticks, labels, legend.
struct PlotSeries {
  std::string name;                               // legend entry
  std::vector<std::pair<double, double>> points;  // (x, y), both > 0; drawn in the given order
  std::vector<std::string> pointLabels;           // empty, or one short label per point
  bool dashed = false;
};
struct PlotSpec {
  std::string title;
  std::string xLabel;  // e.g. "time per frame (ms)"
  std::string yLabel;  // e.g. "RMSE vs converged reference"
  std::vector<PlotSeries> series;
  std::vector<std::pair<double, std::string>> horizontalLines;  // (y > 0, label), dashed
  int widthPx = 720;
  int heightPx = 440;
};
// Returns an <svg> element; an empty string when no point or line is drawable (all <= 0).
std::string LogLogPlotSvg(const PlotSpec& spec);

// The time-versus-error chart of a sweep.json (layout.h): HBAO one series per (steps, resolution,
// blur) ordered by directions, the reference's spp ladder, its noise floor as a horizontal line.
PlotSpec SweepPlot(const nlohmann::json& sweep);

struct LoadedComparison {
  std::string folder;      // absolute or DIR-relative folder of the metrics.json
  std::string relFolder;   // relative to DIR, "." for DIR itself
  nlohmann::json metrics;  // the parsed metrics.json
};
struct LoadedResults {
  std::string dir;
  std::vector<LoadedComparison> comparisons;  // sorted by relFolder
  nlohmann::json run;                         // run.json or null
  nlohmann::json sweep;                       // sweep.json or null
  std::vector<std::string> credits;           // model credit lines to print
  std::vector<CheckResult> checks;            // filled when a baseline was applied
  std::string baselinePath;
};

// Reads DIR per layout.h. Throws ao::Error naming the file when a JSON file is malformed or DIR
// holds neither a metrics.json nor a sweep.json.
LoadedResults LoadResults(const std::string& dir);

// Applies `baselinePath` to every comparison (CheckMetrics); fills results.checks.
void ApplyBaseline(LoadedResults& results, const std::string& baselinePath);

std::string HtmlReport(const LoadedResults& results);       // complete document, no external refs
std::string MarkdownSummary(const LoadedResults& results);  // GitHub/GitLab-flavoured tables

// The credit line of a real model: reads LICENSE.md beside `modelPath` and returns the quoted text
// after "Credit" (or the file's title line); empty when there is no LICENSE.md.
std::string ModelCredit(const std::string& modelPath);

struct ReportOptions {
  std::string htmlPath;      // required
  std::string markdownPath;  // optional
  std::string junitPath;     // optional; needs baselinePath
  std::string baselinePath;  // optional
};
// LoadResults + ApplyBaseline + writers, each output written atomically. Returns the results so
// a caller can decide its exit code (e.g. kExitRegression when a check failed).
LoadedResults WriteReport(const std::string& dir, const ReportOptions& options);

}  // namespace ao::report
