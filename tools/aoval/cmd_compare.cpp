// `aoval compare TEST.exr REF.exr`: every metric per region, error maps, metrics JSON (issue 5 item 1).
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "ao/core/ao_image_input.h"
#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/core/run_record.h"
#include "ao/report/compare.h"
#include "cli.h"
#include "commands.h"

namespace ao::cli {
namespace {

struct CompareOptions {
  std::string testPath, referencePath, gbufferPath, outDir, scene, label;
  double radius = std::numeric_limits<double>::infinity();
  report::CompareSettings settings;
  std::string channel, testChannel, refChannel, transfer;
};

// The AO radius R (world units, > 0, may be +inf) an image says it was made with, if it says. The
// reference writes aoval:radius ("inf" for an unbounded R); `aoval hbao` writes its settings as
// JSON in aoval:settings, whose "radius" is R.
std::optional<double> RadiusFromAttributes(const AoImage& img) {
  if (const auto it = img.attributes.find("radius"); it != img.attributes.end()) {
    try {
      const double r = std::stod(it->second);
      if (r > 0) return r;
    } catch (const std::exception&) {
    }
  }
  if (const auto it = img.attributes.find("settings"); it != img.attributes.end()) {
    const nlohmann::json j = nlohmann::json::parse(it->second, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("radius") && j["radius"].is_number() && j["radius"].get<double>() > 0)
      return j["radius"].get<double>();
  }
  return std::nullopt;
}

}  // namespace

void AddCompareCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto opt = std::make_shared<CompareOptions>();
  CLI::App* sub = app.add_subcommand(
      "compare",
      "Compare TEST.exr with REF.exr: MAE, RMSE, bias, max, p95/p99, PSNR, SSIM, noise-aware MSE per region");
  sub->add_option("test", opt->testPath, "AO EXR under test (channel Y)")->required();
  sub->add_option("reference", opt->referencePath, "Reference AO EXR (Y; stderr and spp when ray traced)")->required();
  sub->add_option("--gbuffer", opt->gbufferPath, "G-buffer EXR: masks sky by id and enables the regions");
  sub->add_option("--out-dir", opt->outDir, "Write metrics.json, previews, error PNGs and EXRs into DIR");
  sub->add_option("--radius", opt->radius,
                  "AO radius (world units) for the border band (default: the radius REF, then TEST, then the "
                  "G-buffer was made with; unknown: --max-radius-px)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--channel", opt->channel,
                  "Channel holding A in both inputs (default Y, aoval's; e.g. ViewLayer.AO.R for Blender Cycles' "
                  "multilayer EXR; R, G, B or A for PNG/TIFF/JPEG)");
  sub->add_option("--test-channel", opt->testChannel, "Channel of TEST only (overrides --channel)");
  sub->add_option("--reference-channel", opt->refChannel, "Channel of REF only (overrides --channel)");
  sub->add_option("--transfer", opt->transfer,
                  "How PNG/TIFF/JPEG inputs encode A: linear (the stored value) or srgb; required for them, "
                  "ignored for EXR");
  sub->add_option("--scene", opt->scene, "Scene name recorded in the JSON (baselines are keyed by scene/label)");
  sub->add_option("--label", opt->label, "Comparison label (default: TEST-vs-REF file stems)");
  sub->add_option("--edge-jump", opt->settings.regions.edgeRelativeJump,
                  "Relative depth jump of a depth edge (default 0.1)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--edge-band", opt->settings.regions.edgeBandPx,
                  "Half-width of the depth-edge band in px (default 4)")
      ->check(CLI::Range(0, 256));
  sub->add_option("--max-radius-px", opt->settings.regions.maxRadiusPx,
                  "Clamp of the projected radius in px (default 64)")
      ->check(CLI::Range(1.0, 1e6));
  sub->add_option("--thin-px", opt->settings.regions.thinMaxPx, "Widest run counted as thin geometry, px (default 3)")
      ->check(CLI::Range(1, 64));
  sub->add_option("--signed-scale", opt->settings.signedScale, "Signed error map spans [-s, s] (default 0.25)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--abs-scale", opt->settings.absScale, "Absolute error map spans [0, s] (default 0.25)")
      ->check(CLI::PositiveNumber);
  sub->callback([opt, &global, &run] {
    run = [opt, &global] {
      RequireInput(opt->testPath);
      RequireInput(opt->referencePath);
      if (!opt->gbufferPath.empty()) RequireInput(opt->gbufferPath);
      AoInputOptions testIn, refIn;
      const std::string both = opt->channel.empty() ? "Y" : opt->channel;
      testIn.channel = opt->testChannel.empty() ? both : opt->testChannel;
      refIn.channel = opt->refChannel.empty() ? both : opt->refChannel;
      if (!opt->transfer.empty()) testIn.transfer = refIn.transfer = ParseAoTransfer(opt->transfer, "--transfer");
      const AoImage test = ReadAoInput(opt->testPath, testIn);
      const AoImage ref = ReadAoInput(opt->referencePath, refIn);

      std::unique_ptr<GBuffer> gbuffer;
      if (!opt->gbufferPath.empty()) gbuffer = std::make_unique<GBuffer>(ReadGBuffer(opt->gbufferPath));
      report::CompareSettings settings = opt->settings;
      // --radius, else the reference's R, the test image's, the G-buffer's (aoval gbuffer writes the
      // HBAO radius), else unknown: the border band is then --max-radius-px wide.
      std::optional<double> radius;
      if (std::isfinite(opt->radius)) radius = opt->radius;
      if (!radius) radius = RadiusFromAttributes(ref);
      if (!radius) radius = RadiusFromAttributes(test);
      if (!radius && gbuffer && gbuffer->aoRadiusWorld && *gbuffer->aoRadiusWorld > 0) radius = gbuffer->aoRadiusWorld;
      settings.regions.radiusWorld = radius.value_or(report::RegionSettings::kUnknownRadius);
      report::CompareLabels labels;
      labels.scene = opt->scene;
      labels.testPath = opt->testPath;
      labels.referencePath = opt->referencePath;
      labels.gbufferPath = opt->gbufferPath;
      labels.testName = std::filesystem::path(opt->testPath).stem().string();
      labels.referenceName = std::filesystem::path(opt->referencePath).stem().string();
      labels.label = opt->label.empty() ? labels.testName + "-vs-" + labels.referenceName : opt->label;
      report::Comparison c;
      nlohmann::json j;
      if (!opt->outDir.empty()) {
        j = report::WriteComparison(opt->outDir, test, ref, gbuffer.get(), settings, labels, &c);
      } else {
        c = report::Compare(test, ref, gbuffer.get(), settings, labels);
        j = report::ComparisonJson(c, settings, labels);
      }
      if (!global.jsonPath.empty()) WriteJson(global.jsonPath, j);
      Out() << report::FormatSummary(c, labels);
      return 0;
    };
  });
}

}  // namespace ao::cli
