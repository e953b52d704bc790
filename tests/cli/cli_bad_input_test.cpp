// Bad input through the `aoval` executable (issue 6 item 2): malformed manifests, models,
// G-buffer and AO EXRs, sweep configs, baselines and metrics. Every refusal must exit 1 with one
// "aoval: <file>: <problem>" line, no sanitizer report, and leave no output (or temporary) behind.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "ao/core/exr_io.h"
#include "ao/core/run_record.h"
#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

namespace fs = std::filesystem;
using Args = std::vector<std::string>;

std::string Join(const Args& a) {
  std::string s;
  for (const std::string& x : a) s += x + " ";
  return s;
}

// Asserts a documented refusal: exit 1, stderr starts with "aoval: ", names `file` and contains
// every `needles` entry, and the folder holds exactly `before` (nothing written, nothing left).
void ExpectRefused(const AovalResult& r, const std::string& what, const std::string& file,
                   const std::vector<std::string>& needles, const std::string& dir,
                   const std::set<std::string>& before) {
  EXPECT_EQ(r.code, 1) << what << "\n" << r.Describe();
  EXPECT_EQ(r.err.rfind("aoval: ", 0), 0u) << what << ": message must start with 'aoval: '\n" << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << what << ": message must name " << file << "\n" << r.err;
  for (const std::string& n : needles)
    EXPECT_NE(r.err.find(n), std::string::npos) << what << ": message must say '" << n << "'\n" << r.err;
  EXPECT_FALSE(HasSanitizerReport(r.err)) << what << "\n" << r.err;
  EXPECT_EQ(Listing(dir), before) << what << ": a failed run left files behind";
}

// --- Manifests --------------------------------------------------------------------------------

struct ManifestCase {
  const char* name;
  const char* json;
  std::vector<std::string> needles;  // besides the file name
};

