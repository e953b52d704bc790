// Log-log line charts as inline SVG (a colour and a marker shape per series, a legend beside the
// plot, point labels placed without overlap, the Pareto front), and the time-versus-error chart of
// a sweep.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

#include "ao/core/error.h"
#include "ao/report/report.h"
#include "ao/report/sweep.h"
#include "xml_util.h"

namespace ao::report {
namespace {

// Okabe & Ito (2008), "Color Universal Design": eight colours told apart under the common colour
// vision deficiencies. Reordered: black first (the sweep's reference), the weak yellow-on-white last.
constexpr std::array<const char*, 8> kPalette = {"#000000", "#0072B2", "#D55E00", "#009E73",
                                                 "#CC79A7", "#E69F00", "#56B4E9", "#F0E442"};
enum class Marker { kCircle, kSquare, kTriangle, kDiamond, kTriangleDown, kCross };
constexpr std::array<const char*, 6> kMarkerNames = {"circle",  "square",        "triangle",
                                                     "diamond", "triangle-down", "cross"};

// Sizes in px (the SVG's user units). Fonts: 13 body, 12 ticks, 11 point labels, 14 axis titles,
// 16 the title; legible at 100% zoom on a 96 dpi screen and in a 1280 px wide screenshot.
constexpr double kFont = 13, kTickFont = 12, kLabelFont = 11, kAxisFont = 14, kTitleFont = 16;
// Average advance of a sans-serif glyph as a share of the font size: DejaVu Sans digits and
// lowercase are 0.55 to 0.64 em, so 0.62 slightly overestimates and boxes err on the large side.
constexpr double kGlyphEm = 0.62;
// The legend's width uses the mean instead (0.56 em, spaces and capitals included): a long name
// that renders wider only runs into the legend box's right padding, never over the plot.
constexpr double kLegendGlyphEm = 0.56;
constexpr double kMarkerBox = 6.5;   // half-size of the box labels keep clear of: largest marker + 1
constexpr double kRingR = 8.5;       // Pareto ring radius; its box is kRingR + 1 (stroke 1.3)
constexpr double kLabelGap = 1.0;    // clear space between two label boxes
constexpr double kLegendRow = 20.0;  // legend line height
constexpr double kLegendSample = 30.0;

struct Box {
  double x0, y0, x1, y1;
  // Open intersection: boxes that only touch do not overlap.
  bool Overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool Inside(const Box& o) const { return x0 >= o.x0 && x1 <= o.x1 && y0 >= o.y0 && y1 <= o.y1; }
};

std::string TickText(double v) {
  if (v >= 1e-3 && v < 1e5) return fmt::format("{:g}", v);
  return fmt::format("{:.0e}", v);
}

bool Drawable(double x, double y) { return x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y); }

// Code points, not bytes: labels and names may hold UTF-8 (an em dash, a degree sign).
std::size_t Glyphs(const std::string& s) {
  return std::size_t(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}
double TextWidth(const std::string& s, double font) { return double(Glyphs(s)) * kGlyphEm * font; }

// Cuts a UTF-8 string to at most `glyphs` code points, ending with an ellipsis when cut.
std::string Ellipsize(const std::string& s, std::size_t glyphs) {
  if (Glyphs(s) <= glyphs || glyphs < 2) return s;
  std::size_t n = 0, i = 0;
  for (; i < s.size(); ++i) {
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80 && n++ == glyphs - 1) break;
  }
  return s.substr(0, i) + "\xE2\x80\xA6";
}

// One marker centred on the origin (placed by a translate), 4.5 to 5.4 px half-size. Filled
// shapes have a thin white edge so overlapping markers stay apart; the cross is stroked, so its
// colour is the stroke's. Triangles reach 1.15 r up and 0.8 r down, close to the circle's area.
std::string MarkerSvg(Marker m, const char* colour) {
  switch (m) {
    case Marker::kCircle:
      return fmt::format("<circle r=\"4.5\" fill=\"{}\" stroke=\"#fff\" stroke-width=\"0.8\"/>", colour);
    case Marker::kCross:
      return fmt::format("<path d=\"M-4,-4L4,4M-4,4L4,-4\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.4\"/>", colour);
    case Marker::kSquare:
      return fmt::format("<path d=\"M-4,-4h8v8h-8z\" fill=\"{}\" stroke=\"#fff\" stroke-width=\"0.8\"/>", colour);
    case Marker::kTriangle:
      return fmt::format("<path d=\"M0,-5.2L5,3.6H-5z\" fill=\"{}\" stroke=\"#fff\" stroke-width=\"0.8\"/>", colour);
    case Marker::kTriangleDown:
      return fmt::format("<path d=\"M0,5.2L5,-3.6H-5z\" fill=\"{}\" stroke=\"#fff\" stroke-width=\"0.8\"/>", colour);
    case Marker::kDiamond:
      return fmt::format("<path d=\"M0,-5.4L5.4,0L0,5.4L-5.4,0z\" fill=\"{}\" stroke=\"#fff\" stroke-width=\"0.8\"/>",
                         colour);
  }
  return "";
}

// Colour cycles with period 8; the marker shifts by one per completed colour cycle, so (colour,
// marker) pairs repeat only after 8 * 6 = 48 series.
std::size_t MarkerIndex(int seriesIndex) {
  const int nc = int(kPalette.size()), nm = int(kMarkerNames.size());
  return std::size_t((seriesIndex % nc + seriesIndex / nc) % nm);
}

struct DrawnPoint {
  int series, index;  // into spec.series and its points
  double x, y;        // data
  double px, py;      // SVG
};

}  // namespace

