// Manifests: every section parses; unknown keys, wrong types and bad values name file and key.
#include "ao/core/manifest.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "support.h"

namespace ao {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

Manifest Parse(const std::string& text) { return ParseManifest(json::parse(text), "m.json", "/base"); }

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Manifest, FullManifestParses) {
  const Manifest m = Parse(R"({
    "description": "test",
    "model": "models/x.glb",
    "camera": {"type": "orthographic", "eye": [0, 5, 0], "target": [0, 0, 0], "up": [0, 0, -1], "height": 4},
    "resolution": [64, 48],
    "ao": {"radius": 1.5, "falloff": "power:2", "weighting": "cosine", "angle_bias_deg": 10, "normals": "shading"},
    "reference": {"spp": 256, "stderr_target": 0.002, "seed": 7, "time_budget_s": 30},
    "hbao": {"directions": 8, "steps": 6, "resolution": "half", "blur_radius": 7, "blur_sharpness": 8,
             "max_radius_px": 64, "normals": "reconstruct", "tangent": "normal", "pattern": "4x4",
             "offscreen": "unoccluded", "angle_bias_deg": 30, "falloff": "quadratic", "radius": 2},
    "effects": {"alpha_mask": "off", "double_sided": true, "ao_ray_sides": "front"}
  })");
  EXPECT_EQ(m.model, "/base/models/x.glb");
  EXPECT_EQ(m.camera.kind, CameraSpec::Kind::kLookAt);
  EXPECT_EQ(m.camera.projection, Projection::kOrthographic);
  EXPECT_DOUBLE_EQ(m.camera.orthoHeight, 4.0);
  EXPECT_EQ((*m.resolution)[0], 64);
  EXPECT_DOUBLE_EQ(*m.ao.radius, 1.5);
  EXPECT_EQ(*m.ao.falloff, "power:2");
  EXPECT_EQ(*m.reference.spp, 256);
  EXPECT_EQ(*m.reference.seed, 7u);
  EXPECT_EQ(*m.hbao.directions, 8);
  EXPECT_EQ(*m.hbao.offscreen, "unoccluded");
  EXPECT_EQ(m.effects.alphaMask, Tristate::kOff);
  EXPECT_EQ(m.effects.doubleSided, Tristate::kOn);
  EXPECT_EQ(m.effects.aoRaySides, "front");
}

TEST(Manifest, BuiltinWithParametersAndInfiniteRadius) {
  const Manifest m = Parse(R"({"builtin": {"name": "crease", "angle_deg": 60}, "ao": {"radius": "inf"}})");
  EXPECT_EQ(m.builtinName, "crease");
  EXPECT_DOUBLE_EQ(m.builtinParams.at("angle_deg"), 60.0);
  EXPECT_TRUE(std::isinf(*m.ao.radius));
}

TEST(Manifest, ErrorsNameTheKey) {
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "colour": 1})"), HasSubstr("m.json: colour: unknown key"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "ao": {"radius": -1}})"), HasSubstr("ao.radius"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "ao": {"radius": "big"}})"), HasSubstr("ao.radius"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "ao": {"falloff": "cubic"}})"), HasSubstr("ao.falloff"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "ao": {"radiuss": 1}})"), HasSubstr("ao.radiuss: unknown key"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "reference": {"spp": 1.5}})"), HasSubstr("reference.spp"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "reference": {"spp": 0}})"), HasSubstr("reference.spp"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "hbao": {"resolution": "quarter"}})"), HasSubstr("hbao.resolution"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "resolution": [0, 10]})"), HasSubstr("resolution"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "resolution": [100000, 100000]})"), HasSubstr("resolution"));
  EXPECT_THAT(ErrorOf(R"({"model": "a.obj", "builtin": "plane"})"), HasSubstr("exactly one"));
  EXPECT_THAT(ErrorOf(R"({})"), HasSubstr("exactly one"));
  EXPECT_THAT(ErrorOf(R"([])"), HasSubstr("must be an object"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "camera": {"eye": [0, 0, 0], "target": [0, 0, 0]}})"),
              HasSubstr("coincide"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "camera": {"eye": [0, 0], "target": [0, 0, 1]}})"),
              HasSubstr("camera.eye"));
  EXPECT_THAT(ErrorOf(R"({"builtin": "plane", "effects": {"alpha_mask": "maybe"}})"), HasSubstr("effects.alpha_mask"));
}

TEST(Manifest, FilesAreReadAndBadJsonNamesTheFile) {
  const std::string dir = test::ScratchDir("manifest");
  WriteTextFile(dir + "/bad.json", "{\"builtin\": ");
  try {
    LoadManifest(dir + "/bad.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.json"));
  }
  WriteTextFile(dir + "/empty.json", "");
  EXPECT_THROW(LoadManifest(dir + "/empty.json"), Error);
  EXPECT_THROW(LoadManifest(dir + "/missing.json"), Error);
  EXPECT_THROW(ManifestFromArgument(dir + "/scene.fbx"), Error);
}

TEST(Manifest, ResolveBuiltinAppliesCameraAndResolution) {
  Manifest m = Parse(R"({"builtin": "plane", "resolution": [33, 17],
                         "camera": {"eye": [0, 3, 0.01], "target": [0, 0, 0], "yfov_deg": 40}})");
  const ResolvedScene r = ResolveScene(m, std::nullopt);
  EXPECT_EQ(r.camera.width, 33);
  EXPECT_NEAR(r.camera.yfovRad, 40.0 * 3.14159265358979323846 / 180.0, 1e-12);
  const ResolvedScene r2 = ResolveScene(m, std::array<int, 2>{8, 6});
  EXPECT_EQ(r2.camera.width, 8);
  EXPECT_EQ(r2.camera.height, 6);
}

TEST(Manifest, EveryShippedManifestParses) {
  namespace fs = std::filesystem;
  int count = 0;
  for (const auto& entry : fs::recursive_directory_iterator(test::SourceDir() + "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const Manifest m = LoadManifest(entry.path().string());
    if (!m.builtinName.empty()) {
      EXPECT_NO_THROW(ResolveScene(m, std::array<int, 2>{16, 12}));
    }
    ++count;
  }
  EXPECT_GT(count, 0);
}

}  // namespace
}  // namespace ao
