// End to end in a real browser: `aoval run` writes a results folder, headless Chromium (Debian's
// `chromium`, installed by tools/setup.sh) renders its report.html with networking blocked. The
// page must ask the network for nothing, its DOM after the scripts ran must hold the plots and
// only data: images, and the screenshots of the page and of the plot alone must not be blank.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include "ao/core/image_codec.h"
#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

namespace fs = std::filesystem;

using test::CountOf;

// Headless, no GPU, no first-run work, no background or component traffic, every connection sent
// to a closed port and every host name unresolvable: a page that needs the network fails to load
// it instead of waiting. HOME and the XDG folders point into `dir` so nothing outside it is written.
AovalResult RunChromium(const std::string& chromium, const std::string& dir, const std::string& url,
                        const std::string& pngPath, const std::string& windowSize) {
  const std::vector<std::string> argv = {chromium,
                                         "--headless",
                                         "--no-sandbox",
                                         "--disable-gpu",
                                         "--no-first-run",
                                         "--disable-background-networking",
                                         "--disable-component-update",
                                         "--disable-sync",
                                         "--disable-extensions",
                                         "--disable-breakpad",
                                         "--disable-crash-reporter",
                                         "--disable-features=MediaRouter,OptimizationHints,Translate",
                                         "--proxy-server=127.0.0.1:9",
                                         "--host-resolver-rules=MAP * ~NOTFOUND",
                                         "--user-data-dir=" + dir + "/profile",
                                         "--window-size=" + windowSize,
                                         "--hide-scrollbars",
                                         "--screenshot=" + pngPath,
                                         "--dump-dom",
                                         url};
  const std::vector<std::string> env = {"HOME=" + dir + "/home", "XDG_CONFIG_HOME=" + dir + "/home/.config",
                                        "XDG_CACHE_HOME=" + dir + "/home/.cache"};
  fs::create_directories(dir + "/home");
  return RunProgram(argv, env, 60.0);
}

// A screenshot's luminance statistics: 8-bit Rec. 709 luma of the sRGB values (no linearising:
// what matters is how much the page varies, not its photometry).
struct Shot {
  int width = 0, height = 0;
  double mean = 0, stddev = 0;          // luma, 0..255
  double inkShare = 0;                  // share of pixels whose luma differs from white by > 16
  std::map<std::string, int> coloured;  // "#RRGGBB" -> pixels within 24 per channel of it
};

Shot ReadShot(const std::string& path, const std::vector<std::string>& colours) {
  ImageReader reader = ImageReader::OpenFile(path);
  Shot s;
  s.width = reader.Width(), s.height = reader.Height();
  const std::size_t n = std::size_t(s.width) * std::size_t(s.height);
  std::vector<float> rgb[3];
  for (int c = 0; c < 3; ++c) {
    rgb[c].resize(n);
    reader.ReadChannel(std::min(c, reader.Channels() - 1), rgb[c].data());
  }
  std::vector<std::array<int, 3>> want;
  for (const std::string& hex : colours)
    want.push_back({std::stoi(hex.substr(1, 2), nullptr, 16), std::stoi(hex.substr(3, 2), nullptr, 16),
                    std::stoi(hex.substr(5, 2), nullptr, 16)});
  std::vector<int> hits(colours.size(), 0);
  double sum = 0, sum2 = 0;
  std::size_t ink = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int r = int(std::lround(rgb[0][i] * 255)), g = int(std::lround(rgb[1][i] * 255)),
              b = int(std::lround(rgb[2][i] * 255));
    const double y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
    sum += y, sum2 += y * y;
    ink += y < 255 - 16;
    for (std::size_t k = 0; k < want.size(); ++k)
      hits[k] += std::abs(r - want[k][0]) <= 24 && std::abs(g - want[k][1]) <= 24 && std::abs(b - want[k][2]) <= 24;
  }
  s.mean = sum / double(n);
  s.stddev = std::sqrt(std::max(0.0, sum2 / double(n) - s.mean * s.mean));
  s.inkShare = double(ink) / double(n);
  for (std::size_t k = 0; k < colours.size(); ++k) s.coloured[colours[k]] = hits[k];
  return s;
}

