// Results-folder loading and the HTML, Markdown and JUnit report writers.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "ao/core/exr_io.h"
#include "ao/core/run_record.h"
#include "ao/report/budget.h"
#include "ao/report/error_maps.h"
#include "ao/report/layout.h"
#include "ao/report/report.h"
#include "ao/report/sweep.h"
#include "xml_util.h"

namespace ao::report {
namespace fs = std::filesystem;
namespace {

double Num(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
}
bool Has(const nlohmann::json& j, const char* k) { return j.is_object() && j.contains(k) && j[k].is_number(); }
std::string Str(const nlohmann::json& j, const char* k) {
  return j.is_object() && j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string();
}

std::vector<std::string> RegionOrder(const nlohmann::json& m) {
  std::vector<std::string> order;
  if (m.contains("region_order") && m["region_order"].is_array())
    for (const auto& r : m["region_order"])
      if (r.is_string()) order.push_back(r.get<std::string>());
  if (order.empty() && m.contains("regions") && m["regions"].is_object())
    for (const auto& [k, v] : m["regions"].items()) order.push_back(k);
  return order;
}

std::string Title(const LoadedComparison& c) {
  const std::string label = Str(c.metrics, "label");
  const std::string scene = Str(c.metrics, "scene");
  std::string t = label.empty() ? c.relFolder : label;
  if (!scene.empty()) t += " (" + scene + ")";
  return t;
}

std::string Fmt(const nlohmann::json& s, const char* k, const char* f = "{:.5f}") {
  return Has(s, k) ? fmt::format(fmt::runtime(f), s[k].get<double>()) : "n/a";
}

std::string PsnrText(const nlohmann::json& s) {
  if (!Has(s, "psnr_db")) return "n/a";
  const double v = s["psnr_db"].get<double>();
  return v >= kPsnrCapDb ? "inf" : fmt::format("{:.2f}", v);
}

// A data URI for the PNG at folder/name, or "" when it is missing.
std::string PngUri(const std::string& folder, const nlohmann::json& images, const char* key) {
  const std::string name = Str(images, key);
  if (name.empty()) return "";
  const fs::path p = fs::path(folder) / name;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return "";
  return "data:image/png;base64," + Base64(ReadBinaryFile(p.string()));
}

const char* kCss = R"(body{font-family:sans-serif;margin:1.5em;color:#222;max-width:1400px}
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;font-size:.85em;margin:.6em 0}th,td{border:1px solid #ccc;padding:.2em .5em;text-align:right}
th:first-child,td:first-child{text-align:left}thead th{background:#f0f0f0}
.grid{display:flex;flex-wrap:wrap;gap:.8em}.grid figure{margin:0;flex:1 1 280px;max-width:420px}
.grid img,.viewer img{width:100%;image-rendering:pixelated;display:block}
figcaption{font-size:.8em;color:#444}.bar{height:10px}
.viewer{position:relative;max-width:840px;margin:.6em 0}.viewer .stack{position:relative}
.viewer .top{position:absolute;left:0;top:0}.viewer input{width:100%}
.pass{color:#070}.fail{color:#b00;font-weight:bold}.note{color:#555;font-size:.85em}
.credits{font-size:.8em;color:#444})";

// Slider: the top image is clipped to the slider's share of the width; the selects pick which of
// the comparison's images lie left (top) and right (bottom).
const char* kScript = R"(document.querySelectorAll('.viewer').forEach(function(v){
var top=v.querySelector('.top'),bot=v.querySelector('.bottom'),r=v.querySelector('input');
function clip(){top.style.clipPath='inset(0 '+(100-r.value)+'% 0 0)';}
function pick(sel,img){function f(){img.src=document.getElementById(sel.value).src;}sel.addEventListener('change',f);f();}
r.addEventListener('input',clip);pick(v.querySelector('.left'),top);pick(v.querySelector('.right'),bot);clip();});)";

std::string RegionTable(const nlohmann::json& m) {
  std::string t =
      "<table class=\"metrics\">\n<thead><tr><th>region</th><th>pixels</th><th>MAE</th><th>RMSE</th><th>bias</th>"
      "<th>max |e| @ (x, y)</th><th>p95 |e|</th><th>p99 |e|</th><th>PSNR dB</th><th>SSIM</th>"
      "<th>noise-aware MSE &#177; SE</th><th>ref noise RMS</th></tr></thead>\n<tbody>\n";
  const nlohmann::json regions = m.contains("regions") ? m["regions"] : nlohmann::json::object();
  for (const std::string& name : RegionOrder(m)) {
    if (!regions.contains(name)) continue;
    const nlohmann::json& s = regions[name];
    std::string desc = Str(s, "description");
    if (Has(s, "depth_min")) desc += fmt::format(", depth {:.4g}..{:.4g}", Num(s, "depth_min"), Num(s, "depth_max"));
    t += fmt::format("<tr><td title=\"{}\">{}</td>", XmlEscape(desc), XmlEscape(name));
    if (s.contains("available") && s["available"] == false) {
      t += "<td colspan=\"11\" class=\"note\">needs a G-buffer</td></tr>\n";
      continue;
    }
    if (Num(s, "pixels") <= 0) {
      t += "<td>0</td><td colspan=\"10\" class=\"note\">no pixels in this region</td></tr>\n";
      continue;
    }
    t += fmt::format(
        "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} @ ({}, "
        "{})</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>",
        int64_t(Num(s, "pixels")), Fmt(s, "mae"), Fmt(s, "rmse"), Fmt(s, "bias", "{:+.5f}"), Fmt(s, "max_abs"),
        int(Num(s, "max_x")), int(Num(s, "max_y")), Fmt(s, "p95_abs"), Fmt(s, "p99_abs"), PsnrText(s),
        Fmt(s, "ssim", "{:.4f}"));
    if (Has(s, "noise_aware_mse"))
      t += fmt::format("<td>{:.3g} &#177; {:.2g}</td><td>{:.3g}</td></tr>\n", Num(s, "noise_aware_mse"),
                       Num(s, "noise_aware_mse_se"), Num(s, "reference_noise_rms"));
    else
      t += "<td>n/a</td><td>n/a</td></tr>\n";
  }
  return t + "</tbody>\n</table>\n";
}

std::string CheckTable(const CheckResult& r) {
  std::string t =
      fmt::format("<p class=\"{}\">Regression gate: {} ({} of {} metrics over tolerance)</p>\n",
                  r.Passed() ? "pass" : "fail", r.Passed() ? "PASS" : "FAIL", r.Regressions(), r.checks.size());
  if (r.Regressions() == 0) return t;
  t += "<table><thead><tr><th>metric</th><th>value</th><th>baseline</th><th>tolerance</th></tr></thead><tbody>\n";
  for (const MetricCheck& c : r.checks)
    if (c.regression)
      t += fmt::format("<tr><td>{}</td><td>{:.6g}</td><td>{:.6g}</td><td>{:.3g}</td></tr>\n", XmlEscape(c.key), c.value,
                       c.baseline, c.tolerance);
  return t + "</tbody></table>\n";
}

const CheckResult* FindCheck(const LoadedResults& r, const LoadedComparison& c) {
  if (r.checks.empty()) return nullptr;
  const std::string key = Str(c.metrics, "scene") + "/" + Str(c.metrics, "label");
  for (const CheckResult& cr : r.checks)
    if (!cr.checks.empty() && cr.checks.front().comparison == key) return &cr;
  return nullptr;
}

}  // namespace

std::string ModelCredit(const std::string& modelPath) {
  const fs::path lic = fs::path(modelPath).parent_path() / "LICENSE.md";
  std::error_code ec;
  if (!fs::is_regular_file(lic, ec)) return "";
  const std::string text = ReadTextFile(lic.string());
  // The first `Credit...: "text"`: "Credit", then on the same line a colon before any quote,
  // blanks, and a quoted non-empty text. (A string search: std::regex costs 13 s of compile time
  // under ASan for this one line.)
  for (std::size_t at = text.find("Credit"); at != std::string::npos; at = text.find("Credit", at + 1)) {
    const std::size_t stop = std::min(text.find_first_of("\"\n", at), text.size());
    const std::size_t colon = text.rfind(':', stop == 0 ? 0 : stop - 1);
    if (colon == std::string::npos || colon < at) continue;
    const std::size_t open = text.find_first_not_of(" \t\r\n\f\v", colon + 1);
    if (open == std::string::npos || text[open] != '"') continue;
    const std::size_t close = text.find('"', open + 1);
    if (close != std::string::npos && close > open + 1) return text.substr(open + 1, close - open - 1);
  }
  const std::size_t nl = text.find('\n');
  std::string title = text.substr(0, nl);
  while (!title.empty() && (title.front() == '#' || title.front() == ' ')) title.erase(title.begin());
  return title.empty() ? "" : title + " (see " + lic.string() + ")";
}

LoadedResults LoadResults(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(fmt::format("{}: not a folder", dir));
  LoadedResults r;
  r.dir = dir;
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file() && it->path().filename() == kMetricsFile) files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    LoadedComparison c;
    c.folder = fs::path(f).parent_path().string();
    c.relFolder = fs::relative(c.folder, dir, ec).string();
    if (c.relFolder.empty()) c.relFolder = ".";
    c.metrics = ReadJson(f);
    if (!c.metrics.is_object() || !c.metrics.contains("regions") || !c.metrics["regions"].is_object())
      throw Error(fmt::format("{}: missing object 'regions'", f));
    r.comparisons.push_back(std::move(c));
  }
  const fs::path runPath = fs::path(dir) / kRunRecordFile;
  const fs::path sweepPath = fs::path(dir) / kSweepFile;
  if (fs::is_regular_file(runPath, ec)) r.run = ReadJson(runPath.string());
  if (fs::is_regular_file(sweepPath, ec)) r.sweep = ReadJson(sweepPath.string());
  auto readBudget = [&](const fs::path& folder) {
    const fs::path budgetPath = fs::path(dir) / folder / kBudgetFile;
    if (!fs::is_regular_file(budgetPath, ec)) return;
    nlohmann::json b = ReadJson(budgetPath.string());
    if (!b.is_object() || !b.contains("regions") || !b["regions"].is_object())
      throw Error(fmt::format("{}: missing object 'regions'", budgetPath.string()));
    b["folder"] = folder.string();
    r.budgets.push_back(std::move(b));
  };
  readBudget(kBudgetDir);
  if (!r.budgets.empty()) {
    r.budget = r.budgets.front();
    std::vector<std::string> sub;
    for (auto it = fs::directory_iterator(fs::path(dir) / kBudgetDir, ec); it != fs::directory_iterator();
         it.increment(ec)) {
      if (ec) break;
      if (it->is_directory()) sub.push_back(it->path().filename().string());
    }
    std::vector<std::string> order;  // run.json's method order, then the rest by name
    if (r.run.is_object() && r.run.contains("method_order") && r.run["method_order"].is_array())
      for (const auto& mth : r.run["method_order"])
        if (mth.is_string()) order.push_back(mth.get<std::string>());
    std::sort(sub.begin(), sub.end(), [&](const std::string& a, const std::string& b) {
      const auto ia = std::find(order.begin(), order.end(), a), ib = std::find(order.begin(), order.end(), b);
      return ia != ib ? ia < ib : a < b;
    });
    for (const std::string& s : sub) readBudget(fs::path(kBudgetDir) / s);
  }
  // run.json may say in which order its comparisons matter ("comparison_order", folders relative
  // to DIR); the rest keep their path order after them.
  if (r.run.is_object() && r.run.contains("comparison_order") && r.run["comparison_order"].is_array()) {
    std::vector<std::string> order;
    for (const auto& o : r.run["comparison_order"])
      if (o.is_string()) order.push_back(fs::path(o.get<std::string>()).lexically_normal().string());
    auto rank = [&](const LoadedComparison& c) {
      const auto it = std::find(order.begin(), order.end(), fs::path(c.relFolder).lexically_normal().string());
      return it == order.end() ? order.size() : std::size_t(it - order.begin());
    };
    std::stable_sort(r.comparisons.begin(), r.comparisons.end(),
                     [&](const LoadedComparison& a, const LoadedComparison& b) { return rank(a) < rank(b); });
  }
  if (r.comparisons.empty() && r.sweep.is_null())
    throw Error(fmt::format("{}: no {} and no {} found", dir, kMetricsFile, kSweepFile));
  // Credits: explicit "credits" arrays, else derived from a "model" path (run.json / sweep.json).
  for (const nlohmann::json* j : {&r.run, &r.sweep}) {
    if (!j->is_object()) continue;
    if (j->contains("credits") && (*j)["credits"].is_array()) {
      for (const auto& c : (*j)["credits"])
        if (c.is_string()) r.credits.push_back(c.get<std::string>());
    } else if (!Str(*j, "model").empty()) {
      const std::string c = ModelCredit(Str(*j, "model"));
      if (!c.empty()) r.credits.push_back(c);
    }
  }
  std::sort(r.credits.begin(), r.credits.end());
  r.credits.erase(std::unique(r.credits.begin(), r.credits.end()), r.credits.end());
  return r;
}