SeriesStyle PlotSeriesStyle(int seriesIndex) {
  AO_CHECK(seriesIndex >= 0);
  return {kPalette[std::size_t(seriesIndex) % kPalette.size()], kMarkerNames[MarkerIndex(seriesIndex)]};
}

std::vector<std::pair<int, int>> ParetoFront(const PlotSpec& spec) {
  std::vector<DrawnPoint> pts;
  for (int s = 0; s < int(spec.series.size()); ++s)
    for (int i = 0; i < int(spec.series[std::size_t(s)].points.size()); ++i) {
      const auto [x, y] = spec.series[std::size_t(s)].points[std::size_t(i)];
      if (Drawable(x, y)) pts.push_back({s, i, x, y, 0, 0});
    }
  // Sort by (x, y); within a run of equal x only the smallest y can survive, and only when it is
  // strictly below every y at a smaller x (an equal y at a smaller x dominates it).
  std::stable_sort(pts.begin(), pts.end(),
                   [](const DrawnPoint& a, const DrawnPoint& b) { return std::tie(a.x, a.y) < std::tie(b.x, b.y); });
  std::vector<std::pair<int, int>> front;
  double bestY = INFINITY;
  for (std::size_t g = 0; g < pts.size();) {
    std::size_t e = g;
    while (e < pts.size() && pts[e].x == pts[g].x) ++e;
    const double groupMin = pts[g].y;
    if (groupMin < bestY)
      for (std::size_t k = g; k < e && pts[k].y == groupMin; ++k) front.emplace_back(pts[k].series, pts[k].index);
    bestY = std::min(bestY, groupMin);
    g = e;
  }
  std::sort(front.begin(), front.end());
  return front;
}