// Every `<name ...>` start tag (up to its '>'), found by search: std::regex recurses per
// character and would overflow the stack on a data: URI of 100 kB.
std::vector<std::string> StartTags(const std::string& s, const std::string& name) {
  std::vector<std::string> out;
  for (std::size_t pos = s.find("<" + name); pos != std::string::npos; pos = s.find("<" + name, pos + 1)) {
    const char next = pos + 1 + name.size() < s.size() ? s[pos + 1 + name.size()] : '>';
    if (next != ' ' && next != '>' && next != '/' && next != '\n') continue;
    const std::size_t end = s.find('>', pos);
    out.push_back(s.substr(pos, end == std::string::npos ? std::string::npos : end + 1 - pos));
  }
  return out;
}

// Every element from `open` (a start-tag prefix) to the first `close` after it.
std::vector<std::string> Elements(const std::string& s, const std::string& open, const std::string& close) {
  std::vector<std::string> out;
  for (std::size_t pos = s.find(open); pos != std::string::npos; pos = s.find(open, pos + 1)) {
    const std::size_t end = s.find(close, pos);
    if (end == std::string::npos) break;
    out.push_back(s.substr(pos, end + close.size() - pos));
  }
  return out;
}

// A data: PNG with a payload (at least 64 base64 characters).
bool HasDataPng(const std::string& tag) {
  const std::string prefix = "src=\"data:image/png;base64,";
  const std::size_t p = tag.find(prefix);
  if (p == std::string::npos) return false;
  std::size_t n = 0;
  for (std::size_t i = p + prefix.size();
       i < tag.size() && (std::isalnum(static_cast<unsigned char>(tag[i])) || tag[i] == '+' || tag[i] == '/'); ++i)
    ++n;
  return n >= 64;
}

// Matches of a short pattern (no long repetitions, see StartTags).
std::vector<std::string> Matches(const std::string& s, const std::regex& re, int group = 0) {
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[group].str());
  return out;
}

