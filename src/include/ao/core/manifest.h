// Scene manifests (DESIGN.md §4): which model, camera, resolution, AO definition, reference and
// HBAO settings, and effects. Unknown keys and invalid values are errors naming the file and key.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ao/core/camera.h"
#include "ao/core/scene.h"

namespace ao {

// "ao" section. Every field optional; the command line overrides, built-ins supply defaults.
struct AoSpec {
  std::optional<std::string> definition;  // "hbao" | "cosine" | "mentalray" | "custom"
  std::optional<double> radius;           // world units, > 0, or "inf"
  std::optional<std::string> falloff;     // "none" | "quadratic" | "linear" | "power:p"
  std::optional<std::string> weighting;   // "uniform" | "cosine"
  std::optional<double> angleBiasDeg;     // [0, 90)
  std::optional<std::string> normals;     // "geometric" | "shading"
  std::optional<double> spread;           // mentalray and custom, (0, 1]
  std::optional<double> falloffExponent;  // mentalray and custom, > 0
};

// "reference" section.
struct ReferenceSpec {
  std::optional<std::int64_t> spp;     // samples per pixel, >= 1
  std::optional<double> stderrTarget;  // per-pixel standard error target, > 0
  std::optional<double> timeBudgetS;   // seconds, > 0
  std::optional<std::uint64_t> seed;
};

// "hbao" section (names as the CLI options).
struct HbaoSpec {
  std::optional<int> directions;          // >= 1
  std::optional<int> steps;               // >= 1
  std::optional<std::string> resolution;  // "full" | "half"
  std::optional<int> blurRadius;          // pixels, >= 0 (0 = no blur)
  std::optional<double> blurSharpness;    // >= 0
  std::optional<double> maxRadiusPx;      // > 0
  std::optional<double> angleBiasDeg;     // [0, 90)
  std::optional<std::string> falloff;
  std::optional<double> radius;          // world units; defaults to the ao radius
  std::optional<std::string> normals;    // "gbuffer" | "reconstruct"
  std::optional<std::string> tangent;    // "gradient" | "normal"
  std::optional<std::string> pattern;    // "4x4" | "none" | "NxN"
  std::optional<std::string> offscreen;  // "clamp" | "unoccluded"
};

// "gtao", "gtao_bitmask" and "sao" sections: the screen-space methods beside HBAO (ao/hbao/hbao.h,
// SsaoMethod). The shared pipeline keys (`common`: resolution, blur_radius, blur_sharpness,
// max_radius_px, normals, tangent, pattern, offscreen; directions and steps for GTAO) default to
// the hbao section's, so every method runs HBAO's pattern, resolution and blur unless told
// otherwise; `radius` defaults to ao.radius (the cosine truth's).
// angle_bias_deg and falloff are refused: only HBAO has them.
struct MethodSpec {
  HbaoSpec common;
  std::optional<double> thickness;    // gtao_bitmask: world units, > 0 or "inf"
  std::optional<int> sectors;         // gtao_bitmask: [1, 32]
  std::optional<int> samples;         // sao: [1, 1024]
  std::optional<double> spiralTurns;  // sao: (0, 1024]
  std::optional<double> bias;         // sao: [0, 1)
  std::optional<double> intensity;    // sao: [0, 100]
};

enum class Tristate { kAuto, kOn, kOff };

// "effects" section.
struct EffectsSpec {
  Tristate alphaMask = Tristate::kAuto;    // auto: from materials; on: test masks; off: ignore
  Tristate doubleSided = Tristate::kAuto;  // auto: from materials; on: never cull; off: cull all
  std::string aoRaySides = "both";         // "both": AO rays hit either side (default) | "front"
};

struct CameraSpec {
  enum class Kind { kNone, kLookAt, kGltfCamera } kind = Kind::kNone;
  Projection projection = Projection::kPerspective;
  glm::dvec3 eye{0.0}, target{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0};
  double yfovDeg = 60.0;
  double orthoHeight = 2.0;
  int gltfCamera = 0;
};

struct Manifest {
  std::string path;         // the manifest file ("" when built from a model path or builtin:)
  std::string description;  // what the scene demonstrates
  std::string model;        // resolved model path, or "" for a builtin
  std::string builtinName;  // "" for a model
  std::map<std::string, double> builtinParams;
  CameraSpec camera;
  std::optional<std::array<int, 2>> resolution;
  AoSpec ao;
  ReferenceSpec reference;
  HbaoSpec hbao;
  // "methods": the screen-space methods `aoval run` runs, in order ("hbao", "gtao", "gtao-bitmask",
  // "sao"; each at most once); empty = HBAO alone.
  std::vector<std::string> methods;
  MethodSpec gtao, gtaoBitmask, sao;
  EffectsSpec effects;
  // Keys a command-line option replaced ("ao.falloff" -> "--falloff"; tools/aoval/overlay.h), so
  // a refusal names the option rather than the file.
  std::map<std::string, std::string> setBy;
};

// The manifest's AO definition (README, "AO definitions"): ao.definition when given. Without it,
// "custom" when ao.weighting, ao.falloff, ao.angle_bias_deg or ao.radius differs from what the
// hbao definition uses (custom takes hbao's values for its unset keys), else "hbao" (the same
// result, so it keeps hbao's name).
std::string ManifestDefinitionName(const Manifest& m);

// No "ao" key is silently dropped: throws ao::Error naming the manifest and the first ao key that
// definition `name` can neither honour nor agrees with (e.g. ao.weighting cosine under hbao,
// ao.falloff under cosine, ao.radius != hbao.radius under hbao). `chosenBy` says where `name`
// came from ("" = the manifest itself; else e.g. "--definition"), for the message.
// ParseManifest runs it with the manifest's own definition, so every command refuses a manifest
// whose ao section contradicts itself; commands that pick another definition run it again.
void CheckAoKeys(const Manifest& m, const std::string& name, const std::string& chosenBy);

// Parses a manifest file; relative model paths resolve against its folder.
Manifest LoadManifest(const std::string& path);
// Parses manifest JSON already in memory; `origin` names it in messages, `baseDir` resolves paths.
Manifest ParseManifest(const nlohmann::json& json, const std::string& origin, const std::string& baseDir);

// SCENE argument of every command: a manifest (.json), a model path (.gltf/.glb/.obj) or
// builtin:NAME?k=v. Throws ao::Error when it is none of them.
Manifest ManifestFromArgument(const std::string& scene);

// A scene ready to render: geometry, camera at the final resolution, default AO radius.
struct ResolvedScene {
  Manifest manifest;
  Scene scene;
  Camera camera;
  double defaultRadiusWorld = 1.0;  // builtin default, else 5% of the bounds' diagonal
};

// Loads the model or builds the builtin, and resolves the camera: the manifest's, else the
// glTF camera it names, else the builtin's, else one that frames the bounds. `resolution`
// (if set) overrides the manifest's. Throws ao::Error for anything invalid.
ResolvedScene ResolveScene(const Manifest& manifest, std::optional<std::array<int, 2>> resolution);

// Parses "WxH" (1..16384 each). Throws ao::Error.
std::array<int, 2> ParseResolution(const std::string& text);

}  // namespace ao
