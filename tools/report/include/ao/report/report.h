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

// A log-log line chart as inline SVG: axes with decade (and 2, 5) ticks, axis titles, a legend
// beside the frame naming each series, horizontal line and the Pareto front once. Series i is drawn
// in PlotSeriesStyle(i): a colour-blind-safe colour and a marker shape, no two series alike.
// Every point carries a <title> tooltip (series, label, x, y); point labels are placed in the first
// free spot of a few around their point and dropped when none is free, so they never overlap each
// other or a marker. Deterministic: the same spec gives the same bytes. Self-contained (no
// external references); points with x or y not finite and > 0 are skipped.
struct PlotSeries {
  std::string name;                               // legend entry and tooltip prefix
  std::vector<std::pair<double, double>> points;  // (x, y), both > 0; drawn in the given order
  std::vector<std::string> pointLabels;           // empty, or one short label per point
  bool dashed = false;                            // dashed line (e.g. a reference ladder)
};
struct PlotSpec {
  std::string title;
  std::string xLabel;  // e.g. "time per frame (ms)"; also names x in tooltips
  std::string yLabel;  // e.g. "RMSE vs converged reference"; also names y in tooltips
  std::vector<PlotSeries> series;
  std::vector<std::pair<double, std::string>> horizontalLines;  // (y > 0, label), dashed black
  // Marks the points no other point beats on both axes (ParetoFront) with a ring and a step line,
  // plus a legend entry. Meant for cost-versus-error plots where lower is better on both axes.
  bool markPareto = false;
  int widthPx = 960;   // >= 480 (smaller is raised); the legend takes at most 35% of it
  int heightPx = 560;  // >= 300; the SVG grows taller when the legend needs more rows
};
// Returns an <svg class="plot"> element; an empty string when no point is drawable.
// Structure, for tests and scripts: <path class="series" data-series="i">; each point a marker
// with class="pt", data-point="i:j" (series i, point j), data-marker and a <title>; each drawn
// label <text class="ptlabel" data-point="i:j" data-box="x0 y0 x1 y1"> (its estimated box, px);
// each front point a <circle class="pareto-ring" data-point="i:j">; the step line <path
// class="pareto">; each horizontal line class="hline".
std::string LogLogPlotSvg(const PlotSpec& spec);

struct SeriesStyle {
  const char* colour;  // "#RRGGBB" from Okabe & Ito's 8-colour palette (black first)
  const char* marker;  // circle, square, triangle, diamond, triangle-down or cross
};
// The style of series `seriesIndex` (>= 0): the colour cycles through 8, the marker shifts once
// per cycle, so the first 48 series all differ in (colour, marker).
SeriesStyle PlotSeriesStyle(int seriesIndex);

// The drawable points (x, y > 0, finite) not dominated by any other: no point has x' <= x and
// y' <= y with one of them strictly smaller. Returned as (series, point index), sorted; equal
// points are all kept.
std::vector<std::pair<int, int>> ParetoFront(const PlotSpec& spec);

// The time-versus-error chart of a sweep.json (layout.h): the reference's spp ladder first
// (dashed, black), HBAO one series per (steps, resolution, blur) ordered by directions, the
// reference's noise floor as a horizontal line, the Pareto front marked.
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
  nlohmann::json budget;                      // budget/budget.json or null (the first method's)
  // Every budget: budget/budget.json first, then budget/<method>/budget.json in run.json's
  // method order (aoval run with several methods); each with "folder", its path relative to DIR.
  std::vector<nlohmann::json> budgets;
  std::vector<std::string> credits;  // model credit lines to print
  std::vector<CheckResult> checks;   // filled when a baseline was applied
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