TEST(CliBadInput, Manifests) {
  const std::string dir = ScratchDir("cli_bad_manifest");
  const std::vector<ManifestCase> cases = {
      {"empty", "", {"not valid JSON"}},
      {"truncated", R"({"builtin": "plane", "camera": {"eye": [0, 1)", {"not valid JSON"}},
      {"array_root", "[1, 2]", {"the manifest: must be an object"}},
      {"string_root", "\"plane\"", {"the manifest: must be an object"}},
      {"no_scene", R"({"resolution": [8, 8]})", {"model", "builtin"}},
      {"both_scenes", R"({"model": "a.obj", "builtin": "plane"})", {"exactly one"}},
      {"unknown_top", R"({"builtin": "plane", "resolutoin": [8, 8]})", {"resolutoin", "unknown key"}},
      {"unknown_builtin_param", R"({"builtin": {"name": "plane", "sise": 2}})", {"sise"}},
      {"unknown_camera",
       R"({"builtin": "plane", "camera": {"eye": [0, 1, 3], "target": [0, 0, 0], "fov": 50}})",
       {"camera.fov", "unknown key"}},
      {"unknown_ao", R"({"builtin": "plane", "ao": {"radiuss": 1}})", {"ao.radiuss", "unknown key"}},
      {"unknown_reference", R"({"builtin": "plane", "reference": {"sp": 4}})", {"reference.sp", "unknown key"}},
      {"unknown_hbao", R"({"builtin": "plane", "hbao": {"dirs": 4}})", {"hbao.dirs", "unknown key"}},
      {"unknown_effects", R"({"builtin": "plane", "effects": {"alpha": "on"}})", {"effects.alpha", "unknown key"}},
      {"string_for_number", R"({"builtin": "plane", "ao": {"radius": "1.5"}})", {"ao.radius", "number"}},
      {"array_for_object", R"({"builtin": "plane", "ao": [1]})", {"ao", "object"}},
      {"object_for_array", R"({"builtin": "plane", "resolution": {"w": 8, "h": 8}})", {"resolution"}},
      {"string_resolution", R"({"builtin": "plane", "resolution": "8x8"})", {"resolution"}},
      {"float_spp", R"({"builtin": "plane", "reference": {"spp": 1.5}})", {"reference.spp", "integer"}},
      {"bool_directions", R"({"builtin": "plane", "hbao": {"directions": true}})", {"hbao.directions"}},
      {"number_model", R"({"model": 3})", {"model"}},
      {"overflow_radius", R"({"builtin": "plane", "ao": {"radius": 1e400}})", {"1e400"}},
      {"overflow_eye", R"({"builtin": "plane", "camera": {"eye": [0, 1e999, 3], "target": [0, 0, 0]}})", {"1e999"}},
      {"negative_radius", R"({"builtin": "plane", "ao": {"radius": -1}})", {"ao.radius"}},
      {"zero_radius", R"({"builtin": "plane", "hbao": {"radius": 0}})", {"hbao.radius"}},
      {"bias_90", R"({"builtin": "plane", "ao": {"angle_bias_deg": 90}})", {"ao.angle_bias_deg"}},
      {"bad_falloff", R"({"builtin": "plane", "ao": {"falloff": "cubic"}})", {"ao.falloff"}},
      {"eye_is_target",
       R"({"builtin": "plane", "camera": {"eye": [0, 1, 0], "target": [0, 1, 0]}})",
       {"camera", "coincide"}},
      {"up_parallel",
       R"({"builtin": "plane", "camera": {"eye": [0, 2, 0], "target": [0, 0, 0], "up": [0, 1, 0]}})",
       {"camera", "parallel"}},
      {"up_zero",
       R"({"builtin": "plane", "camera": {"eye": [0, 2, 1], "target": [0, 0, 0], "up": [0, 0, 0]}})",
       {"camera"}},
      {"eye_huge", R"({"builtin": "plane", "camera": {"eye": [0, 1e308, 1], "target": [0, -1e308, 0]}})", {"camera"}},
      {"fov_0",
       R"({"builtin": "plane", "camera": {"eye": [0, 1, 3], "target": [0, 0, 0], "yfov_deg": 0}})",
       {"camera.yfov_deg"}},
      {"fov_180",
       R"({"builtin": "plane", "camera": {"eye": [0, 1, 3], "target": [0, 0, 0], "yfov_deg": 180}})",
       {"camera.yfov_deg"}},
      {"ortho_height_0",
       R"({"builtin": "plane", "camera": {"type": "orthographic", "eye": [0, 1, 3], "target": [0, 0, 0], "height": 0}})",
       {"camera.height"}},
      {"camera_type",
       R"({"builtin": "plane", "camera": {"type": "fisheye", "eye": [0, 1, 3], "target": [0, 0, 0]}})",
       {"camera.type"}},
      {"no_eye", R"({"builtin": "plane", "camera": {"target": [0, 0, 0]}})", {"camera.eye"}},
      {"gltf_camera_missing", R"({"builtin": "plane", "camera": {"gltf_camera": 0}})", {"gltf_camera"}},
      {"resolution_huge", R"({"builtin": "plane", "resolution": [100000, 100000]})", {"resolution", "100000"}},
      {"resolution_zero", R"({"builtin": "plane", "resolution": [0, 5]})", {"resolution", "0x5"}},
      {"resolution_negative", R"({"builtin": "plane", "resolution": [-8, 8]})", {"resolution"}},
      {"resolution_three", R"({"builtin": "plane", "resolution": [8, 8, 8]})", {"resolution"}},
      {"spp_huge", R"({"builtin": "plane", "reference": {"spp": 1000000000000}})", {"reference.spp"}},
      {"spp_float_huge", R"({"builtin": "plane", "reference": {"spp": 1e12}})", {"reference.spp"}},
      {"spp_zero", R"({"builtin": "plane", "reference": {"spp": 0}})", {"reference.spp"}},
      {"stderr_negative", R"({"builtin": "plane", "reference": {"stderr_target": -0.1}})", {"reference.stderr_target"}},
      {"unknown_builtin", R"({"builtin": "plan"})", {"plan"}},
      {"missing_model", R"({"model": "nothere.glb"})", {"nothere.glb"}},
      {"unknown_extension", R"({"model": "model.fbx"})", {"model.fbx"}},
      {"bad_tristate", R"({"builtin": "plane", "effects": {"alpha_mask": "maybe"}})", {"effects.alpha_mask"}},
  };
  for (const ManifestCase& c : cases) {
    const std::string file = dir + "/" + c.name + ".json";
    WriteFile(file, c.json);
    const std::set<std::string> before = Listing(dir);
    // Without --resolution so the manifest's own resolution is what is checked.
    const bool hasResolution = std::string(c.json).find("resolution") != std::string::npos;
    Args args = {"gbuffer", file, "--out", dir + "/out.exr"};
    if (!hasResolution) args.insert(args.end(), {"--resolution", "8x6"});
    ExpectRefused(RunAoval(args), c.name, c.name + std::string(".json"), c.needles, dir, before);
  }
  // The same parser behind the other commands that take a SCENE or --manifest.
  const std::string bad = dir + "/unknown_ao.json";
  const std::set<std::string> before = Listing(dir);
  ExpectRefused(RunAoval({"reference", bad, "--out", dir + "/r.exr", "--spp", "8"}), "reference", "unknown_ao.json",
                {"ao.radiuss"}, dir, before);
  ExpectRefused(RunAoval({"run", bad, "--out", dir + "/run", "--spp", "8"}), "run", "unknown_ao.json", {"ao.radiuss"},
                dir, before);
}

TEST(CliBadInput, SceneArguments) {
  const std::string dir = ScratchDir("cli_bad_scene_arg");
  const std::set<std::string> before = Listing(dir);
  const std::string out = dir + "/out.exr";
  struct Case {
    Args args;
    std::string file;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {{"gbuffer", dir + "/missing.obj", "--out", out}, "missing.obj", {"no such file"}},
      {{"gbuffer", dir + "/missing.json", "--out", out}, "missing.json", {}},
      {{"gbuffer", dir + "/model.fbx", "--out", out}, "model.fbx", {}},
      {{"gbuffer", "builtin:nope", "--out", out}, "builtin:nope", {"unknown"}},
      {{"gbuffer", "builtin:crease?angle_deg=abc", "--out", out}, "angle_deg", {}},
      {{"gbuffer", "builtin:crease?bogus=1", "--out", out}, "bogus", {}},
      {{"reference", "builtin:plane", "--out", out, "--resolution", "8x8", "--debug-pixel", "9,9"}, "9,9", {"outside"}},
      // Inputs that do not exist are input errors (1) in every command; option values are usage
      // errors (2, CliUsage).
      {{"compare", dir + "/missing.exr", dir + "/missing2.exr"}, "missing.exr", {"no such file"}},
      {{"report", dir + "/no_such_folder"}, "no_such_folder", {"no such folder"}},
      {{"run", "builtin:plane", "--out", dir + "/r", "--baseline", dir + "/missing.json"},
       "missing.json",
       {"no such file"}},
      {{"hbao", dir + "/missing.exr", "--out", out}, "missing.exr", {}},
      {{"check", dir + "/missing.json", "--baseline", dir + "/b.json"}, "missing.json", {}},
  };
  for (const Case& c : cases) ExpectRefused(RunAoval(c.args), Join(c.args), c.file, c.needles, dir, before);
}

