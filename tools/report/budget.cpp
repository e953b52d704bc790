// The error budget's composition, JSON, bar chart and Markdown table (budget.h).
#include "ao/report/budget.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "ao/core/error.h"
#include "ao/core/run_record.h"
#include "ao/report/error_maps.h"
#include "xml_util.h"

namespace ao::report {

const std::vector<BudgetComponentInfo>& BudgetComponents() {
  // Okabe-Ito colours: distinguishable with the common colour-vision deficiencies.
  static const std::vector<BudgetComponentInfo> kComponents = {
      {"thickness", "thickness", "R_guard - R_scene",
       "hidden geometry behind the depth layer; thin objects taken as infinitely deep",
       "depth peeling, a second layer, a thickness heuristic", "#0072B2"},
      {"off_screen", "off-screen", "R_layer - R_guard", "occluders outside the frame", "a guard band", "#E69F00"},
      {"model", "horizon model", "X_conv - R_layer",
       "the method's integration: per-slice bias, tangent, falloff on the horizon, texel snapping",
       "a better estimator", "#009E73"},
      {"sampling", "sampling", "X_raw - X_conv", "finite directions and steps, the jitter pattern",
       "more samples, temporal accumulation", "#CC79A7"},
      {"resolution", "resolution", "X_res - X_raw", "half resolution and joint bilateral upsampling", "full resolution",
       "#56B4E9"},
      {"filtering", "filtering", "X - X_res", "the cross-bilateral blur", "a different filter", "#D55E00"}};
  return kComponents;
}

namespace {

void CheckPlane(const Plane* p, const char* what, int w, int h) {
  if (p == nullptr) throw Error(fmt::format("error budget: the {} image is missing", what));
  if (p->width != w || p->height != h)
    throw Error(
        fmt::format("error budget: the {} image is {}x{}, the G-buffer {}x{}", what, p->width, p->height, w, h));
  for (float v : p->data)
    if (!std::isfinite(v)) throw Error(fmt::format("error budget: the {} image holds a non-finite value", what));
}

double Sq(double v) { return v * v; }

}  // namespace

Budget ComputeBudget(const BudgetInputs& in, const GBuffer& gbuffer, const RegionSettings& regionSettings) {
  const int w = gbuffer.Width(), h = gbuffer.Height();
  if (in.sceneRef == nullptr || in.guardRef == nullptr || in.layerRef == nullptr)
    throw Error("error budget: a reference image is missing");
  CheckPlane(&in.sceneRef->accessibility, "R_scene", w, h);
  CheckPlane(&in.guardRef->accessibility, "R_guard", w, h);
  CheckPlane(&in.layerRef->accessibility, "R_layer", w, h);
  CheckPlane(in.converged, "X_conv", w, h);
  CheckPlane(in.raw, "X_raw", w, h);
  CheckPlane(in.resolution, "X_res", w, h);
  CheckPlane(in.final, "X", w, h);
  auto se = [&](const AoImage& a, const char* what) {
    if (a.stdError.data.empty()) return Plane(w, h, 0.0f);
    CheckPlane(&a.stdError, what, w, h);
    return a.stdError;
  };
  const Plane seScene = se(*in.sceneRef, "R_scene stderr"), seGuard = se(*in.guardRef, "R_guard stderr"),
              seLayer = se(*in.layerRef, "R_layer stderr");

  Budget b;
  b.width = w;
  b.height = h;
  const std::size_t n = BudgetComponents().size();
  b.components.assign(n, Plane(w, h, 0.0f));
  b.stdErrorBound.assign(n, Plane(w, h, 0.0f));
  b.total = Plane(w, h, 0.0f);
  b.valid = Mask(w, h, 0);
  // The chain R_scene -> R_guard -> R_layer -> X_conv -> X_raw -> X_res -> X: each component is the
  // step between two neighbours, so the six telescope to X - R_scene.
  const Plane* chain[7] = {&in.sceneRef->accessibility,
                           &in.guardRef->accessibility,
                           &in.layerRef->accessibility,
                           in.converged,
                           in.raw,
                           in.resolution,
                           in.final};
  const Plane* chainSe[7] = {&seScene, &seGuard, &seLayer, nullptr, nullptr, nullptr, nullptr};
  for (std::size_t i = 0; i < b.total.data.size(); ++i) {
    if (gbuffer.id.data[i] < 0) continue;
    b.valid.data[i] = 1;
    for (std::size_t c = 0; c < n; ++c) {
      b.components[c].data[i] = float(double(chain[c + 1]->data[i]) - double(chain[c]->data[i]));
      const double va = chainSe[c] ? Sq(chainSe[c]->data[i]) : 0.0;
      const double vb = chainSe[c + 1] ? Sq(chainSe[c + 1]->data[i]) : 0.0;
      b.stdErrorBound[c].data[i] = float(std::sqrt(va + vb));
    }
    b.total.data[i] = float(double(in.final->data[i]) - double(in.sceneRef->accessibility.data[i]));
  }
  Plane seCosine;
  if (in.cosineRef != nullptr) {
    CheckPlane(&in.cosineRef->accessibility, "R_scene (cosine)", w, h);
    seCosine = se(*in.cosineRef, "R_scene (cosine) stderr");
    b.definition = Plane(w, h, 0.0f);
    for (std::size_t i = 0; i < b.total.data.size(); ++i) {
      if (!b.valid.data[i]) continue;
      b.definition.data[i] =
          float(double(in.sceneRef->accessibility.data[i]) - double(in.cosineRef->accessibility.data[i]));
      seCosine.data[i] = float(std::sqrt(Sq(seCosine.data[i]) + Sq(seScene.data[i])));
    }
  }

  const std::vector<Region> regions = ComputeRegions(b.valid, &gbuffer, regionSettings);
  const Plane zero(w, h, 0.0f);
  for (const Region& r : regions) {
    BudgetRegion br;
    br.name = r.name;
    br.description = r.description;
    br.available = r.available;
    MetricInputs total{&b.total, &zero, &seScene, nullptr};
    br.total = ComputeStats(total, r.mask, nullptr);
    for (std::size_t c = 0; c < n; ++c) {
      MetricInputs mi{&b.components[c], &zero, &b.stdErrorBound[c], nullptr};
      br.components.push_back(ComputeStats(mi, r.mask, nullptr));
      Plane without(w, h, 0.0f);
      for (std::size_t i = 0; i < without.data.size(); ++i)
        without.data[i] = float(double(b.total.data[i]) - double(b.components[c].data[i]));
      MetricInputs wi{&without, &zero, nullptr, nullptr};
      br.rmseWithout.push_back(ComputeStats(wi, r.mask, nullptr).rmse);
    }
    if (in.cosineRef != nullptr) {
      MetricInputs di{&b.definition, &zero, &seCosine, nullptr};
      br.definition = ComputeStats(di, r.mask, nullptr);
    }
    b.regions.push_back(std::move(br));
  }
  return b;
}

nlohmann::json BudgetJson(const Budget& b, const nlohmann::json& extra) {
  nlohmann::json j = nlohmann::json::object();
  nlohmann::json comps = nlohmann::json::array();
  for (const BudgetComponentInfo& c : BudgetComponents())
    comps.push_back({{"key", c.key},
                     {"name", c.name},
                     {"formula", c.formula},
                     {"what", c.what},
                     {"removed_by", c.removedBy},
                     {"colour", c.colour}});
  j["components"] = comps;
  j["region_order"] = nlohmann::json::array();
  j["regions"] = nlohmann::json::object();
  for (const BudgetRegion& r : b.regions) {
    j["region_order"].push_back(r.name);
    nlohmann::json o = {{"description", r.description}, {"available", r.available}, {"pixels", r.total.pixels}};
    o["total"] = {{"rmse", r.total.rmse},
                  {"bias", r.total.bias},
                  {"bias_se", r.total.biasSe},
                  {"mean_square", r.total.mse},
                  {"noise_aware_mse", r.total.noiseAwareMse},
                  {"noise_aware_mse_se", r.total.noiseAwareMseSe}};
    nlohmann::json cj = nlohmann::json::object();
    for (std::size_t c = 0; c < r.components.size(); ++c) {
      const ErrorStats& s = r.components[c];
      cj[BudgetComponents()[c].key] = {{"rmse", s.rmse},
                                       {"bias", s.bias},
                                       {"bias_se_bound", s.biasSe},
                                       {"mean_square", s.mse},
                                       {"noise_rms_bound", s.referenceNoiseRms},
                                       {"rmse_without", r.rmseWithout[c]}};
    }
    o["components"] = cj;
    if (!b.definition.data.empty())
      o["definition"] = {{"rmse", r.definition.rmse},
                         {"bias", r.definition.bias},
                         {"bias_se_bound", r.definition.biasSe},
                         {"mean_square", r.definition.mse}};
    j["regions"][r.name] = o;
  }
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

nlohmann::json WriteBudget(const std::string& dir, const Budget& b, const nlohmann::json& extra, double signedScale) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw Error(fmt::format("{}: cannot create the budget folder: {}", dir, ec.message()));
  nlohmann::json images = nlohmann::json::object();
  auto write = [&](const std::string& key, const Plane& plane, const std::string& quantity) {
    WriteBinaryFile((fs::path(dir) / (key + ".png")).string(), SignedErrorPng(plane, b.valid, signedScale));
    ChannelImage img;
    img.width = b.width;
    img.height = b.height;
    img.Add("Y", plane);
    img.stringAttributes["aoval:quantity"] = quantity;
    WriteExr((fs::path(dir) / (key + ".exr")).string(), img);
    images[key] = key + ".png";  // relative to budget.json's folder
  };
  for (std::size_t c = 0; c < b.components.size(); ++c)
    write(BudgetComponents()[c].key, b.components[c], BudgetComponents()[c].formula);
  if (!b.definition.data.empty()) write("definition", b.definition, "R_scene(hbao) - R_scene(cosine)");
  nlohmann::json more = extra;
  more["images"] = images;
  more["signed_scale"] = signedScale;
  nlohmann::json j = BudgetJson(b, more);
  WriteJson((fs::path(dir) / "budget.json").string(), j);
  return j;
}

namespace {

double Get(const nlohmann::json& j, const char* k) {
  return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
}

struct Row {
  std::string name, description;
  double totalMse = 0, totalRmse = 0;
  std::vector<double> ms, rms, without;
};

std::vector<Row> Rows(const nlohmann::json& budget) {
  std::vector<Row> rows;
  if (!budget.is_object() || !budget.contains("regions") || !budget.contains("region_order")) return rows;
  for (const auto& name : budget["region_order"]) {
    if (!name.is_string() || !budget["regions"].contains(name.get<std::string>())) continue;
    const nlohmann::json& r = budget["regions"][name.get<std::string>()];
    if (Get(r, "pixels") <= 0) continue;
    Row row;
    row.name = name.get<std::string>();
    row.description = r.value("description", "");
    row.totalMse = Get(r["total"], "mean_square");
    row.totalRmse = Get(r["total"], "rmse");
    for (const BudgetComponentInfo& c : BudgetComponents()) {
      const nlohmann::json cj = r["components"].contains(c.key) ? r["components"][c.key] : nlohmann::json::object();
      row.ms.push_back(Get(cj, "mean_square"));
      row.rms.push_back(Get(cj, "rmse"));
      row.without.push_back(Get(cj, "rmse_without"));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::string BudgetBarsSvg(const nlohmann::json& budget) {
  const std::vector<Row> rows = Rows(budget);
  if (rows.empty()) return "";
  const int left = 130, barW = 600, right = 170, rowH = 28, top = 46, legendH = 46;
  const int width = left + barW + right;
  const int height = top + int(rows.size()) * rowH + legendH;
  double scale = 0.0;
  for (const Row& r : rows) {
    double sum = 0.0;
    for (double v : r.ms) sum += v;
    scale = std::max({scale, sum, r.totalMse});
  }
  if (!(scale > 0.0)) scale = 1.0;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"budget\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"sans-serif\" font-size=\"13\" role=\"img\" aria-label=\"error budget per region\">\n",
      width, height, width, height);
  s += fmt::format(
      "<text x=\"{}\" y=\"18\" font-size=\"15\" font-weight=\"bold\">Error budget: mean square of each "
      "component per region</text>\n",
      left);
  s += fmt::format(
      "<text x=\"{}\" y=\"36\" font-size=\"11\" fill=\"#555\">segments: components' mean squares "
      "(they overlap and may cancel, so the bar need not equal the total); black tick: the total's "
      "MSE</text>\n",
      left);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const int y = top + int(i) * rowH;
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\"><title>{}</title>{}</text>\n", left - 8, y + 18,
                     XmlEscape(r.description), XmlEscape(r.name));
    double x = left;
    for (std::size_t c = 0; c < r.ms.size(); ++c) {
      const double wpx = barW * r.ms[c] / scale;
      if (wpx <= 0.0) continue;
      const double share = r.totalMse > 0.0 ? 100.0 * r.ms[c] / r.totalMse : 0.0;
      s += fmt::format(
          "<rect class=\"segment\" x=\"{:.2f}\" y=\"{}\" width=\"{:.2f}\" height=\"{}\" fill=\"{}\"><title>{} ({}): "
          "RMS {:.4f}, mean square {:.3g} ({:.0f}% of the total's MSE); RMSE without it {:.4f}</title></rect>\n",
          x, y + 4, wpx, rowH - 8, BudgetComponents()[c].colour, BudgetComponents()[c].name, r.name, r.rms[c], r.ms[c],
          share, r.without[c]);
      x += wpx;
    }
    const double tx = left + barW * r.totalMse / scale;
    s += fmt::format(
        "<line x1=\"{:.2f}\" y1=\"{}\" x2=\"{:.2f}\" y2=\"{}\" stroke=\"#000\" stroke-width=\"2.5\">"
        "<title>total ({}): RMSE {:.4f}</title></line>\n",
        tx, y + 1, tx, y + rowH - 1, r.name, r.totalRmse);
    s += fmt::format("<text x=\"{}\" y=\"{}\">RMSE {:.4f}</text>\n", left + barW + 10, y + 18, r.totalRmse);
  }
  const int ly = top + int(rows.size()) * rowH + 18;
  int lx = left;
  for (const BudgetComponentInfo& c : BudgetComponents()) {
    s += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"14\" fill=\"{}\"/><text x=\"{}\" y=\"{}\"><title>{}: "
        "{}</title>{}</text>\n",
        lx, ly - 11, c.colour, lx + 19, ly + 1, c.formula, XmlEscape(c.what), c.name);
    lx += 19 + int(7.5 * double(std::string(c.name).size())) + 22;
  }
  return s + "</svg>\n";
}

std::string BudgetMarkdown(const nlohmann::json& budget) {
  const std::vector<Row> rows = Rows(budget);
  if (rows.empty()) return "";
  std::string md = "| region | total RMSE |";
  for (const BudgetComponentInfo& c : BudgetComponents()) md += fmt::format(" {} RMS (RMSE without) |", c.name);
  md += "\n|---|---:|";
  for (std::size_t c = 0; c < BudgetComponents().size(); ++c) md += "---:|";
  md += "\n";
  for (const Row& r : rows) {
    md += fmt::format("| {} | {:.4f} |", r.name, r.totalRmse);
    for (std::size_t c = 0; c < r.rms.size(); ++c) md += fmt::format(" {:.4f} ({:.4f}) |", r.rms[c], r.without[c]);
    md += "\n";
  }
  return md;
}

}  // namespace ao::report
