// `aoval run SCENE --out DIR`: the main job (pipeline.h). This file is its command line: the
// options, laid over the manifest, and the call.
#include <fmt/format.h>

#include <memory>
#include <optional>

#include "ao/core/manifest.h"
#include "ao/core/parallel.h"
#include "cli.h"
#include "commands.h"
#include "pipeline.h"
#include "settings.h"

namespace ao::cli {

namespace {

struct RunArgs {
  std::string scene, out, resolution, simd = "auto", baseline, radius, methods;
  std::int64_t spp = 0;
  double stderrTarget = -1.0, timeBudgetS = -1.0;
  std::uint64_t seed = 0;
  int repeats = 5;
  bool noBudget = false;
};

}  // namespace

void AddRunCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand(
      "run",
      "The main job: G-buffer, references (hbao and cosine definitions), HBAO (and the other methods listed), "
      "comparisons, error budget and report in DIR");
  sub->add_option("SCENE", a->scene, "Manifest (.json), model (.gltf/.glb/.obj) or builtin:NAME?k=v")->required();
  sub->add_option("--out", a->out, "Results folder (created; an earlier aoval results folder is replaced)")->required();
  sub->add_option("--resolution", a->resolution, "WxH, overriding the manifest");
  auto* oRadius =
      sub->add_option("--radius", a->radius, "AO radius for both sides, world units or inf (overrides the manifest)");
  auto* oSpp =
      sub->add_option("--spp", a->spp, "Reference samples per pixel (cap when adaptive; default: manifest, else 1024)");
  auto* oTarget =
      sub->add_option("--stderr-target", a->stderrTarget, "Reference per-pixel standard-error target (0 = fixed spp)");
  auto* oBudget = sub->add_option("--time-budget", a->timeBudgetS, "Seconds per reference definition (0 = none)");
  auto* oSeed = sub->add_option("--seed", a->seed, "Reference seed (default: manifest, else 1)");
  auto* oMethods = sub->add_option("--methods", a->methods,
                                   "Screen-space methods, comma-separated: hbao,gtao,gtao-bitmask,sao or all "
                                   "(default: the manifest's \"methods\", else hbao)");
  sub->add_option("--simd", a->simd, "SIMD target of the methods: auto | scalar | sse4 | avx2 | avx3");
  sub->add_option("--repeats", a->repeats, "Timed runs of each method after one warm-up (median and spread recorded)")
      ->check(CLI::Range(1, 1000));
  sub->add_flag("--no-budget", a->noBudget,
                "Skip the error budget (depth-layer references and method variants; on by default)");
  sub->add_option("--baseline", a->baseline, "Baseline JSON: adds the regression gate (exit 3 on a regression)");
  sub->callback([a, &global, &run, oRadius, oSpp, oTarget, oBudget, oSeed, oMethods] {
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
      if (oMethods->count()) o.methods = ParseMethodList(a->methods, "--methods");
      std::optional<std::array<int, 2>> res;
      if (!a->resolution.empty()) res = ParseOption("--resolution", [&] { return ParseResolution(a->resolution); });
      ResolvedScene scene = ResolveScene(ManifestFromArgument(a->scene), res);
      // The options lay over the manifest; everything downstream reads only the manifest.
      Manifest& m = scene.manifest;
      if (oRadius->count()) {
        const double r = ParseOption("--radius", [&] { return ParseRadiusText(a->radius, "--radius"); });
        m.ao.radius = r;
        m.hbao.radius = r;
        for (MethodSpec* spec : {&m.gtao, &m.gtaoBitmask, &m.sao}) spec->common.radius = r;
      }
      if (oSpp->count()) m.reference.spp = a->spp;
      if (oTarget->count()) m.reference.stderrTarget = a->stderrTarget;
      if (oBudget->count()) m.reference.timeBudgetS = a->timeBudgetS;
      if (oSeed->count()) m.reference.seed = a->seed;
      // The default demo keeps its reference affordable on two cores without a manifest.
      if (!m.reference.spp) m.reference.spp = 1024;
      return RunPipeline(scene, o);
    };
  });
}

}  // namespace ao::cli
