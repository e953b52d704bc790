// Comparison outputs and the report writers: files per layout.h, a well-formed self-contained HTML
// with images, tables and SVG curves, Markdown, and the aoval compare/check/report commands.
#include "ao/report/report.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "ao/core/exr_io.h"
#include "ao/core/run_record.h"
#include "ao/report/compare.h"
#include "ao/report/layout.h"
#include "cli_support.h"
#include "support.h"

namespace ao::report {
namespace {
namespace fs = std::filesystem;

// A 40x30 scene: background at depth 10, a box at depth 6 (x 14..25, y 8..19), sky in the top row.
GBuffer SceneGBuffer() {
  Camera cam;
  cam.projection = Projection::kOrthographic;
  cam.orthoHeight = 30;
  cam.width = 40;
  cam.height = 30;
  GBuffer g;
  g.Allocate(cam, false);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      g.depth(x, y) = 10;
      g.id(x, y) = 0;
      if (x >= 14 && x <= 25 && y >= 8 && y <= 19) g.depth(x, y) = 6, g.id(x, y) = 1;
      if (y == 0) g.depth(x, y) = 0, g.id(x, y) = -1;
    }
  return g;
}

// Reference: smooth AO with a darkened rim round the box; the test adds a halo and an offset.
void MakeImages(AoImage& test, AoImage& ref, double haloStrength) {
  ref.accessibility = Plane(40, 30);
  ref.stdError = Plane(40, 30, 0.004f);
  ref.spp = Plane(40, 30, 256.0f);
  test.accessibility = Plane(40, 30);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const double base = 0.7 + 0.2 * std::sin(0.3 * x) * std::cos(0.2 * y);
      const bool nearBox = x >= 11 && x <= 28 && y >= 5 && y <= 22;
      ref.accessibility(x, y) = float(base);
      test.accessibility(x, y) = float(std::clamp(base + 0.01 - (nearBox ? haloStrength : 0.0), 0.0, 1.0));
      if (y == 0) ref.accessibility(x, y) = test.accessibility(x, y) = 1.0f, ref.spp(x, y) = 0, ref.stdError(x, y) = 0;
    }
}

CompareLabels Labels() {
  CompareLabels l;
  l.scene = "box";
  l.label = "hbao-vs-reference_hbao";
  l.testName = "HBAO";
  l.referenceName = "reference (hbao definition)";
  return l;
}

nlohmann::json Sweep() {
  nlohmann::json hbao = nlohmann::json::array();
  for (int steps : {4, 8})
    for (int dirs : {4, 8, 16})
      hbao.push_back({{"directions", dirs},
                      {"steps", steps},
                      {"resolution", "full"},
                      {"blur", false},
                      {"time_ms", 0.5 * dirs * steps / 16.0},
                      {"time_ms_spread", 0.01},
                      {"rmse", 0.2 / std::sqrt(dirs * steps)}});
  nlohmann::json refs = nlohmann::json::array();
  for (int spp : {4, 16, 64, 256})
    refs.push_back({{"spp", spp}, {"time_ms", 3.0 * spp}, {"rmse", 0.3 / std::sqrt(spp)}});
  return {{"scene", "box"}, {"metric", "rmse"}, {"hbao", hbao}, {"reference", refs}, {"reference_noise_floor", 0.004}};
}

// A small tag-balance checker: every non-void element closes in order; <script>/<style> bodies
// are raw text; <?...?>, <!...> and self-closing tags (SVG) are skipped. Returns "" if balanced.
std::string TagBalance(const std::string& html) {
  static const std::set<std::string> kVoid = {"meta",   "img",  "input", "br",  "hr", "link",
                                              "source", "area", "base",  "col", "wbr"};
  std::vector<std::string> stack;
  std::size_t i = 0;
  while ((i = html.find('<', i)) != std::string::npos) {
    const std::size_t end = html.find('>', i);
    if (end == std::string::npos) return "unterminated tag at " + std::to_string(i);
    std::string tag = html.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty() || tag[0] == '!' || tag[0] == '?') continue;
    const bool closing = tag[0] == '/';
    const bool selfClosing = tag.back() == '/';
    std::string name = tag.substr(closing ? 1 : 0);
    name = name.substr(0, name.find_first_of(" \t\n/"));
    if (closing) {
      if (stack.empty() || stack.back() != name)
        return "unexpected </" + name + "> (open: " + (stack.empty() ? "none" : stack.back()) + ")";
      stack.pop_back();
      continue;
    }
    if (selfClosing || kVoid.count(name)) continue;
    if (name == "script" || name == "style") {
      const std::size_t close = html.find("</" + name + ">", i);
      if (close == std::string::npos) return "unclosed <" + name + ">";
      i = close + name.size() + 3;
      continue;
    }
    stack.push_back(name);
  }
  return stack.empty() ? "" : "unclosed <" + stack.back() + ">";
}

using test::CountOf;