// Absurd sizes are refused from an estimate before anything is allocated. The budget is lowered
// with AOVAL_MEMORY_LIMIT_MB so that the test does not depend on the machine's memory.
TEST(CliBadInput, MemoryBudgetRefusesBeforeAllocating) {
  const std::string dir = ScratchDir("cli_bad_memory");
  const std::set<std::string> before = Listing(dir);
  const std::vector<std::string> env = {"AOVAL_MEMORY_LIMIT_MB=64"};
  for (const char* cmd : {"gbuffer", "reference", "run"}) {
    Args args = {cmd, "builtin:plane", "--resolution", "4096x4096", "--out", dir + "/out"};
    if (std::string(cmd) != "gbuffer") args.insert(args.end(), {"--spp", "8"});
    ExpectRefused(RunAoval(args, env), cmd, "4096x4096", {"MiB", "budget"}, dir, before);
  }
  // A G-buffer EXR that is small on disk (one constant Z channel compresses to almost nothing)
  // but large in memory once HBAO runs on it.
  {
    ASSERT_EQ(RunAoval({"gbuffer", "builtin:plane", "--resolution", "8x6", "--out", dir + "/small.exr"}).code, 0);
    ChannelImage big = ReadExr(dir + "/small.exr");
    big.width = 2048;
    big.height = 2048;
    big.channels.clear();
    big.Add("Z", Plane(2048, 2048, 3.0f));
    WriteExr(dir + "/big_gbuffer.exr", big);
    std::filesystem::remove(dir + "/small.exr");
  }
  const std::set<std::string> withBig = Listing(dir);
  ExpectRefused(RunAoval({"hbao", dir + "/big_gbuffer.exr", "--out", dir + "/ao.exr"}, env), "hbao", "big_gbuffer.exr",
                {"2048x2048", "budget"}, dir, withBig);
  // A sweep config that asks for a huge image.
  const std::string cfg = dir + "/big_sweep.json";
  WriteFile(cfg, R"({"scene": "builtin:plane", "resolution": [4096, 4096]})");
  const std::set<std::string> withCfg = Listing(dir);  // includes big_gbuffer.exr
  ExpectRefused(RunAoval({"sweep", cfg, "--out", dir + "/sw"}, env), "sweep", "4096x4096", {"budget"}, dir, withCfg);
}

// --- Models through `aoval gbuffer` -------------------------------------------------------------

TEST(CliBadInput, GltfInvalidFolder) {
  const fs::path root = fs::path(SharedScenes()) / "gltf-invalid";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " is absent";
  const std::string dir = ScratchDir("cli_bad_gltf_invalid");
  int files = 0, loaded = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    ++files;
    const std::string out = dir + "/out.exr";
    const AovalResult r = RunAoval({"gbuffer", e.path().string(), "--resolution", "16x12", "--out", out});
    EXPECT_FALSE(HasSanitizerReport(r.err)) << e.path() << r.err;
    if (r.code == 0) {
      ++loaded;
      const ChannelImage img = ReadExr(out);
      EXPECT_EQ(img.width, 16) << e.path();
      for (const auto& [name, plane] : img.channels)
        for (float v : plane.data) ASSERT_TRUE(std::isfinite(v)) << e.path() << " channel " << name;
      fs::remove(out);
    } else {
      ExpectRefused(r, e.path().string(), e.path().filename().string(), {}, dir, {});
    }
  }
  EXPECT_GE(files, 10) << "the folder lost its files?";
  EXPECT_GE(loaded, 1) << "the positive control (BoxTextured) must load";
  EXPECT_LT(loaded, files) << "some of these files must be refused";
}

