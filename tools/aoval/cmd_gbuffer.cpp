// `aoval gbuffer SCENE --out FILE.exr`: primary visibility through every pixel centre (Embree),
// written as one multichannel EXR with the camera in its header (DESIGN.md §3).
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <optional>

#include "ao/core/gbuffer.h"
#include "ao/core/manifest.h"
#include "ao/core/parallel.h"
#include "ao/core/run_record.h"
#include "ao/reference/gbuffer_render.h"
#include "ao/reference/ray_scene.h"
#include "cli.h"
#include "commands.h"
#include "settings.h"

namespace ao::cli {

namespace {
struct GbufferArgs {
  std::string scene;
  std::string out;
  std::string resolution;
  bool shadingNormals = false;
};
}  // namespace

void AddGbufferCommand(CLI::App& app, GlobalOptions& global, RunFn& run) {
  auto args = std::make_shared<GbufferArgs>();
  CLI::App* sub = app.add_subcommand("gbuffer", "Render the G-buffer of SCENE to a multichannel EXR");
  sub->add_option("SCENE", args->scene, "Manifest (.json), model (.gltf/.glb/.obj) or builtin:NAME?k=v")->required();
  sub->add_option("--out", args->out, "Output EXR (channels Z, N.*, P.*, id; Ns.* with --shading-normals)")->required();
  sub->add_option("--resolution", args->resolution, "WxH, overriding the manifest");
  sub->add_flag("--shading-normals", args->shadingNormals, "Also write interpolated shading normals (Ns.X Ns.Y Ns.Z)");
  sub->callback([args, &global, &run] {
    run = [args, &global] {
      const double t0 = NowMs();
      std::optional<std::array<int, 2>> res;
      if (!args->resolution.empty())
        res = ParseOption("--resolution", [&] { return ParseResolution(args->resolution); });
      const ResolvedScene resolved = ResolveScene(ManifestFromArgument(args->scene), res);
      const double tLoad = NowMs();
      RayScene rays(resolved.scene, resolved.manifest.effects, ViewFrameCentre(resolved.scene, resolved.camera));
      const double tBuild = NowMs();
      GBufferOptions options;
      options.shadingNormals = args->shadingNormals;
      GBuffer g = RenderGBuffer(rays, resolved.camera, options);
      // The radius HBAO would run with (hbao.radius, else ao.radius, else the scene's default), so
      // `aoval hbao G.exr` works at the scene's scale without --manifest or --radius.
      g.aoRadiusWorld = HbaoRadius(resolved.manifest, resolved.defaultRadiusWorld);
      const double tRender = NowMs();
      WriteGBuffer(args->out, g);
      const double tWrite = NowMs();
      std::int64_t skyPixels = 0;
      for (std::int32_t id : g.id.data) skyPixels += id < 0;
      if (!global.jsonPath.empty()) {
        EffectsUsed effects = rays.Effects();
        effects.shadingNormals = args->shadingNormals;
        nlohmann::json rec = NewRunRecord("gbuffer");
        rec["scene"] = args->scene;
        rec["source"] = resolved.scene.source;
        rec["out"] = args->out;
        rec["threads"] = global.threads > 0 ? global.threads : DefaultThreadCount();
        rec["resolution"] = {g.Width(), g.Height()};
        rec["ao_radius"] = std::isfinite(*g.aoRadiusWorld) ? nlohmann::json(*g.aoRadiusWorld) : nlohmann::json("inf");
        rec["triangles"] = resolved.scene.TriangleCount();
        rec["effects"] = effects.ToJson();
        rec["results"] = {{"pixels", std::int64_t(g.Width()) * g.Height()}, {"sky_pixels", skyPixels}};
        rec["timings_ms"] = {{"load", tLoad - t0},
                             {"build_bvh", tBuild - tLoad},
                             {"primary_rays", tRender - tBuild},
                             {"write", tWrite - tRender},
                             {"total", tWrite - t0}};
        WriteJson(global.jsonPath, rec);
      }
      fmt::print(Out(), "wrote {} ({}x{}, {} sky pixels)\n", args->out, g.Width(), g.Height(), skyPixels);
      return 0;
    };
  });
}

}  // namespace ao::cli