TEST(Compare, WritesLayoutAndFiniteJson) {
  const std::string dir = test::ScratchDir("report_compare");
  const GBuffer g = SceneGBuffer();
  AoImage test, ref;
  MakeImages(test, ref, 0.15);
  CompareSettings s;
  s.regions.radiusWorld = 3.0;
  Comparison c;
  const nlohmann::json j = WriteComparison(dir, test, ref, &g, s, Labels(), &c);
  for (const char* f :
       {kMetricsFile, kTestPng, kReferencePng, kSignedErrorPng, kAbsErrorPng, kSignedErrorExr, kAbsErrorExr})
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / f)) << f;
  EXPECT_EQ(j["regions"]["all"]["pixels"], 40 * 29);
  // The halo lives round the box: the depth-edge band must show more error than the image.
  EXPECT_GT(j["regions"]["depth_edges"]["rmse"].get<double>(), j["regions"]["all"]["rmse"].get<double>());
  EXPECT_LT(j["regions"]["all"]["bias"].get<double>(), 0.0);
  EXPECT_TRUE(j["regions"]["all"].contains("ssim"));
  EXPECT_TRUE(j["regions"]["all"].contains("noise_aware_mse"));
  EXPECT_EQ(j["error_maps"]["signed_scale"], kDefaultSignedScale);
  // The error EXR holds test - reference, 0 on sky.
  const ChannelImage e = ReadExr((fs::path(dir) / kSignedErrorExr).string());
  const Plane* y = e.Find("Y");
  ASSERT_NE(y, nullptr);
  EXPECT_FLOAT_EQ((*y)(2, 2), test.accessibility(2, 2) - ref.accessibility(2, 2));
  EXPECT_EQ((*y)(5, 0), 0.0f);
  const std::string summary = FormatSummary(c, Labels());
  EXPECT_NE(summary.find("Max error"), std::string::npos);
  EXPECT_NE(summary.find("depth_edges"), std::string::npos);
}

TEST(Compare, SizeMismatchAndNanAreErrors) {
  AoImage a, b;
  a.accessibility = Plane(4, 4, 0.5f);
  b.accessibility = Plane(5, 4, 0.5f);
  CompareLabels l;
  l.testPath = "t.exr";
  l.referencePath = "r.exr";
  try {
    Compare(a, b, nullptr, {}, l);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("t.exr is 4x4 but r.exr is 5x4"), std::string::npos) << e.what();
  }
  b.accessibility = Plane(4, 4, 0.5f);
  b.accessibility(1, 2) = std::nanf("");
  EXPECT_THROW(Compare(a, b, nullptr, {}, l), Error);
}

TEST(Report, HtmlIsSelfContainedWellFormedWithImagesTablesCurves) {
  const std::string dir = test::ScratchDir("report_html");
  const GBuffer g = SceneGBuffer();
  AoImage test, ref;
  MakeImages(test, ref, 0.15);
  CompareLabels l = Labels();
  WriteComparison((fs::path(dir) / kCompareDir / l.label).string(), test, ref, &g, {}, l);
  l.label = "reference_cosine-vs-reference_hbao";
  MakeImages(test, ref, 0.05);
  WriteComparison((fs::path(dir) / kCompareDir / l.label).string(), test, ref, nullptr, {}, l);
  WriteJson((fs::path(dir) / kSweepFile).string(), Sweep());
  WriteJson((fs::path(dir) / kRunRecordFile).string(),
            {{"scene", "box"}, {"credits", {"Sponza by Frank Meinl, Crytek, after Marko Dabrovic"}}});
  ReportOptions o;
  o.htmlPath = (fs::path(dir) / kReportHtml).string();
  o.markdownPath = (fs::path(dir) / kReportMarkdown).string();
  const LoadedResults r = WriteReport(dir, o);
  ASSERT_EQ(r.comparisons.size(), 2u);
  const std::string html = ReadTextFile(o.htmlPath);
  EXPECT_EQ(TagBalance(html), "");
  // 2 comparisons x 4 images + 2 x 2 colour bars, all embedded.
  EXPECT_EQ(CountOf(html, "src=\"data:image/png;base64,"), 12u);
  EXPECT_EQ(CountOf(html, "class=\"viewer\""), 2u);
  EXPECT_NE(html.find("type=\"range\""), std::string::npos);
  EXPECT_EQ(CountOf(html, "<table class=\"metrics\">"), 2u);
  EXPECT_NE(html.find("<td>depth_edges</td>") == std::string::npos ? html.find(">depth_edges</td>") : 0,
            std::string::npos);
  EXPECT_NE(html.find("needs a G-buffer"), std::string::npos);  // the second comparison has none
  EXPECT_EQ(CountOf(html, "<svg "), 1u);
  EXPECT_EQ(CountOf(html, "<path class=\"series\""), 3u);  // 2 step counts + the reference ladder
  EXPECT_EQ(CountOf(html, "class=\"hline\""), 1u);         // the converged reference's noise floor
  EXPECT_NE(html.find("time (ms"), std::string::npos);
  EXPECT_NE(html.find("Frank Meinl"), std::string::npos);
  // Offline: no external scripts, stylesheets, fonts or images.
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  EXPECT_EQ(CountOf(html, "http"), CountOf(html, "http://www.w3.org/2000/svg"));
  const std::string md = ReadTextFile(o.markdownPath);
  EXPECT_NE(md.find("| all |"), std::string::npos);
  EXPECT_NE(md.find("### hbao-vs-reference_hbao (box)"), std::string::npos);
}

