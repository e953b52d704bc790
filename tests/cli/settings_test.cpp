// Manifest -> settings (tools/aoval/settings.h, issue 9): no manifest key is silently ignored.
// Every ao key under every definition either changes the AO definition the reference computes or
// is refused with a message naming the manifest, the key and the definition; every hbao and
// reference key changes the settings of the commands that read that section.
#include "settings.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ao/core/error.h"
#include "ao/core/manifest.h"

namespace ao::cli {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

constexpr double kSceneRadius = 1.0;  // the scene's default radius passed to the settings functions

Manifest Parse(const json& j) { return ParseManifest(j, "m.json", "/base"); }

// A manifest of builtin:plane with `ao` and, when not null, `hbao` sections.
json WithAo(const json& ao, const json& hbao = nullptr) {
  json j = {{"builtin", "plane"}, {"ao", ao}};
  if (!hbao.is_null()) j["hbao"] = hbao;
  return j;
}

// The message of the error that parsing and building the manifest's own definition throws, or "".
std::string ErrorOf(const json& j) {
  try {
    const Manifest m = Parse(j);
    (void)DefinitionFromManifest(m, ManifestDefinitionName(m), kSceneRadius);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Describe() lists every field of a definition: equal strings, equal definitions.
std::string OwnDefinition(const json& j) {
  const Manifest m = Parse(j);
  return DefinitionFromManifest(m, ManifestDefinitionName(m), kSceneRadius).Describe();
}

enum class Outcome { kHonoured, kRefused };
constexpr Outcome H = Outcome::kHonoured;
constexpr Outcome X = Outcome::kRefused;

struct KeyCase {
  const char* key;
  json value;  // differs from every definition's own value for the key
  // Expected outcome under hbao, cosine, mentalray, custom and no definition.
  Outcome expect[5];
};

TEST(ManifestAoKeys, EveryKeyUnderEveryDefinitionIsHonouredOrRefused) {
  const char* definitions[5] = {"hbao", "cosine", "mentalray", "custom", nullptr};
  // Values chosen non-dyadic and different from every preset's (hbao's quadratic falloff,
  // mentalray's power:1, its 0.8 spread, the scene's radius 1).
  const std::vector<KeyCase> cases = {
      {"radius", 0.37, {H, H, H, H, H}},        {"falloff", "power:3", {H, X, X, H, H}},
      {"angle_bias_deg", 7.3, {H, X, X, H, H}}, {"normals", "shading", {H, H, H, H, H}},
      {"spread", 0.61, {X, X, H, H, X}},        {"falloff_exponent", 2.3, {X, X, H, H, X}},
  };
  for (int d = 0; d < 5; ++d) {
    json base = json::object();
    if (definitions[d]) base["definition"] = definitions[d];
    const std::string name = definitions[d] ? definitions[d] : "(none)";
    const std::string without = OwnDefinition(WithAo(base));
    std::vector<KeyCase> all = cases;
    // weighting: the value opposite to the definition's own.
    const bool cosineOwn = d == 1 || d == 2;
    all.push_back({"weighting", cosineOwn ? "uniform" : "cosine", {X, X, X, H, H}});
    for (const KeyCase& c : all) {
      json ao = base;
      ao[c.key] = c.value;
      const std::string error = ErrorOf(WithAo(ao));
      SCOPED_TRACE(std::string("definition ") + name + ", ao." + c.key + " = " + c.value.dump());
      if (c.expect[d] == Outcome::kRefused) {
        EXPECT_THAT(error, HasSubstr(std::string("m.json: ao.") + c.key));
        // A definition named in the manifest is named in the message; without one, the fix is.
        EXPECT_THAT(error, HasSubstr(definitions[d] ? std::string("definition ") + definitions[d] : "ao.definition"));
      } else {
        ASSERT_EQ(error, "");
        EXPECT_NE(OwnDefinition(WithAo(ao)), without) << "the key changed nothing";
      }
    }
  }
}

TEST(ManifestAoKeys, DefinitionKeySelectsThePreset) {
  EXPECT_EQ(ManifestDefinitionName(Parse(WithAo(json::object()))), "hbao");
  for (const char* d : {"hbao", "cosine", "mentalray", "custom"})
    EXPECT_EQ(ManifestDefinitionName(Parse(WithAo({{"definition", d}}))), d);
  const std::string hbao = OwnDefinition(WithAo({{"definition", "hbao"}}));
  EXPECT_EQ(OwnDefinition(WithAo(json::object())), hbao) << "no definition means hbao";
  EXPECT_NE(OwnDefinition(WithAo({{"definition", "cosine"}})), hbao);
  EXPECT_NE(OwnDefinition(WithAo({{"definition", "mentalray"}})), hbao);
  // custom starts from the hbao definition's values: with no other key, the same quantity.
  EXPECT_EQ(OwnDefinition(WithAo({{"definition", "custom"}})), hbao);
}

TEST(ManifestAoKeys, RefusalsSayWhyAndWhatToDo) {
  EXPECT_EQ(ErrorOf(WithAo({{"definition", "hbao"}, {"weighting", "cosine"}})),
            "m.json: ao.weighting: cosine conflicts with definition hbao, which is uniform; remove the key or use "
            "definition custom");
  EXPECT_THAT(ErrorOf(WithAo({{"definition", "cosine"}, {"falloff", "quadratic"}})),
              HasSubstr("which has no falloff; set hbao.falloff for HBAO's"));
  EXPECT_THAT(ErrorOf(WithAo({{"definition", "cosine"}, {"angle_bias_deg", 10}})),
              HasSubstr("which has no angle bias; set hbao.angle_bias_deg for HBAO's"));
  EXPECT_THAT(ErrorOf(WithAo({{"definition", "mentalray"}, {"falloff", "quadratic"}})),
              HasSubstr("power:p with p = ao.falloff_exponent"));
  EXPECT_THAT(ErrorOf(WithAo({{"spread", 0.5}})), HasSubstr("set ao.definition to mentalray or custom"));
  EXPECT_THAT(ErrorOf(WithAo({{"definition", "custom"}, {"falloff", "linear"}, {"falloff_exponent", 2}})),
              HasSubstr("m.json: ao.falloff: linear conflicts with definition custom"));
}

TEST(ManifestAoKeys, ValuesThatAgreeWithTheDefinitionAreAccepted) {
  EXPECT_EQ(OwnDefinition(WithAo({{"definition", "hbao"}, {"weighting", "uniform"}})),
            OwnDefinition(WithAo({{"definition", "hbao"}})));
  EXPECT_EQ(OwnDefinition(WithAo(
                {{"definition", "cosine"}, {"weighting", "cosine"}, {"falloff", "none"}, {"angle_bias_deg", 0}})),
            OwnDefinition(WithAo({{"definition", "cosine"}})));
  // mentalray's default exponent 1 is linear; power:2 repeats ao.falloff_exponent 2.
  EXPECT_EQ(OwnDefinition(WithAo({{"definition", "mentalray"}, {"falloff", "linear"}})),
            OwnDefinition(WithAo({{"definition", "mentalray"}})));
  EXPECT_EQ(OwnDefinition(WithAo({{"definition", "mentalray"}, {"falloff", "power:2"}, {"falloff_exponent", 2}})),
            OwnDefinition(WithAo({{"definition", "mentalray"}, {"falloff_exponent", 2}})));
  EXPECT_EQ(OwnDefinition(WithAo({{"definition", "custom"}, {"falloff", "power:2"}, {"falloff_exponent", 2}})),
            OwnDefinition(WithAo({{"definition", "custom"}, {"falloff_exponent", 2}})));
  // The shipped manifests' definition-less {"falloff": "none"} stays the hbao definition.
  EXPECT_EQ(ManifestDefinitionName(Parse(WithAo({{"radius", "inf"}, {"falloff", "none"}}))), "hbao");
}

// hbao uses the HBAO run's falloff, bias and radius (hbao.*, else ao.*).
TEST(ManifestAoKeys, HbaoDefinitionFollowsTheHbaoSectionAndRefusesOtherAoValues) {
  const json hbao = {{"falloff", "linear"}, {"angle_bias_deg", 12}, {"radius", 2}};
  const Manifest m = Parse(WithAo({{"definition", "hbao"}}, hbao));
  const AoDefinition d = DefinitionFromManifest(m, "hbao", kSceneRadius);
  EXPECT_EQ(d.weighting, Weighting::kUniform);
  EXPECT_EQ(d.falloff.Name(), "linear");
  EXPECT_NEAR(d.angleBiasRad, 12.0 * 3.14159265358979323846 / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(d.radiusWorld, 2.0);
  // Repeating hbao.*'s values is fine; another value is refused, naming both keys.
  EXPECT_EQ(ErrorOf(WithAo({{"definition", "hbao"}, {"falloff", "linear"}, {"radius", 2}}, hbao)), "");
  const std::vector<std::pair<const char*, json>> conflicts = {
      {"falloff", "quadratic"}, {"angle_bias_deg", 3}, {"radius", 0.37}};
  for (const auto& [key, value] : conflicts) {
    const std::string error = ErrorOf(WithAo({{"definition", "hbao"}, {key, value}}, hbao));
    EXPECT_THAT(error, HasSubstr(std::string("m.json: ao.") + key)) << key;
    EXPECT_THAT(error, HasSubstr(std::string("hbao.") + key)) << key;
    EXPECT_THAT(error, HasSubstr("use definition custom")) << key;
  }
}

// Without a definition, ao values that hbao cannot honour make it custom, from hbao's values.
TEST(ManifestAoKeys, NoDefinitionWithOtherValuesIsCustomFromHbaosValues) {
  const json hbao = {{"falloff", "linear"}, {"angle_bias_deg", 12}, {"radius", 2}};
  {
    // Only the weighting given: cosine, with the HBAO run's falloff, bias and radius.
    const Manifest m = Parse(WithAo({{"weighting", "cosine"}}, hbao));
    EXPECT_EQ(ManifestDefinitionName(m), "custom");
    const AoDefinition d = DefinitionFromManifest(m, "custom", kSceneRadius);
    EXPECT_EQ(d.weighting, Weighting::kCosine);
    EXPECT_EQ(d.falloff.Name(), "linear");
    EXPECT_NEAR(d.angleBiasRad, 12.0 * 3.14159265358979323846 / 180.0, 1e-12);
    EXPECT_DOUBLE_EQ(d.radiusWorld, 2.0);
  }
  {
    // ao values other than hbao.*'s: the reference uses ao's, HBAO keeps hbao's.
    const Manifest m = Parse(WithAo({{"falloff", "none"}, {"angle_bias_deg", 3}, {"radius", 0.37}}, hbao));
    EXPECT_EQ(ManifestDefinitionName(m), "custom");
    const AoDefinition d = DefinitionFromManifest(m, "custom", kSceneRadius);
    EXPECT_EQ(d.weighting, Weighting::kUniform);
    EXPECT_EQ(d.falloff.Name(), "none");
    EXPECT_NEAR(d.angleBiasRad, 3.0 * 3.14159265358979323846 / 180.0, 1e-12);
    EXPECT_DOUBLE_EQ(d.radiusWorld, 0.37);
    const HbaoSettings h = HbaoSettingsFromManifest(m, kSceneRadius);
    EXPECT_EQ(h.falloff.Name(), "linear");
    EXPECT_DOUBLE_EQ(h.radiusWorld, 2.0);
  }
  {
    // An explicit custom likewise starts from the hbao definition.
    const Manifest m = Parse(WithAo({{"definition", "custom"}, {"weighting", "cosine"}}));
    const AoDefinition d = DefinitionFromManifest(m, "custom", kSceneRadius);
    EXPECT_EQ(d.falloff.Name(), "quadratic");
    EXPECT_DOUBLE_EQ(d.radiusWorld, kSceneRadius);
  }
}

// A definition named elsewhere (--definition, a sweep config) replaces ao.definition; the other ao
// keys must still suit it. The comparison presets of `aoval run` take only radius and normals.
TEST(ManifestAoKeys, OtherSourcesOfTheDefinition) {
  const Manifest m = Parse(WithAo({{"falloff", "power:3"}, {"radius", 0.37}, {"normals", "shading"}}));
  try {
    (void)DefinitionFromManifest(m, "cosine", kSceneRadius, "--definition");
    ADD_FAILURE() << "ao.falloff was dropped under --definition cosine";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("ao.falloff: power:3 conflicts with definition cosine (from --definition)"));
  }
  EXPECT_THROW((void)DefinitionFromManifest(m, "exact", kSceneRadius, "--definition"), Error);
  const AoDefinition cosine = PresetFromManifest(m, "cosine", kSceneRadius);
  EXPECT_EQ(cosine.weighting, Weighting::kCosine);
  EXPECT_EQ(cosine.falloff.Name(), "none");
  EXPECT_DOUBLE_EQ(cosine.radiusWorld, 0.37);
  EXPECT_EQ(cosine.normals, NormalSource::kShading);
  EXPECT_EQ(PresetFromManifest(m, "hbao", kSceneRadius).falloff.Name(), "power:3");
}

// Every hbao key changes HBAO's settings (aoval hbao --manifest, run and sweep read them all).
TEST(ManifestSections, EveryHbaoKeyChangesTheHbaoSettings) {
  const std::vector<std::pair<const char*, json>> keys = {
      {"directions", 9},          {"steps", 11},           {"resolution", "full"},
      {"blur_radius", 3},         {"blur_sharpness", 5.5}, {"max_radius_px", 37},
      {"angle_bias_deg", 7.3},    {"falloff", "linear"},   {"radius", 0.37},
      {"normals", "reconstruct"}, {"tangent", "normal"},   {"pattern", "8x8"},
      {"offscreen", "clamp"}};
  const std::string base =
      HbaoSettingsJson(HbaoSettingsFromManifest(Parse(WithAo(json::object())), kSceneRadius)).dump();
  for (const auto& [key, value] : keys) {
    const Manifest m = Parse(WithAo(json::object(), {{key, value}}));
    EXPECT_NE(HbaoSettingsJson(HbaoSettingsFromManifest(m, kSceneRadius)).dump(), base) << "hbao." << key;
  }
}

// Every reference key changes the reference settings (aoval run; aoval reference reads the same).
TEST(ManifestSections, EveryReferenceKeyChangesTheReferenceSettings) {
  const AoDefinition def = PresetCosine(1.0);
  const ReferenceSettings base = ReferenceSettingsFromManifest(Parse(WithAo(json::object())), def);
  auto with = [&](const json& reference) {
    json j = WithAo(json::object());
    j["reference"] = reference;
    return ReferenceSettingsFromManifest(Parse(j), def);
  };
  EXPECT_NE(with({{"spp", 77}}).spp, base.spp);
  EXPECT_NE(with({{"stderr_target", 0.0037}}).stderrTarget, base.stderrTarget);
  EXPECT_NE(with({{"time_budget_s", 3.7}}).timeBudgetS, base.timeBudgetS);
  EXPECT_NE(with({{"seed", 37}}).seed, base.seed);
}

}  // namespace
}  // namespace ao::cli
