// Log-log line charts as inline SVG, and the time-versus-error chart of a sweep.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "ao/report/report.h"
#include "xml_util.h"

namespace ao::report {
namespace {

// Okabe & Ito (2008) colour-blind-safe palette; black is kept for the reference.
const char* kPalette[] = {"#E69F00", "#56B4E9", "#009E73", "#D55E00", "#0072B2", "#CC79A7", "#F0E442", "#999999"};

std::string TickText(double v) {
  if (v >= 1e-3 && v < 1e5) return fmt::format("{:g}", v);
  return fmt::format("{:.0e}", v);
}

}  // namespace

std::string LogLogPlotSvg(const PlotSpec& spec) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const PlotSeries& s : spec.series) {
    for (const auto& [x, y] : s.points) {
      if (!(x > 0) || !(y > 0) || !std::isfinite(x) || !std::isfinite(y)) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  }
  if (!(x0 <= x1)) return "";
  for (const auto& [y, label] : spec.horizontalLines)
    if (y > 0 && std::isfinite(y)) y0 = std::min(y0, y), y1 = std::max(y1, y);
  // Log ranges padded by 5% of a decade-span so end points are not on the frame.
  double lx0 = std::log10(x0), lx1 = std::log10(x1), ly0 = std::log10(y0), ly1 = std::log10(y1);
  if (lx1 - lx0 < 0.3) lx0 -= 0.15, lx1 += 0.15;
  if (ly1 - ly0 < 0.3) ly0 -= 0.15, ly1 += 0.15;
  const double padX = 0.05 * (lx1 - lx0), padY = 0.05 * (ly1 - ly0);
  lx0 -= padX, lx1 += padX, ly0 -= padY, ly1 += padY;

  const int w = spec.widthPx, h = spec.heightPx;
  const double left = 70, right = 200, top = 30, bottom = 50;  // px: room for ticks, legend, labels
  const double pw = w - left - right, ph = h - top - bottom;
  auto X = [&](double x) { return left + (std::log10(x) - lx0) / (lx1 - lx0) * pw; };
  auto Y = [&](double y) { return top + (ly1 - std::log10(y)) / (ly1 - ly0) * ph; };

  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n",
      w, h, w, h);
  s += fmt::format("<title>{}</title>\n", XmlEscape(spec.title));
  s += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#fff\" stroke=\"#333\"/>\n", left, top,
      pw, ph);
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
  for (double v : ticks(lx0, lx1)) {
    const double px = X(v);
    s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>", px, top,
                     top + ph);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", px, top + ph + 15,
                     TickText(v));
  }
  for (double v : ticks(ly0, ly1)) {
    const double py = Y(v);
    s += fmt::format("<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"#ddd\"/>", py, left,
                     left + pw);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n", left - 5, py + 4, TickText(v));
  }
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"13\">{}</text>\n", left + pw / 2,
                   h - 12.0, XmlEscape(spec.xLabel));
  s += fmt::format(
      "<text transform=\"translate(16 {:.1f}) rotate(-90)\" text-anchor=\"middle\" font-size=\"13\">{}</text>\n",
      top + ph / 2, XmlEscape(spec.yLabel));
  s += fmt::format(
      "<text x=\"{:.1f}\" y=\"18\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">{}</text>\n",
      left + pw / 2, XmlEscape(spec.title));

  double legendY = top + 10;
  const double legendX = left + pw + 12;
  for (const auto& [y, label] : spec.horizontalLines) {
    if (!(y > 0) || !std::isfinite(y)) continue;
    s += fmt::format(
        "<line class=\"hline\" x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#000\" "
        "stroke-dasharray=\"6 4\"/>\n",
        left, left + pw, Y(y));
    s += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#000\" stroke-dasharray=\"6 4\"/>",
        legendX, legendX + 22, legendY);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", legendX + 28, legendY + 4, XmlEscape(label));
    legendY += 18;
  }
  int colour = 0;
  for (const PlotSeries& ser : spec.series) {
    const bool isBlack = ser.dashed;
    const std::string c = isBlack ? "#000000" : kPalette[colour++ % 8];
    std::string path;
    std::string marks;
    for (std::size_t i = 0; i < ser.points.size(); ++i) {
      const auto [x, y] = ser.points[i];
      if (!(x > 0) || !(y > 0) || !std::isfinite(x) || !std::isfinite(y)) continue;
      path += fmt::format("{}{:.1f},{:.1f} ", path.empty() ? "M" : "L", X(x), Y(y));
      marks += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\"><title>{}: {:g} ms, {:g}</title></circle>", X(x),
          Y(y), c, XmlEscape(ser.name), x, y);
      if (i < ser.pointLabels.size() && !ser.pointLabels[i].empty())
        marks += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"9\" fill=\"#444\">{}</text>", X(x) + 5,
                             Y(y) - 5, XmlEscape(ser.pointLabels[i]));
    }
    if (path.empty()) continue;
    s += fmt::format("<path class=\"series\" d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\"{}/>\n{}\n", path,
                     c, isBlack ? " stroke-dasharray=\"2 2\"" : "", marks);
    s += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\" stroke-width=\"2\"/>"
        "<circle cx=\"{4:.1f}\" cy=\"{2:.1f}\" r=\"3.5\" fill=\"{3}\"/>",
        legendX, legendX + 22, legendY, c, legendX + 11);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", legendX + 28, legendY + 4, XmlEscape(ser.name));
    legendY += 18;
  }
  s += "</svg>\n";
  return s;
}

PlotSpec SweepPlot(const nlohmann::json& sweep) {
  PlotSpec p;
  const std::string metric = sweep.value("metric", std::string("rmse"));
  p.title = fmt::format(
      "Time versus {}{}", metric,
      sweep.contains("scene") && sweep["scene"].is_string() ? " — " + sweep["scene"].get<std::string>() : "");
  p.xLabel = "time (ms, median of warm runs)";
  p.yLabel = metric + " vs converged reference";
  auto num = [](const nlohmann::json& j, const char* k) {
    return j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
  };
  // HBAO: group by (steps, resolution, blur); order points by directions.
  std::map<std::tuple<int, std::string, bool>, std::vector<const nlohmann::json*>> groups;
  if (sweep.contains("hbao") && sweep["hbao"].is_array()) {
    for (const nlohmann::json& pt : sweep["hbao"]) {
      if (!pt.is_object()) continue;
      groups[{int(num(pt, "steps")), pt.value("resolution", std::string("full")), pt.value("blur", false)}].push_back(
          &pt);
    }
  }
  for (auto& [key, pts] : groups) {
    std::stable_sort(pts.begin(), pts.end(), [&](const nlohmann::json* a, const nlohmann::json* b) {
      return num(*a, "directions") < num(*b, "directions");
    });
    PlotSeries s;
    s.name = fmt::format("HBAO {} steps, {}{}", std::get<0>(key), std::get<1>(key), std::get<2>(key) ? ", blur" : "");
    for (const nlohmann::json* pt : pts) {
      s.points.emplace_back(num(*pt, "time_ms"), num(*pt, metric.c_str()));
      s.pointLabels.push_back(fmt::format("{}d", int(num(*pt, "directions"))));
    }
    p.series.push_back(std::move(s));
  }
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
  const double floor = num(sweep, "reference_noise_floor");
  if (floor > 0) p.horizontalLines.emplace_back(floor, "converged reference noise");
  return p;
}

}  // namespace ao::report
