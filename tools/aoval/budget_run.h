// Computes the images of the error budget (DESIGN.md §8, ao/report/budget.h) for an HBAO run: the
// depth-layer truths R_layer and R_guard (Embree on the G-buffer's heightfield) and HBAO's
// converged, raw and resolution variants on the same G-buffer. `aoval run` calls it by default.
#pragma once

#include <vector>

#include "ao/core/gbuffer.h"
#include "ao/hbao/hbao.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"

namespace ao::cli {

struct BudgetRunSettings {
  int guardBandPx = -1;                // default -1 = AutoGuardBand; >= 0 px per side otherwise
  double convergenceTolerance = -1.0;  // default -1 = auto; > 0: X_conv is reached when doubling the
                                       // directions and steps changes the image by an RMS below this
  int maxDirections = 96;              // caps of the doubling, [1, 256] and [1, 1024]: the
                                       // last doubling costs as much as all before it; on the
                                       // demo 48 -> 96 changes the image by 2.0e-3 RMS
  int maxSteps = 96;
  bool traceWholeGuard = false;  // default false; true traces R_guard at every pixel (tests)
  int referenceDivisor = 4;      // default 4, [1, 64]: R_layer and R_guard take 1/this of the
                                 // scene reference's samples (adaptive: its target times the
                                 // square root), so their standard errors are about twice
                                 // R_scene's at 4 -- the budget's terms are >= 0.01 where they
                                 // matter, and the depth layer's dense mesh traces ~2.4x slower
                                 // per ray than the demo scene (measured), so full count would
                                 // triple the run's time
};

// The guard band g (pixels per side) that holds every occluder HBAO could reach: the largest
// projected AO radius over the G-buffer's geometry, in full-resolution pixels, clamped to HBAO's
// cap (max_radius_px, doubled at half resolution); 0 for an image without geometry.
int AutoGuardBand(const GBuffer& gbuffer, const HbaoSettings& hbao);

// The auto tolerance: the RMS standard error of the scene reference (a sampling change below it
// cannot be told from the truth's noise), at least 2e-3 (on the demo, doubling 48x48 to 64x64 still
// changes the image by 1.9e-3 RMS; each doubling roughly halves the change).
double AutoConvergenceTolerance(double sceneRmsStderr);

struct ConvergenceLevel {
  int directions = 0, steps = 0;
  double rmsChange = 0.0;  // RMS over geometry pixels of the change from the previous level (0 first)
};

struct BudgetRun {
  int guardBandPx = 0;
  ReferenceResult layer;  // R_layer
  ReferenceResult guard;  // R_guard, cropped back to the image (== layer when guardBandPx == 0)
  HbaoResult converged;   // X_conv: full resolution, no blur, the last level below
  HbaoResult raw;         // X_raw: the run's sampling, full resolution, no blur
  HbaoResult resolution;  // X_res: the run's resolution and upsampling, no blur
  HbaoSettings convergedSettings;
  ReferenceSettings layerSettings;        // what R_layer and R_guard used
  std::vector<ConvergenceLevel> levels;   // from the run's (directions, steps), doubling both
  bool convergedWithinTolerance = false;  // false when the caps stopped the doubling first
  double tolerance = 0.0;
  double layerMs = 0.0, guardMs = 0.0, hbaoMs = 0.0;
  std::int64_t guardTracedPixels = 0;  // R_guard is traced only where a pixel's projected radius
                                       // reaches the edge; elsewhere it is R_layer (same rays, layer)
};

// The two halves of RunBudget, for runs of several methods: the depth-layer truths depend only on
// the reference's definition and on the reach of the methods that use it (the guard band is the
// largest AutoGuardBand of `methods`, R_guard traced where any of them reaches the edge), so they are
// traced once per definition; the variants (X_res, X_raw, X_conv) are per method. The first fills
// guardBandPx, layer, guard, layerSettings, layerMs, guardMs and guardTracedPixels of its result;
// the second fills the rest of `out` (tolerance: as RunBudget's). For SAO the doubling doubles the
// spiral samples (capped at 1024) and levels[].directions holds them (steps 0).
BudgetRun RunBudgetReferences(const RayScene& scene, const GBuffer& gbuffer, const GBufferOptions& gopt,
                              const std::vector<HbaoSettings>& methods, const ReferenceSettings& reference,
                              const BudgetRunSettings& settings = {});
void RunBudgetVariants(const GBuffer& gbuffer, const HbaoSettings& method, double sceneRmsStderr,
                       const BudgetRunSettings& settings, BudgetRun& out);

// `scene`: the run's RayScene (renders the guard band's G-buffer); `gbuffer`: the run's, rendered
// from `scene` with `gopt`; `reference`: the scene reference's settings (R_layer and R_guard use the
// same definition, sampler, seed and stopping rule, paired pixel by pixel with R_scene);
// `sceneRmsStderr` feeds the auto tolerance. Progress on stderr. Deterministic for any thread count.
BudgetRun RunBudget(const RayScene& scene, const GBuffer& gbuffer, const GBufferOptions& gopt, const HbaoSettings& hbao,
                    const ReferenceSettings& reference, double sceneRmsStderr, const BudgetRunSettings& settings = {});

}  // namespace ao::cli
