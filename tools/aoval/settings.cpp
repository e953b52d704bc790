// Manifest -> settings resolution shared by the commands (see settings.h).
#include "settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "ao/core/constants.h"
#include "ao/core/error.h"

namespace ao::cli {

namespace {
constexpr double kDeg = kPi / 180.0;
}  // namespace

double HbaoRadius(const Manifest& m, double sceneDefaultRadius) {
  return m.hbao.radius.value_or(m.ao.radius.value_or(sceneDefaultRadius));
}

double HbaoAngleBiasRad(const Manifest& m) {
  return m.hbao.angleBiasDeg.value_or(m.ao.angleBiasDeg.value_or(0.0)) * kDeg;
}

namespace {
// The keys of a section that shape the shared pipeline (every method's; HbaoSpec, MethodSpec::common).
void ApplyPipelineKeys(const HbaoSpec& h, HbaoSettings& s) {
  if (h.directions) s.directions = *h.directions;
  if (h.steps) s.steps = *h.steps;
  if (h.resolution) s.resolution = ParseHbaoResolution(*h.resolution);
  if (h.blurRadius) s.blurRadius = *h.blurRadius;
  if (h.blurSharpness) s.blurSharpness = *h.blurSharpness;
  if (h.maxRadiusPx) s.maxRadiusPx = *h.maxRadiusPx;
  if (h.normals) s.normals = ParseHbaoNormals(*h.normals);
  if (h.tangent) s.tangent = ParseHbaoTangent(*h.tangent);
  if (h.pattern) s.patternSize = ParseHbaoPattern(*h.pattern);
  if (h.offscreen) s.offscreen = ParseHbaoOffscreen(*h.offscreen);
}
}  // namespace

HbaoSettings HbaoSettingsFromManifest(const Manifest& m, double sceneDefaultRadius) {
  HbaoSettings s;
  s.radiusWorld = HbaoRadius(m, sceneDefaultRadius);
  s.angleBiasRad = HbaoAngleBiasRad(m);
  if (m.ao.falloff) s.falloff = Falloff::Parse(*m.ao.falloff);
  const HbaoSpec& h = m.hbao;
  if (h.falloff) s.falloff = Falloff::Parse(*h.falloff);
  ApplyPipelineKeys(h, s);
  return s;
}

std::vector<SsaoMethod> MethodsFromManifest(const Manifest& m) {
  std::vector<SsaoMethod> out;
  for (const std::string& name : m.methods) out.push_back(ParseSsaoMethod(name));
  if (out.empty()) out.push_back(SsaoMethod::kHbao);
  return out;
}

std::vector<SsaoMethod> ParseMethodList(const std::string& text, const char* option) {
  if (text == "all") return {SsaoMethod::kHbao, SsaoMethod::kGtao, SsaoMethod::kGtaoBitmask, SsaoMethod::kSao};
  std::vector<SsaoMethod> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string name = text.substr(start, comma - start);
    SsaoMethod mth;
    try {
      mth = ParseSsaoMethod(name);
    } catch (const Error& e) {
      throw UsageError(fmt::format("{} {}: {}", option, text, e.what()));
    }
    if (std::find(out.begin(), out.end(), mth) != out.end())
      throw UsageError(fmt::format("{} {}: '{}' is listed twice", option, text, name));
    out.push_back(mth);
    start = comma + 1;
  }
  return out;
}

const HbaoSpec& MethodSection(const Manifest& m, SsaoMethod method) {
  switch (method) {
    case SsaoMethod::kGtao:
      return m.gtao.common;
    case SsaoMethod::kGtaoBitmask:
      return m.gtaoBitmask.common;
    case SsaoMethod::kSao:
      return m.sao.common;
    case SsaoMethod::kHbao:
      break;
  }
  return m.hbao;
}

