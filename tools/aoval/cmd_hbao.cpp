// `aoval hbao GBUFFER.exr --out hbao.exr`: CPU HBAO (hbao_cpu) on a G-buffer EXR, every parameter
// an option; defaults < the G-buffer's recorded radius (aoval:aoRadius) < the manifest's "ao" and
// "hbao" sections (--manifest) < the command line.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "ao/core/constants.h"
#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/core/manifest.h"
#include "ao/core/memory.h"
#include "ao/core/parallel.h"
#include "ao/core/run_record.h"
#include "ao/hbao/hbao.h"
#include "cli.h"
#include "commands.h"
#include "settings.h"

namespace ao::cli {

namespace {

struct HbaoArgs {
  std::string gbuffer, out, manifest;
  int directions = 0, steps = 0, blurRadius = 0, repeat = 1;
  double radius = 0, maxRadiusPx = 0, angleBiasDeg = 0, blurSharpness = 0;
  std::string falloff, resolution, normals, tangent, pattern, offscreen, simd = "auto", implementation = "simd";
  std::string method = "hbao", thickness;
  int sectors = 0, samples = 0;
  double spiralTurns = 0, saoBias = 0, intensity = 0;
  std::uint64_t seed = 1;
};

struct Stat {
  double median = 0, min = 0, max = 0;
};
Stat Summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.front(), v.back()};
}
nlohmann::json ToJson(const Stat& s) { return {{"median", s.median}, {"min", s.min}, {"max", s.max}}; }

}  // namespace

void AddHbaoCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto a = std::make_shared<HbaoArgs>();
  CLI::App* sub = app.add_subcommand(
      "hbao", "Run CPU HBAO (Bavoil, Sainz, Dimitrov 2008), or with --method GTAO or SAO, on a G-buffer EXR");
  sub->alias("ssao");
  auto* oMethod = sub->add_option("--method", a->method, "hbao | gtao | gtao-bitmask | sao (default hbao)");
  auto* oThickness = sub->add_option("--thickness", a->thickness,
                                     "gtao-bitmask: occluder thickness, world units or inf (default: half the radius)");
  auto* oSectors = sub->add_option("--sectors", a->sectors, "gtao-bitmask: sectors per slice (default 32)")
                       ->check(CLI::Range(1, 32));
  auto* oSamples = sub->add_option("--samples", a->samples, "sao: spiral samples per pixel (default 16)")
                       ->check(CLI::Range(1, 1024));
  auto* oTurns = sub->add_option("--spiral-turns", a->spiralTurns, "sao: turns of the spiral (default 7)");
  auto* oSaoBias = sub->add_option("--sao-bias", a->saoBias, "sao: bias subtracted from n.v (default 0.1)");
  auto* oIntensity = sub->add_option("--intensity", a->intensity, "sao: intensity (default 1)");
  sub->add_option("GBUFFER", a->gbuffer, "G-buffer EXR (from `aoval gbuffer` or your engine)")->required();
  sub->add_option("--out", a->out, "Output AO EXR (channel Y = accessibility)")->required();
  sub->add_option("--manifest", a->manifest, "Take defaults from this manifest's \"ao\" and \"hbao\" sections");
  auto* oDirections = sub->add_option("--directions", a->directions, "Directions Nd, GTAO: slices (default 6)")
                          ->check(CLI::Range(1, 256));
  auto* oSteps = sub->add_option("--steps", a->steps, "Steps per direction Ns, GTAO: per side (default 6)")
                     ->check(CLI::Range(1, 1024));
  auto* oRadius = sub->add_option(
      "--radius", a->radius,
      "AO radius R in world units, or inf (default: the manifest's, else the G-buffer's aoval:aoRadius)");
  auto* oMaxPx =
      sub->add_option("--max-radius-px", a->maxRadiusPx, "Maximum projected radius in AO pixels (default 64)");
  auto* oBias = sub->add_option("--angle-bias-deg", a->angleBiasDeg, "Angle bias in degrees, [0, 90) (default 0)");
  auto* oFalloff = sub->add_option("--falloff", a->falloff, "none | quadratic | linear | power:p (default quadratic)");
  auto* oRes = sub->add_option("--resolution", a->resolution, "AO resolution: full | half (default half)");
  auto* oBlurR = sub->add_option("--blur-radius", a->blurRadius, "Blur radius in pixels, 0 = off (default 7: 15x15)");
  auto* oBlurS = sub->add_option("--blur-sharpness", a->blurSharpness, "Blur depth sharpness (default 16)");
  auto* oNormals =
      sub->add_option("--normals", a->normals, "gbuffer | reconstruct (for --tangent normal; default gbuffer)");
  auto* oTangent = sub->add_option("--tangent", a->tangent, "gradient | normal (default gradient)");
  auto* oPattern = sub->add_option("--pattern", a->pattern, "Rotation/jitter pattern: none | NxN (default 4x4)");
  auto* oOff =
      sub->add_option("--offscreen", a->offscreen, "unoccluded | clamp (default unoccluded: never invents occlusion)");
  sub->add_option("--simd", a->simd, "auto | scalar | sse4 | avx2 | avx3 (default auto)");
  sub->add_option("--implementation", a->implementation, "simd | scalar-twin (the plain C++ twin; default simd)");
  sub->add_option("--seed", a->seed, "Seed of the rotation/jitter pattern (default 1)");
  // One name and one rule with `aoval run --repeats`: one untimed warm-up, then N timed runs.
  sub->add_option("--repeats,--repeat", a->repeat,
                  "Timed runs after one untimed warm-up (median and spread in the JSON; default 1)")
      ->check(CLI::Range(1, 1000));
  sub->callback([a, &global, &run, oDirections, oSteps, oRadius, oMaxPx, oBias, oFalloff, oRes, oBlurR, oBlurS,
                 oNormals, oTangent, oPattern, oOff, oMethod, oThickness, oSectors, oSamples, oTurns, oSaoBias,
                 oIntensity] {
    run = [=, &global] {
      const SsaoMethod method = ParseOption("--method", [&] { return ParseSsaoMethod(a->method); });
      HbaoSettings s;
      if (method != SsaoMethod::kHbao) {
        s.method = method;
        s.falloff = Falloff{};  // only HBAO has a falloff option
      }
      // Where R comes from: it sets the scale of everything, so it is never silently 1.
      std::string radiusFrom;
      // Manifest defaults first ("ao" supplies radius, falloff and bias unless "hbao" overrides).
      if (!a->manifest.empty()) {
        const Manifest m = LoadManifest(a->manifest);
        s = MethodSettingsFromManifest(m, method, s.radiusWorld);
        const bool fromSection = method == SsaoMethod::kHbao          ? bool(m.hbao.radius)
                                 : method == SsaoMethod::kGtao        ? bool(m.gtao.common.radius)
                                 : method == SsaoMethod::kGtaoBitmask ? bool(m.gtaoBitmask.common.radius)
                                                                      : bool(m.sao.common.radius);
        if (fromSection || m.ao.radius) radiusFrom = "manifest";
      }
      if (oDirections->count()) s.directions = a->directions;
      if (oSteps->count()) s.steps = a->steps;
      if (oRadius->count()) {
        s.radiusWorld = a->radius;
        radiusFrom = "command line";
      }
      if (oMaxPx->count()) s.maxRadiusPx = a->maxRadiusPx;
      if (oBias->count()) s.angleBiasRad = a->angleBiasDeg * kPi / 180.0;
      if (oFalloff->count()) s.falloff = ParseOption("--falloff", [&] { return Falloff::Parse(a->falloff); });
      if (oRes->count()) s.resolution = ParseOption("--resolution", [&] { return ParseHbaoResolution(a->resolution); });
      if (oBlurR->count()) s.blurRadius = a->blurRadius;
      if (oBlurS->count()) s.blurSharpness = a->blurSharpness;
      if (oNormals->count()) s.normals = ParseOption("--normals", [&] { return ParseHbaoNormals(a->normals); });
      if (oTangent->count()) s.tangent = ParseOption("--tangent", [&] { return ParseHbaoTangent(a->tangent); });
      if (oPattern->count()) s.patternSize = ParseOption("--pattern", [&] { return ParseHbaoPattern(a->pattern); });
      if (oOff->count()) s.offscreen = ParseOption("--offscreen", [&] { return ParseHbaoOffscreen(a->offscreen); });
      if (oThickness->count())
        s.gtao.thicknessWorld =
            ParseOption("--thickness", [&] { return ParseRadiusText(a->thickness, "--thickness"); });
      if (oSectors->count()) s.gtao.sectors = a->sectors;
      if (oSamples->count()) s.sao.samples = a->samples;
      if (oTurns->count()) s.sao.spiralTurns = a->spiralTurns;
      if (oSaoBias->count()) s.sao.bias = a->saoBias;
      if (oIntensity->count()) s.sao.intensity = a->intensity;
      const bool gtaoOnly = oThickness->count() || oSectors->count();
      const bool saoOnly = oSamples->count() || oTurns->count() || oSaoBias->count() || oIntensity->count();
      if ((oBias->count() || oFalloff->count()) && method != SsaoMethod::kHbao)
        throw UsageError(
            "--angle-bias-deg and --falloff are options of --method hbao: only HBAO takes an angle bias "
            "and a falloff");
      if (gtaoOnly && method != SsaoMethod::kGtaoBitmask)
        throw UsageError("--thickness and --sectors are options of --method gtao-bitmask");
      if (saoOnly && method != SsaoMethod::kSao)
        throw UsageError("--samples, --spiral-turns, --sao-bias and --intensity are options of --method sao");
      s.patternSeed = a->seed;
      if (a->implementation == "scalar-twin")
        s.implementation = HbaoImplementation::kScalarTwin;
      else if (a->implementation != "simd")
        throw UsageError(fmt::format("--implementation '{}' is not one of simd, scalar-twin", a->implementation));
      s.Validate();
      ParseOption("--simd", [&] { SelectSimdTarget(a->simd); });

      const double t0 = NowMs();
      const GBuffer g = ReadGBuffer(a->gbuffer);
      const double tRead = NowMs();
      if (radiusFrom.empty()) {
        // A G-buffer from `aoval gbuffer`/`aoval run` records the scene's radius; an engine's
        // usually does not, and 1 world unit is meaningless for a scene in centimetres.
        if (!g.aoRadiusWorld)
          throw Error(
              fmt::format("{}: the G-buffer does not record the scene's AO radius (header attribute "
                          "aoval:aoRadius); pass --radius R in the scene's world units, or --manifest "
                          "with an ao.radius",
                          a->gbuffer));
        s.radiusWorld = *g.aoRadiusWorld;
        radiusFrom = "gbuffer";
      }
      CheckMemory(EstimateHbaoBytes(g.Width(), g.Height(), s),
                  fmt::format("{} ({}x{}): {}", a->gbuffer, g.Width(), g.Height(), MethodDisplayName(s.method)));
      // One untimed warm-up (first-touch page faults, Highway's dispatch), then --repeats timed runs.
      HbaoTimingSeries times;
      const HbaoResult r = RunHbaoTimed(g, s, 1, a->repeat, times);
      const std::vector<double>&prep = times.prepare, &ao = times.ao, &up = times.upsample, &blur = times.blur,
            &total = times.total;
      AoImage image;
      image.accessibility = r.accessibility;
      image.attributes["producer"] = Name(s.method);
      image.attributes["simd_target"] = r.target;
      image.attributes["settings"] = HbaoSettingsJson(s).dump();
      const double tWriteStart = NowMs();
      WriteAoExr(a->out, image);
      const double tWrite = NowMs();

      double sum = 0.0, mn = 1.0, mx = 0.0;
      for (float v : r.accessibility.data) {
        sum += v;
        mn = std::min(mn, double(v));
        mx = std::max(mx, double(v));
      }
      const double mean = r.accessibility.data.empty() ? 1.0 : sum / double(r.accessibility.data.size());
      const Stat aoStat = Summarise(ao);
      if (!global.jsonPath.empty()) {
        nlohmann::json rec = NewRunRecord("hbao");
        rec["method"] = Name(s.method);
        rec["gbuffer"] = a->gbuffer;
        rec["out"] = a->out;
        if (!a->manifest.empty()) rec["manifest"] = a->manifest;
        rec["threads"] = global.threads > 0 ? global.threads : DefaultThreadCount();
        rec["simd_target"] = r.target;
        rec["simd_requested"] = a->simd;
        rec["seed"] = s.patternSeed;
        rec["radius_from"] = radiusFrom;        // "command line", "manifest" or "gbuffer" (aoval:aoRadius)
        rec["settings"] = HbaoSettingsJson(s);  // the one writer of HBAO settings (settings.h)
        rec["resolution"] = {g.Width(), g.Height()};
        rec["ao_resolution"] = {r.rawAccessibility.width, r.rawAccessibility.height};
        rec["results"] = {{"mean_accessibility", mean},
                          {"min_accessibility", mn},
                          {"max_accessibility", mx},
                          {"samples", r.samples},
                          {"ns_per_sample", r.samples > 0 ? aoStat.median * 1e6 / double(r.samples) : 0.0}};
        rec["timings_ms"] = {{"runs", int(ao.size())},
                             {"warmup_excluded", true},
                             {"read", tRead - t0},
                             {"prepare", ToJson(Summarise(prep))},
                             {"ao", ToJson(aoStat)},
                             {"upsample", ToJson(Summarise(up))},
                             {"blur", ToJson(Summarise(blur))},
                             {"total", ToJson(Summarise(total))},
                             {"write", tWrite - tWriteStart}};
        WriteJson(global.jsonPath, rec);
      }
      fmt::print(Out(), "wrote {} ({}x{}, AO at {}x{}, {} target, mean A {:.4f}, AO {:.2f} ms, total {:.2f} ms)\n",
                 a->out, g.Width(), g.Height(), r.rawAccessibility.width, r.rawAccessibility.height, r.target, mean,
                 aoStat.median, Summarise(total).median);
      return 0;
    };
  });
}

}  // namespace ao::cli
