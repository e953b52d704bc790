// The results-folder layout shared by `aoval compare`, `aoval run`, `aoval sweep` and `aoval report`.
// One place defines the names; docs/report.md shows the same tree for users.
//
//   DIR/
//     run.json                   optional: the run's record (scene, settings, timings); read for the title
//     gbuffer.exr                optional: the G-buffer the comparisons used
//     <images>.exr               optional: AO images (e.g. reference_hbao.exr, hbao.exr); not read by report
//     compare/<label>/           one folder per comparison (WriteComparison), e.g.
//                                  compare/hbao-vs-reference_hbao, compare/hbao-vs-reference_cosine,
//                                  compare/reference_cosine-vs-reference_hbao (the definition error)
//       metrics.json             every metric per region, settings, scales, relative image paths
//       test.png reference.png   accessibility previews
//       error_signed.png error_abs.png  colour-mapped errors (scales in metrics.json "error_maps")
//       error_signed.exr error_abs.exr  float errors, channel Y, 0 on sky
//     budget/                    optional (aoval run): the error budget (ao/report/budget.h)
//       budget.json              components per region, convergence levels, guard band, timings
//       <component>.png .exr     signed component images (thickness, off_screen, model, sampling,
//                                resolution, filtering, definition), scale in budget.json
//     sweep.json                 optional: time-versus-error points (format below); aoval run
//                                writes its HBAO direction ladder and the reference's rounds
//
// `aoval report DIR` collects every file named metrics.json at any depth under DIR (sorted by
// relative path, so the order is deterministic) plus DIR/sweep.json and DIR/run.json if present.
// `aoval compare --out-dir D` writes the comparison files directly into D (D/metrics.json, ...).
//
// sweep.json (written by `aoval sweep`, read by the report's curves):
//   { "scene": "...",
//     "metric": "rmse",                     the error axis of the curves (a key of the metric set)
//     "hbao": [ {"directions": 6, "steps": 6, "resolution": "half"|"full", "blur": true,
//                "time_ms": 3.1, "time_ms_spread": 0.2, "rmse": 0.03, ...more metrics}, ... ],
//     "reference": [ {"spp": 16, "time_ms": 900, "time_ms_spread": 10, "rmse": 0.05, ...}, ... ],
//     "reference_noise_floor": 0.002 }      RMS stderr of the converged reference (horizontal line)
//   Curves: HBAO one polyline per (steps, resolution, blur), points ordered by directions; the
//   reference one polyline ordered by spp. Points whose time or error is not > 0 are skipped
//   (log axes).
#pragma once

namespace ao::report {

inline constexpr const char* kRunRecordFile = "run.json";
inline constexpr const char* kGBufferFile = "gbuffer.exr";
inline constexpr const char* kCompareDir = "compare";  // DIR/compare/<label>/
inline constexpr const char* kMetricsFile = "metrics.json";
inline constexpr const char* kTestPng = "test.png";
inline constexpr const char* kReferencePng = "reference.png";
inline constexpr const char* kSignedErrorPng = "error_signed.png";
inline constexpr const char* kAbsErrorPng = "error_abs.png";
inline constexpr const char* kSignedErrorExr = "error_signed.exr";
inline constexpr const char* kAbsErrorExr = "error_abs.exr";
inline constexpr const char* kSweepFile = "sweep.json";
inline constexpr const char* kBudgetDir = "budget";  // DIR/budget/: budget.json, <component>.png/.exr
inline constexpr const char* kBudgetFile = "budget.json";
inline constexpr const char* kReportHtml = "report.html";
inline constexpr const char* kReportMarkdown = "summary.md";
inline constexpr const char* kReportJUnit = "junit.xml";

}  // namespace ao::report