HbaoSettings MethodSettingsFromManifest(const Manifest& m, SsaoMethod method, double sceneDefaultRadius) {
  HbaoSettings s = HbaoSettingsFromManifest(m, sceneDefaultRadius);
  if (method == SsaoMethod::kHbao) return s;
  const MethodSpec& spec = method == SsaoMethod::kGtao          ? m.gtao
                           : method == SsaoMethod::kGtaoBitmask ? m.gtaoBitmask
                                                                : m.sao;
  const HbaoSpec& h = MethodSection(m, method);
  s.method = method;
  s.angleBiasRad = 0.0;
  s.falloff = Falloff{};
  s.radiusWorld = h.radius.value_or(m.ao.radius.value_or(sceneDefaultRadius));
  ApplyPipelineKeys(h, s);
  if (spec.thickness) s.gtao.thicknessWorld = *spec.thickness;
  if (spec.sectors) s.gtao.sectors = *spec.sectors;
  if (spec.samples) s.sao.samples = *spec.samples;
  if (spec.spiralTurns) s.sao.spiralTurns = *spec.spiralTurns;
  if (spec.bias) s.sao.bias = *spec.bias;
  if (spec.intensity) s.sao.intensity = *spec.intensity;
  return s;
}

const char* MatchedDefinition(SsaoMethod method) {
  return method == SsaoMethod::kGtao || method == SsaoMethod::kGtaoBitmask ? "cosine" : "hbao";
}

const char* MethodDisplayName(SsaoMethod method) {
  switch (method) {
    case SsaoMethod::kHbao:
      return "HBAO";
    case SsaoMethod::kGtao:
      return "GTAO";
    case SsaoMethod::kGtaoBitmask:
      return "GTAO bitmask";
    case SsaoMethod::kSao:
      return "SAO";
  }
  return "?";
}

AoDefinition PresetFromManifest(const Manifest& m, const std::string& name, double sceneDefaultRadius) {
  const double aoRadius = m.ao.radius.value_or(sceneDefaultRadius);
  AoDefinition d;
  if (name == "hbao") {
    const HbaoSettings h = HbaoSettingsFromManifest(m, sceneDefaultRadius);
    d = PresetHbao(h.radiusWorld, h.angleBiasRad);
    d.falloff = h.falloff;
  } else if (name == "cosine") {
    d = PresetCosine(aoRadius);
  } else {
    throw Error(fmt::format("preset '{}' is not one of hbao, cosine", name));
  }
  if (m.ao.normals) d.normals = ParseNormalSource(*m.ao.normals);
  d.Validate();
  return d;
}

AoDefinition DefinitionFromManifest(const Manifest& m, const std::string& name, double sceneDefaultRadius,
                                    const std::string& chosenBy) {
  CheckAoKeys(m, name, chosenBy);  // every ao key below is honoured or refused there
  const double aoRadius = m.ao.radius.value_or(sceneDefaultRadius);
  AoDefinition d;
  if (name == "hbao" || name == "cosine") {
    return PresetFromManifest(m, name, sceneDefaultRadius);
  } else if (name == "mentalray") {
    d = PresetMentalRay(aoRadius, m.ao.spread.value_or(kMentalRayDefaultSpread),
                        m.ao.falloffExponent.value_or(kMentalRayDefaultFalloffExponent));
  } else {
    // custom: the hbao definition's values (the default definition) for every unset key.
    d = PresetFromManifest(m, "hbao", sceneDefaultRadius);
    if (m.ao.radius) d.radiusWorld = *m.ao.radius;
    if (m.ao.weighting) d.weighting = ParseWeighting(*m.ao.weighting);
    if (m.ao.falloff) d.falloff = Falloff::Parse(*m.ao.falloff);
    if (m.ao.falloffExponent) d.falloff.kind = Falloff::Kind::kPower, d.falloff.power = *m.ao.falloffExponent;
    if (m.ao.angleBiasDeg) d.angleBiasRad = *m.ao.angleBiasDeg * kDeg;
    if (m.ao.spread) d.coneHalfAngleRad = *m.ao.spread * 0.5 * kPi;  // as mentalray's spread
  }
  if (m.ao.normals) d.normals = ParseNormalSource(*m.ao.normals);
  d.Validate();
  return d;
}