TEST(Report, TagBalanceCheckerCatchesErrors) {
  EXPECT_NE(TagBalance("<div><p></div>"), "");
  EXPECT_NE(TagBalance("<table><tr><td>x</td></tr>"), "");
  EXPECT_EQ(TagBalance("<div><img src=x><svg><path d=\"\"/></svg><script>if(a<b){}</script></div>"), "");
}

TEST(Report, PlotSkipsNonPositiveAndEmpty) {
  PlotSpec p;
  p.series.push_back({"a", {{0.0, 1.0}, {-1, 2}}, {}, false});
  EXPECT_EQ(LogLogPlotSvg(p), "");
  p.series.push_back({"b", {{1.0, 0.1}, {10.0, 0.01}}, {"x", "y"}, false});
  const std::string svg = LogLogPlotSvg(p);
  EXPECT_EQ(TagBalance(svg), "");
  EXPECT_EQ(CountOf(svg, "<path class=\"series\""), 1u);
}

TEST(Report, ModelCreditFromLicense) {
  const std::string dir = test::ScratchDir("report_credit");
  WriteTextFile((fs::path(dir) / "LICENSE.md").string(), "# Thing\nLicense: x. Credit: \"Model by Someone\".\n");
  EXPECT_EQ(ModelCredit((fs::path(dir) / "m.obj").string()), "Model by Someone");
  // "Credit line:" (a word between), a second colon, the quote on the next line; an earlier
  // "Credit" without a quoted text is passed over.
  WriteTextFile((fs::path(dir) / "LICENSE.md").string(),
                "# Thing\nCredit is due.\n- Credit line: see: \n  \"Thing, by A: B\" and more\n");
  EXPECT_EQ(ModelCredit((fs::path(dir) / "m.obj").string()), "Thing, by A: B");
  // No credit: the title line and where the licence is.
  WriteTextFile((fs::path(dir) / "LICENSE.md").string(), "# Thing\nCredit: none given\n");
  EXPECT_EQ(ModelCredit((fs::path(dir) / "m.obj").string()),
            "Thing (see " + (fs::path(dir) / "LICENSE.md").string() + ")");
  EXPECT_EQ(ModelCredit((fs::path(dir) / "nope" / "m.obj").string()), "");
}

using ao::test::RunAovalLine;

TEST(Cli, CompareCheckReport) {
  const fs::path dir = test::ScratchDir("report_cli");
  AoImage test, ref, worse;
  MakeImages(test, ref, 0.05);
  MakeImages(worse, ref, 0.15);
  WriteAoExr((dir / "hbao.exr").string(), test);
  WriteAoExr((dir / "worse.exr").string(), worse);
  WriteAoExr((dir / "ref.exr").string(), ref);
  WriteGBuffer((dir / "g.exr").string(), SceneGBuffer());
  const std::string d = dir.string();
  const std::string common = " --scene box --label hbao-vs-ref --gbuffer " + d + "/g.exr ";
  ASSERT_EQ(RunAovalLine("compare " + d + "/hbao.exr " + d + "/ref.exr" + common + "--out-dir " + d + "/good --json " +
                         d + "/m.json"),
            0);
  EXPECT_TRUE(fs::is_regular_file(dir / "m.json"));
  ASSERT_EQ(RunAovalLine("compare " + d + "/worse.exr " + d + "/ref.exr" + common + "--out-dir " + d + "/bad"), 0);
  const std::string baseline = d + "/baseline.json";
  ASSERT_EQ(RunAovalLine("check " + d + "/good --baseline " + baseline + " --update"), 0);
  EXPECT_EQ(RunAovalLine("check " + d + "/good --baseline " + baseline), 0);
  EXPECT_EQ(RunAovalLine("check " + d + "/good/metrics.json --baseline " + baseline + " --junit " + d + "/j.xml"), 0);
  EXPECT_EQ(RunAovalLine("check " + d + "/bad --baseline " + baseline + " --junit " + d + "/j.xml"),
            int(kExitRegression));
  EXPECT_NE(ReadTextFile(d + "/j.xml").find("<failure"), std::string::npos);
  WriteTextFile(d + "/broken.json", "{\"format\": 1}");
  EXPECT_EQ(RunAovalLine("check " + d + "/good --baseline " + d + "/broken.json"), int(kExitError));
  EXPECT_EQ(RunAovalLine("report " + d + "/good --out " + d + "/r.html --baseline " + baseline), 0);
  EXPECT_EQ(RunAovalLine("report " + d + "/bad --out " + d + "/r2.html --baseline " + baseline), int(kExitRegression));
  EXPECT_TRUE(fs::is_regular_file(dir / "r2.html"));
  EXPECT_EQ(TagBalance(ReadTextFile(d + "/r.html")), "");
  EXPECT_EQ(RunAovalLine("compare " + d + "/hbao.exr " + d + "/missing.exr"), int(kExitError));  // a missing input
}

}  // namespace
}  // namespace ao::report