std::string LogLogPlotSvg(const PlotSpec& spec) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const PlotSeries& s : spec.series) {
    for (const auto& [x, y] : s.points) {
      if (!Drawable(x, y)) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  if (!(x0 <= x1)) return "";
  for (const auto& [y, label] : spec.horizontalLines)
    if (y > 0 && std::isfinite(y)) y0 = std::min(y0, y), y1 = std::max(y1, y);
  // Log ranges padded by 5% of their span so end points are not on the frame.
  double lx0 = std::log10(x0), lx1 = std::log10(x1), ly0 = std::log10(y0), ly1 = std::log10(y1);
  if (lx1 - lx0 < 0.3) lx0 -= 0.15, lx1 += 0.15;
  if (ly1 - ly0 < 0.3) ly0 -= 0.15, ly1 += 0.15;
  const double padX = 0.05 * (lx1 - lx0), padY = 0.05 * (ly1 - ly0);
  lx0 -= padX, lx1 += padX, ly0 -= padY, ly1 += padY;

  // Legend entries: every drawn series, every horizontal line, the Pareto front.
  struct LegendEntry {
    std::string name;
    std::string sample;  // SVG for the line/marker sample, drawn at the origin (translated)
    std::string tip;     // tooltip: the whole name, or what the entry means
  };
  std::vector<LegendEntry> legend, lineLegend;  // series first, then the horizontal lines
  std::vector<int> seriesDrawn(spec.series.size(), 0);
  for (std::size_t s = 0; s < spec.series.size(); ++s)
    for (const auto& [x, y] : spec.series[s].points) seriesDrawn[s] += Drawable(x, y);
  const std::vector<std::pair<int, int>> front =
      spec.markPareto ? ParetoFront(spec) : std::vector<std::pair<int, int>>{};

  // Margins (px): left holds tick labels (up to 6 glyphs at 12 px) and the rotated axis title;
  // top the title; bottom tick labels and the axis title; right the legend.
  std::size_t longest = 0;
  for (std::size_t s = 0; s < spec.series.size(); ++s)
    if (seriesDrawn[s]) longest = std::max(longest, Glyphs(spec.series[s].name));
  for (const auto& [y, label] : spec.horizontalLines) longest = std::max(longest, Glyphs(label));
  const std::string paretoName = "Pareto front";
  if (!front.empty()) longest = std::max(longest, Glyphs(paretoName));
  const int w0 = std::max(spec.widthPx, 480), h0 = std::max(spec.heightPx, 300);
  // The legend takes at most 35% of the width; longer names are cut (the entry's tooltip has all).
  const std::size_t maxGlyphs = std::size_t(std::max(4.0, (0.35 * w0 - kLegendSample - 24) / (kLegendGlyphEm * kFont)));
  const std::size_t legendGlyphs = std::min(longest, maxGlyphs);
  const double legendW = kLegendSample + 24 + double(legendGlyphs) * kLegendGlyphEm * kFont;
  const double left = 84, top = 42, bottom = 58, right = legendW + 28;
  const double w = w0, pw = w - left - right, ph = h0 - top - bottom;
  auto X = [&](double x) { return left + (std::log10(x) - lx0) / (lx1 - lx0) * pw; };
  auto Y = [&](double y) { return top + (ly1 - std::log10(y)) / (ly1 - ly0) * ph; };
  const Box plotBox{left, top, left + pw, top + ph};

  std::vector<DrawnPoint> pts;
  for (int s = 0; s < int(spec.series.size()); ++s)
    for (int i = 0; i < int(spec.series[std::size_t(s)].points.size()); ++i) {
      const auto [x, y] = spec.series[std::size_t(s)].points[std::size_t(i)];
      if (Drawable(x, y)) pts.push_back({s, i, x, y, X(x), Y(y)});
    }

  std::string body;
  // Ticks: every decade; with fewer than 3 decades also 2 and 5 times it.
  auto ticks = [](double l0, double l1) {
    std::vector<double> t;
    const bool fine = l1 - l0 < 3.0;
    for (int e = int(std::floor(l0)); e <= int(std::ceil(l1)); ++e) {
      for (double m : {1.0, 2.0, 5.0}) {
        if (m != 1.0 && !fine) continue;
        const double v = m * std::pow(10.0, e);
        if (std::log10(v) >= l0 && std::log10(v) <= l1) t.push_back(v);
      }
    }
    return t;
  };
  body += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#fff\" stroke=\"#333\"/>\n", left, top,
      pw, ph);
  for (double v : ticks(lx0, lx1)) {
    const double px = X(v);
    body += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#e4e4e4\"/>", px,
                        top, top + ph);
    body += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"{:g}\">{}</text>\n", px,
                        top + ph + 17, kTickFont, TickText(v));
  }
  for (double v : ticks(ly0, ly1)) {
    const double py = Y(v);
    body += fmt::format("<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"#e4e4e4\"/>", py,
                        left, left + pw);
    body += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\" font-size=\"{:g}\">{}</text>\n", left - 6,
                        py + 4, kTickFont, TickText(v));
  }
  body += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"{:g}\">{}</text>\n",
                      left + pw / 2, h0 - 14.0, kAxisFont, XmlEscape(spec.xLabel));
  body += fmt::format(
      "<text transform=\"translate(20 {:.1f}) rotate(-90)\" text-anchor=\"middle\" font-size=\"{:g}\">{}</text>\n",
      top + ph / 2, kAxisFont, XmlEscape(spec.yLabel));
  body += fmt::format(
      "<text x=\"{:.1f}\" y=\"26\" text-anchor=\"middle\" font-size=\"{:g}\" font-weight=\"bold\">{}</text>\n",
      left + pw / 2, kTitleFont, XmlEscape(spec.title));

  for (const auto& [y, label] : spec.horizontalLines) {
    if (!(y > 0) || !std::isfinite(y)) continue;
    body += fmt::format(
        "<line class=\"hline\" x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#000\" "
        "stroke-dasharray=\"6 4\"><title>{3}: {4:.4g}</title></line>\n",
        left, left + pw, Y(y), XmlEscape(label), y);
    lineLegend.push_back({label,
                          fmt::format("<line x1=\"0\" y1=\"0\" x2=\"{:g}\" y2=\"0\" stroke=\"#000\" "
                                      "stroke-dasharray=\"6 4\"/>",
                                      kLegendSample),
                          fmt::format("{}: {:.4g}", label, y)});
  }

  // Pareto front: a step line (best y reachable at each x) under the series, rings over it.
  std::string rings;
  if (!front.empty()) {
    std::vector<const DrawnPoint*> fp;
    for (const DrawnPoint& p : pts)
      if (std::binary_search(front.begin(), front.end(), std::make_pair(p.series, p.index))) fp.push_back(&p);
    // Equal x: the front holds equal points only (ParetoFront), so the order among them is moot.
    std::stable_sort(fp.begin(), fp.end(), [](const DrawnPoint* a, const DrawnPoint* b) { return a->x < b->x; });
    std::string d = fmt::format("M{:.1f},{:.1f}", fp[0]->px, fp[0]->py);
    for (std::size_t k = 1; k < fp.size(); ++k) d += fmt::format("H{:.1f}V{:.1f}", fp[k]->px, fp[k]->py);
    body += fmt::format("<path class=\"pareto\" d=\"{}\" fill=\"none\" stroke=\"#777\" stroke-width=\"1.2\"/>\n", d);
    for (const DrawnPoint* p : fp)
      rings += fmt::format(
          "<circle class=\"pareto-ring\" data-point=\"{}:{}\" cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:g}\" fill=\"none\" "
          "stroke=\"#555\" stroke-width=\"1.3\"/>",
          p->series, p->index, p->px, p->py, kRingR);
    rings += "\n";
  }

  // Series: the line, then markers with a tooltip each.
  std::string markers;
  for (std::size_t s = 0; s < spec.series.size(); ++s) {
    if (!seriesDrawn[s]) continue;
    const PlotSeries& ser = spec.series[s];
    const SeriesStyle st = PlotSeriesStyle(int(s));
    const Marker m = Marker(MarkerIndex(int(s)));
    std::string path;
    for (const DrawnPoint& p : pts) {
      if (p.series != int(s)) continue;
      path += fmt::format("{}{:.1f},{:.1f} ", path.empty() ? "M" : "L", p.px, p.py);
      const std::string label =
          std::size_t(p.index) < ser.pointLabels.size() ? ser.pointLabels[std::size_t(p.index)] : "";
      const std::string tip =
          fmt::format("{}{}\n{}: {:.4g}\n{}: {:.4g}", ser.name, label.empty() ? "" : " \xE2\x80\x94 " + label,
                      spec.xLabel.empty() ? "x" : spec.xLabel, p.x, spec.yLabel.empty() ? "y" : spec.yLabel, p.y);
      markers += fmt::format(
          "<g class=\"pt\" data-point=\"{}:{}\" data-marker=\"{}\" transform=\"translate({:.1f} {:.1f})\">{}"
          "<title>{}</title></g>",
          s, p.index, st.marker, p.px, p.py, MarkerSvg(m, st.colour), XmlEscape(tip));
    }
    body += fmt::format(
        "<path class=\"series\" data-series=\"{}\" d=\"{}\" fill=\"none\" stroke=\"{}\" "
        "stroke-width=\"2\"{}/>\n",
        s, path, st.colour, ser.dashed ? " stroke-dasharray=\"5 3\"" : "");
    legend.push_back({ser.name,
                      fmt::format("<line x1=\"0\" y1=\"0\" x2=\"{:g}\" y2=\"0\" stroke=\"{}\" stroke-width=\"2\"{}/>{}",
                                  kLegendSample, st.colour, ser.dashed ? " stroke-dasharray=\"5 3\"" : "",
                                  "<g transform=\"translate(" + fmt::format("{:g}", kLegendSample / 2) + " 0)\">" +
                                      MarkerSvg(m, st.colour) + "</g>"),
                      ser.name});
  }
  body += rings + markers + "\n";
  legend.insert(legend.end(), lineLegend.begin(), lineLegend.end());
  if (!front.empty())
    legend.push_back({paretoName,
                      fmt::format("<path d=\"M0,-5H{0:g}V5H{1:g}\" fill=\"none\" stroke=\"#777\" "
                                  "stroke-width=\"1.2\"/><circle cx=\"{0:g}\" cy=\"-5\" r=\"5\" "
                                  "fill=\"none\" stroke=\"#555\" stroke-width=\"1.3\"/>",
                                  kLegendSample / 2, kLegendSample),
                      "Pareto front: the points no other point beats on both axes"});

  // Point labels: first free box of a few around the point, inside the frame, clear of every
  // marker and earlier label; none free means no label (the tooltip still has it). Front points
  // are labelled first, then series and point order: deterministic.
  auto onFront = [&](const DrawnPoint& p) {
    return std::binary_search(front.begin(), front.end(), std::make_pair(p.series, p.index));
  };
  auto halfBox = [&](const DrawnPoint& p) { return onFront(p) ? kRingR + 1 : kMarkerBox; };
  std::vector<Box> taken;
  for (const DrawnPoint& p : pts) {
    const double hb = halfBox(p);
    taken.push_back({p.px - hb, p.py - hb, p.px + hb, p.py + hb});
  }
  const std::size_t nMarkerBoxes = taken.size();
  std::vector<std::size_t> order(pts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_partition(order.begin(), order.end(), [&](std::size_t k) { return onFront(pts[k]); });
  std::string labels;
  for (std::size_t k : order) {
    const DrawnPoint& p = pts[k];
    const PlotSeries& ser = spec.series[std::size_t(p.series)];
    if (std::size_t(p.index) >= ser.pointLabels.size() || ser.pointLabels[std::size_t(p.index)].empty()) continue;
    const std::string& text = ser.pointLabels[std::size_t(p.index)];
    const double tw = TextWidth(text, kLabelFont), th = kLabelFont;  // box: ascent 0.8, descent 0.2 em
    const double g = halfBox(p) + 1.5;
    // (left, top) of the box, in order: right and left with the baseline just above or the top
    // just below the point; centred above and below; the four diagonal corners.
    const std::array<std::pair<double, double>, 10> candidates = {{{p.px + g, p.py - 2 - th},
                                                                   {p.px + g, p.py + 2},
                                                                   {p.px - g - tw, p.py - 2 - th},
                                                                   {p.px - g - tw, p.py + 2},
                                                                   {p.px - tw / 2, p.py - g - th},
                                                                   {p.px - tw / 2, p.py + g},
                                                                   {p.px + g, p.py - g - th},
                                                                   {p.px + g, p.py + g},
                                                                   {p.px - g - tw, p.py - g - th},
                                                                   {p.px - g - tw, p.py + g}}};
    for (const auto& [bx, by] : candidates) {
      const Box b{bx, by, bx + tw, by + th};
      const Box padded{b.x0 - kLabelGap, b.y0 - kLabelGap, b.x1 + kLabelGap, b.y1 + kLabelGap};
      if (!b.Inside(plotBox)) continue;
      bool free = true;
      for (std::size_t t = 0; t < taken.size() && free; ++t) free = !(t < nMarkerBoxes ? b : padded).Overlaps(taken[t]);
      if (!free) continue;
      taken.push_back(b);
      labels += fmt::format(
          "<text class=\"ptlabel\" data-point=\"{}:{}\" data-box=\"{:.1f} {:.1f} {:.1f} {:.1f}\" x=\"{:.1f}\" "
          "y=\"{:.1f}\" font-size=\"{:g}\" fill=\"#333\">{}</text>",
          p.series, p.index, b.x0, b.y0, b.x1, b.y1, b.x0, b.y1 - 0.2 * th, kLabelFont, XmlEscape(text));
      break;
    }
  }
  body += labels + "\n";

  // Legend: beside the frame, in a box; the SVG grows taller when it has more rows than fit.
  const double lx = left + pw + 16, ly = top;
  const double legendH = 10 + kLegendRow * double(legend.size());
  const double h = std::max(double(h0), ly + legendH + 8);
  body += fmt::format(
      "<g class=\"legend\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
      "fill=\"#fff\" stroke=\"#ccc\"/>\n",
      lx, ly, legendW, legendH);
  for (std::size_t k = 0; k < legend.size(); ++k) {
    const double ey = ly + 5 + kLegendRow * (double(k) + 0.5);
    body += fmt::format(
        "<g class=\"legend-entry\"><title>{}</title><g transform=\"translate({:.1f} {:.1f})\">{}</g>"
        "<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text></g>\n",
        XmlEscape(legend[k].tip), lx + 8, ey, legend[k].sample, lx + 8 + kLegendSample + 8, ey + 4.5,
        XmlEscape(Ellipsize(legend[k].name, legendGlyphs)));
  }
  body += "</g>\n";

  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{0:g}\" height=\"{1:g}\" viewBox=\"0 0 {0:g} "
      "{1:g}\" font-family=\"sans-serif\" font-size=\"{2:g}\" role=\"img\" aria-label=\"{3}\" "
      "style=\"max-width:100%;height:auto\">\n",
      w, h, kFont, XmlEscape(spec.title));
  s += fmt::format("<title>{}</title>\n", XmlEscape(spec.title));
  s += body;
  s += "</svg>\n";
  return s;
}

