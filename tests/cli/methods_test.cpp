// The screen-space methods in the tools (issue 13): one `aoval run` with every method (results,
// budgets per method against the matched truth, the time-versus-error ladder, the report's
// sections), `aoval hbao --method` (alias ssao), manifests' method sections and the sweep's
// method axis.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/manifest.h"
#include "ao/core/run_record.h"
#include "ao/report/sweep.h"
#include "cli_support.h"
#include "settings.h"
#include "support.h"

namespace ao::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

const std::vector<std::string> kMethods = {"hbao", "gtao", "gtao-bitmask", "sao"};

TEST(Methods, OneRunComparesEveryMethod) {
  const std::string dir = ScratchDir("methods_run");
  const std::string out = dir + "/all";
  const AovalResult r = RunAoval({"run", "builtin:halo", "--resolution", "96x64", "--spp", "64", "--repeats", "1",
                                  "--methods", "all", "--out", out});
  ASSERT_EQ(r.code, 0) << r.Describe();
  const json run = ReadJson(out + "/run.json");
  ASSERT_EQ(run["method_order"], json(kMethods));
  for (const std::string& m : kMethods) {
    SCOPED_TRACE(m);
    const json& rec = run["methods"][m];
    EXPECT_EQ(rec["settings"]["method"], m);
    EXPECT_EQ(rec["matched_definition"], m == "gtao" || m == "gtao-bitmask" ? "cosine" : "hbao");
    EXPECT_GT(rec["samples"].get<double>(), 0.0);
    // Every method's image, in range, and its comparisons against both truths.
    const AoImage img = ReadAoExr(out + "/" + m + ".exr");
    ASSERT_EQ(img.accessibility.width, 96);
    for (float v : img.accessibility.data) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
    for (const char* def : {"hbao", "cosine"})
      EXPECT_TRUE(fs::is_regular_file(out + "/compare/" + m + "-vs-reference_" + def + "/metrics.json")) << def;
    // The budget of each method, against its matched truth: the first in budget/, the others in
    // budget/<method>/; the comparison it decomposes carries it.
    const std::string bdir = m == "hbao" ? out + "/budget" : out + "/budget/" + m;
    const json b = ReadJson(bdir + "/budget.json");
    EXPECT_EQ(b["method"], m);
    EXPECT_EQ(b["definition"], rec["matched_definition"]);
    const json metrics =
        ReadJson(out + "/compare/" + m + "-vs-reference_" + b["definition"].get<std::string>() + "/metrics.json");
    EXPECT_EQ(metrics["budget"]["method"], m);
    // The six components and the total come from the same images: the total's RMSE is the
    // comparison's own RMSE against the matched truth (both over the same pixels, 1e-6: float
    // images, double sums).
    EXPECT_NEAR(b["regions"]["all"]["total"]["rmse"].get<double>(), metrics["regions"]["all"]["rmse"].get<double>(),
                1e-6);
    EXPECT_TRUE(fs::is_regular_file(bdir + "/thickness.png"));
    if (m == "sao") {
      EXPECT_TRUE(b["converged"].contains("samples")) << "SAO doubles its samples, not directions";
    }
  }
  // The bitmask's thickness ladder includes the run's thickness (half the radius by default).
  const json bm = ReadJson(out + "/budget/gtao-bitmask/budget.json");
  ASSERT_TRUE(bm.contains("thickness_ladder"));
  int runs = 0;
  for (const json& t : bm["thickness_ladder"]) {
    runs += t["run"].get<bool>();
    EXPECT_GE(t["left_rms"].get<double>(), 0.0);
  }
  EXPECT_EQ(runs, 1);
  // Several methods: the ladder is measured against the cosine truth they share, every point
  // carries both errors, and the Pareto front and equal-time sentences span the methods.
  const json sweep = ReadJson(out + "/sweep.json");
  EXPECT_EQ(sweep["definition"], "cosine");
  std::set<std::string> seen;
  for (const json& p : sweep["hbao"]) {
    seen.insert(p["method"].get<std::string>());
    EXPECT_TRUE(p.contains("noise_aware_rmse_hbao") && p.contains("noise_aware_rmse_cosine"));
    EXPECT_EQ(p["noise_aware_rmse"], p["noise_aware_rmse_cosine"]);
  }
  EXPECT_EQ(seen, std::set<std::string>(kMethods.begin(), kMethods.end()));
  ASSERT_FALSE(sweep["equal_time"].empty());
  EXPECT_THAT(sweep["equal_time"][0]["text"].get<std::string>(), HasSubstr("GTAO"));
  // The report shows them side by side, a budget each.
  const std::string html = ReadFile(out + "/report.html");
  for (const char* id : {"id=\"methods\"", "id=\"budget\"", "id=\"budget-gtao\"", "id=\"budget-gtao-bitmask\"",
                         "id=\"budget-sao\"", "Equal time"})
    EXPECT_THAT(html, HasSubstr(id));
  EXPECT_THAT(ReadFile(out + "/summary.md"), HasSubstr("Error budget of GTAO bitmask vs cosine"));
}

