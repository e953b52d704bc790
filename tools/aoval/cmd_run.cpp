// `aoval run SCENE --out DIR`: the main job (pipeline.h). This file is its command line: the
// options, laid over the manifest, and the call.
#include <fmt/format.h>

#include <memory>
#include <optional>

#include "ao/core/manifest.h"
#include "ao/core/parallel.h"
#include "cli.h"
#include "commands.h"
#include "overlay.h"
#include "pipeline.h"
#include "settings.h"

namespace ao::cli {

namespace {

struct RunArgs {
  std::string scene, out, simd = "auto", baseline;
  int repeats = 5;
  bool noBudget = false;
};

}  // namespace

void AddRunCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto a = std::make_shared<RunArgs>();
  auto overlay = std::make_shared<ManifestOverlay>();
  CLI::App* sub = app.add_subcommand(
      "run",
      "The main job: G-buffer, references (hbao and cosine definitions), HBAO (and the other methods listed), "
      "comparisons, error budget and report in DIR");
  sub->add_option("SCENE", a->scene, "Manifest (.json), model (.gltf/.glb/.obj) or builtin:NAME?k=v")->required();
  sub->add_option("--out", a->out, "Results folder (created; an earlier aoval results folder is replaced)")->required();
  AddSceneOverlays(*overlay, sub);
  AddReferenceOverlays(*overlay, sub);
  overlay->Add<std::string>(sub, "--methods", {"methods"},
                            "Screen-space methods, comma-separated: hbao,gtao,gtao-bitmask,sao or all "
                            "(default: the manifest's \"methods\", else hbao)",
                            [](Manifest& m, const std::string& v) {
                              m.methods.clear();
                              for (SsaoMethod method : ParseMethodList(v, "--methods"))
                                m.methods.push_back(Name(method));
                            });
  sub->add_option("--simd", a->simd, "SIMD target of the methods: auto | scalar | sse4 | avx2 | avx3");
  sub->add_option("--repeats", a->repeats, "Timed runs of each method after one warm-up (median and spread recorded)")
      ->check(CLI::Range(1, 1000));
  sub->add_flag("--no-budget", a->noBudget,
                "Skip the error budget (depth-layer references and method variants; on by default)");
  sub->add_option("--baseline", a->baseline, "Baseline JSON: adds the regression gate (exit 3 on a regression)");
  sub->callback([a, overlay, &global, &run] {
    run = [=, &global]() -> int {
      PipelineOptions o;
      o.sceneArgument = a->scene;
      o.out = a->out;
      o.baseline = a->baseline;
      o.simd = a->simd;
      o.jsonPath = global.jsonPath;
      o.repeats = a->repeats;
      o.budget = !a->noBudget;
      o.threads = global.threads > 0 ? global.threads : DefaultThreadCount();
      // The options lay over the manifest (overlay.h); everything downstream reads only the manifest.
      Manifest m = ManifestFromArgument(a->scene);
      overlay->ApplyTo(m);
      // The default demo keeps its reference affordable on two cores without a manifest.
      if (!m.reference.spp) m.reference.spp = 1024;
      return RunPipeline(ResolveScene(m, std::nullopt), o);
    };
  });
}

}  // namespace ao::cli