TEST(CliBadInput, MalformedModels) {
  const std::string dir = ScratchDir("cli_bad_models");
  struct Case {
    const char* file;
    std::string bytes;
    std::vector<std::string> needles;
  };
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  std::vector<Case> cases = {
      {"empty.glb", "", {"empty"}},
      {"empty.gltf", "", {"empty"}},
      {"empty.obj", "", {"no triangles"}},
      {"junk.glb", "glTF\x02\x00\x00\x00garbage", {}},
      {"truncated.gltf", R"({"asset": {"version": "2.0"}, "meshes": [)", {}},
      {"no_buffer.gltf",
       R"({"asset": {"version": "2.0"}, "buffers": [{"uri": "missing.bin", "byteLength": 36}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})",
       {"missing.bin"}},
      {"index_out_of_range.obj", tri + "f 1 2 9\n", {"out of range"}},
      {"negative_index.obj", tri + "f 1 2 -7\n", {"out of range"}},
      {"overflow_vertex.obj", "v 0 0 0\nv 1 0 0\nv 1e400 1 0\nf 1 2 3\n", {"not finite"}},
      {"only_vertices.obj", tri, {"no triangles"}},
      {"degenerate.obj", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n", {"bounds"}},
      {"missing_mtl.obj", "mtllib nope.mtl\n" + tri + "usemtl a\nf 1 2 3\n", {"nope.mtl"}},
      {"missing_texture.obj", "mtllib tex.mtl\n" + tri + "vt 0 0\nusemtl a\nf 1/1 2/1 3/1\n", {"nope.png"}},
  };
  WriteFile(dir + "/tex.mtl", "newmtl a\nmap_d nope.png\n");
  // A valid binary glTF, cut in half: from the shared folder when present.
  const fs::path glb = fs::path(SharedScenes()) / "gltf-invalid/BoxBadNormals-glTF-Binary/BoxBadNormals.glb";
  if (fs::exists(glb)) {
    const std::string whole = ReadFile(glb.string());
    cases.push_back({"half.glb", whole.substr(0, whole.size() / 2), {}});
    cases.push_back({"header_only.glb", whole.substr(0, 12), {}});
  }
  for (const Case& c : cases) WriteFile(dir + "/" + c.file, c.bytes);
  const std::set<std::string> before = Listing(dir);
  for (const Case& c : cases) {
    const AovalResult r = RunAoval({"gbuffer", dir + "/" + c.file, "--resolution", "16x12", "--out", dir + "/out.exr"});
    ExpectRefused(r, c.file, c.file, c.needles, dir, before);
  }
}

// --- G-buffer EXRs through `aoval hbao`, AO EXRs through `aoval compare` -------------------------

class CliBadExr : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ScratchDir("cli_bad_exr");
    good_ = dir_ + "/good.exr";
    ASSERT_EQ(RunAoval({"gbuffer", "builtin:demo", "--resolution", "24x16", "--out", good_}).code, 0);
    image_ = ReadExr(good_);
  }
  // Writes a modified copy of the valid G-buffer.
  std::string Variant(const std::string& name, const std::function<void(ChannelImage&)>& edit) {
    ChannelImage img = image_;
    edit(img);
    const std::string path = dir_ + "/" + name;
    WriteExr(path, img);
    return path;
  }
  static Plane* Channel(ChannelImage& img, const std::string& name) {
    for (auto& [n, p] : img.channels)
      if (n == name) return &p;
    return nullptr;
  }
  // A pixel that sees geometry (id >= 0).
  std::pair<int, int> HitPixel() const {
    const Plane* id = image_.Find("id");
    for (int y = 0; y < id->height; ++y)
      for (int x = 0; x < id->width; ++x)
        if ((*id)(x, y) >= 0) return {x, y};
    ADD_FAILURE() << "no hit pixel";
    return {0, 0};
  }
  std::string dir_, good_;
  ChannelImage image_;
};