TEST(Methods, HbaoCommandRunsEveryMethod) {
  const std::string dir = ScratchDir("methods_hbao");
  const std::string gb = dir + "/gb.exr";
  ASSERT_EQ(RunAoval({"gbuffer", "builtin:crease", "--resolution", "48x32", "--out", gb}).code, 0);
  for (const std::string& m : kMethods) {
    SCOPED_TRACE(m);
    const AovalResult r =
        RunAoval({"--json", dir + "/" + m + ".json", "ssao", gb, "--method", m, "--out", dir + "/" + m + ".exr"});
    ASSERT_EQ(r.code, 0) << r.Describe();
    const json rec = ReadJson(dir + "/" + m + ".json");
    EXPECT_EQ(rec["method"], m);
    EXPECT_EQ(rec["settings"]["method"], m);
    EXPECT_LT(rec["results"]["mean_accessibility"].get<double>(), 1.0) << "the crease occludes";
  }
  // Method options belong to their method; angle bias and falloff to HBAO (exit 2: the command line).
  EXPECT_EQ(RunAoval({"hbao", gb, "--method", "gtao", "--samples", "8", "--out", dir + "/x.exr"}).code, 2);
  EXPECT_EQ(RunAoval({"hbao", gb, "--method", "sao", "--thickness", "1", "--out", dir + "/x.exr"}).code, 2);
  EXPECT_EQ(RunAoval({"hbao", gb, "--method", "phong", "--out", dir + "/x.exr"}).code, 2);
  EXPECT_EQ(RunAoval({"run", "builtin:crease", "--methods", "hbao,hbao", "--out", dir + "/y"}).code, 2);
  const AovalResult bias =
      RunAoval({"hbao", gb, "--method", "gtao", "--angle-bias-deg", "10", "--out", dir + "/x.exr"});
  EXPECT_EQ(bias.code, 2);
  EXPECT_THAT(bias.err, HasSubstr("only HBAO takes an angle bias"));  // the command line, exit 2
  EXPECT_FALSE(fs::exists(dir + "/x.exr"));
}

Manifest Parse(const json& j) { return ParseManifest(j, "m.json", "/base"); }