TEST(ReportChromium, RendersOfflineWithPlotsAndImages) {
  const std::string chromium = FindOnPath("chromium");
  ASSERT_FALSE(chromium.empty())
      << "`chromium` is not on PATH. This test renders report.html in headless Chromium; run tools/setup.sh, which "
         "installs Debian's chromium package (CI runs it).";
  const std::string dir = ScratchDir("chromium");
  const std::string results = dir + "/results";

  // The cheapest built-in scene whose HBAO error is not zero (builtin:plane's is, which leaves the
  // time-versus-error plot without a drawable point): ~1.5 s.
  const AovalResult run =
      RunAoval({"run", "builtin:crease", "--resolution", "96x64", "--spp", "64", "--out", results}, {}, 120.0);
  ASSERT_EQ(run.code, 0) << run.Describe();
  const std::string htmlPath = results + "/report.html";
  const std::string html = ReadFile(htmlPath);
  ASSERT_FALSE(html.empty()) << htmlPath;

  // The file itself: no resource from the network, whatever the attribute or CSS construct.
  const std::regex networkRef(R"((?:\b(?:src|href|srcset|poster|action|formaction|data|background)\s*=\s*["']?\s*)"
                              R"((?:https?:)?//))",
                              std::regex::icase);
  EXPECT_EQ(Matches(html, networkRef).size(), 0u) << "report.html loads a network resource";
  const std::regex cssNetwork(R"((?:url\(\s*["']?\s*(?:https?:)?//|@import))", std::regex::icase);
  EXPECT_EQ(Matches(html, cssNetwork).size(), 0u) << "report.html's CSS loads a network resource";
  EXPECT_EQ(CountOf(html, "<link"), 0u);

  // Page: a 1280 px wide window, tall enough for the budget and sweep sections.
  const std::string pagePng = dir + "/page.png";
  const AovalResult page = RunChromium(chromium, dir, "file://" + htmlPath, pagePng, "1280,3000");
  ASSERT_FALSE(page.timedOut) << page.Describe();
  ASSERT_EQ(page.code, 0) << page.Describe();
  const std::string& dom = page.out;
  ASSERT_NE(dom.find("</html>"), std::string::npos) << "no DOM dumped:\n" << page.Describe();

  // The DOM after the scripts: the viewers' images get their src from the grid by script, so a
  // data: URI on every <img> (more than the file has) shows the script ran.
  const std::vector<std::string> domImgs = StartTags(dom, "img");
  const std::vector<std::string> fileImgs = StartTags(html, "img");
  const std::size_t fileImgsWithData = std::size_t(std::count_if(fileImgs.begin(), fileImgs.end(), HasDataPng));
  EXPECT_GE(domImgs.size(), 10u);
  for (const std::string& img : domImgs)
    EXPECT_TRUE(HasDataPng(img)) << "an <img> without a data: PNG in the rendered DOM: " << img.substr(0, 200);
  EXPECT_GT(domImgs.size(), fileImgsWithData) << "the viewer script did not set its images' src";

  // The time-versus-error plot, with its series, points and tooltips.
  std::vector<std::string> plots;
  for (const std::string& svg : Elements(dom, "<svg", "</svg>"))
    if (svg.substr(0, svg.find('>')).find("class=\"plot\"") != std::string::npos) plots.push_back(svg);
  ASSERT_GE(plots.size(), 1u) << "no <svg class=\"plot\"> in the rendered DOM";
  const std::string& plot = plots.front();
  EXPECT_GE(CountOf(plot, "<path class=\"series\""), 2u);  // the reference and HBAO
  const std::vector<std::string> points = Elements(plot, "<g class=\"pt\"", "</g>");
  EXPECT_GE(points.size(), 5u);  // the run's direction ladder
  for (const std::string& pt : points)
    EXPECT_TRUE(std::regex_search(pt, std::regex("<title>[^<]+</title></g>$"))) << "a point without a tooltip: " << pt;
  EXPECT_GE(CountOf(plot, "class=\"pareto-ring\""), 1u);
  EXPECT_GE(CountOf(plot, "class=\"legend-entry\""), 3u);

  // The error budget opens the page: its bar chart with a segment per component that has error
  // (the crease: every HBAO stage has some) and its seven component images.
  std::vector<std::string> budgets;
  for (const std::string& svg : Elements(dom, "<svg", "</svg>"))
    if (svg.substr(0, svg.find('>')).find("class=\"budget\"") != std::string::npos) budgets.push_back(svg);
  ASSERT_EQ(budgets.size(), 1u) << "no <svg class=\"budget\"> in the rendered DOM";
  EXPECT_GE(CountOf(budgets.front(), "<rect class=\"segment\""), 4u);
  EXPECT_LT(dom.find("id=\"budget\""), dom.find("id=\"sweep\""));
  EXPECT_EQ(CountOf(dom, "alt=\"budget "), 7u);

  const std::vector<std::string> seriesColours =
      Matches(plot, std::regex(R"re(<path class="series"[^>]*stroke="(#[0-9A-Fa-f]{6})")re"), 1);
  const Shot pageShot = ReadShot(pagePng, {});
  EXPECT_EQ(pageShot.width, 1280);
  EXPECT_EQ(pageShot.height, 3000);
  // Measured on this page (Chromium 156): stddev 34, ink 12.7%; blank (body hidden): 0 and 0;
  // text only (images and SVGs hidden): 27 and 3.9%. So the stddev tells a blank page and the ink
  // share one without its images and plots.
  EXPECT_GT(pageShot.stddev, 10.0) << "the page looks blank";
  EXPECT_GT(pageShot.inkShare, 0.08) << "the page looks like text without its images and plots";

  // The plot alone, in a page of its own: its series colours must be on screen.
  const std::string plotHtml = dir + "/plot.html";
  WriteFile(plotHtml, "<!DOCTYPE html><html><head><meta charset=\"utf-8\"></head><body style=\"margin:0\">" + plot +
                          "</body></html>\n");
  const std::string plotPng = dir + "/plot.png";
  const AovalResult plotRun = RunChromium(chromium, dir, "file://" + plotHtml, plotPng, "1000,640");
  ASSERT_EQ(plotRun.code, 0) << plotRun.Describe();
  const Shot plotShot = ReadShot(plotPng, seriesColours);
  // Measured: stddev 22, black 2186 and blue 290 pixels (lines and markers; the frame and text
  // are black too); a blank page has 0 of each.
  EXPECT_GT(plotShot.stddev, 10.0) << "the plot looks blank";
  ASSERT_GE(seriesColours.size(), 2u);
  for (const auto& [colour, pixels] : plotShot.coloured)
    EXPECT_GE(pixels, 40) << "series colour " << colour << " barely on screen in the plot";

  if (!::testing::Test::HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

}  // namespace
}  // namespace ao::test