TEST_F(CliBadExr, GBuffersAreRefusedWithFileChannelAndPixel) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const auto [hx, hy] = HitPixel();
  const std::string pixel = "(" + std::to_string(hx) + ", " + std::to_string(hy) + ")";
  struct Case {
    std::string file;
    std::vector<std::string> needles;
  };
  std::vector<Case> cases;
  WriteFile(dir_ + "/empty.exr", "");
  cases.push_back({"empty.exr", {}});
  const std::string whole = ReadFile(good_);
  WriteFile(dir_ + "/half.exr", whole.substr(0, whole.size() / 2));
  cases.push_back({"half.exr", {}});
  WriteFile(dir_ + "/header_cut.exr", whole.substr(0, 40));
  cases.push_back({"header_cut.exr", {}});
  WriteFile(dir_ + "/text.exr", "this is not an image\n");
  cases.push_back({"text.exr", {}});
  Variant("no_z.exr",
          [](ChannelImage& img) { std::erase_if(img.channels, [](const auto& c) { return c.first == "Z"; }); });
  cases.push_back({"no_z.exr", {"Z"}});
  Variant("nan_z.exr", [&](ChannelImage& img) { (*Channel(img, "Z"))(hx, hy) = nan; });
  cases.push_back({"nan_z.exr", {"Z", "NaN", pixel}});
  Variant("nan_z_sky.exr", [&](ChannelImage& img) {
    // NaN is refused even where the id says sky: NaN is never a sky marker.
    Plane& z = *Channel(img, "Z");
    const Plane& id = *Channel(img, "id");
    for (std::size_t i = 0; i < z.data.size(); ++i)
      if (id.data[i] < 0) z.data[i] = nan;
  });
  if (std::find_if(image_.Find("id")->data.begin(), image_.Find("id")->data.end(), [](float v) { return v < 0; }) !=
      image_.Find("id")->data.end())
    cases.push_back({"nan_z_sky.exr", {"Z", "NaN"}});
  for (const char* ch : {"N.X", "N.Z", "P.Y", "P.Z"}) {
    const std::string name = std::string("nan_") + ch + ".exr";
    Variant(name, [&](ChannelImage& img) { (*Channel(img, ch))(hx, hy) = nan; });
    cases.push_back({name, {std::string(1, ch[0]), "not finite", pixel}});
  }
  Variant("inf_p.exr", [&](ChannelImage& img) { (*Channel(img, "P.X"))(hx, hy) = inf; });
  cases.push_back({"inf_p.exr", {"P", "not finite", pixel}});
  Variant("nan_id.exr", [&](ChannelImage& img) { (*Channel(img, "id"))(hx, hy) = nan; });
  cases.push_back({"nan_id.exr", {"id", pixel}});
  Variant("huge_id.exr", [&](ChannelImage& img) { (*Channel(img, "id"))(hx, hy) = 1e20f; });
  cases.push_back({"huge_id.exr", {"id", pixel}});
  Variant("no_camera.exr", [](ChannelImage& img) {
    img.matrixAttributes.clear();
    img.stringAttributes.clear();
    img.floatAttributes.clear();
  });
  cases.push_back({"no_camera.exr", {"worldToCamera"}});
  Variant("no_projection.exr", [](ChannelImage& img) {
    img.matrixAttributes.erase("worldToNDC");
    img.stringAttributes.erase("aoval:projection");
  });
  cases.push_back({"no_projection.exr", {"camera"}});
  Variant("singular_camera.exr",
          [](ChannelImage& img) { img.matrixAttributes["worldToCamera"] = std::vector<float>(16, 0.0f); });
  cases.push_back({"singular_camera.exr", {"camera"}});
  Variant("nan_camera.exr", [&](ChannelImage& img) { img.matrixAttributes["worldToCamera"][5] = nan; });
  cases.push_back({"nan_camera.exr", {"worldToCamera", "not finite"}});
  Variant("fov_zero.exr", [](ChannelImage& img) { img.floatAttributes["aoval:yfovRad"] = 0.0f; });
  cases.push_back({"fov_zero.exr", {"field of view"}});
  Variant("fov_nan.exr", [&](ChannelImage& img) { img.floatAttributes["aoval:yfovRad"] = nan; });
  cases.push_back({"fov_nan.exr", {"field of view"}});
  Variant("bad_projection.exr", [](ChannelImage& img) { img.stringAttributes["aoval:projection"] = "fisheye"; });
  cases.push_back({"bad_projection.exr", {"fisheye"}});
  // An engine's G-buffer does not know the scene's AO radius: without --radius, HBAO refuses
  // rather than run at 1 world unit.
  Variant("no_radius.exr", [](ChannelImage& img) { img.floatAttributes.erase("aoval:aoRadius"); });
  cases.push_back({"no_radius.exr", {"aoval:aoRadius", "--radius"}});
  Variant("bad_radius.exr", [](ChannelImage& img) { img.floatAttributes["aoval:aoRadius"] = -1.0f; });
  cases.push_back({"bad_radius.exr", {"aoval:aoRadius", "positive"}});

  const std::set<std::string> before = Listing(dir_);
  for (const Case& c : cases) {
    const AovalResult r = RunAoval({"hbao", dir_ + "/" + c.file, "--out", dir_ + "/ao.exr"});
    ExpectRefused(r, c.file, c.file, c.needles, dir_, before);
  }
  // `aoval compare --gbuffer` reads G-buffers through the same reader.
  const std::string ao = dir_ + "/ok_ao.exr";
  ASSERT_EQ(RunAoval({"hbao", good_, "--out", ao}).code, 0);
  const std::set<std::string> withAo = Listing(dir_);
  ExpectRefused(RunAoval({"compare", ao, ao, "--gbuffer", dir_ + "/nan_z.exr", "--out-dir", dir_ + "/cmp"}),
                "compare --gbuffer", "nan_z.exr", {"NaN"}, dir_, withAo);
}

// Inf (and Z <= 0) is documented as sky: such a G-buffer is accepted and its AO is finite, with
// A = 1 at the sky pixel.
TEST_F(CliBadExr, InfiniteDepthIsSkyAndGivesFiniteAo) {
  const auto [hx, hy] = HitPixel();
  const std::string path = Variant("inf_z.exr", [&](ChannelImage& img) {
    (*Channel(img, "Z"))(hx, hy) = std::numeric_limits<float>::infinity();
    (*Channel(img, "id"))(hx, hy) = 7.0f;  // the id says hit; the depth says sky
  });
  const std::string noIdNoN = Variant("z_only.exr", [&](ChannelImage& img) {
    std::erase_if(img.channels, [](const auto& c) { return c.first != "Z"; });
    (*Channel(img, "Z"))(hx, hy) = -1.0f;
  });
  const std::string zeroN = Variant("zero_n.exr", [&](ChannelImage& img) {
    for (const char* ch : {"N.X", "N.Y", "N.Z"}) (*Channel(img, ch))(hx, hy) = 0.0f;
  });
  for (const std::string& in : {path, noIdNoN, zeroN}) {
    for (const char* tangent : {"gradient", "normal"}) {
      const std::string out = dir_ + "/ao_inf.exr";
      const AovalResult r = RunAoval({"hbao", in, "--out", out, "--resolution", "full", "--tangent", tangent});
      ASSERT_EQ(r.code, 0) << in << " " << tangent << r.Describe();
      const AoImage ao = ReadAoExr(out);  // refuses NaN itself
      for (float v : ao.accessibility.data) ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << in << " " << tangent;
      if (in != zeroN) {
        EXPECT_EQ(ao.accessibility(hx, hy), 1.0f) << "sky is open";
      }
      fs::remove(out);
    }
  }
}

