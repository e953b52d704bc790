// The main job as a module (`aoval run` is its command line): G-buffer -> references under the
// `hbao` and `cosine` definitions (and the manifest's own) -> every screen-space method the run
// lists on the same G-buffer -> comparisons against both truths -> the error budget per method ->
// the time-versus-error ladder -> report, all in one results folder. The folder is assembled
// under a temporary name beside it and renamed into place at the end, so a failed run leaves no
// partial results folder.
#pragma once

#include <string>
#include <vector>

#include "ao/core/manifest.h"
#include "ao/hbao/hbao.h"
#include "ao/reference/gbuffer_render.h"

namespace ao::cli {

struct PipelineOptions {
  std::string sceneArgument;  // as given (recorded; names the scene in messages)
  std::string out;            // results folder
  std::string baseline;       // "" = no regression gate
  std::string simd = "auto";  // SelectSimdTarget's name
  std::string jsonPath;       // "" = no copy of run.json elsewhere
  int repeats = 5;            // timed runs of each method after one warm-up
  bool budget = true;         // the error budget (depth-layer truths, method variants)
  int threads = 0;            // recorded; the caller sets the thread limit
};

// Runs the pipeline on `scene` (its manifest already carries every command-line overlay) and
// returns the exit code: kExitOk, or kExitRegression when the baseline finds a regression.
// Throws ao::Error (bad input, exit 1) or ao::UsageError (exit 2) before writing anything.
int RunPipeline(const ResolvedScene& scene, const PipelineOptions& options);

}  // namespace ao::cli
