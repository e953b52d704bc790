// Smoke test of the main pipeline through the executable: gbuffer -> hbao -> reference -> compare,
// then `aoval run`, whose results folder must hold run.json, report.html, summary.md and one
// metrics.json per comparison, every JSON parsing without a NaN; and `aoval run` failing must not
// touch an earlier results folder nor leave a temporary one.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/core/run_record.h"
#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

namespace fs = std::filesystem;

// Every number in `j` is finite, and no value is null (WriteJson refuses non-finite numbers, but
// a NaN serialised by another path would come back as null).
void ExpectFiniteJson(const nlohmann::json& j, const std::string& where) {
  if (j.is_null()) {
    ADD_FAILURE() << where << " is null";
  }
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  }
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) ExpectFiniteJson(*it, where + "." + it.key());
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) ExpectFiniteJson(j[i], where + "[" + std::to_string(i) + "]");
}

// Reads and checks a JSON file the way a user's script would: strict parse, then no NaN text.
void ExpectCleanJsonFile(const std::string& path) {
  const std::string text = ReadFile(path);
  EXPECT_EQ(text.find("NaN"), std::string::npos) << path;
  EXPECT_EQ(text.find("nan"), std::string::npos) << path;
  ExpectFiniteJson(ReadJson(path), path);
}

void ExpectAoInRange(const std::string& path) {
  const AoImage img = ReadAoExr(path);
  ASSERT_FALSE(img.accessibility.empty()) << path;
  for (float v : img.accessibility.data) ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << path;
}