TEST_F(CliBadExr, AoImagesThroughCompare) {
  const std::string a = dir_ + "/a.exr", b = dir_ + "/b.exr";
  ASSERT_EQ(RunAoval({"hbao", good_, "--out", a}).code, 0);
  ASSERT_EQ(RunAoval({"reference", "builtin:demo", "--resolution", "24x16", "--spp", "8", "--out", b}).code, 0);
  AoImage img = ReadAoExr(a);
  auto writeAo = [&](const std::string& name, const std::function<void(ChannelImage&)>& edit) {
    ChannelImage c;
    c.width = img.accessibility.width;
    c.height = img.accessibility.height;
    c.Add("Y", img.accessibility);
    edit(c);
    WriteExr(dir_ + "/" + name, c);
  };
  writeAo("nan_y.exr", [](ChannelImage& c) { c.channels[0].second(3, 2) = std::numeric_limits<float>::quiet_NaN(); });
  // Renamed by a move: assigning the literal trips a GCC 12 -Wrestrict false positive.
  writeAo("no_y.exr", [](ChannelImage& c) { c.channels[0].first = std::string(1, 'R'); });
  {
    ChannelImage small;
    small.width = 12;
    small.height = 8;
    small.Add("Y", Plane(12, 8, 0.5f));
    WriteExr(dir_ + "/small.exr", small);
  }
  WriteFile(dir_ + "/empty_ao.exr", "");
  const std::set<std::string> before = Listing(dir_);
  struct Case {
    std::string test, ref, file;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"nan_y.exr", "b.exr", "nan_y.exr", {"Y", "not finite", "(3, 2)"}},
      {"a.exr", "nan_y.exr", "nan_y.exr", {"Y", "not finite"}},
      {"no_y.exr", "b.exr", "no_y.exr", {"Y"}},
      {"a.exr", "small.exr", "small.exr", {"24x16", "12x8"}},
      {"empty_ao.exr", "b.exr", "empty_ao.exr", {}},
      {good_.substr(dir_.size() + 1), "b.exr", "good.exr", {"Y"}},
  };
  for (const Case& c : cases) {
    const AovalResult r =
        RunAoval({"compare", dir_ + "/" + c.test, dir_ + "/" + c.ref, "--out-dir", dir_ + "/cmp", "--gbuffer", good_});
    ExpectRefused(r, c.test + " vs " + c.ref, c.file, c.needles, dir_, before);
  }
}

// The OpenImageIO module (libaoval_oiio.so) is opened only to read or write a PNG: without it,
// EXR-only work still runs, and a PNG texture is refused with a message naming the module.
TEST(CliBadInput, MissingImageModule) {
  const std::string dir = ScratchDir("cli_bad_module");
  const std::string missing = dir + "/nowhere/libaoval_oiio.so";
  const std::vector<std::string> env = {"AOVAL_OIIO_MODULE=" + missing};
  const std::string a = dir + "/a.exr";
  ASSERT_EQ(RunAoval({"reference", "builtin:plane", "--resolution", "16x12", "--spp", "4", "--out", a}, env).code, 0);
  const AovalResult metrics = RunAoval({"compare", a, a, "--json", dir + "/m.json"}, env);
  EXPECT_EQ(metrics.code, 0) << metrics.Describe();
  WritePng8(dir + "/mask.png", 2, 2, 4, std::vector<std::uint8_t>(16, 255));
  WriteFile(dir + "/m.mtl", "newmtl a\nmap_d mask.png\n");
  WriteFile(dir + "/m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\n");
  const std::set<std::string> before = Listing(dir);
  ExpectRefused(RunAoval({"gbuffer", dir + "/m.obj", "--resolution", "16x12", "--out", dir + "/g.exr"}, env),
                "gbuffer without the module", "mask.png",
                {"cannot load " + missing, "PNG/JPEG textures and PNG output need it"}, dir, before);
  const AovalResult pngs = RunAoval({"compare", a, a, "--out-dir", dir + "/cmp"}, env);
  EXPECT_EQ(pngs.code, 1) << pngs.Describe();
  EXPECT_NE(pngs.err.find("cannot load " + missing), std::string::npos) << pngs.err;
  // --image-module names it instead, before the variable. A process of its own: a process loads
  // the module once, and this test process may have loaded it already.
  const AovalResult byOption = RunAovalProcess({"--image-module", missing, "compare", a, a, "--out-dir", dir + "/cmp"},
                                               {"AOVAL_OIIO_MODULE=" + dir + "/elsewhere.so"});
  EXPECT_EQ(byOption.code, 1) << byOption.Describe();
  EXPECT_NE(byOption.err.find("cannot load " + missing), std::string::npos) << byOption.err;
}

// --- Sweep configs, baselines, metrics ------------------------------------------------------------

