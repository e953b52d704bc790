// The error budget (DESIGN.md §8, issue 10): why a screen-space method is wrong. Six signed
// component images that sum to the method's total error against the scene reference exactly, each
// with its metrics per region and "RMSE without this component". This module only composes images
// it is given; tools/aoval/budget_run.h computes them (depth-layer references, HBAO variants).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/report/metrics.h"
#include "ao/report/regions.h"

namespace ao::report {

// One component: JSON key, name for tables, its formula, what it is, what removes it, and its
// colour (the same in every chart and legend of the report).
struct BudgetComponentInfo {
  const char* key;
  const char* name;
  const char* formula;
  const char* what;
  const char* removedBy;
  const char* colour;  // #rrggbb
};
// The six components in order: thickness, off_screen, model, sampling, resolution, filtering.
const std::vector<BudgetComponentInfo>& BudgetComponents();

// The images of one budget (borrowed; all the same size). The three references are Monte Carlo
// images with their stdError planes; the method's four are deterministic.
struct BudgetInputs {
  const AoImage* sceneRef = nullptr;   // R_scene
  const AoImage* guardRef = nullptr;   // R_guard (R_layer again when the guard band is 0)
  const AoImage* layerRef = nullptr;   // R_layer
  const Plane* converged = nullptr;    // X_conv: converged sampling, full resolution, no blur
  const Plane* raw = nullptr;          // X_raw: the run's sampling, full resolution, no blur
  const Plane* resolution = nullptr;   // X_res: the run's resolution and upsampling, no blur
  const Plane* final = nullptr;        // X: the run's output
  const AoImage* cosineRef = nullptr;  // optional: R_scene under `cosine`, for the definition error
};

struct BudgetRegion {
  std::string name, description;
  bool available = false;
  ErrorStats total;                    // X - R_scene against R_scene's noise
  std::vector<ErrorStats> components;  // order of BudgetComponents(); noise = the bound below
  std::vector<double> rmseWithout;     // RMSE(total - component)
  ErrorStats definition;               // R_scene(hbao) - R_scene(cosine); pixels 0 without cosineRef
};

struct Budget {
  int width = 0, height = 0;
  std::vector<Plane> components;  // signed, order of BudgetComponents(); 0 on sky
  // Per-pixel bound on each component's standard error: the references' errors added in
  // quadrature as if independent. They share their sample sequences (same seed, same pixel), so
  // a difference of two is less noisy than this; bias_se and the noise RMS are upper bounds.
  std::vector<Plane> stdErrorBound;
  Plane total;       // X - R_scene, 0 on sky
  Plane definition;  // R_scene - R_cosine (empty without cosineRef): beside the six, not among them
  Mask valid;
  std::vector<BudgetRegion> regions;  // order of ComputeRegions
};

// Components in double, stored as float; total the same. Throws ao::Error when an image is
// missing, sizes differ or a value is not finite. Deterministic.
Budget ComputeBudget(const BudgetInputs& in, const GBuffer& gbuffer, const RegionSettings& regions);

// {"components": [{key, name, formula, what, removed_by, colour}], "region_order": [...],
//  "regions": {name: {"pixels", "description", "total": {rmse, bias, bias_se, mean_square},
//                     "components": {key: {rmse, bias, bias_se_bound, mean_square, noise_rms_bound,
//                                          rmse_without}}}}}
// No inf/NaN. `extra` (an object) is merged in at the top level (settings, images, timings).
nlohmann::json BudgetJson(const Budget& budget, const nlohmann::json& extra = nlohmann::json::object());

// Writes DIR/<key>.png (signed error map, scale `signedScale`), DIR/<key>.exr (channel Y) for each
// component and the definition error, and DIR/budget.json (BudgetJson with "images" naming the
// PNGs relative to DIR's parent, i.e. "budget/<key>.png" for DIR = results/budget, and the
// "signed_scale"). Returns the JSON written. Each file atomically.
nlohmann::json WriteBudget(const std::string& dir, const Budget& budget, const nlohmann::json& extra,
                           double signedScale);

// A horizontal stacked bar per available region: each component's mean square as a segment in
// its colour (components overlap, so the bar is not the total), the total's MSE as a black tick,
// a <title> per segment. Inline SVG; "" when the JSON has no region with pixels.
std::string BudgetBarsSvg(const nlohmann::json& budget);

// The budget table of one region as GitHub-flavoured Markdown rows (for summary.md).
std::string BudgetMarkdown(const nlohmann::json& budget);

}  // namespace ao::report
