// How a manifest becomes HBAO and reference settings, in one place, so `aoval run`, `aoval
// hbao`, `aoval reference` and `aoval sweep` agree on radius, falloff and angle bias.
// Precedence everywhere: built-in defaults < the scene's default radius < the manifest's "ao"
// section < its "hbao"/"reference" section < command-line options (applied by each command).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ao/core/ao_definition.h"
#include "ao/core/manifest.h"
#include "ao/hbao/hbao.h"
#include "ao/reference/reference.h"

namespace ao::cli {

// HBAO's radius: hbao.radius, else ao.radius, else the scene's default.
double HbaoRadius(const Manifest& m, double sceneDefaultRadius);
// HBAO's angle bias in radians: hbao.angle_bias_deg, else ao.angle_bias_deg, else 0.
double HbaoAngleBiasRad(const Manifest& m);
// Every HBAO setting the manifest gives, on top of HbaoSettings' defaults.
HbaoSettings HbaoSettingsFromManifest(const Manifest& m, double sceneDefaultRadius);

// The screen-space methods a run computes: the manifest's "methods", else HBAO alone.
std::vector<SsaoMethod> MethodsFromManifest(const Manifest& m);
// Parses "hbao,gtao,..." or "all" (every method); throws ao::UsageError naming `option`.
std::vector<SsaoMethod> ParseMethodList(const std::string& text, const char* option);
// The section holding `method`'s pipeline keys: hbao, gtao, gtao_bitmask or sao.
const HbaoSpec& MethodSection(const Manifest& m, SsaoMethod method);
// Settings of `method`: HBAO's are HbaoSettingsFromManifest's; the others start from HBAO's shared
// pipeline keys (resolution, blur, pattern, off-screen policy, max radius, directions and steps),
// take no angle bias and no falloff, radius gtao.radius (etc.), else ao.radius, else the scene's
// (the cosine truth's radius), then their own section (MethodSpec).
HbaoSettings MethodSettingsFromManifest(const Manifest& m, SsaoMethod method, double sceneDefaultRadius);
// The reference definition each method approximates: "hbao" for HBAO, "cosine" for GTAO and its
// bitmask variant; SAO, an estimator, is reported against both and budgeted against "hbao".
const char* MatchedDefinition(SsaoMethod method);
// The manifest/report key of a method: "hbao", "gtao", "gtao-bitmask", "sao"; its display name:
// "HBAO", "GTAO", "GTAO bitmask", "SAO".
const char* MethodDisplayName(SsaoMethod method);

// The named definition (DESIGN.md §1) for this manifest. Every ao key is honoured or refused
// (CheckAoKeys in ao/core/manifest.h; the README's "AO definitions" has the table):
//   hbao:      uniform weighting with the HBAO run's radius, falloff and angle bias, so that the
//              comparison isolates the screen-space approximation error; ao.weighting may only
//              say uniform, ao.falloff/angle_bias_deg/radius only repeat hbao.* when both are set;
//   cosine:    cosine weighting, no falloff, no bias, ao.radius (else the scene's default);
//   mentalray: cosine within the cone of ao.spread (default 0.8), falloff power ao.falloff_exponent
//              (default 1), ao.radius;
//   custom:    the hbao definition's values, replaced by every ao key given (weighting, falloff,
//              angle_bias_deg, radius, spread as mentalray's cone, falloff_exponent as power:p).
// ao.normals applies to all. `chosenBy` names where `name` came from when not from the manifest
// ("--definition", a sweep config), for the messages. Throws ao::Error for an unknown name or a
// key the definition cannot honour.
AoDefinition DefinitionFromManifest(const Manifest& m, const std::string& name, double sceneDefaultRadius,
                                    const std::string& chosenBy = "");
// A comparison preset, "hbao" or "cosine", beside the manifest's own definition (as `aoval run`
// computes both): only ao.radius, ao.normals and, for hbao, the HBAO run's settings apply; the
// ao keys shaping the manifest's own definition are honoured by that one, not by the preset.
AoDefinition PresetFromManifest(const Manifest& m, const std::string& name, double sceneDefaultRadius);

// The reference section on top of ReferenceSettings' defaults, for definition `def`.
ReferenceSettings ReferenceSettingsFromManifest(const Manifest& m, const AoDefinition& def);

// Per-stage timings of repeated HBAO runs, milliseconds, in run order.
struct HbaoTimingSeries {
  std::vector<double> prepare, ao, upsample, blur, total;
  void Add(const HbaoTimings& t);
};
// Runs HBAO `warmups` times untimed, then `runs` (>= 1) times, appending each run's stage timings
// to `series`. Returns the last result (every run gives the same image: HBAO is deterministic).
HbaoResult RunHbaoTimed(const GBuffer& gbuffer, const HbaoSettings& settings, int warmups, int runs,
                        HbaoTimingSeries& series);

// JSON of a definition and of HBAO settings, for run records.
nlohmann::json DefinitionJson(const std::string& name, const AoDefinition& d);
nlohmann::json HbaoSettingsJson(const HbaoSettings& s);

// "inf" or a positive finite number; throws ao::Error naming `option`.
double ParseRadiusText(const std::string& text, const char* option);

}  // namespace ao::cli
