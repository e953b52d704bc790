// The log-log plot (svg_plot.cpp): distinct series styles, tooltips on every point, point labels
// that never overlap, the Pareto front against brute force, a legend outside the frame, no NaN or
// inf in the output. The SVG is read back through the structure report.h documents.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>

#include "ao/report/report.h"
#include "support.h"

namespace ao::report {
namespace {

struct Rect {
  double x0, y0, x1, y1;
  bool Overlaps(const Rect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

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

std::string Attr(const std::string& element, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t p = element.find(key);
  if (p == std::string::npos) return "";
  const std::size_t b = p + key.size();
  return element.substr(b, element.find('"', b) - b);
}

std::vector<double> Numbers(const std::string& s) {
  std::vector<double> v;
  std::istringstream in(s);
  for (double d; in >> d;) v.push_back(d);
  return v;
}

// (series, point) of data-point="i:j".
std::pair<int, int> PointId(const std::string& element) {
  const std::string id = Attr(element, "data-point");
  const std::size_t colon = id.find(':');
  EXPECT_NE(colon, std::string::npos) << element;
  return {std::stoi(id.substr(0, colon)), std::stoi(id.substr(colon + 1))};
}

// A marker's centre from its translate(x y).
std::pair<double, double> Centre(const std::string& pt) {
  const std::string t = Attr(pt, "transform");
  EXPECT_EQ(t.rfind("translate(", 0), 0u) << pt;
  const std::vector<double> v = Numbers(t.substr(10, t.size() - 11));
  EXPECT_EQ(v.size(), 2u) << pt;
  return v.size() == 2 ? std::make_pair(v[0], v[1]) : std::make_pair(0.0, 0.0);
}

// The frame: the first <rect> of the SVG.
Rect Frame(const std::string& svg) {
  const std::string r = svg.substr(svg.find("<rect "), 200);
  const double x = std::stod(Attr(r, "x")), y = std::stod(Attr(r, "y"));
  return {x, y, x + std::stod(Attr(r, "width")), y + std::stod(Attr(r, "height"))};
}

using test::CountOf;

using test::Lcg;

TEST(Plot, SeriesStylesDiffer) {
  std::set<std::pair<std::string, std::string>> styles;
  for (int i = 0; i < 48; ++i)
    EXPECT_TRUE(styles.insert({PlotSeriesStyle(i).colour, PlotSeriesStyle(i).marker}).second) << "series " << i;
  // At least 8 colours and 6 shapes; the first 6 series differ in both.
  std::set<std::string> colours, markers;
  for (int i = 0; i < 48; ++i) colours.insert(PlotSeriesStyle(i).colour), markers.insert(PlotSeriesStyle(i).marker);
  EXPECT_GE(colours.size(), 8u);
  EXPECT_GE(markers.size(), 6u);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < i; ++j) {
      EXPECT_STRNE(PlotSeriesStyle(i).colour, PlotSeriesStyle(j).colour);
      EXPECT_STRNE(PlotSeriesStyle(i).marker, PlotSeriesStyle(j).marker);
    }

  // What is drawn: 20 series; each point's marker and colour are its series', the line has that
  // colour too, no two series look alike, and the legend names each series exactly once.
  PlotSpec p;
  p.title = "styles";
  for (int s = 0; s < 20; ++s) {
    PlotSeries ser;
    ser.name = "series " + std::to_string(s);
    for (int i = 0; i < 3; ++i) ser.points.emplace_back(1.0 + s + 0.3 * i, 0.1 * (1 + i) * (1 + 0.1 * s));
    p.series.push_back(ser);
  }
  const std::string svg = LogLogPlotSvg(p);
  std::map<int, std::set<std::pair<std::string, std::string>>> drawn;
  for (const std::string& pt : Elements(svg, "<g class=\"pt\"", "</g>")) {
    const std::string marker = Attr(pt, "data-marker");
    const std::string shape = pt.substr(pt.find('>') + 1);
    // A filled shape's colour is its fill; the cross is stroked.
    const std::string colour = marker == "cross" ? Attr(shape, "stroke") : Attr(shape, "fill");
    EXPECT_EQ(shape.rfind(marker == "circle" ? "<circle" : "<path", 0), 0u) << pt;
    drawn[PointId(pt).first].insert({colour, marker});
  }
  ASSERT_EQ(drawn.size(), 20u);
  std::set<std::pair<std::string, std::string>> pairs;
  for (const auto& [s, st] : drawn) {
    ASSERT_EQ(st.size(), 1u) << "series " << s << " mixes styles";
    EXPECT_EQ(*st.begin(),
              std::make_pair(std::string(PlotSeriesStyle(s).colour), std::string(PlotSeriesStyle(s).marker)));
    pairs.insert(*st.begin());
  }
  EXPECT_EQ(pairs.size(), 20u) << "two series share colour and marker";
  for (const std::string& line : Elements(svg, "<path class=\"series\"", "/>"))
    EXPECT_EQ(Attr(line, "stroke"), PlotSeriesStyle(std::stoi(Attr(line, "data-series"))).colour);
  const std::vector<std::string> legend = Elements(svg, "<g class=\"legend-entry\">", "</g>\n");
  EXPECT_EQ(legend.size(), 20u);
  for (int s = 0; s < 20; ++s) EXPECT_EQ(CountOf(svg, ">series " + std::to_string(s) + "</text>"), 1u) << s;
}

TEST(Plot, EveryPointHasATooltipAndBadValuesAreSkipped) {
  PlotSpec p;
  p.xLabel = "time (ms)";
  p.yLabel = "RMSE";
  p.series.push_back({"HBAO <4> & co",
                      {{0.0, 1.0}, {NAN, 1.0}, {1.0, INFINITY}, {-1.0, 2.0}, {2.0, 0.5}, {4.0, 0.25}, {8.0, 0.125}},
                      {"a", "b", "c", "d", "2d", "4d", ""},
                      false});
  p.series.push_back({"reference", {{10.0, 0.3}, {20.0, 0.2}}, {"64 spp", "128 spp"}, true});
  p.horizontalLines.emplace_back(NAN, "bad line");
  p.horizontalLines.emplace_back(0.01, "noise");
  const std::string svg = LogLogPlotSvg(p);
  EXPECT_EQ(svg, LogLogPlotSvg(p)) << "not deterministic";
  const std::vector<std::string> pts = Elements(svg, "<g class=\"pt\"", "</g>");
  ASSERT_EQ(pts.size(), 5u);  // 3 drawable HBAO points, 2 reference points
  const std::map<std::pair<int, int>, std::string> expected = {
      {{0, 4}, "HBAO &lt;4&gt; &amp; co \xE2\x80\x94 2d\ntime (ms): 2\nRMSE: 0.5"},
      {{0, 5}, "HBAO &lt;4&gt; &amp; co \xE2\x80\x94 4d\ntime (ms): 4\nRMSE: 0.25"},
      {{0, 6}, "HBAO &lt;4&gt; &amp; co\ntime (ms): 8\nRMSE: 0.125"},
      {{1, 0}, "reference \xE2\x80\x94 64 spp\ntime (ms): 10\nRMSE: 0.3"},
      {{1, 1}, "reference \xE2\x80\x94 128 spp\ntime (ms): 20\nRMSE: 0.2"}};
  for (const std::string& pt : pts) {
    const auto it = expected.find(PointId(pt));
    ASSERT_NE(it, expected.end()) << pt;
    EXPECT_NE(pt.find("<title>" + it->second + "</title></g>"), std::string::npos) << pt;
  }
  // No attribute holds NaN or inf, and the bad line is neither drawn nor listed.
  for (std::size_t at = svg.find("=\""); at != std::string::npos; at = svg.find("=\"", at + 1)) {
    const std::size_t end = svg.find('"', at + 2);
    ASSERT_NE(end, std::string::npos) << "an unterminated attribute at " << at;
    std::string v = svg.substr(at + 2, end - at - 2);
    at = end;
    std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    EXPECT_EQ(v.find("nan"), std::string::npos) << v;
    EXPECT_EQ(v.find("inf"), std::string::npos) << v;
  }
  EXPECT_EQ(CountOf(svg, "class=\"hline\""), 1u);
  EXPECT_EQ(svg.find("bad line"), std::string::npos);
  EXPECT_EQ(CountOf(svg, " stroke-dasharray=\"5 3\""), 2u);  // the dashed series and its legend sample
}

TEST(Plot, LabelsNeverOverlapOnACrowdedPlot) {
  // 6 series of 15 points each packed into a small part of the plot (x and y each within a
  // factor of 2, in a frame 3 decades wide and tall), every point labelled, labels up to 9
  // glyphs: most cannot be placed.
  Lcg rng{12345};
  PlotSpec p;
  p.markPareto = true;
  for (int s = 0; s < 6; ++s) {
    PlotSeries ser;
    ser.name = "crowd " + std::to_string(s);
    for (int i = 0; i < 15; ++i) {
      ser.points.emplace_back(1.0 + rng.Next(), 0.1 * (1.0 + rng.Next()));
      ser.pointLabels.push_back(i % 3 == 0 ? std::to_string(i) + " dirs/8" : std::to_string(i) + "d");
    }
    p.series.push_back(ser);
  }
  // Far points so the crowd is a small part of the frame.
  p.series.push_back({"far", {{0.1, 1.0}, {100.0, 0.001}}, {"first", "last"}, false});
  const std::string svg = LogLogPlotSvg(p);
  const Rect frame = Frame(svg);
  std::vector<std::pair<double, double>> centres;
  for (const std::string& pt : Elements(svg, "<g class=\"pt\"", "</g>")) centres.push_back(Centre(pt));
  ASSERT_EQ(centres.size(), 92u);

  std::vector<Rect> boxes;
  const std::vector<std::string> labels = Elements(svg, "<text class=\"ptlabel\"", "</text>");
  for (const std::string& l : labels) {
    const std::vector<double> b = Numbers(Attr(l, "data-box"));
    ASSERT_EQ(b.size(), 4u) << l;
    const Rect r{b[0], b[1], b[2], b[3]};
    // The box is the text's: its left edge at x, its baseline inside, wide enough for the text
    // (DejaVu Sans digits are 0.64 em; the box allows 0.62 em, and no glyph here is wider).
    const auto [s, i] = PointId(l);
    const std::string text = l.substr(l.find('>') + 1, l.size() - l.find('>') - 8);
    EXPECT_EQ(text, p.series[std::size_t(s)].pointLabels[std::size_t(i)]);
    EXPECT_NEAR(std::stod(Attr(l, "x")), r.x0, 0.051);
    const double baseline = std::stod(Attr(l, "y")), font = std::stod(Attr(l, "font-size"));
    EXPECT_TRUE(baseline > r.y0 && baseline <= r.y1) << l;
    EXPECT_GE(r.x1 - r.x0, 0.6 * font * double(text.size()) - 0.1) << l;
    EXPECT_GE(r.y1 - r.y0, font - 0.1) << l;
    EXPECT_TRUE(r.x0 >= frame.x0 && r.x1 <= frame.x1 && r.y0 >= frame.y0 && r.y1 <= frame.y1) << "outside: " << l;
    // Clear of every marker (largest half-size 5.4 px).
    for (const auto& [cx, cy] : centres) EXPECT_FALSE(r.Overlaps({cx - 5.4, cy - 5.4, cx + 5.4, cy + 5.4})) << l;
    boxes.push_back(r);
  }
  for (std::size_t a = 0; a < boxes.size(); ++a)
    for (std::size_t b = 0; b < a; ++b) EXPECT_FALSE(boxes[a].Overlaps(boxes[b])) << labels[a] << "\n" << labels[b];
  // The input is crowded enough to drop labels, and not so crowded that none fit.
  EXPECT_GE(labels.size(), 8u);
  EXPECT_LT(labels.size(), 92u / 2);
  EXPECT_NE(svg.find(">first</text>"), std::string::npos);
  EXPECT_NE(svg.find(">last</text>"), std::string::npos);
}

TEST(Plot, ParetoFrontEqualsBruteForce) {
  // Coarse grid values so ties in x, in y and in both occur; y falls with x on the whole (a cost
  // against error trade-off), so the front has several steps; a few points not drawable.
  Lcg rng{777};
  PlotSpec p;
  for (int s = 0; s < 4; ++s) {
    PlotSeries ser;
    ser.name = "s" + std::to_string(s);
    for (int i = 0; i < 14; ++i) {
      const double x = 1.0 + std::floor(8 * rng.Next());
      ser.points.emplace_back(x, 0.1 * (10.0 - x + std::floor(4 * rng.Next())));
    }
    p.series.push_back(ser);
  }
  p.series[0].points.emplace_back(0.0, 0.01);  // would dominate everything if it were drawn
  p.series[1].points.emplace_back(0.5, NAN);
  p.series[2].points.push_back(p.series[3].points[0]);  // an exact duplicate across series

  std::vector<std::pair<int, int>> brute;
  for (int s = 0; s < int(p.series.size()); ++s)
    for (int i = 0; i < int(p.series[std::size_t(s)].points.size()); ++i) {
      const auto [x, y] = p.series[std::size_t(s)].points[std::size_t(i)];
      if (!(x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y))) continue;
      bool dominated = false;
      for (const PlotSeries& o : p.series)
        for (const auto& [ox, oy] : o.points)
          if (ox > 0 && oy > 0 && std::isfinite(ox) && std::isfinite(oy) && ox <= x && oy <= y && (ox < x || oy < y))
            dominated = true;
      if (!dominated) brute.emplace_back(s, i);
    }
  ASSERT_GE(brute.size(), 5u);   // a front with steps, not a single corner
  ASSERT_LE(brute.size(), 40u);  // and points off it
  EXPECT_EQ(ParetoFront(p), brute);