PlotSpec SweepPlot(const nlohmann::json& sweep) {
  PlotSpec p;
  p.markPareto = true;
  const std::string metric = sweep.value("metric", std::string("rmse"));
  p.title = fmt::format(
      "Time versus {}{}", metric == "noise_aware_rmse" ? std::string("error to the truth") : metric,
      sweep.contains("scene") && sweep["scene"].is_string() ? " — " + sweep["scene"].get<std::string>() : "");
  p.xLabel = "time (ms, median of warm runs)";
  // aoval run's own ladder measures the error to the truth (noise taken out), a sweep's against
  // its converged reference.
  p.yLabel = metric == "noise_aware_rmse" ? std::string("RMSE to the truth (noise-aware)")
                                          : metric + " vs converged reference";
  auto num = [](const nlohmann::json& j, const char* k) {
    return j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
  };
  // The reference first, so it takes the palette's black.
  if (sweep.contains("reference") && sweep["reference"].is_array()) {
    std::vector<const nlohmann::json*> pts;
    for (const nlohmann::json& pt : sweep["reference"])
      if (pt.is_object()) pts.push_back(&pt);
    std::stable_sort(pts.begin(), pts.end(),
                     [&](const nlohmann::json* a, const nlohmann::json* b) { return num(*a, "spp") < num(*b, "spp"); });
    PlotSeries s;
    s.name = "reference (spp ladder)";
    s.dashed = true;
    for (const nlohmann::json* pt : pts) {
      s.points.emplace_back(num(*pt, "time_ms"), num(*pt, metric.c_str()));
      s.pointLabels.push_back(fmt::format("{} spp", int(num(*pt, "spp"))));
    }
    if (!s.points.empty()) p.series.push_back(std::move(s));
  }
  // The screen-space methods: one curve per (method, steps, thickness, resolution, blur), points
  // ordered by directions (SAO: by samples; it has no steps).
  using Key = std::tuple<int, std::string, int, double, std::string, bool>;
  std::map<Key, std::vector<const nlohmann::json*>> groups;
  auto methodRank = [](const std::string& m) {
    return m == "hbao" ? 0 : m == "gtao" ? 1 : m == "gtao-bitmask" ? 2 : 3;
  };
  if (sweep.contains("hbao") && sweep["hbao"].is_array()) {
    for (const nlohmann::json& pt : sweep["hbao"]) {
      if (!pt.is_object()) continue;
      const std::string method = pt.value("method", std::string("hbao"));
      const double thick =
          pt.contains("thickness") ? (pt["thickness"].is_number() ? num(pt, "thickness") : INFINITY) : 0.0;
      groups[{methodRank(method), method, method == "sao" ? 0 : int(num(pt, "steps")), thick,
              pt.value("resolution", std::string("full")), pt.value("blur", false)}]
          .push_back(&pt);
    }
  }
  for (auto& [key, pts] : groups) {
    const std::string& method = std::get<1>(key);
    const bool sao = method == "sao";
    std::stable_sort(pts.begin(), pts.end(), [&](const nlohmann::json* a, const nlohmann::json* b) {
      return sao ? num(*a, "samples") < num(*b, "samples") : num(*a, "directions") < num(*b, "directions");
    });
    PlotSeries s;
    const std::string tail = fmt::format("{}{}", std::get<4>(key), std::get<5>(key) ? ", blur" : "");
    const double thick = std::get<3>(key);
    const std::string thickText = method == "gtao-bitmask" && thick != 0.0
                                      ? (std::isfinite(thick) ? fmt::format(" t={:g}", thick) : " t=inf")
                                      : "";
    s.name = sao ? fmt::format("SAO, {}", tail)
                 : fmt::format("{} {} steps{}, {}", MethodLabel(method), std::get<2>(key), thickText, tail);
    for (const nlohmann::json* pt : pts) {
      s.points.emplace_back(num(*pt, "time_ms"), num(*pt, metric.c_str()));
      s.pointLabels.push_back(sao ? fmt::format("{}smp", int(num(*pt, "samples")))
                                  : fmt::format("{}{}", int(num(*pt, "directions")), method == "hbao" ? "d" : "sl"));
    }
    p.series.push_back(std::move(s));
  }
  const double floor = num(sweep, "reference_noise_floor");
  if (floor > 0) p.horizontalLines.emplace_back(floor, "converged reference noise");
  return p;
}

}  // namespace ao::report
