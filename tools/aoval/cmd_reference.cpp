// `aoval reference SCENE --out ref.exr`: the ray-traced AO ground truth (Y, stderr, spp) with its
// JSON record; `--debug-pixel x,y` recomputes one pixel and prints its estimate and error.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/manifest.h"
#include "ao/core/memory.h"
#include "ao/core/parallel.h"
#include "ao/core/progress.h"
#include "ao/core/run_record.h"
#include "ao/reference/depth_layer.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "ao/reference/reference.h"
#include "cli.h"
#include "commands.h"
#include "overlay.h"
#include "settings.h"

namespace ao::cli {

namespace {

struct ReferenceArgs {
  std::string scene, out, debugPixel, sampler, falloffQuery;
  std::string occluders = "scene";
  int guardBand = 0;
  std::int64_t minSpp = 0;
  int replicates = 8, batch = 64;
};

std::array<int, 2> ParsePixel(const std::string& text) {
  int x = 0, y = 0;
  char c = 0;
  if (std::sscanf(text.c_str(), "%d,%d%c", &x, &y, &c) != 2)
    throw UsageError(fmt::format("--debug-pixel '{}' must be x,y", text));
  return {x, y};
}

}  // namespace

void AddReferenceCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto a = std::make_shared<ReferenceArgs>();
  auto overlay = std::make_shared<ManifestOverlay>();
  CLI::App* sub =
      app.add_subcommand("reference", "Ray-trace the AO ground truth of SCENE (EXR channels Y, stderr, spp)");
  sub->add_option("SCENE", a->scene,
                  "Manifest (.json), model (.gltf/.glb/.obj), builtin:NAME?k=v, or an engine's G-buffer (.exr, with "
                  "--occluders depth-layer: the depth-layer truth of its own depth)")
      ->required();
  auto* oOut = sub->add_option("--out", a->out, "Output EXR (Y = accessibility, stderr, spp)");
  // The options with a manifest key lay over the manifest (overlay.h) and follow its rules
  // (README, "AO definitions"): --falloff under --definition cosine is refused as ao.falloff is.
  AddSceneOverlays(*overlay, sub);
  overlay->Add<std::string>(
      sub, "--definition", {"ao.definition"},
      "hbao | cosine | mentalray | custom (default: the manifest's definition, else hbao)",
      [](Manifest& m, const std::string& v) {
        if (v != "hbao" && v != "cosine" && v != "mentalray" && v != "custom")
          throw UsageError(fmt::format("--definition '{}' is not one of hbao, cosine, mentalray, custom", v));
        m.ao.definition = v;
      });
  overlay->AddChecked(
      sub, "--falloff", "ao.falloff", "none | quadratic | linear | power:p (ao.falloff)", Falloff::Parse,
      [](Manifest & m) -> auto& { return m.ao.falloff; });
  overlay->AddChecked(
      sub, "--weighting", "ao.weighting", "uniform | cosine (ao.weighting)", ParseWeighting,
      [](Manifest & m) -> auto& { return m.ao.weighting; });
  overlay->Add<double>(sub, "--angle-bias-deg", {"ao.angle_bias_deg"}, "Angle bias in degrees, [0, 90)",
                       [](Manifest& m, double v) { m.ao.angleBiasDeg = v; });
  overlay->AddChecked(
      sub, "--normals", "ao.normals", "geometric | shading (default geometric)", ParseNormalSource,
      [](Manifest & m) -> auto& { return m.ao.normals; });
  overlay->Add<double>(sub, "--spread", {"ao.spread"}, "mentalray, custom: spread in (0, 1] (default 0.8)",
                       [](Manifest& m, double v) { m.ao.spread = v; });
  overlay->Add<double>(sub, "--falloff-exponent", {"ao.falloff_exponent"},
                       "mentalray, custom: falloff exponent p > 0 (default 1)",
                       [](Manifest& m, double v) { m.ao.falloffExponent = v; });
  AddReferenceOverlays(*overlay, sub);
  sub->add_option("--replicates", a->replicates, "Independent scrambles per pixel for the error bars (default 8)");
  sub->add_option("--batch", a->batch, "Samples per pixel per adaptive round, a multiple of --replicates (default 64)");
  sub->add_option("--min-spp", a->minSpp, "Adaptive: the pilot's minimum samples per pixel (default: one batch)");
  sub->add_option("--sampler", a->sampler, "owen-sobol | independent (default owen-sobol)");
  sub->add_option("--occluders", a->occluders,
                  "scene (all geometry, default) | depth-layer (only the G-buffer's depth layer as a heightfield: "
                  "the truth a perfect single-layer screen-space method can reach)");
  sub->add_option("--guard-band", a->guardBand,
                  "depth-layer: pixels of widened frustum on each side whose layer occludes too, cropped "
                  "from the output (default 0)")
      ->check(CLI::Range(0, 4096));
  sub->add_option("--falloff-query", a->falloffQuery,
                  "intersect (the falloff of the hit distance, default) | occlusion (a random distance per ray)");
  sub->add_option("--debug-pixel", a->debugPixel, "x,y: recompute one pixel and print its estimate and error");
  sub->callback([a, overlay, &global, &run, oOut] {
    run = [=, &global] {
      if (a->debugPixel.empty() && !oOut->count())
        throw UsageError("reference: --out FILE.exr is required (or --debug-pixel x,y)");
      overlay->Check();  // a malformed option is a usage error before any input is read
      const double t0 = NowMs();
      // An engine's own G-buffer (an EXR): its depth layer is the only scene there is.
      const bool engine = std::filesystem::path(a->scene).extension() == ".exr";
      std::optional<GBuffer> engineGBuffer;
      ResolvedScene resolved;
      if (engine) {
        if (a->occluders != "depth-layer")
          throw UsageError(fmt::format("{}: a G-buffer has no scene to trace; use --occluders depth-layer", a->scene));
        if (a->guardBand > 0)
          throw UsageError(fmt::format("{}: --guard-band needs the scene to render the band", a->scene));
        if (overlay->Given("--resolution"))
          throw UsageError(fmt::format("{}: --resolution does not apply to a G-buffer", a->scene));
        engineGBuffer = ReadGBuffer(a->scene);
        if (!overlay->Given("--radius") && !engineGBuffer->aoRadiusWorld)
          throw Error(
              fmt::format("{}: the G-buffer records no AO radius (aoval:aoRadius); pass --radius R in its "
                          "world units",
                          a->scene));
        resolved.camera = engineGBuffer->camera;
        resolved.scene.source = a->scene;
        // No manifest: the options lay over an empty one; the radius is --radius's, else recorded.
        overlay->ApplyTo(resolved.manifest);
        resolved.defaultRadiusWorld = resolved.manifest.ao.radius.value_or(engineGBuffer->aoRadiusWorld.value_or(1.0));
      } else {
        Manifest withOptions = ManifestFromArgument(a->scene);
        overlay->ApplyTo(withOptions);
        resolved = ResolveScene(withOptions, std::nullopt);
      }
      const Manifest& m = resolved.manifest;
      // Definition and sampling: the manifest's, options included (settings.h, shared with aoval
      // run and aoval sweep); --definition replaces ao.definition and the other ao keys must suit it.
      const std::string finalName = ManifestDefinitionName(m);
      const AoDefinition def = DefinitionFromManifest(m, finalName, resolved.defaultRadiusWorld,
                                                      overlay->Given("--definition") ? "--definition" : "");
      ReferenceSettings s = ReferenceSettingsFromManifest(m, def);
      s.replicates = a->replicates;
      s.batchSpp = a->batch;
      s.minSpp = a->minSpp;
      if (a->falloffQuery == "intersect")
        s.falloffQuery = FalloffQuery::kIntersect;
      else if (a->falloffQuery == "occlusion")
        s.falloffQuery = FalloffQuery::kOcclusion;
      else if (!a->falloffQuery.empty())
        throw UsageError(fmt::format("--falloff-query '{}' is not one of occlusion, intersect", a->falloffQuery));
      const bool depthLayer = a->occluders == "depth-layer";
      if (!depthLayer && a->occluders != "scene")
        throw UsageError(fmt::format("--occluders '{}' is not one of scene, depth-layer", a->occluders));
      if (!depthLayer && a->guardBand > 0) throw UsageError("--guard-band applies to --occluders depth-layer");
      if (depthLayer && !a->debugPixel.empty())
        throw UsageError("--debug-pixel traces the scene; it does not combine with --occluders depth-layer");
      if (a->sampler == "independent")
        s.sampler = SamplerKind::kIndependent;
      else if (!a->sampler.empty() && a->sampler != "owen-sobol")
        throw UsageError(fmt::format("--sampler '{}' is not one of owen-sobol, independent", a->sampler));
      s.Validate();
      CheckMemory(EstimateReferenceBytes(resolved.camera.width, resolved.camera.height, s),
                  fmt::format("{}: {}x{} reference", a->scene, resolved.camera.width, resolved.camera.height));

      const double tLoad = NowMs();
      std::optional<RayScene> sceneRays;
      if (!engine) sceneRays.emplace(resolved.scene, m.effects, ViewFrameCentre(resolved.scene, resolved.camera));
      EffectsUsed effects = engine ? EffectsUsed{} : sceneRays->Effects();
      effects.shadingNormals = def.normals == NormalSource::kShading;
      const double tBuild = NowMs();
      const Camera& cam = resolved.camera;
      const int threads = global.threads > 0 ? global.threads : DefaultThreadCount();

      nlohmann::json rec = NewRunRecord("reference");
      rec["scene"] = a->scene;
      rec["source"] = resolved.scene.source;
      rec["threads"] = threads;
      rec["resolution"] = {cam.width, cam.height};
      rec["triangles"] = resolved.scene.TriangleCount();
      rec["effects"] = effects.ToJson();
      rec["definition"] = DefinitionJson(finalName, def);
      rec["settings"] = {{"spp", s.spp},
                         {"stderr_target", s.stderrTarget},
                         {"time_budget_s", s.timeBudgetS},
                         {"seed", s.seed},
                         {"replicates", s.replicates},
                         {"batch_spp", s.batchSpp},
                         {"min_spp", s.EffectiveMinSpp()},
                         {"floor_spp", s.FloorSpp()},
                         {"occluders", a->occluders},
                         {"guard_band_px", a->guardBand},
                         {"falloff_query", s.falloffQuery == FalloffQuery::kOcclusion ? "occlusion" : "intersect"},
                         {"sampler", s.sampler == SamplerKind::kOwenSobol ? "owen-sobol" : "independent"},
                         {"stopping",
                          "pilot until the 95% upper confidence bound of its standard error <= sqrt(2) target, "
                          "then as many samples on fresh scrambles; estimate from both, error bar "
                          "from the fresh ones"}};

      if (!a->debugPixel.empty()) {
        const auto [x, y] = ParsePixel(a->debugPixel);
        if (x < 0 || y < 0 || x >= cam.width || y >= cam.height)
          throw Error(fmt::format("--debug-pixel {},{} is outside the {}x{} image", x, y, cam.width, cam.height));
        PrimaryHits hits;
        hits.width = cam.width;
        hits.height = cam.height;
        hits.hits.assign(std::size_t(cam.width) * std::size_t(cam.height), PrimaryHit{});
        const PrimaryHit hit = TracePrimary(*sceneRays, cam, x, y);
        hits.hits[std::size_t(y) * std::size_t(cam.width) + std::size_t(x)] = hit;
        const PixelEstimate e = ComputeReferencePixel(*sceneRays, hits, x, y, s);
        fmt::print(Out(), "pixel ({}, {}) of {}x{}: {}\n", x, y, cam.width, cam.height, def.Describe());
        if (hit.IsSky()) {
          fmt::print(Out(), "  sky: A = 1, stderr 0, spp 0\n");
        } else {
          fmt::print(Out(),
                     "  hit instance {} triangle {} at ({:.9g}, {:.9g}, {:.9g}), normal ({:.6f}, {:.6f}, {:.6f})\n",
                     hit.instance, hit.primitive, hit.position.x, hit.position.y, hit.position.z, hit.geometricNormal.x,
                     hit.geometricNormal.y, hit.geometricNormal.z);
          fmt::print(Out(), "  A = {:.6f}  stderr {:.6f}  spp {}  rays {}\n", e.accessibility, e.stdError, e.spp,
                     e.raysTraced);
          std::string reps;
          for (double r : e.replicateMeans) reps += fmt::format(" {:.6f}", r);
          fmt::print(Out(), "  replicate means (A):{}\n", reps);
        }
        rec["debug_pixel"] = {{"x", x},
                              {"y", y},
                              {"sky", hit.IsSky()},
                              {"accessibility", e.accessibility},
                              {"stderr", e.stdError},
                              {"spp", e.spp},
                              {"rays", e.raysTraced},
                              {"replicate_means", e.replicateMeans}};
        if (!global.jsonPath.empty()) WriteJson(global.jsonPath, rec);
        return 0;
      }

      // Depth layer: the G-buffer of the camera widened by the guard band, meshed, traced, cropped.
      const Camera traced = depthLayer ? cam.WithGuardBand(a->guardBand) : cam;
      PrimaryHits hits;
      std::optional<Scene> layerScene;
      std::optional<RayScene> layer;
      if (depthLayer) {
        CheckMemory(EstimateReferenceBytes(traced.width, traced.height, s),
                    fmt::format("{}: {}x{} depth-layer reference", a->scene, traced.width, traced.height));
        const GBuffer g =
            engine ? *engineGBuffer
                   : RenderGBuffer(*sceneRays, traced, GBufferOptions{def.normals == NormalSource::kShading});
        if (def.normals == NormalSource::kShading && g.snx.data.empty())
          throw Error(fmt::format("{}: the shading-normal definition needs the G-buffer's Ns channels", a->scene));
        layerScene.emplace(DepthLayerScene(g));
        layer.emplace(*layerScene, EffectsSpec{}, ViewFrameCentre(*layerScene, traced));
        hits = DepthLayerHits(*layer, g);
      } else {
        RenderGBuffer(*sceneRays, cam, GBufferOptions{}, &hits);
      }
      const double tPrimary = NowMs();
      std::int64_t lit = 0;
      for (const PrimaryHit& h : hits.hits) lit += !h.IsSky();
      // At most this many rounds a pixel: the cap's, twice when adaptive (pilot, then as many fresh samples).
      const std::int64_t maxRounds = (s.spp + s.batchSpp - 1) / s.batchSpp * (s.stderrTarget > 0.0 ? 2 : 1);
      ReferenceResult r;
      {
        Progress progress("reference", lit * maxRounds);
        r = ComputeReference(depthLayer ? *layer : *sceneRays, hits, traced, s, &progress);
      }
      if (depthLayer) {
        r.image = CropAoImage(r.image, a->guardBand, a->guardBand, cam.width, cam.height);
        r.image.attributes["occluders"] = "depth-layer";
        r.image.attributes["guard_band_px"] = std::to_string(a->guardBand);
      }
      const double tRef = NowMs();
      r.image.attributes["definition_name"] = finalName;
      r.image.attributes["scene"] = resolved.scene.source;
      WriteAoExr(a->out, r.image);
      const double tWrite = NowMs();

      const ReferenceStats& st = r.stats;  // of the traced image (with the guard band, if any)
      // Mean accessibility of the written image: its pixels are the traced ones offset by the band.
      const int band = depthLayer ? a->guardBand : 0;
      double meanA = 0.0;
      std::int64_t litOut = 0;
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          if (hits.At(x + band, y + band).IsSky()) continue;
          meanA += r.image.accessibility(x, y);
          ++litOut;
        }
      if (litOut > 0) meanA /= double(litOut);
      rec["out"] = a->out;
      rec["results"] = {{"rays_traced", st.raysTraced},
                        {"rays_per_second", st.raysPerSecond},
                        {"samples", st.samples},
                        {"mean_spp", st.meanSpp},
                        {"traced_resolution", {traced.width, traced.height}},
                        {"pixels", st.pixels},
                        {"sky_pixels", st.skyPixels},
                        {"pixels_converged", st.pixelsConverged},
                        {"pilot_samples", st.pilotSamples},
                        {"pixels_within_target", st.pixelsWithinTarget},
                        {"mean_stderr", st.meanStderr},
                        {"max_stderr", st.maxStderr},
                        {"mean_accessibility", meanA},
                        {"rounds", st.rounds},
                        {"time_budget_reached", st.timeBudgetReached}};
      rec["timings_ms"] = {
          {"load", tLoad - t0},           {"build_bvh", tBuild - tLoad}, {"primary_rays", tPrimary - tBuild},
          {"reference", tRef - tPrimary}, {"write", tWrite - tRef},      {"total", tWrite - t0}};
      if (!global.jsonPath.empty()) WriteJson(global.jsonPath, rec);
      fmt::print(
          Out(),
          "wrote {} ({}x{}): mean A {:.4f}, mean stderr {:.5f}, max {:.5f}, {} rays ({:.1f} M rays/s), {} rounds{}\n",
          a->out, cam.width, cam.height, meanA, st.meanStderr, st.maxStderr, st.raysTraced, st.raysPerSecond * 1e-6,
          st.rounds, st.timeBudgetReached ? " (time budget reached)" : "");
      return 0;
    };
  });
}

}  // namespace ao::cli