TEST(CliBadInput, SweepConfigs) {
  const std::string dir = ScratchDir("cli_bad_sweep");
  const std::vector<ManifestCase> cases = {
      {"empty", "", {"not valid JSON"}},
      {"truncated", R"({"scene": "builtin:plane", "hbao": {)", {"not valid JSON"}},
      {"array", "[]", {"object"}},
      {"no_scene", R"({"resolution": [8, 8]})", {"scene"}},
      {"scene_number", R"({"scene": 5})", {"scene"}},
      {"unknown_top", R"({"scene": "builtin:plane", "grid": {}})", {"grid", "unknown key"}},
      {"unknown_hbao", R"({"scene": "builtin:plane", "hbao": {"dirs": [2]}})", {"hbao.dirs", "unknown key"}},
      {"unknown_reference", R"({"scene": "builtin:plane", "reference": {"sp": [8]}})", {"reference.sp", "unknown key"}},
      {"unknown_timing", R"({"scene": "builtin:plane", "timing": {"warm": 1}})", {"timing.warm", "unknown key"}},
      {"hbao_not_object", R"({"scene": "builtin:plane", "hbao": [2]})", {"hbao", "object"}},
      {"directions_string", R"({"scene": "builtin:plane", "hbao": {"directions": "4"}})", {"hbao.directions"}},
      {"directions_elem", R"({"scene": "builtin:plane", "hbao": {"directions": ["4"]}})", {"hbao.directions"}},
      {"directions_zero", R"({"scene": "builtin:plane", "hbao": {"directions": [0]}})", {"hbao.directions"}},
      {"directions_float_huge", R"({"scene": "builtin:plane", "hbao": {"directions": [1e300]}})", {"hbao.directions"}},
      {"steps_empty", R"({"scene": "builtin:plane", "hbao": {"steps": []}})", {"hbao.steps"}},
      {"spp_small", R"({"scene": "builtin:plane", "reference": {"spp": [4]}})", {"reference.spp"}},
      {"radius_overflow", R"({"scene": "builtin:plane", "hbao": {"radius": [1e400]}})", {"1e400"}},
      {"resolution_zero", R"({"scene": "builtin:plane", "resolution": [0, 4]})", {"resolution"}},
      {"definition", R"({"scene": "builtin:plane", "definition": "exact"})", {"definition"}},
      {"metric", R"({"scene": "builtin:plane", "metric": "psnr"})", {"metric"}},
      {"directions_fraction",
       R"({"scene": "builtin:plane", "hbao": {"directions": [2.5]}})",
       {"hbao.directions", "2.5", "integer"}},
      {"steps_bool", R"({"scene": "builtin:plane", "hbao": {"steps": [true]}})", {"hbao.steps", "integer"}},
      {"spp_fraction", R"({"scene": "builtin:plane", "reference": {"spp": [16.5]}})", {"reference.spp", "integer"}},
      {"resolution_fraction", R"({"scene": "builtin:plane", "resolution": [8.5, 8]})", {": resolution:", "integer"}},
  };
  for (const ManifestCase& c : cases) WriteFile(dir + "/" + c.name + ".json", c.json);
  const std::set<std::string> before = Listing(dir);
  for (const ManifestCase& c : cases) {
    const AovalResult r = RunAoval({"sweep", dir + "/" + c.name + ".json", "--out", dir + "/out"});
    ExpectRefused(r, c.name, c.name, c.needles, dir, before);
  }
  // Refused before any work, and the message names the config as well as the value: once the
  // runner passed the scene and the spp on without the config's name.
  const std::vector<ManifestCase> unnamed = {
      {"spp_huge", R"({"scene": "builtin:plane", "reference": {"spp": [1000000000000]}})", {"spp", "1000000000000"}},
      {"converged_huge",
       R"({"scene": "builtin:plane", "reference": {"converged_spp": 1000000000000}})",
       {"spp", "1000000000000"}},
      {"resolution_huge", R"({"scene": "builtin:plane", "resolution": [100000, 100000]})", {"100000x100000"}},
      {"missing_scene_file", R"({"scene": "nothere.json"})", {"nothere.json"}},
  };
  for (const ManifestCase& c : unnamed) WriteFile(dir + "/" + c.name + ".json", c.json);
  const std::set<std::string> withUnnamed = Listing(dir);
  for (const ManifestCase& c : unnamed) {
    const AovalResult r = RunAoval({"sweep", dir + "/" + c.name + ".json", "--out", dir + "/out"});
    ExpectRefused(r, c.name, c.name + std::string(".json: "), c.needles, dir, withUnnamed);
  }
  // Merge of shard folders that are not sweeps.
  fs::create_directories(dir + "/shard_empty");
  WriteFile(dir + "/bad_shard.json", "{\"hbao\": 3}");
  const std::set<std::string> withShard = Listing(dir);
  ExpectRefused(RunAoval({"sweep", "merge", dir + "/shard_empty", "--out", dir + "/merged"}), "merge empty folder",
                "shard_empty", {}, dir, withShard);
  ExpectRefused(RunAoval({"sweep", "merge", dir + "/bad_shard.json", "--out", dir + "/merged"}), "merge bad shard",
                "bad_shard.json", {}, dir, withShard);
}