TEST(CliPipeline, GbufferHbaoReferenceCompare) {
  const std::string dir = ScratchDir("cli_pipeline");
  const std::string gb = dir + "/gb.exr", hb = dir + "/hbao.exr", ref = dir + "/ref.exr";
  AovalResult r =
      RunAoval({"--json", dir + "/gb.json", "gbuffer", "builtin:crease", "--resolution", "48x32", "--out", gb});
  ASSERT_EQ(r.code, 0) << r.Describe();
  r = RunAoval({"--json", dir + "/hbao.json", "hbao", gb, "--out", hb});
  ASSERT_EQ(r.code, 0) << r.Describe();
  r = RunAoval({"--json", dir + "/ref.json", "reference", "builtin:crease", "--resolution", "48x32", "--spp", "16",
                "--out", ref});
  ASSERT_EQ(r.code, 0) << r.Describe();
  r = RunAoval({"--json", dir + "/cmp.json", "compare", hb, ref, "--gbuffer", gb, "--out-dir", dir + "/cmp"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_FALSE(HasSanitizerReport(r.err)) << r.err;
  ExpectAoInRange(hb);
  ExpectAoInRange(ref);
  const ChannelImage g = ReadExr(gb);
  EXPECT_EQ(g.width, 48);
  EXPECT_EQ(g.height, 32);
  for (const char* ch : {"Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "id"}) EXPECT_NE(g.Find(ch), nullptr) << ch;
  for (const char* j : {"gb.json", "hbao.json", "ref.json", "cmp.json", "cmp/metrics.json"})
    ExpectCleanJsonFile(dir + "/" + j);
  EXPECT_EQ(ReadJson(dir + "/hbao.json")["command"], "hbao");
  EXPECT_EQ(ReadJson(dir + "/ref.json")["command"], "reference");
}

// The border band's R comes from the inputs when --radius is absent: REF's aoval:radius (the
// reference writes it), TEST's (`aoval hbao` writes it in aoval:settings), the G-buffer's, else
// unknown ("inf"). Before the reference wrote aoval:radius, the first case recorded "inf".
TEST(CliPipeline, CompareTakesTheRadiusTheInputsWereMadeWith) {
  const std::string dir = ScratchDir("cli_compare_radius");
  const std::string gb = dir + "/gb.exr", hb = dir + "/hbao.exr", ref = dir + "/ref.exr", bare = dir + "/bare.exr";
  AovalResult r = RunAoval({"gbuffer", "builtin:crease", "--resolution", "32x24", "--out", gb});
  ASSERT_EQ(r.code, 0) << r.Describe();
  r = RunAoval({"hbao", gb, "--radius", "0.45", "--out", hb});
  ASSERT_EQ(r.code, 0) << r.Describe();
  r = RunAoval({"reference", "builtin:crease", "--resolution", "32x24", "--spp", "8", "--radius", "0.7", "--out", ref});
  ASSERT_EQ(r.code, 0) << r.Describe();
  AoImage stripped = ReadAoExr(hb);
  stripped.attributes.clear();
  WriteAoExr(bare, stripped);
  const std::optional<double> gbRadius = ReadGBuffer(gb).aoRadiusWorld;
  ASSERT_TRUE(gbRadius.has_value());
  ASSERT_NE(*gbRadius, 0.45);
  auto radius = [&](std::vector<std::string> args) {
    const std::string json = dir + "/cmp.json";
    std::filesystem::remove(json);
    args.insert(args.begin(), {"--json", json, "compare"});
    const AovalResult c = RunAoval(args);
    EXPECT_EQ(c.code, 0) << c.Describe();
    return c.code == 0 ? ReadJson(json)["settings"]["radius"] : nlohmann::json();
  };
  EXPECT_EQ(radius({hb, ref}), 0.7);    // REF's aoval:radius wins over TEST's
  EXPECT_EQ(radius({ref, hb}), 0.45);   // REF's, here from aoval hbao's aoval:settings
  EXPECT_EQ(radius({ref, bare}), 0.7);  // TEST's when REF says nothing
  EXPECT_EQ(radius({bare, bare, "--gbuffer", gb}), *gbRadius);
  EXPECT_EQ(radius({bare, bare}), "inf");  // unknown: the band is --max-radius-px wide
  EXPECT_EQ(radius({hb, ref, "--radius", "2"}), 2.0);
}

TEST(CliPipeline, DepthLayerReferenceWithGuardBand) {
  // builtin:halo: the depth layer takes the floating slab as solid, so it is darker than the
  // scene's truth overall; a guard band adds occluders just outside the frame, so it is darker
  // than the unguarded layer, and the output keeps the camera's size.
  const std::string dir = ScratchDir("cli_depth_layer");
  const std::vector<std::string> common = {"reference", "builtin:halo", "--resolution", "64x48", "--spp", "64"};
  auto run = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = common;
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", dir + "/" + name + ".exr"});
    const AovalResult r = RunAoval(args);
    EXPECT_EQ(r.code, 0) << r.Describe();
    return ReadAoExr(dir + "/" + name + ".exr");
  };
  const AoImage scene = run("scene", {});
  const AoImage layer = run("layer", {"--occluders", "depth-layer"});
  const AoImage guard = run("guard", {"--occluders", "depth-layer", "--guard-band", "12"});
  ASSERT_EQ(guard.accessibility.width, 64);
  ASSERT_EQ(guard.accessibility.height, 48);
  EXPECT_EQ(guard.attributes.at("occluders"), "depth-layer");
  double sumScene = 0.0, sumLayer = 0.0, sumGuard = 0.0;
  for (std::size_t i = 0; i < scene.accessibility.data.size(); ++i) {
    sumScene += scene.accessibility.data[i];
    sumLayer += layer.accessibility.data[i];
    sumGuard += guard.accessibility.data[i];
  }
  // Mean differences of ~0.03 and ~0.001 (measured at 160x120) against a mean standard error of
  // ~0.003 / sqrt(3072 pixels): far outside noise.
  EXPECT_LT(sumGuard, sumScene);
  EXPECT_LT(sumGuard, sumLayer);
  // An engine's G-buffer alone gives the same depth-layer truth: `aoval gbuffer` writes what an
  // engine would (depth, normals, camera, the AO radius), and the layer is meshed from it. The
  // camera's matrix is stored as floats, so a grazing ray may end differently on a few pixels.
  {
    const AovalResult g =
        RunAoval({"gbuffer", "builtin:halo", "--resolution", "64x48", "--out", dir + "/engine_gbuffer.exr"});
    ASSERT_EQ(g.code, 0) << g.Describe();
    const AovalResult e = RunAoval({"reference", dir + "/engine_gbuffer.exr", "--occluders", "depth-layer", "--spp",
                                    "64", "--out", dir + "/engine_layer.exr"});
    ASSERT_EQ(e.code, 0) << e.Describe();
    const AoImage engine = ReadAoExr(dir + "/engine_layer.exr");
    ASSERT_EQ(engine.accessibility.data.size(), layer.accessibility.data.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < layer.accessibility.data.size(); ++i)
      differ += std::abs(engine.accessibility.data[i] - layer.accessibility.data[i]) > 1e-5f;
    EXPECT_LE(differ, layer.accessibility.data.size() / 100) << "pixels that differ by more than float rounding";
    // Without a scene there is nothing else to trace or to widen: usage errors.
    for (const std::vector<std::string>& bad :
         {std::vector<std::string>{"reference", dir + "/engine_gbuffer.exr", "--out", dir + "/x.exr"},
          {"reference", dir + "/engine_gbuffer.exr", "--occluders", "depth-layer", "--guard-band", "4", "--out",
           dir + "/x.exr"}}) {
      const AovalResult b = RunAoval(bad);
      EXPECT_EQ(b.code, 2) << b.Describe();
      EXPECT_NE(b.err.find("engine_gbuffer.exr"), std::string::npos) << b.err;
    }
  }
  // --guard-band needs the depth layer; an unknown occluder set is named.
  AovalResult r = RunAoval({"reference", "builtin:halo", "--guard-band", "4", "--out", dir + "/x.exr"});
  EXPECT_EQ(r.code, 2) << r.Describe();
  EXPECT_NE(r.err.find("--guard-band applies to --occluders depth-layer"), std::string::npos) << r.err;
  r = RunAoval({"reference", "builtin:halo", "--occluders", "layers", "--out", dir + "/x.exr"});
  EXPECT_EQ(r.code, 2) << r.Describe();
  EXPECT_NE(r.err.find("'layers'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/x.exr"));
}

TEST(CliPipeline, RunWritesTheResultsFolder) {
  const std::string dir = ScratchDir("cli_run");
  const std::string out = dir + "/results";
  const AovalResult r = RunAoval({"--json", dir + "/run_record.json", "run", "builtin:plane", "--resolution", "32x24",
                                  "--spp", "16", "--repeats", "1", "--out", out});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_FALSE(HasSanitizerReport(r.err)) << r.err;
  for (const char* f :
       {"run.json", "report.html", "summary.md", "gbuffer.exr", "hbao.exr", "reference_hbao.exr",
        "reference_cosine.exr", "sweep.json", "budget_reference_layer.exr", "budget_reference_guard.exr",
        "budget/budget.json", "budget/thickness.png", "budget/off_screen.exr", "budget/model.png",
        "budget/sampling.png", "budget/resolution.png", "budget/filtering.png", "budget/definition.png"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / f)) << f;
  int metrics = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "compare")) {
    const fs::path m = e.path() / "metrics.json";
    ASSERT_TRUE(fs::is_regular_file(m)) << m;
    ExpectCleanJsonFile(m.string());
    ++metrics;
  }
  EXPECT_EQ(metrics, 3) << "hbao vs both references, and the definition error";
  // The report leads with HBAO's own-definition comparison (run.json's comparison_order), not the
  // alphabetical first one.
  std::ifstream html(out + "/report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  const std::size_t own = page.find("hbao-vs-reference_hbao"), other = page.find("hbao-vs-reference_cosine");
  ASSERT_NE(own, std::string::npos);
  ASSERT_NE(other, std::string::npos);
  EXPECT_LT(own, other);
  // It opens with the error budget, then the time-versus-error plot, then the comparisons; the
  // records carry the budget (run.json, the decomposed comparison's metrics.json, summary.md).
  const std::size_t budget = page.find("id=\"budget\""), sweep = page.find("id=\"sweep\"");
  ASSERT_NE(budget, std::string::npos);
  ASSERT_NE(sweep, std::string::npos);
  EXPECT_LT(budget, sweep);
  EXPECT_LT(sweep, page.find("<h2>Summary</h2>"));
  EXPECT_TRUE(ReadJson(out + "/run.json").contains("budget"));
  EXPECT_TRUE(ReadJson(out + "/compare/hbao-vs-reference_hbao/metrics.json").contains("budget"));
  std::ifstream md(out + "/summary.md");
  const std::string summary((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(summary.find("Error budget"), std::string::npos);
  int jsonFiles = 0;
  for (const auto& e : fs::recursive_directory_iterator(out))
    if (e.path().extension() == ".json") ExpectCleanJsonFile(e.path().string()), ++jsonFiles;
  EXPECT_GE(jsonFiles, 4);
  ExpectCleanJsonFile(dir + "/run_record.json");
  for (const char* f : {"hbao.exr", "reference_hbao.exr", "reference_cosine.exr"}) ExpectAoInRange(out + "/" + f);
  // The G-buffer records HBAO's radius, so `aoval hbao results/gbuffer.exr` runs at the same scale.
  const ChannelImage gbuffer = ReadExr(out + "/gbuffer.exr");
  const auto radius = gbuffer.floatAttributes.find("aoval:aoRadius");
  ASSERT_NE(radius, gbuffer.floatAttributes.end());
  EXPECT_GT(radius->second, 0.0f);
  // Nothing else beside the folder: no temporary results folder survives a successful run.
  EXPECT_EQ(Listing(dir), (std::set<std::string>{"results", "run_record.json"}));
  // --no-budget: no budget folder, no depth-layer references, no budget section. An infinite
  // radius (no number in JSON) still gives clean records.
  const AovalResult nb = RunAoval({"run", "builtin:plane", "--resolution", "16x12", "--spp", "8", "--repeats", "1",
                                   "--radius", "inf", "--no-budget", "--out", out});
  ASSERT_EQ(nb.code, 0) << nb.Describe();
  EXPECT_FALSE(fs::exists(fs::path(out) / "budget"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "budget_reference_layer.exr"));
  std::ifstream html2(out + "/report.html");
  const std::string page2((std::istreambuf_iterator<char>(html2)), std::istreambuf_iterator<char>());
  EXPECT_EQ(page2.find("id=\"budget\""), std::string::npos);
  EXPECT_FALSE(ReadJson(out + "/run.json").contains("budget"));
}

// A failing run leaves an earlier results folder as it was and no temporary folder beside it;
// a folder that is not a results folder is never replaced.
TEST(CliPipeline, FailedRunKeepsEarlierResults) {
  const std::string dir = ScratchDir("cli_run_fail");
  const std::string out = dir + "/results";
  fs::create_directories(out);
  WriteFile(out + "/run.json", "{\"earlier\": true}");
  WriteFile(out + "/keep.txt", "earlier results");
  const std::string bad = dir + "/bad.json";
  WriteFile(bad, R"({"builtin": "plane", "reference": {"spp": 0}})");
  // A baseline that parses but is not one: the run fails at its very end, in the report step,
  // after the temporary results folder holds every image.
  const std::string badBaseline = dir + "/bad_baseline.json";
  WriteFile(badBaseline, R"({"format": "aoval-baseline-1"})");
  // Fails while resolving settings, on the memory estimate, on a missing model, and last step.
  const std::vector<std::vector<std::string>> failing = {
      {"run", bad, "--out", out},
      {"run", "builtin:plane", "--resolution", "16x12", "--spp", "8", "--repeats", "1", "--baseline", badBaseline,
       "--out", out},
      {"run", "builtin:plane", "--resolution", "4096x4096", "--spp", "8", "--out", out},
      {"run", dir + "/missing.glb", "--out", out},
  };
  for (const auto& args : failing) {
    const AovalResult r = RunAoval(args, {"AOVAL_MEMORY_LIMIT_MB=64"});
    EXPECT_EQ(r.code, 1) << args.back() << r.Describe();
    EXPECT_EQ(r.err.rfind("aoval: ", 0), 0u) << r.err;
    EXPECT_EQ(Listing(dir), (std::set<std::string>{"bad.json", "bad_baseline.json", "results"})) << args[1];
    EXPECT_EQ(Listing(out), (std::set<std::string>{"keep.txt", "run.json"})) << args[1];
    EXPECT_EQ(ReadFile(out + "/keep.txt"), "earlier results");
  }
  // A non-empty folder without run.json is somebody else's: refused, untouched.
  const std::string foreign = dir + "/photos";
  fs::create_directories(foreign);
  WriteFile(foreign + "/holiday.jpg", "jpeg");
  const AovalResult r =
      RunAoval({"run", "builtin:plane", "--resolution", "16x12", "--spp", "8", "--repeats", "1", "--out", foreign});
  EXPECT_EQ(r.code, 1) << r.Describe();
  EXPECT_NE(r.err.find("photos"), std::string::npos) << r.err;
  EXPECT_EQ(Listing(foreign), (std::set<std::string>{"holiday.jpg"}));
  EXPECT_EQ(Listing(dir), (std::set<std::string>{"bad.json", "bad_baseline.json", "photos", "results"}));
  // And a successful run does replace an earlier results folder, entirely.
  const AovalResult ok =
      RunAoval({"run", "builtin:plane", "--resolution", "16x12", "--spp", "8", "--repeats", "1", "--out", out});
  ASSERT_EQ(ok.code, 0) << ok.Describe();
  EXPECT_FALSE(fs::exists(out + "/keep.txt"));
  EXPECT_TRUE(ReadJson(out + "/run.json").contains("command"));
}

// A failure while writing (the output folder does not exist and cannot be created) is an error
// naming the output, not a crash, and leaves no temporary file.
TEST(CliPipeline, UnwritableOutputIsAnError) {
  const std::string dir = ScratchDir("cli_unwritable");
  WriteFile(dir + "/file", "x");
  const std::string out = dir + "/file/sub/out.exr";  // a path through a regular file
  const AovalResult r = RunAoval({"gbuffer", "builtin:plane", "--resolution", "8x6", "--out", out});
  EXPECT_EQ(r.code, 1) << r.Describe();
  EXPECT_NE(r.err.find("out.exr"), std::string::npos) << r.err;
  EXPECT_EQ(Listing(dir), (std::set<std::string>{"file"}));
  const AovalResult j =
      RunAoval({"--json", out, "gbuffer", "builtin:plane", "--resolution", "8x6", "--out", dir + "/ok.exr"});
  EXPECT_EQ(j.code, 1) << j.Describe();
  EXPECT_NE(j.err.find("out.exr"), std::string::npos) << j.err;
}

}  // namespace
}  // namespace ao::test