void ApplyBaseline(LoadedResults& r, const std::string& baselinePath) {
  const nlohmann::json baseline = ReadJson(baselinePath);
  r.baselinePath = baselinePath;
  r.checks.clear();
  for (const LoadedComparison& c : r.comparisons)
    r.checks.push_back(CheckMetrics(c.metrics, (fs::path(c.folder) / kMetricsFile).string(), baseline, baselinePath));
}

namespace {

std::string MethodKeyLabel(const std::string& key) { return key.empty() ? std::string("X") : MethodLabel(key); }

// A convergence level in words: "24&#215;24" (directions x steps) or "256 samples" (SAO).
std::string LevelText(const nlohmann::json& l) {
  if (l.contains("samples")) return fmt::format("{} samples", int(Num(l, "samples")));
  return fmt::format("{}&#215;{}", int(Num(l, "directions")), int(Num(l, "steps")));
}

// The error budget of one method: bars, the table per region, the component images in a row.
std::string BudgetSection(const LoadedResults& r, const nlohmann::json& b, bool first) {
  const std::string method = Str(b, "method");
  const std::string def = Str(b, "definition").empty() ? std::string("hbao") : Str(b, "definition");
  std::string h =
      fmt::format("<section id=\"{}\">\n<h2>Error budget{}: why {} differs from the ray-traced truth ({})</h2>\n",
                  first ? std::string("budget") : "budget-" + XmlEscape(method),
                  r.budgets.size() > 1 ? " of " + XmlEscape(MethodKeyLabel(method)) : std::string(),
                  r.budgets.size() > 1 ? XmlEscape(MethodKeyLabel(method)) : std::string("the method"), XmlEscape(def));
  const nlohmann::json conv = b.contains("converged") ? b["converged"] : nlohmann::json::object();
  // How far X_conv is from converged: the last doubling's change, against the tolerance.
  std::string convText = conv.contains("samples")
                             ? fmt::format("converged sampling {}", LevelText(conv))
                             : fmt::format("converged sampling {} directions&#215;steps", LevelText(conv));
  if (conv.contains("levels") && conv["levels"].is_array() && conv["levels"].size() >= 2) {
    const nlohmann::json& last = conv["levels"].back();
    const nlohmann::json& prev = conv["levels"][conv["levels"].size() - 2];
    convText += fmt::format(
        ": doubling {} to {} changed the image by {:.3g} RMS, {} the tolerance "
        "{:.3g}{}",
        LevelText(prev), LevelText(last), Num(last, "rms_change"),
        conv.value("within_tolerance", false) ? "below" : "above", Num(conv, "tolerance"),
        conv.value("within_tolerance", false)
            ? ""
            : " (the caps stopped it: the sampling and model terms share an uncertainty of "
              "about that change)");
  }
  h += fmt::format(
      "<p class=\"note\">{} &#8722; R_scene splits into six signed images that sum to it exactly (DESIGN.md &#167;8): "
      "each is the step between two of R_scene &#8594; R_guard &#8594; R_layer &#8594; X_conv &#8594; X_raw &#8594; "
      "X_res &#8594; X. Guard band {} px; {}. \"RMSE without\" is the total's RMSE with that component removed: what "
      "fixing it alone would give (components of opposite sign cancel, so it can be larger than the total).</p>\n",
      XmlEscape(method.empty() ? std::string("X") : method), int(Num(b, "guard_band_px")), convText);
  h += BudgetBarsSvg(b);
  if (b.contains("thickness_ladder") && b["thickness_ladder"].is_array() && !b["thickness_ladder"].empty()) {
    h += "<p class=\"note\">How much of the thickness term the bitmask removes: at the run's sampling (full "
         "resolution, no blur), the thickness error left at thickness t is thickness + X(t) &#8722; X(&#8734;), over "
         "all pixels.</p>\n<table class=\"summary thickness\">\n<thead><tr><th>thickness (world "
         "units)</th><th>thickness "
         "term RMS</th><th>left at t (RMS)</th><th>removed</th></tr></thead>\n<tbody>\n";
    for (const auto& t : b["thickness_ladder"])
      h += fmt::format("<tr><td>{:.4g}{}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.0f}%</td></tr>\n",
                       Num(t, "thickness"), t.value("run", false) ? " (the run's)" : "", Num(t, "thickness_rms"),
                       Num(t, "left_rms"), 100.0 * Num(t, "removed_fraction"));
    h += "</tbody>\n</table>\n";
  }
  // Table: one row per region; per component RMS, bias and RMSE without.
  h += "<table class=\"budget\">\n<thead><tr><th>region</th><th>pixels</th><th>total RMSE</th>";
  for (const BudgetComponentInfo& c : BudgetComponents())
    h += fmt::format(
        "<th title=\"{} = {}\"><span style=\"color:{}\">&#9632;</span> {}<br>RMS / bias / RMSE without</th>",
        XmlEscape(c.what), c.formula, c.colour, c.name);
  h += "<th title=\"R_scene(hbao) - R_scene(cosine)\">definition<br>RMS / bias</th></tr></thead>\n<tbody>\n";
  if (b.contains("region_order") && b["region_order"].is_array())
    for (const auto& nameJ : b["region_order"]) {
      if (!nameJ.is_string() || !b["regions"].contains(nameJ.get<std::string>())) continue;
      const std::string name = nameJ.get<std::string>();
      const nlohmann::json& reg = b["regions"][name];
      h += fmt::format("<tr><td title=\"{}\">{}</td><td>{}</td>", XmlEscape(Str(reg, "description")), XmlEscape(name),
                       int64_t(Num(reg, "pixels")));
      if (Num(reg, "pixels") <= 0) {
        h += "<td colspan=\"8\" class=\"note\">no pixels in this region</td></tr>\n";
        continue;
      }
      h += fmt::format("<td>{:.4f}</td>", Num(reg["total"], "rmse"));
      for (const BudgetComponentInfo& c : BudgetComponents()) {
        const nlohmann::json cj =
            reg["components"].contains(c.key) ? reg["components"][c.key] : nlohmann::json::object();
        h += fmt::format("<td title=\"bias SE &#8804; {:.2g}\">{:.4f} / {:+.4f} / {:.4f}</td>",
                         Num(cj, "bias_se_bound"), Num(cj, "rmse"), Num(cj, "bias"), Num(cj, "rmse_without"));
      }
      if (reg.contains("definition"))
        h += fmt::format("<td>{:.4f} / {:+.4f}</td>", Num(reg["definition"], "rmse"), Num(reg["definition"], "bias"));
      else
        h += "<td>n/a</td>";
      h += "</tr>\n";
    }
  h += "</tbody>\n</table>\n";
  // Component images in a row, one scale for all.
  const nlohmann::json images = b.contains("images") ? b["images"] : nlohmann::json::object();
  const double ss = Num(b, "signed_scale");
  h += "<div class=\"grid budget-images\">\n";
  std::vector<std::pair<std::string, std::string>> shown;
  for (const BudgetComponentInfo& c : BudgetComponents())
    shown.emplace_back(c.key, std::string(c.name) + " = " + c.formula);
  shown.emplace_back("definition", "definition = R_scene(hbao) &#8722; R_scene(cosine)");
  for (const auto& [key, caption] : shown) {
    const std::string uri = PngUri((fs::path(r.dir) / Str(b, "folder")).string(), images, key.c_str());
    if (uri.empty()) continue;
    h += fmt::format("<figure><img alt=\"budget {}\" src=\"{}\"><figcaption>{}</figcaption></figure>\n", key, uri,
                     caption);
  }
  h += fmt::format(
      "</div>\n<p class=\"note\">Signed maps: blue &#8722;{:g} (this step makes the image darker), white 0, red +{:g} "
      "(lighter); grey = sky. <img class=\"bar\" style=\"width:256px;display:inline\" alt=\"signed colour bar\" "
      "src=\"data:image/png;base64,{}\"></p>\n</section>\n",
      ss, ss, Base64(ColourBarPng(true, 256, 8)));
  return h;
}

// aoval run with several methods: one row each, side by side on the same G-buffer.
std::string MethodsSection(const LoadedResults& r) {
  const nlohmann::json& ms = r.run["methods"];
  std::string h =
      "<section id=\"methods\">\n<h2>Methods side by side (same G-buffer, same truths)</h2>\n<table "
      "class=\"summary\">\n<thead><tr><th>method</th><th>approximates</th><th>sampling</th><th>total ms</th><th>AO "
      "ms</th><th>ns / sample</th><th>RMSE vs hbao truth</th><th>RMSE vs cosine truth</th><th>largest budget "
      "term (RMS)</th></tr></thead>\n<tbody>\n";
  const nlohmann::json comps = r.run.contains("comparisons") ? r.run["comparisons"] : nlohmann::json::object();
  for (const auto& keyJ : r.run["method_order"]) {
    if (!keyJ.is_string() || !ms.contains(keyJ.get<std::string>())) continue;
    const std::string key = keyJ.get<std::string>();
    const nlohmann::json& m = ms[key];
    const nlohmann::json st = m.contains("settings") ? m["settings"] : nlohmann::json::object();
    const std::string sampling = st.contains("samples")
                                     ? fmt::format("{} samples", int(Num(st, "samples")))
                                     : fmt::format("{}&#215;{}{}", int(Num(st, "directions")), int(Num(st, "steps")),
                                                   key == "hbao" ? "" : " slices");
    auto rmse = [&](const char* def) {
      const std::string label = key + "-vs-reference_" + def;
      return comps.contains(label) ? fmt::format("{:.4f}", Num(comps[label], "rmse")) : std::string("&#8212;");
    };
    std::string largest = "&#8212;";
    for (const nlohmann::json& b : r.budgets) {
      if (Str(b, "method") != key || !b.contains("regions") || !b["regions"].contains("all")) continue;
      const nlohmann::json& all = b["regions"]["all"];
      double best = -1.0;
      for (const BudgetComponentInfo& c : BudgetComponents())
        if (all.contains("components") && all["components"].contains(c.key) &&
            Num(all["components"][c.key], "rmse") > best) {
          best = Num(all["components"][c.key], "rmse");
          largest = fmt::format("{} {:.4f}", c.name, best);
        }
    }
    const nlohmann::json t = m.contains("timings") ? m["timings"] : nlohmann::json::object();
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{}</td><td>{}</"
        "td><td>{}</td></tr>\n",
        XmlEscape(MethodLabel(key)), XmlEscape(Str(m, "matched_definition")), sampling,
        t.contains("total") ? Num(t["total"], "median_ms") : 0.0, t.contains("ao") ? Num(t["ao"], "median_ms") : 0.0,
        Num(m, "ns_per_sample"), rmse("hbao"), rmse("cosine"), XmlEscape(largest));
  }
  h += "</tbody>\n</table>\n<p class=\"note\">\"approximates\": the reference definition the method is an estimate "
       "of, against which its budget is computed (SAO, an estimator rather than an integral of either, is budgeted "
       "against hbao and shown against both). Times are medians of warm runs on this machine.</p>\n</section>\n";
  return h;
}