TEST(CliBadInput, BaselinesAndMetrics) {
  const std::string dir = ScratchDir("cli_bad_check");
  // A real metrics.json from a small comparison.
  const std::string gb = dir + "/gb.exr", ao = dir + "/ao.exr", ref = dir + "/ref.exr";
  ASSERT_EQ(RunAoval({"gbuffer", "builtin:crease", "--resolution", "16x12", "--out", gb}).code, 0);
  ASSERT_EQ(RunAoval({"hbao", gb, "--out", ao}).code, 0);
  ASSERT_EQ(RunAoval({"reference", "builtin:crease", "--resolution", "16x12", "--spp", "8", "--out", ref}).code, 0);
  ASSERT_EQ(RunAoval({"compare", ao, ref, "--gbuffer", gb, "--scene", "crease", "--out-dir", dir + "/cmp"}).code, 0);
  const std::string metrics = dir + "/cmp/metrics.json";
  const std::string good = dir + "/good_baseline.json";
  ASSERT_EQ(RunAoval({"check", metrics, "--baseline", good, "--update"}).code, 0);
  ASSERT_EQ(RunAoval({"check", metrics, "--baseline", good}).code, 0);
  const nlohmann::json base = ReadJson(good);
  ASSERT_TRUE(base.contains("comparisons") && !base["comparisons"].empty());
  const std::string key = base["comparisons"].begin().key();

  auto edited = [&](auto edit) {
    nlohmann::json j = base;
    edit(j);
    return j.dump();
  };
  const std::vector<std::pair<std::string, std::string>> baselines = {
      {"b_empty.json", ""},
      {"b_truncated.json", base.dump().substr(0, 40)},
      {"b_array.json", "[]"},
      {"b_format.json", edited([](nlohmann::json& j) { j["format"] = "aoval-baseline-99"; })},
      {"b_comparisons_array.json", edited([](nlohmann::json& j) { j["comparisons"] = nlohmann::json::array(); })},
      {"b_value_string.json",
       edited([&](nlohmann::json& j) { j["comparisons"][key]["metrics"]["all.rmse"]["value"] = "0.1"; })},
      {"b_no_value.json",
       edited([&](nlohmann::json& j) { j["comparisons"][key]["metrics"]["all.rmse"].erase("value"); })},
      {"b_better.json",
       edited([&](nlohmann::json& j) { j["comparisons"][key]["metrics"]["all.rmse"]["better"] = "sideways"; })},
      {"b_tolerance.json",
       edited([&](nlohmann::json& j) { j["comparisons"][key]["metrics"]["all.rmse"]["tolerance"] = -1; })},
  };
  for (const auto& [name, text] : baselines) WriteFile(dir + "/" + name, text);
  const nlohmann::json m = ReadJson(metrics);
  WriteFile(dir + "/m_empty.json", "");
  WriteFile(dir + "/m_array.json", "[1]");
  nlohmann::json noAll = m;
  noAll.erase("regions");
  WriteFile(dir + "/m_no_regions.json", noAll.dump());
  WriteFile(dir + "/m_truncated.json", m.dump().substr(0, m.dump().size() / 2));
  const std::set<std::string> before = Listing(dir);
  for (const auto& [name, text] : baselines) {
    const AovalResult r = RunAoval({"check", metrics, "--baseline", dir + "/" + name});
    ExpectRefused(r, name, name, {}, dir, before);
  }
  for (const char* name : {"m_empty.json", "m_array.json", "m_no_regions.json", "m_truncated.json"}) {
    const AovalResult r = RunAoval({"check", dir + "/" + name, "--baseline", good});
    ExpectRefused(r, name, name, {}, dir, before);
  }
  ExpectRefused(RunAoval({"check", dir + "/missing.json", "--baseline", good}), "missing metrics", "missing.json", {},
                dir, before);
  ExpectRefused(RunAoval({"check", metrics, "--baseline", dir + "/missing_b.json"}), "missing baseline",
                "missing_b.json", {}, dir, before);
  // A failed check writes no JUnit file either.
  ExpectRefused(RunAoval({"check", metrics, "--baseline", dir + "/b_empty.json", "--junit", dir + "/j.xml"}),
                "junit on failure", "b_empty.json", {}, dir, before);
  // A metric the baseline lists but the metrics file lacks: the message names the metrics file
  // and the key (not the baseline).
  WriteFile(dir + "/b_unknown_metric.json", edited([&](nlohmann::json& j) {
              j["comparisons"][key]["metrics"]["all.rmsd"] = j["comparisons"][key]["metrics"]["all.rmse"];
            }));
  const std::set<std::string> withMetric = Listing(dir);
  ExpectRefused(RunAoval({"check", metrics, "--baseline", dir + "/b_unknown_metric.json"}), "unknown metric",
                "metrics.json", {"all.rmsd"}, dir, withMetric);
  // Keys the baseline format does not define, at every level, with and without --update: refused
  // naming the baseline and the key (they were once ignored, a misspelt tolerance silently lost).
  const std::vector<std::pair<std::string, std::string>> unknownKeys = {
      {"b_key_top.json", edited([](nlohmann::json& j) { j["comparison"] = nlohmann::json::object(); })},
      {"b_key_entry.json", edited([&](nlohmann::json& j) { j["comparisons"][key]["metric"] = 1; })},
      {"b_key_metric.json",
       edited([&](nlohmann::json& j) { j["comparisons"][key]["metrics"]["all.rmse"]["tolerence"] = 0.5; })},
  };
  const std::vector<std::string> unknownNeedles = {"comparison: unknown key", key + ".metric: unknown key",
                                                   key + ".metrics.all.rmse.tolerence: unknown key"};
  for (const auto& [name, text] : unknownKeys) WriteFile(dir + "/" + name, text);
  const std::set<std::string> withUnknown = Listing(dir);
  for (std::size_t i = 0; i < unknownKeys.size(); ++i) {
    const std::string& name = unknownKeys[i].first;
    ExpectRefused(RunAoval({"check", metrics, "--baseline", dir + "/" + name}), name, name + ": ", {unknownNeedles[i]},
                  dir, withUnknown);
    ExpectRefused(RunAoval({"check", metrics, "--baseline", dir + "/" + name, "--update"}), name + " --update",
                  name + ": ", {unknownNeedles[i]}, dir, withUnknown);
    EXPECT_EQ(ReadFile(dir + "/" + name), unknownKeys[i].second) << name << ": --update rewrote a refused baseline";
  }
}

}  // namespace
}  // namespace ao::test