ReferenceSettings ReferenceSettingsFromManifest(const Manifest& m, const AoDefinition& def) {
  ReferenceSettings s;
  s.definition = def;
  if (m.reference.spp) s.spp = *m.reference.spp;
  if (m.reference.stderrTarget) s.stderrTarget = *m.reference.stderrTarget;
  if (m.reference.timeBudgetS) s.timeBudgetS = *m.reference.timeBudgetS;
  if (m.reference.seed) s.seed = *m.reference.seed;
  return s;
}

void HbaoTimingSeries::Add(const HbaoTimings& t) {
  prepare.push_back(t.prepareMs);
  ao.push_back(t.aoMs);
  upsample.push_back(t.upsampleMs);
  blur.push_back(t.blurMs);
  total.push_back(t.totalMs);
}

HbaoResult RunHbaoTimed(const GBuffer& gbuffer, const HbaoSettings& settings, int warmups, int runs,
                        HbaoTimingSeries& series) {
  AO_CHECK(warmups >= 0 && runs >= 1);
  // One workspace for all runs, as a renderer's frame loop keeps its buffers: the timed runs then
  // measure the kernels, not page faults of fresh planes (hbao.h, HbaoWorkspace).
  HbaoWorkspace workspace;
  HbaoResult r;
  for (int i = 0; i < warmups; ++i) RunHbao(gbuffer, settings, workspace, r);
  for (int i = 0; i < runs; ++i) {
    RunHbao(gbuffer, settings, workspace, r);
    series.Add(r.timings);
  }
  return r;
}

nlohmann::json DefinitionJson(const std::string& name, const AoDefinition& d) {
  return {{"name", name},
          {"weighting", Name(d.weighting)},
          {"radius", std::isfinite(d.radiusWorld) ? nlohmann::json(d.radiusWorld) : nlohmann::json("inf")},
          {"falloff", d.falloff.Name()},
          {"angle_bias_deg", d.angleBiasRad / kDeg},
          {"normals", Name(d.normals)},
          {"cone_half_angle_deg", d.coneHalfAngleRad / kDeg},
          {"describe", d.Describe()}};
}

nlohmann::json HbaoSettingsJson(const HbaoSettings& s) {
  nlohmann::json j = {{"directions", s.directions},
                      {"steps", s.steps},
                      {"radius", std::isfinite(s.radiusWorld) ? nlohmann::json(s.radiusWorld) : nlohmann::json("inf")},
                      {"max_radius_px", s.maxRadiusPx},
                      {"angle_bias_deg", s.angleBiasRad / kDeg},
                      {"falloff", s.falloff.Name()},
                      {"resolution", Name(s.resolution)},
                      {"blur_radius", s.blurRadius},
                      {"blur_sharpness", s.blurSharpness},
                      {"normals", Name(s.normals)},
                      {"tangent", Name(s.tangent)},
                      {"pattern", s.patternSize == 0 ? std::string("none") : fmt::format("{0}x{0}", s.patternSize)},
                      {"pattern_seed", s.patternSeed},
                      {"offscreen", Name(s.offscreen)},
                      {"implementation", s.implementation == HbaoImplementation::kSimd ? "simd" : "scalar-twin"}};
  j["method"] = Name(s.method);
  if (s.method == SsaoMethod::kGtaoBitmask) {
    const double t = s.EffectiveThickness();
    j["thickness"] = std::isfinite(t) ? nlohmann::json(t) : nlohmann::json("inf");
    j["sectors"] = s.gtao.sectors;
  }
  if (s.method == SsaoMethod::kSao) {
    j.erase("directions");
    j.erase("steps");
    j["samples"] = s.sao.samples;
    j["spiral_turns"] = s.sao.spiralTurns;
    j["bias"] = s.sao.bias;
    j["intensity"] = s.sao.intensity;
  }
  if (s.method != SsaoMethod::kHbao) {
    j.erase("angle_bias_deg");
    j.erase("falloff");
  }
  return j;
}

double ParseRadiusText(const std::string& text, const char* option) {
  if (text == "inf") return std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double r = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !(r > 0.0) || !std::isfinite(r))
    throw Error(fmt::format("{} '{}' must be a positive number or inf", option, text));
  return r;
}

}  // namespace ao::cli