// The time-versus-error chart of sweep.json (a sweep's, or aoval run's ladder and reference rounds).
std::string SweepSection(const LoadedResults& r) {
  std::string h = "<section id=\"sweep\">\n<h2>Time versus error</h2>\n";
  const std::string svg = LogLogPlotSvg(SweepPlot(r.sweep));
  h += svg.empty() ? "<p class=\"note\">The sweep has no drawable points (time and error must be &gt; 0).</p>\n" : svg;
  if (Str(r.sweep, "metric") == "noise_aware_rmse")
    h += fmt::format(
        "<p class=\"note\">Log-log, error to the {} truth: each method's noise-aware RMSE against the reference (the "
        "reference's own noise taken out), one point per direction (GTAO: slice, SAO: sample) count at the run's "
        "steps; the reference's rounds with their RMS standard error, which for an unbiased estimator is its RMS error "
        "to the truth (time includes its BVH and primary rays).</p>\n",
        XmlEscape(Str(r.sweep, "definition").empty() ? std::string("hbao") : Str(r.sweep, "definition")));
  else
    h +=
        "<p class=\"note\">Log-log. Each method (HBAO, GTAO, its bitmask, SAO): one line per step count (and "
        "thickness, resolution, blur), one point per direction (slice, sample) count. Reference: its samples-per-pixel "
        "ladder; the dashed horizontal line is the converged reference's own "
        "noise (RMS standard error), below which no error can be resolved.</p>\n";
  if (r.sweep.contains("equal_time") && r.sweep["equal_time"].is_array() && !r.sweep["equal_time"].empty()) {
    h += "<p><b>Equal time</b></p>\n<ul class=\"equal-time\">\n";
    for (const auto& e : r.sweep["equal_time"])
      if (e.is_object() && e.contains("text") && e["text"].is_string())
        h += "<li>" + XmlEscape(e["text"].get<std::string>()) + "</li>\n";
    h += "</ul>\n<p><b>Equal error</b> (the Pareto front)</p>\n";
  }
  if (r.sweep.contains("equal_error") && r.sweep["equal_error"].is_array()) {
    h += "<ul>\n";
    for (const auto& e : r.sweep["equal_error"])
      if (e.is_object() && e.contains("text") && e["text"].is_string())
        h += "<li>" + XmlEscape(e["text"].get<std::string>()) + "</li>\n";
    h += "</ul>\n";
  }
  return h + "</section>\n";
}

}  // namespace

