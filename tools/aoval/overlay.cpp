// Command-line options over the manifest (overlay.h).
#include "overlay.h"

#include "ao/core/manifest.h"
#include "cli.h"
#include "settings.h"

namespace ao::cli {

void ManifestOverlay::ApplyTo(Manifest& m) const {
  for (const Entry& e : entries_) {
    if (!e.option->count()) continue;
    ParseOption(e.name.c_str(), [&] { e.apply(m); });
    for (const std::string& key : e.keys) m.setBy[key] = e.name;
  }
}

void ManifestOverlay::Check() const {
  Manifest scratch;
  ApplyTo(scratch);
}

bool ManifestOverlay::Given(const std::string& name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return e.option->count() > 0;
  return false;
}

void AddSceneOverlays(ManifestOverlay& overlay, CLI::App* sub) {
  overlay.Add<std::string>(sub, "--resolution", {"resolution"}, "WxH, overriding the manifest",
                           [](Manifest& m, const std::string& v) { m.resolution = ParseResolution(v); });
  AddRadiusOverlay(overlay, sub, "AO radius for both sides, world units or inf (overrides the manifest)");
}

void AddRadiusOverlay(ManifestOverlay& overlay, CLI::App* sub, const std::string& help) {
  overlay.Add<std::string>(sub, "--radius",
                           {"ao.radius", "hbao.radius", "gtao.radius", "gtao_bitmask.radius", "sao.radius"}, help,
                           [](Manifest& m, const std::string& v) {
                             const double r = ParseRadiusText(v, "--radius");
                             m.ao.radius = r;
                             for (HbaoSpec* h : MethodSections(m)) h->radius = r;
                           });
}

void AddReferenceOverlays(ManifestOverlay& overlay, CLI::App* sub) {
  overlay
      .Add<std::int64_t>(sub, "--spp", {"reference.spp"},
                         "Reference samples per pixel: the count, or the cap when adaptive (default: manifest, else "
                         "1024)",
                         [](Manifest& m, std::int64_t v) { m.reference.spp = v; })
      ->check(CLI::Range(std::int64_t(1), (std::int64_t(1) << 31) - 1));
  overlay.Add<double>(sub, "--stderr-target", {"reference.stderr_target"},
                      "Adaptive: per-pixel standard-error target (0 = fixed spp)",
                      [](Manifest& m, double v) { m.reference.stderrTarget = v; });
  overlay.Add<double>(sub, "--time-budget", {"reference.time_budget_s"},
                      "Seconds per reference; no new round starts after it (0 = none)",
                      [](Manifest& m, double v) { m.reference.timeBudgetS = v; });
  overlay.Add<std::uint64_t>(sub, "--seed", {"reference.seed"},
                             "Seed of the Owen scrambles (default: manifest, else 1)",
                             [](Manifest& m, std::uint64_t v) { m.reference.seed = v; });
}

std::vector<HbaoSpec*> MethodSections(Manifest& m) {
  return {&m.hbao, &m.gtao.common, &m.gtaoBitmask.common, &m.sao.common};
}

}  // namespace ao::cli