  // Drawn: off by default; on, one ring per front point, the step line and one legend entry.
  EXPECT_EQ(LogLogPlotSvg(p).find("pareto"), std::string::npos);
  p.markPareto = true;
  const std::string svg = LogLogPlotSvg(p);
  std::vector<std::pair<int, int>> ringed;
  for (const std::string& r : Elements(svg, "<circle class=\"pareto-ring\"", "/>")) ringed.push_back(PointId(r));
  std::sort(ringed.begin(), ringed.end());
  EXPECT_EQ(ringed, brute);
  EXPECT_EQ(CountOf(svg, "<path class=\"pareto\""), 1u);
  EXPECT_EQ(CountOf(svg, ">Pareto front</text>"), 1u);
}

TEST(Plot, LegendBesideTheFrameAndDefaultSize) {
  PlotSpec p;
  p.series.push_back({"a series with a name far longer than any legend should show in full, cut",
                      {{1.0, 0.1}, {10.0, 0.01}},
                      {},
                      false});
  p.series.push_back({"b", {{2.0, 0.05}}, {}, false});
  const std::string svg = LogLogPlotSvg(p);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"960\" height=\"560\"", 0), 0u);
  const Rect frame = Frame(svg);
  const std::string legendRect = Elements(svg, "<g class=\"legend\"><rect", "/>").at(0);
  const double lx = std::stod(Attr(legendRect, "x")), lw = std::stod(Attr(legendRect, "width"));
  EXPECT_GE(lx, frame.x1) << "the legend covers the plot";
  EXPECT_LE(lx + lw, 960.0);
  EXPECT_GE(frame.x1 - frame.x0, 0.6 * 960 - 84) << "the legend takes too much room";
  // The long name is cut with an ellipsis; its tooltip has it whole.
  EXPECT_NE(svg.find("<title>" + p.series[0].name + "</title>"), std::string::npos);
  EXPECT_NE(svg.find("\xE2\x80\xA6</text>"), std::string::npos);
  // Many series: the SVG grows taller instead of the legend running off its bottom.
  for (int s = 0; s < 30; ++s) p.series.push_back({fmt::format("s{}", s), {{3.0 + s, 0.02}}, {}, false});
  const std::string tall = LogLogPlotSvg(p);
  EXPECT_GT(std::stod(Attr(tall.substr(0, tall.find('>')), "height")), 560.0);
}

TEST(Plot, SweepPlotMarksTheFrontAndDrawsTheReferenceFirst) {
  const nlohmann::json sweep = {
      {"metric", "rmse"},
      {"hbao",
       {{{"steps", 4}, {"directions", 2}, {"time_ms", 1.0}, {"rmse", 0.1}},
        {{"steps", 4}, {"directions", 4}, {"time_ms", 2.0}, {"rmse", 0.05}}}},
      {"reference",
       {{{"spp", 16}, {"time_ms", 5.0}, {"rmse", 0.04}}, {{"spp", 64}, {"time_ms", 20.0}, {"rmse", 0.02}}}}};
  const PlotSpec p = SweepPlot(sweep);
  EXPECT_TRUE(p.markPareto);
  ASSERT_EQ(p.series.size(), 2u);
  EXPECT_TRUE(p.series[0].dashed);
  EXPECT_STREQ(PlotSeriesStyle(0).colour, "#000000");  // the reference in black
  const std::vector<std::pair<int, int>> front = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
  EXPECT_EQ(ParetoFront(p), front);
}

}  // namespace
}  // namespace ao::report