std::string HtmlReport(const LoadedResults& r) {
  std::string scene = Str(r.run, "scene");
  if (scene.empty() && !r.comparisons.empty()) scene = Str(r.comparisons.front().metrics, "scene");
  if (scene.empty()) scene = Str(r.sweep, "scene");
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += fmt::format("<title>aoval report{}</title>\n", scene.empty() ? "" : ": " + XmlEscape(scene));
  h += fmt::format("<style>\n{}\n</style>\n</head>\n<body>\n", kCss);
  h += fmt::format("<h1>aoval report{}</h1>\n", scene.empty() ? "" : ": " + XmlEscape(scene));
  std::string version = Str(r.run, "version");
  if (version.empty() && !r.comparisons.empty()) version = Str(r.comparisons.front().metrics, "version");
  h += fmt::format(
      "<p class=\"note\">aoval {} &#183; all metrics on accessibility A in [0,1] (1 = open), "
      "error e = test &#8722; reference, sky excluded. Definitions: docs/report.md.</p>\n",
      XmlEscape(version));
  if (!r.credits.empty()) {
    h += "<p class=\"credits\">Models: ";
    for (std::size_t i = 0; i < r.credits.size(); ++i) h += (i ? "; " : "") + XmlEscape(r.credits[i]);
    h += "</p>\n";
  }

  // What users come for first: why the method is wrong, and what accuracy costs in time.
  if (r.run.is_object() && r.run.contains("methods") && r.run["methods"].is_object() && r.run["methods"].size() > 1 &&
      r.run.contains("method_order"))
    h += MethodsSection(r);
  for (std::size_t i = 0; i < r.budgets.size(); ++i) h += BudgetSection(r, r.budgets[i], i == 0);
  if (r.sweep.is_object()) h += SweepSection(r);

  // At a glance: one row per comparison.
  if (!r.comparisons.empty()) {
    h += "<h2>Summary</h2>\n<table "
         "class=\"summary\">\n<thead><tr><th>comparison</th><th>pixels</th><th>MAE</th><th>RMSE</th>"
         "<th>bias</th><th>p99 |e|</th><th>PSNR dB</th><th>SSIM</th><th>gate</th></tr></thead>\n<tbody>\n";
    for (const LoadedComparison& c : r.comparisons) {
      const nlohmann::json& regions = c.metrics["regions"];
      const nlohmann::json s = regions.contains("all") ? regions["all"] : nlohmann::json::object();
      const CheckResult* cr = FindCheck(r, c);
      h += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></"
          "tr>\n",
          XmlEscape(Title(c)), int64_t(Num(s, "pixels")), Fmt(s, "mae"), Fmt(s, "rmse"), Fmt(s, "bias", "{:+.5f}"),
          Fmt(s, "p99_abs"), PsnrText(s), Fmt(s, "ssim", "{:.4f}"),
          cr ? (cr->Passed() ? "<span class=\"pass\">pass</span>" : "<span class=\"fail\">FAIL</span>") : "&#8212;");
    }
    h += "</tbody>\n</table>\n";
  }

  int index = 0;
  for (const LoadedComparison& c : r.comparisons) {
    const std::string id = fmt::format("c{}", index++);
    const nlohmann::json images = c.metrics.contains("images") ? c.metrics["images"] : nlohmann::json::object();
    const nlohmann::json maps = c.metrics.contains("error_maps") ? c.metrics["error_maps"] : nlohmann::json::object();
    const std::string testName = Str(c.metrics, "test_name").empty() ? "test" : Str(c.metrics, "test_name");
    const std::string refName =
        Str(c.metrics, "reference_name").empty() ? "reference" : Str(c.metrics, "reference_name");
    h += fmt::format("<section id=\"{}\">\n<h2>{}</h2>\n", id, XmlEscape(Title(c)));
    struct Img {
      const char* key;
      std::string caption;
    };
    const double ss = Num(maps, "signed_scale"), as = Num(maps, "abs_scale");
    const std::vector<Img> imgs = {
        {"test", testName},
        {"reference", refName},
        {"error_signed",
         fmt::format("signed error {} &#8722; {}: blue &#8722;{:g} (too occluded), white 0, red +{:g} (too open); "
                     "grey = sky",
                     XmlEscape(testName), XmlEscape(refName), ss, ss)},
        {"error_abs", fmt::format("absolute error on magma: black 0 &#8230; yellow &#8805; {:g}; grey = sky", as)}};
    std::string grid = "<div class=\"grid\">\n";
    std::vector<std::pair<std::string, std::string>> present;  // (element id, caption)
    for (const Img& im : imgs) {
      const std::string uri = PngUri(c.folder, images, im.key);
      if (uri.empty()) continue;
      const std::string eid = id + "-" + im.key;
      grid += fmt::format("<figure><img id=\"{}\" alt=\"{}\" src=\"{}\">", eid, im.key, uri);
      if (std::string(im.key) == "error_signed")
        grid += fmt::format("<img class=\"bar\" alt=\"signed colour bar\" src=\"data:image/png;base64,{}\">",
                            Base64(ColourBarPng(true, 256, 8)));
      if (std::string(im.key) == "error_abs")
        grid += fmt::format("<img class=\"bar\" alt=\"absolute colour bar\" src=\"data:image/png;base64,{}\">",
                            Base64(ColourBarPng(false, 256, 8)));
      grid += fmt::format(
          "<figcaption>{}</figcaption></figure>\n",
          std::string(im.key) == "test" || std::string(im.key) == "reference" ? XmlEscape(im.caption) : im.caption);
      present.emplace_back(eid, im.key);
    }
    grid += "</div>\n";
    if (present.size() >= 2) {
      auto options = [&](std::size_t selected) {
        std::string o;
        for (std::size_t i = 0; i < present.size(); ++i)
          o += fmt::format("<option value=\"{}\"{}>{}</option>", present[i].first, i == selected ? " selected" : "",
                           present[i].second);
        return o;
      };
      // The viewer's images get their src from the grid's by script: each PNG is embedded once.
      h += fmt::format(
          "<div class=\"viewer\"><div class=\"stack\"><img class=\"bottom\" alt=\"right\">"
          "<img class=\"top\" alt=\"left\"></div>\n"
          "<input type=\"range\" min=\"0\" max=\"100\" value=\"50\" aria-label=\"slider\">\n"
          "<label>left <select class=\"left\">{}</select></label> "
          "<label>right <select class=\"right\">{}</select></label></div>\n",
          options(0), options(1));
    }
    h += grid;
    h += RegionTable(c.metrics);
    if (const CheckResult* cr = FindCheck(r, c)) h += CheckTable(*cr);
    h += "</section>\n";
  }

  h += fmt::format("<script>\n{}\n</script>\n</body>\n</html>\n", kScript);
  return h;
}

