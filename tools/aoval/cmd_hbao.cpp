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
#include "overlay.h"
#include "settings.h"

namespace ao::cli {

namespace {

struct HbaoArgs {
  std::string gbuffer, out, manifest, simd = "auto", implementation = "simd", method = "hbao";
  int repeat = 1;
  std::uint64_t seed = 1;
};

// A string option of the shared pipeline: checked with `parse`, written to every method's section
// (overlay.h, MethodSections), as the command line's choice for whichever method runs.
template <class Parse>
void AddPipelineOverlay(ManifestOverlay& overlay, CLI::App* sub, const std::string& name, const std::string& key,
                        const std::string& help, std::optional<std::string> HbaoSpec::*field, Parse parse) {
  overlay.Add<std::string>(sub, name, {"hbao." + key, "gtao." + key, "gtao_bitmask." + key, "sao." + key}, help,
                           [field, parse](Manifest& m, const std::string& v) {
                             parse(v);
                             for (HbaoSpec* h : MethodSections(m)) h->*field = v;
                           });
}
template <class T>
CLI::Option* AddPipelineNumber(ManifestOverlay& overlay, CLI::App* sub, const std::string& name, const std::string& key,
                               const std::string& help, std::optional<T> HbaoSpec::*field) {
  return overlay.Add<T>(sub, name, {"hbao." + key, "gtao." + key, "gtao_bitmask." + key, "sao." + key}, help,
                        [field](Manifest& m, const T& v) {
                          for (HbaoSpec* h : MethodSections(m)) h->*field = v;
                        });
}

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
  auto overlay = std::make_shared<ManifestOverlay>();
  CLI::App* sub = app.add_subcommand(
      "hbao", "Run CPU HBAO (Bavoil, Sainz, Dimitrov 2008), or with --method GTAO or SAO, on a G-buffer EXR");
  sub->alias("ssao");
  sub->add_option("--method", a->method, "hbao | gtao | gtao-bitmask | sao (default hbao)");
  sub->add_option("GBUFFER", a->gbuffer, "G-buffer EXR (from `aoval gbuffer` or your engine)")->required();
  sub->add_option("--out", a->out, "Output AO EXR (channel Y = accessibility)")->required();
  sub->add_option("--manifest", a->manifest, "Take defaults from this manifest's \"ao\" and method sections");
  // Every option with a manifest key lays over the manifest (overlay.h): the settings then come
  // from it through settings.h, as in `aoval run`.
  ManifestOverlay& ov = *overlay;
  AddPipelineNumber<int>(ov, sub, "--directions", "directions", "Directions Nd, GTAO: slices (default 6)",
                         &HbaoSpec::directions)
      ->check(CLI::Range(1, 256));
  AddPipelineNumber<int>(ov, sub, "--steps", "steps", "Steps per direction Ns, GTAO: per side (default 6)",
                         &HbaoSpec::steps)
      ->check(CLI::Range(1, 1024));
  AddRadiusOverlay(ov, sub,
                   "AO radius R in world units, or inf (default: the manifest's, else the G-buffer's aoval:aoRadius)");
  AddPipelineNumber<double>(ov, sub, "--max-radius-px", "max_radius_px",
                            "Maximum projected radius in AO pixels (default 64)", &HbaoSpec::maxRadiusPx);
  ov.Add<double>(sub, "--angle-bias-deg", {"hbao.angle_bias_deg"}, "hbao: angle bias in degrees, [0, 90) (default 0)",
                 [](Manifest& m, double v) { m.hbao.angleBiasDeg = v; });
  ov.AddChecked(
      sub, "--falloff", "hbao.falloff", "hbao: none | quadratic | linear | power:p (default quadratic)", Falloff::Parse,
      [](Manifest & m) -> auto& { return m.hbao.falloff; });
  AddPipelineOverlay(ov, sub, "--resolution", "resolution", "AO resolution: full | half (default half)",
                     &HbaoSpec::resolution, ParseHbaoResolution);
  AddPipelineNumber<int>(ov, sub, "--blur-radius", "blur_radius", "Blur radius in pixels, 0 = off (default 7: 15x15)",
                         &HbaoSpec::blurRadius);
  AddPipelineNumber<double>(ov, sub, "--blur-sharpness", "blur_sharpness", "Blur depth sharpness (default 16)",
                            &HbaoSpec::blurSharpness);
  AddPipelineOverlay(ov, sub, "--normals", "normals", "gbuffer | reconstruct (for --tangent normal; default gbuffer)",
                     &HbaoSpec::normals, ParseHbaoNormals);
  AddPipelineOverlay(ov, sub, "--tangent", "tangent", "gradient | normal (default gradient)", &HbaoSpec::tangent,
                     ParseHbaoTangent);
  AddPipelineOverlay(ov, sub, "--pattern", "pattern", "Rotation/jitter pattern: none | NxN (default 4x4)",
                     &HbaoSpec::pattern, ParseHbaoPattern);
  AddPipelineOverlay(ov, sub, "--offscreen", "offscreen",
                     "unoccluded | clamp (default unoccluded: never invents occlusion)", &HbaoSpec::offscreen,
                     ParseHbaoOffscreen);
  ov.Add<std::string>(
      sub, "--thickness", {"gtao_bitmask.thickness"},
      "gtao-bitmask: occluder thickness, world units or inf (default: half the radius)",
      [](Manifest& m, const std::string& v) { m.gtaoBitmask.thickness = ParseRadiusText(v, "--thickness"); });
  ov.Add<int>(sub, "--sectors", {"gtao_bitmask.sectors"}, "gtao-bitmask: sectors per slice (default 32)",
              [](Manifest& m, int v) { m.gtaoBitmask.sectors = v; })
      ->check(CLI::Range(1, 32));
  ov.Add<int>(sub, "--samples", {"sao.samples"}, "sao: spiral samples per pixel (default 16)", [](Manifest& m, int v) {
      m.sao.samples = v;
    })->check(CLI::Range(1, 1024));
  ov.Add<double>(sub, "--spiral-turns", {"sao.spiral_turns"}, "sao: turns of the spiral (default 7)",
                 [](Manifest& m, double v) { m.sao.spiralTurns = v; });
  ov.Add<double>(sub, "--sao-bias", {"sao.bias"}, "sao: bias subtracted from n.v (default 0.1)",
                 [](Manifest& m, double v) { m.sao.bias = v; });
  ov.Add<double>(sub, "--intensity", {"sao.intensity"}, "sao: intensity (default 1)",
                 [](Manifest& m, double v) { m.sao.intensity = v; });
  sub->add_option("--simd", a->simd, "auto | scalar | sse4 | avx2 | avx3 (default auto)");
  sub->add_option("--implementation", a->implementation, "simd | scalar-twin (the plain C++ twin; default simd)");
  sub->add_option("--seed", a->seed, "Seed of the rotation/jitter pattern (default 1)");
  // One name and one rule with `aoval run --repeats`: one untimed warm-up, then N timed runs.
  sub->add_option("--repeats,--repeat", a->repeat,
                  "Timed runs after one untimed warm-up (median and spread in the JSON; default 1)")
      ->check(CLI::Range(1, 1000));
  sub->callback([a, overlay, &global, &run] {
    run = [=, &global] {
      const SsaoMethod method = ParseOption("--method", [&] { return ParseSsaoMethod(a->method); });
      const ManifestOverlay& options = *overlay;
      options.Check();
      const bool gtaoOnly = options.Given("--thickness") || options.Given("--sectors");
      const bool saoOnly = options.Given("--samples") || options.Given("--spiral-turns") ||
                           options.Given("--sao-bias") || options.Given("--intensity");
      if ((options.Given("--angle-bias-deg") || options.Given("--falloff")) && method != SsaoMethod::kHbao)
        throw UsageError(
            "--angle-bias-deg and --falloff are options of --method hbao: only HBAO takes an angle bias "
            "and a falloff");
      if (gtaoOnly && method != SsaoMethod::kGtaoBitmask)
        throw UsageError("--thickness and --sectors are options of --method gtao-bitmask");
      if (saoOnly && method != SsaoMethod::kSao)
        throw UsageError("--samples, --spiral-turns, --sao-bias and --intensity are options of --method sao");
      // Defaults < the manifest's ao and method sections (--manifest) < the options, all in one
      // manifest. Where R comes from: it sets the scale of everything, so it is never silently 1.
      Manifest m = a->manifest.empty() ? Manifest{} : LoadManifest(a->manifest);
      std::string radiusFrom = MethodSection(m, method).radius || m.ao.radius ? "manifest" : "";
      options.ApplyTo(m);
      if (options.Given("--radius")) radiusFrom = "command line";
      HbaoSettings s = MethodSettingsFromManifest(m, method, HbaoSettings{}.radiusWorld);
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