std::string ParseError(const json& j) {
  try {
    (void)Parse(j);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Methods, ManifestSections) {
  json j = {{"builtin", "plane"},
            {"ao", {{"radius", 0.7}}},
            {"hbao", {{"radius", 0.9}, {"resolution", "full"}, {"angle_bias_deg", 20}, {"pattern", "none"}}},
            {"methods", {"hbao", "gtao", "sao"}},
            {"gtao", {{"steps", 9}}},
            {"sao", {{"samples", 24}, {"bias", 0.05}, {"intensity", 1.5}, {"spiral_turns", 5}}},
            {"gtao_bitmask", {{"thickness", 0.2}, {"sectors", 16}}}};
  const Manifest m = Parse(j);
  const std::vector<SsaoMethod> ms = cli::MethodsFromManifest(m);
  ASSERT_EQ(ms.size(), 3u);
  EXPECT_EQ(ms[1], SsaoMethod::kGtao);
  const HbaoSettings g = cli::MethodSettingsFromManifest(m, SsaoMethod::kGtao, 1.0);
  EXPECT_EQ(g.method, SsaoMethod::kGtao);
  EXPECT_EQ(g.steps, 9);
  EXPECT_EQ(g.resolution, HbaoResolution::kFull) << "the shared pipeline keys come from hbao";
  EXPECT_EQ(g.patternSize, 0);
  EXPECT_EQ(g.angleBiasRad, 0.0) << "only HBAO has an angle bias";
  EXPECT_EQ(g.radiusWorld, 0.7) << "GTAO's radius is the cosine truth's (ao.radius), not hbao.radius";
  EXPECT_EQ(g.tangent, HbaoTangent::kGradient) << "the depth's own normal, as XeGTAO and SAO reconstruct it";
  const HbaoSettings s = cli::MethodSettingsFromManifest(m, SsaoMethod::kSao, 1.0);
  EXPECT_EQ(s.sao.samples, 24);
  EXPECT_EQ(s.sao.bias, 0.05);
  EXPECT_EQ(s.sao.intensity, 1.5);
  EXPECT_EQ(s.sao.spiralTurns, 5.0);
  const HbaoSettings b = cli::MethodSettingsFromManifest(m, SsaoMethod::kGtaoBitmask, 1.0);
  EXPECT_EQ(b.gtao.thicknessWorld, 0.2);
  EXPECT_EQ(b.gtao.sectors, 16);
  EXPECT_EQ(cli::MethodSettingsFromManifest(Parse({{"builtin", "plane"}}), SsaoMethod::kGtaoBitmask, 2.0)
                .EffectiveThickness(),
            1.0)
      << "the default thickness is half the radius";
  EXPECT_EQ(cli::MethodsFromManifest(Parse({{"builtin", "plane"}})), std::vector<SsaoMethod>{SsaoMethod::kHbao});

  // Refusals name the manifest and the key.
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"methods", {"hbao", "ssdo"}}}), HasSubstr("m.json: methods: 'ssdo'"));
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"methods", {"sao", "sao"}}}), HasSubstr("listed twice"));
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"methods", json::array()}}), HasSubstr("methods"));
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"gtao", {{"angle_bias_deg", 10}}}}),
              HasSubstr("gtao.angle_bias_deg: only HBAO"));
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"sao", {{"directions", 4}}}}),
              HasSubstr("sao.directions: unknown key"));
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"gtao", {{"thickness", 1}}}}),
              HasSubstr("gtao.thickness: unknown key"));
  EXPECT_THAT(ParseError({{"builtin", "plane"}, {"gtao_bitmask", {{"sectors", 33}}}}),
              HasSubstr("gtao_bitmask.sectors"));
}

TEST(Methods, SweepHasAMethodAxis) {
  json cfg = {{"scene", "builtin:plane"},
              {"hbao",
               {{"method", {"hbao", "sao", "gtao-bitmask"}},
                {"directions", {2, 4}},
                {"steps", {2, 4}},
                {"thickness", {0.1, 0.5}},
                {"angle_bias_deg", {0, 10}}}},
              {"reference", {{"spp", {8}}}}};
  const report::SweepConfig c = report::ParseSweepConfig(cfg, "s.json");
  int hbao = 0, sao = 0, bitmask = 0;
  std::set<int> saoSamples;
  for (const report::SweepPoint& p : report::EnumerateGrid(c)) {
    if (p.kind != "hbao") continue;
    if (p.method == "hbao") ++hbao;
    if (p.method == "sao") {
      ++sao;
      saoSamples.insert(p.samples);
      EXPECT_EQ(p.angleBiasDeg, 0.0);
    }
    if (p.method == "gtao-bitmask") {
      ++bitmask;
      EXPECT_TRUE(p.thickness == 0.1 || p.thickness == 0.5);
    }
  }
  EXPECT_EQ(hbao, 2 * 4) << "both biases x 2 directions x 2 steps";
  EXPECT_EQ(sao, 3) << "the products 4, 8 and 16 once each, at bias 0 only";
  EXPECT_EQ(saoSamples, (std::set<int>{4, 8, 16}));
  EXPECT_EQ(bitmask, 2 * 4) << "two thicknesses x 2 x 2, at bias 0 only";
  cfg["hbao"]["angle_bias_deg"] = {10};
  EXPECT_THROW(report::ParseSweepConfig(cfg, "s.json"), Error) << "the other methods need the 0 entry";
  cfg["hbao"]["angle_bias_deg"] = {0};
  cfg["hbao"]["method"] = {"hbao", "gtao"};
  EXPECT_THROW(report::ParseSweepConfig(cfg, "s.json"), Error) << "thickness without gtao-bitmask";
  cfg["hbao"].erase("thickness");
  cfg["hbao"]["method"] = {"hbao", "voxel"};
  EXPECT_THROW(report::ParseSweepConfig(cfg, "s.json"), Error);
}

}  // namespace
}  // namespace ao::test