std::string MarkdownSummary(const LoadedResults& r) {
  std::string scene = Str(r.run, "scene");
  if (scene.empty() && !r.comparisons.empty()) scene = Str(r.comparisons.front().metrics, "scene");
  std::string md = fmt::format("## aoval{}\n\n", scene.empty() ? "" : ": " + scene);
  if (!r.checks.empty()) {
    int reg = 0, total = 0;
    for (const CheckResult& c : r.checks) reg += c.Regressions(), total += int(c.checks.size());
    md += reg == 0
              ? fmt::format("**Regression gate: PASS** ({} metrics within tolerance of {})\n\n", total, r.baselinePath)
              : fmt::format("**Regression gate: FAIL** ({} of {} metrics over tolerance of {})\n\n", reg, total,
                            r.baselinePath);
    for (const CheckResult& c : r.checks)
      for (const MetricCheck& m : c.checks)
        if (m.regression) md += "- " + m.Describe() + "\n";
    if (reg) md += "\n";
  }
  for (const nlohmann::json& b : r.budgets)
    md += fmt::format(
              "### Error budget{} (RMS of each component, and the total's RMSE without it)\n\n",
              r.budgets.size() > 1 ? " of " + MethodKeyLabel(Str(b, "method")) + " vs " + Str(b, "definition") : "") +
          BudgetMarkdown(b) + "\n";
  if (r.sweep.is_object() && r.sweep.contains("equal_time") && r.sweep["equal_time"].is_array() &&
      !r.sweep["equal_time"].empty()) {
    md += "### Equal time\n\n";
    for (const auto& e : r.sweep["equal_time"])
      if (e.is_object() && e.contains("text") && e["text"].is_string())
        md += "- " + e["text"].get<std::string>() + "\n";
    md += "\n";
  }
  for (const LoadedComparison& c : r.comparisons) {
    md += fmt::format(
        "### {}\n\n| region | pixels | MAE | RMSE | bias | p99 abs | PSNR dB | SSIM "
        "|\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
        Title(c));
    const nlohmann::json& regions = c.metrics["regions"];
    for (const std::string& name : RegionOrder(c.metrics)) {
      if (!regions.contains(name)) continue;
      const nlohmann::json& s = regions[name];
      if (s.contains("available") && s["available"] == false) {
        md += fmt::format("| {} | n/a (needs a G-buffer) | | | | | | |\n", name);
        continue;
      }
      if (Num(s, "pixels") <= 0) {
        md += fmt::format("| {} | 0 | | | | | | |\n", name);
        continue;
      }
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", name, int64_t(Num(s, "pixels")), Fmt(s, "mae"),
                        Fmt(s, "rmse"), Fmt(s, "bias", "{:+.5f}"), Fmt(s, "p99_abs"), PsnrText(s),
                        Fmt(s, "ssim", "{:.4f}"));
    }
    md += "\n";
  }
  if (!r.credits.empty()) {
    md += "Models: ";
    for (std::size_t i = 0; i < r.credits.size(); ++i) md += (i ? "; " : "") + r.credits[i];
    md += "\n";
  }
  return md;
}

LoadedResults WriteReport(const std::string& dir, const ReportOptions& o) {
  if (o.htmlPath.empty()) throw Error("report: an HTML output path is required");
  if (!o.junitPath.empty() && o.baselinePath.empty()) throw Error("report: --junit needs --baseline (the thresholds)");
  LoadedResults r = LoadResults(dir);
  if (!o.baselinePath.empty()) ApplyBaseline(r, o.baselinePath);
  WriteTextFile(o.htmlPath, HtmlReport(r));
  if (!o.markdownPath.empty()) WriteTextFile(o.markdownPath, MarkdownSummary(r));
  if (!o.junitPath.empty()) WriteTextFile(o.junitPath, JUnitXml(r.checks));
  return r;
}

}  // namespace ao::report
