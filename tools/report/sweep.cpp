// Sweep bookkeeping: config, grid, shards, Pareto front, equal-error comparisons, merge, CSV.
#include "ao/report/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <type_traits>

#include "ao/core/error.h"
#include "ao/core/run_record.h"

namespace ao::report {
namespace {

void OnlyKeys(const nlohmann::json& obj, const std::set<std::string>& allowed, const std::string& path,
              const std::string& where) {
  if (!obj.is_object())
    throw Error(fmt::format("{}: {} must be an object", path, where.empty() ? "the config" : where));
  for (const auto& [k, v] : obj.items())
    if (!allowed.count(k)) throw Error(fmt::format("{}: {}{}: unknown key", path, where.empty() ? "" : where + ".", k));
}

// True when `e` holds a T exactly: integer lists take only JSON integers in T's range (2.5 is not
// truncated to 2, true is not 1), number lists any number, booleans and strings only their own.
template <class T>
bool Holds(const nlohmann::json& e) {
  if constexpr (std::is_same_v<T, bool>) {
    return e.is_boolean();
  } else if constexpr (std::is_same_v<T, std::string>) {
    return e.is_string();
  } else if constexpr (std::is_integral_v<T>) {
    if (e.is_number_unsigned()) return e.get<std::uint64_t>() <= std::uint64_t(std::numeric_limits<T>::max());
    if (e.is_number_integer())
      return e.get<std::int64_t>() >= std::int64_t(std::numeric_limits<T>::min()) &&
             e.get<std::int64_t>() <= std::int64_t(std::numeric_limits<T>::max());
    return false;
  } else {
    return e.is_number();
  }
}

template <class T>
constexpr const char* KindName() {
  if constexpr (std::is_same_v<T, bool>)
    return "true or false";
  else if constexpr (std::is_same_v<T, std::string>)
    return "a string";
  else if constexpr (std::is_integral_v<T>)
    return "an integer";
  else
    return "a number";
}

// obj[key] as a non-empty array of T, else `fallback` when absent. Errors name the config file
// and the key.
template <class T>
std::vector<T> List(const nlohmann::json& obj, const char* key, const std::string& path, const std::string& where,
                    std::vector<T> fallback) {
  if (!obj.contains(key)) return fallback;
  const nlohmann::json& v = obj[key];
  const std::string name = where.empty() ? std::string(key) : where + "." + key;
  if (!v.is_array() || v.empty()) throw Error(fmt::format("{}: {}: must be a non-empty array", path, name));
  std::vector<T> out;
  for (const auto& e : v) {
    if (!Holds<T>(e))
      throw Error(
          fmt::format("{}: {}: element {} has the wrong type (must be {})", path, name, e.dump(), KindName<T>()));
    out.push_back(e.get<T>());
  }
  return out;
}

double Num(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
}

// Single-quotes `s` for a POSIX shell unless it is made of characters no shell treats specially.
std::string ShellQuote(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                       "0123456789_-+=/.,:@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// The last run of decimal digits in the final component of `path`: {position, length}, or
// {npos, 0}.
std::pair<std::size_t, std::size_t> LastNumber(const std::string& path) {
  const std::size_t nameStart = path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1;
  const std::size_t end = path.find_last_of("0123456789");
  if (end == std::string::npos || end < nameStart) return {std::string::npos, 0};
  std::size_t begin = end;
  while (begin > nameStart && std::isdigit(static_cast<unsigned char>(path[begin - 1]))) --begin;
  return {begin, end + 1 - begin};
}

std::string Str(const nlohmann::json& j, const char* k) {
  return j.is_object() && j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string();
}

}  // namespace

std::uint64_t Fnv1a64(const void* data, std::size_t size, std::uint64_t hash) {
  constexpr std::uint64_t kPrime = 1099511628211ull;  // the 64-bit FNV prime
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * kPrime;
  return hash;
}

std::string HashHex(std::uint64_t hash) { return fmt::format("{:016x}", hash); }

std::string SweepConfigHash(const nlohmann::json& configSource, const std::string& version,
                            const std::string& sceneHash) {
  // nlohmann::json objects are key-sorted, so dump() is canonical for equal configs.
  const std::string text = "aoval " + version + "\nconfig " + configSource.dump() + "\nscene " + sceneHash;
  return HashHex(Fnv1a64(text.data(), text.size()));
}

std::string RerunCommand(const nlohmann::json& info, int k, const std::string& outDir) {
  const int n = info.value("count", 1), own = info.value("index", -1);
  std::string out = outDir;
  if (out.empty()) {
    out = Str(info, "out");
    const auto [pos, len] = LastNumber(out);
    if (pos != std::string::npos && out.substr(pos, len) == std::to_string(own))
      out.replace(pos, len, std::to_string(k));
    else
      out = fmt::format("<folder for shard {}>", k);
  }
  const std::string exe = Str(info, "executable").empty() ? "aoval" : Str(info, "executable");
  const int threads = info.value("threads", 0);
  std::string cmd = ShellQuote(exe);
  if (threads > 0) cmd += fmt::format(" --threads {}", threads);
  const std::string config = Str(info, "config_path").empty() ? "CONFIG" : Str(info, "config_path");
  cmd += fmt::format(" sweep {} --shard {}/{} --out {}", ShellQuote(config), k, n,
                     out.front() == '<' ? out : ShellQuote(out));
  return cmd;
}

std::string MethodLabel(const std::string& method) {
  if (method == "gtao") return "GTAO";
  if (method == "gtao-bitmask") return "GTAO bitmask";
  if (method == "sao") return "SAO";
  return "HBAO";
}

std::string SweepPointName(const nlohmann::json& p) {
  const std::string method = p.value("method", std::string("hbao"));
  const std::string tail =
      fmt::format("{}{}", p.value("resolution", std::string("full")), p.value("blur", false) ? " blur" : "");
  if (method == "sao") return fmt::format("SAO {} samples {}", int(Num(p, "samples")), tail);
  std::string thick;
  if (method == "gtao-bitmask" && p.contains("thickness"))
    thick = p["thickness"].is_number() && Num(p, "thickness") > 0 ? fmt::format(" thickness {:g}", Num(p, "thickness"))
            : p["thickness"].is_string()                          ? " thickness inf"
                                                                  : "";
  if (method != "hbao")  // GTAO's directions are slices, each searched both ways
    return fmt::format("{} {} slices x {}s{} {}", MethodLabel(method), int(Num(p, "directions")), int(Num(p, "steps")),
                       thick, tail);
  return fmt::format("{} {}d x {}s{} {}", MethodLabel(method), int(Num(p, "directions")), int(Num(p, "steps")), thick,
                     tail);
}

// The metric as the sentences name it.
std::string MetricWords(const std::string& metric) {
  return metric == "noise_aware_rmse" ? "RMSE to the truth" : metric;
}

SweepConfig ParseSweepConfig(const nlohmann::json& j, const std::string& path) {
  OnlyKeys(j, {"scene", "resolution", "definition", "metric", "hbao", "reference", "timing", "description"}, path, "");
  SweepConfig c;
  c.source = j;
  if (!j.contains("scene") || !j["scene"].is_string()) throw Error(fmt::format("{}: scene: missing string", path));
  c.scene = j["scene"].get<std::string>();
  if (c.scene.rfind("builtin:", 0) != 0 && std::filesystem::path(c.scene).is_relative())
    c.scene = (std::filesystem::path(path).parent_path() / c.scene).lexically_normal().string();
  c.resolution = List<int>(j, "resolution", path, "", {});
  if (!c.resolution.empty() && (c.resolution.size() != 2 || c.resolution[0] < 1 || c.resolution[1] < 1))
    throw Error(fmt::format("{}: resolution: must be [width, height] >= 1", path));
  if (j.contains("definition")) c.definition = j["definition"].is_string() ? j["definition"].get<std::string>() : "";
  if (c.definition != "hbao" && c.definition != "cosine")
    throw Error(fmt::format("{}: definition: must be \"hbao\" or \"cosine\"", path));
  if (j.contains("metric")) c.metric = j["metric"].is_string() ? j["metric"].get<std::string>() : "";
  if (c.metric != "rmse" && c.metric != "mae" && c.metric != "p99_abs" && c.metric != "noise_aware_mse")
    throw Error(fmt::format("{}: metric: must be rmse, mae, p99_abs or noise_aware_mse", path));
  const nlohmann::json h = j.contains("hbao") ? j["hbao"] : nlohmann::json::object();
  OnlyKeys(h, {"directions", "steps", "resolution", "blur", "radius", "angle_bias_deg", "method", "thickness"}, path,
           "hbao");
  c.methods = List<std::string>(h, "method", path, "hbao", c.methods);
  c.thickness = List<double>(h, "thickness", path, "hbao", {});
  for (std::size_t i = 0; i < c.methods.size(); ++i) {
    const std::string& v = c.methods[i];
    if (v != "hbao" && v != "gtao" && v != "gtao-bitmask" && v != "sao")
      throw Error(fmt::format("{}: hbao.method: \"{}\" is not hbao, gtao, gtao-bitmask or sao", path, v));
    if (std::find(c.methods.begin(), c.methods.begin() + std::ptrdiff_t(i), v) != c.methods.begin() + std::ptrdiff_t(i))
      throw Error(fmt::format("{}: hbao.method: \"{}\" is listed twice", path, v));
  }
  for (double v : c.thickness)
    if (!(v > 0)) throw Error(fmt::format("{}: hbao.thickness: {} is not > 0", path, v));
  if (!c.thickness.empty() && std::find(c.methods.begin(), c.methods.end(), "gtao-bitmask") == c.methods.end())
    throw Error(
        fmt::format("{}: hbao.thickness: only method gtao-bitmask has a thickness; add it to hbao.method", path));
  c.directions = List<int>(h, "directions", path, "hbao", c.directions);
  c.steps = List<int>(h, "steps", path, "hbao", c.steps);
  c.hbaoResolution = List<std::string>(h, "resolution", path, "hbao", c.hbaoResolution);
  c.blur = List<bool>(h, "blur", path, "hbao", c.blur);
  c.radius = List<double>(h, "radius", path, "hbao", {});
  c.angleBiasDeg = List<double>(h, "angle_bias_deg", path, "hbao", c.angleBiasDeg);
  for (int v : c.directions)
    if (v < 1 || v > 256) throw Error(fmt::format("{}: hbao.directions: {} is outside [1, 256]", path, v));
  for (int v : c.steps)
    if (v < 1 || v > 1024) throw Error(fmt::format("{}: hbao.steps: {} is outside [1, 1024]", path, v));
  for (const std::string& v : c.hbaoResolution)
    if (v != "full" && v != "half")
      throw Error(fmt::format("{}: hbao.resolution: \"{}\" is not full or half", path, v));
  for (double v : c.radius)
    if (!(v > 0) || !std::isfinite(v))
      throw Error(fmt::format("{}: hbao.radius: {} is not a finite value > 0", path, v));
  for (double v : c.angleBiasDeg)
    if (!(v >= 0 && v < 90)) throw Error(fmt::format("{}: hbao.angle_bias_deg: {} is outside [0, 90)", path, v));
  if (std::any_of(c.methods.begin(), c.methods.end(), [](const std::string& v) { return v != "hbao"; }) &&
      std::find(c.angleBiasDeg.begin(), c.angleBiasDeg.end(), 0.0) == c.angleBiasDeg.end())
    throw Error(
        fmt::format("{}: hbao.angle_bias_deg: only HBAO has an angle bias and the other methods run at its 0 "
                    "entry; add 0 to the list",
                    path));
  const nlohmann::json r = j.contains("reference") ? j["reference"] : nlohmann::json::object();
  OnlyKeys(r, {"spp", "converged_spp", "seed"}, path, "reference");
  c.spp = List<std::int64_t>(r, "spp", path, "reference", c.spp);
  // The reference's own limit (ReferenceSettings::Validate): checked here so the message names the config.
  constexpr std::int64_t kMaxSpp = (std::int64_t(1) << 31) - 1;
  for (std::int64_t v : c.spp) {
    if (v < 8) throw Error(fmt::format("{}: reference.spp: {} is below 8 (the reference's replicate count)", path, v));
    if (v > kMaxSpp)
      throw Error(fmt::format("{}: reference.spp: {} is above 2^31 - 1 (the reference's limit)", path, v));
  }
  if (r.contains("converged_spp")) {
    if (!r["converged_spp"].is_number_integer() || r["converged_spp"].get<std::int64_t>() < 8 ||
        r["converged_spp"].get<std::int64_t>() > kMaxSpp)
      throw Error(fmt::format("{}: reference.converged_spp: {} is not an integer in [8, 2^31 - 1]", path,
                              r["converged_spp"].dump()));
    c.convergedSpp = r["converged_spp"].get<std::int64_t>();
  }
  if (r.contains("seed")) {
    if (!r["seed"].is_number_unsigned()) throw Error(fmt::format("{}: reference.seed: must be an integer >= 0", path));
    c.seed = r["seed"].get<std::uint64_t>();
  }
  const nlohmann::json t = j.contains("timing") ? j["timing"] : nlohmann::json::object();
  OnlyKeys(t, {"warmup", "repeats", "reference_repeats"}, path, "timing");
  auto intIn = [&](const char* key, int& out, int lo, int hi) {
    if (!t.contains(key)) return;
    // Compared as int64: get<int> would wrap 4294967297 to 1.
    if (!t[key].is_number_integer() || t[key].get<std::int64_t>() < lo || t[key].get<std::int64_t>() > hi)
      throw Error(fmt::format("{}: timing.{}: must be an integer in [{}, {}]", path, key, lo, hi));
    out = int(t[key].get<std::int64_t>());
  };
  intIn("warmup", c.warmup, 0, 100);
  intIn("repeats", c.repeats, 1, 1000);
  intIn("reference_repeats", c.referenceRepeats, 1, 100);
  return c;
}

std::string NoiseFloorKey(double radiusWorld, double angleBiasDeg) {
  return fmt::format("radius {:g}, bias {:g} deg", radiusWorld, angleBiasDeg);
}

std::vector<SweepPoint> EnumerateGrid(const SweepConfig& c) {
  std::vector<SweepPoint> pts;
  const std::vector<double> radii = c.radius.empty() ? std::vector<double>{0.0} : c.radius;
  for (double r : radii)
    for (double b : c.angleBiasDeg)
      for (const std::string& method : c.methods) {
        if (method != "hbao" && b != 0.0) continue;  // only HBAO has an angle bias
        const std::vector<double> thick =
            method == "gtao-bitmask" && !c.thickness.empty() ? c.thickness : std::vector<double>{0.0};
        for (double t : thick)
          for (const std::string& res : c.hbaoResolution)
            for (bool blur : c.blur) {
              std::set<int> saoSamples;  // SAO: each product directions x steps once
              for (int s : c.steps)
                for (int d : c.directions) {
                  SweepPoint p;
                  p.kind = "hbao";
                  p.method = method;
                  p.radius = r, p.angleBiasDeg = b, p.resolution = res, p.blur = blur, p.steps = s, p.directions = d;
                  p.thickness = t;
                  if (method == "sao") {
                    p.samples = std::min(1024, d * s);
                    if (!saoSamples.insert(p.samples).second) continue;
                  }
                  p.index = int(pts.size());
                  pts.push_back(p);
                }
            }
      }
  for (double r : radii)
    for (double b : c.angleBiasDeg)
      for (std::int64_t spp : c.spp) {
        SweepPoint p;
        p.index = int(pts.size());
        p.kind = "reference";
        p.radius = r, p.angleBiasDeg = b, p.spp = spp;
        pts.push_back(p);
      }
  return pts;
}

std::pair<int, int> ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  int k = -1, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    k = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("junk");
    n = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw Error(fmt::format("--shard {}: expected k/N, e.g. 0/4", text));
  }
  if (n < 1 || k < 0 || k >= n) throw Error(fmt::format("--shard {}: needs 0 <= k < N", text));
  return {k, n};
}

nlohmann::json PointJson(const SweepPoint& p) {
  nlohmann::json j = {{"index", p.index}, {"kind", p.kind}, {"radius", p.radius}, {"angle_bias_deg", p.angleBiasDeg}};
  if (p.kind == "hbao") {
    j["method"] = p.method;
    if (p.method == "sao") {
      j["samples"] = p.samples;
    } else {
      j["directions"] = p.directions;
      j["steps"] = p.steps;
    }
    if (p.method == "gtao-bitmask") {
      if (std::isfinite(p.thickness))
        j["thickness"] = p.thickness;
      else
        j["thickness"] = "inf";
    }
    j["resolution"] = p.resolution;
    j["blur"] = p.blur;
  } else {
    j["spp"] = p.spp;
  }
  return j;
}

std::pair<double, double> MedianAndSpread(std::vector<double> t) {
  if (t.empty()) return {0.0, 0.0};
  std::sort(t.begin(), t.end());
  const std::size_t n = t.size();
  const double median = n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
  return {median, 0.5 * (t.back() - t.front())};
}

nlohmann::json AssembleSweep(const SweepConfig& c, const std::vector<nlohmann::json>& recordsIn,
                             const nlohmann::json& noiseFloors, std::pair<int, int> shard, int gridSize,
                             const SweepOrigin& origin) {
  std::vector<nlohmann::json> records = recordsIn;
  std::sort(records.begin(), records.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
    return a["index"].get<int>() < b["index"].get<int>();
  });
  nlohmann::json hbao = nlohmann::json::array(), ref = nlohmann::json::array();
  for (const nlohmann::json& r : records) (r["kind"] == "hbao" ? hbao : ref).push_back(r);
  const std::string& m = c.metric;

  // Pareto front of the HBAO points (per radius/bias combination): no other point of the same
  // combination is at most as slow and at most as wrong, and strictly better in one.
  nlohmann::json pareto = nlohmann::json::array();
  std::vector<const nlohmann::json*> front;
  // The truth a point is measured against: the reference of its radius, and of its angle bias
  // under the hbao definition (the cosine truth has no bias, so every method shares it).
  auto sameTruth = [&](const nlohmann::json& a, const nlohmann::json& b) {
    return Num(a, "radius") == Num(b, "radius") &&
           (c.definition != "hbao" || Num(a, "angle_bias_deg") == Num(b, "angle_bias_deg"));
  };
  for (const nlohmann::json& a : hbao) {
    bool dominated = false;
    for (const nlohmann::json& b : hbao) {
      if (&a == &b || !sameTruth(a, b)) continue;
      const double ta = Num(a, "time_ms"), tb = Num(b, "time_ms"), ea = Num(a, m.c_str()), eb = Num(b, m.c_str());
      if (tb <= ta && eb <= ea && (tb < ta || eb < ea)) dominated = true;
    }
    if (!dominated) front.push_back(&a);
  }
  std::stable_sort(front.begin(), front.end(), [](const nlohmann::json* a, const nlohmann::json* b) {
    return Num(*a, "time_ms") < Num(*b, "time_ms");
  });
  for (const nlohmann::json* p : front) pareto.push_back((*p)["index"]);

  // Equal error: the reference time for the same error, interpolating log(time) linearly in
  // log(error) between the ladder's neighbouring points (the ladder sorted by spp).
  nlohmann::json equal = nlohmann::json::array();
  for (const nlohmann::json* p : front) {
    std::vector<const nlohmann::json*> ladder;
    for (const nlohmann::json& r : ref)
      if (sameTruth(r, *p)) ladder.push_back(&r);
    std::stable_sort(ladder.begin(), ladder.end(),
                     [](const nlohmann::json* a, const nlohmann::json* b) { return Num(*a, "spp") < Num(*b, "spp"); });
    const double e = Num(*p, m.c_str()), t = Num(*p, "time_ms");
    const std::string who = SweepPointName(*p);
    nlohmann::json entry = {{"hbao_index", (*p)["index"]}, {"error", e}, {"hbao_time_ms", t}};
    std::string text;
    if (ladder.empty() || !(e > 0)) continue;
    if (e >= Num(*ladder.front(), m.c_str())) {
      entry["reference_time_ms_at_most"] = Num(*ladder.front(), "time_ms");
      text = fmt::format(
          "{} reaches {} {:.4g} in {:.3g} ms; the ray tracer's cheapest ladder point ({} spp, {:.3g} ms) is "
          "already at least as accurate",
          who, m, e, t, int64_t(Num(*ladder.front(), "spp")), Num(*ladder.front(), "time_ms"));
    } else if (e < Num(*ladder.back(), m.c_str())) {
      entry["reference_time_ms_at_least"] = Num(*ladder.back(), "time_ms");
      text = fmt::format(
          "{} reaches {} {:.4g} in {:.3g} ms; the ray tracer needs more than {:.3g} ms ({} spp, the ladder's end)", who,
          m, e, t, Num(*ladder.back(), "time_ms"), int64_t(Num(*ladder.back(), "spp")));
    } else {
      for (std::size_t i = 0; i + 1 < ladder.size(); ++i) {
        const double e0 = Num(*ladder[i], m.c_str()), e1 = Num(*ladder[i + 1], m.c_str());
        const double t0 = Num(*ladder[i], "time_ms"), t1 = Num(*ladder[i + 1], "time_ms");
        if (!(e <= e0 && e >= e1) || !(e0 > 0 && e1 > 0 && t0 > 0 && t1 > 0)) continue;
        const double f = e0 == e1 ? 0.0 : (std::log(e) - std::log(e0)) / (std::log(e1) - std::log(e0));
        const double tr = std::exp(std::log(t0) + f * (std::log(t1) - std::log(t0)));
        entry["reference_time_ms"] = tr;
        text =
            fmt::format("{} reaches {} {:.4g} in {:.3g} ms; the ray tracer needs {:.3g} ms for the same {} ({:.0f}x)",
                        who, m, e, t, tr, m, t > 0 ? tr / t : 0.0);
        break;
      }
    }
    if (text.empty()) continue;
    entry["text"] = text;
    equal.push_back(entry);
  }

  // Equal time, when several methods ran: at a few time budgets, each method's lowest error among
  // its points within the budget, and the ray tracer's time for the best of them.
  nlohmann::json equalTime = nlohmann::json::array();
  std::vector<std::string> methodsSeen;
  for (const nlohmann::json& p : hbao) {
    const std::string mth = p.value("method", std::string("hbao"));
    if (std::find(methodsSeen.begin(), methodsSeen.end(), mth) == methodsSeen.end()) methodsSeen.push_back(mth);
  }
  if (methodsSeen.size() > 1 && !hbao.empty()) {
    const nlohmann::json& anchor = hbao.front();  // the first truth's group
    double slowestFirst = 0.0, slowest = 0.0;     // the time by which every method has a point
    for (const std::string& mth : methodsSeen) {
      double fastest = INFINITY;
      for (const nlohmann::json& p : hbao)
        if (sameTruth(p, anchor) && p.value("method", std::string("hbao")) == mth)
          fastest = std::min(fastest, Num(p, "time_ms"));
      slowestFirst = std::max(slowestFirst, fastest);
    }
    for (const nlohmann::json& p : hbao)
      if (sameTruth(p, anchor)) slowest = std::max(slowest, Num(p, "time_ms"));
    std::vector<double> budgets;
    for (double decade = 0.1; decade < 1e6; decade *= 10)
      for (double f : {1.0, 2.0, 5.0})
        if (f * decade >= slowestFirst && f * decade <= slowest * 1.0001) budgets.push_back(f * decade);
    if (budgets.size() > 4) budgets.erase(budgets.begin() + 4, budgets.end());
    if (budgets.empty() && std::isfinite(slowestFirst) && slowestFirst > 0) budgets.push_back(slowestFirst);
    std::vector<const nlohmann::json*> ladder;
    for (const nlohmann::json& r : ref)
      if (sameTruth(r, anchor)) ladder.push_back(&r);
    std::stable_sort(ladder.begin(), ladder.end(),
                     [](const nlohmann::json* a, const nlohmann::json* b) { return Num(*a, "spp") < Num(*b, "spp"); });
    for (double budget : budgets) {
      nlohmann::json entry = {{"time_ms", budget}, {"methods", nlohmann::json::object()}};
      std::string text = fmt::format("At {:g} ms", budget);
      double best = INFINITY;
      bool firstMethod = true;
      for (const std::string& mth : methodsSeen) {
        const nlohmann::json* pick = nullptr;
        for (const nlohmann::json& p : hbao)
          if (sameTruth(p, anchor) && p.value("method", std::string("hbao")) == mth && Num(p, "time_ms") <= budget &&
              (!pick || Num(p, m.c_str()) < Num(*pick, m.c_str())))
            pick = &p;
        if (!pick) continue;
        const double e = Num(*pick, m.c_str());
        best = std::min(best, e);
        entry["methods"][mth] = {{"index", (*pick)["index"]}, {"error", e}, {"time_ms", Num(*pick, "time_ms")}};
        text += fmt::format("{} {} reaches {} {:.4f} ({})", firstMethod ? ":" : ",", MethodLabel(mth), MetricWords(m),
                            e, SweepPointName(*pick));
        firstMethod = false;
      }
      if (firstMethod) continue;
      // The ray tracer's time for the best of them, log-log interpolated along its ladder.
      if (!ladder.empty() && best > 0) {
        if (best >= Num(*ladder.front(), m.c_str())) {
          text += fmt::format("; the ray tracer's cheapest ladder point ({:.3g} ms) is already as accurate",
                              Num(*ladder.front(), "time_ms"));
          entry["reference_time_ms_at_most"] = Num(*ladder.front(), "time_ms");
        } else if (best < Num(*ladder.back(), m.c_str())) {
          text += fmt::format("; the ray tracer needs more than {:.3g} ms for the best of them",
                              Num(*ladder.back(), "time_ms"));
          entry["reference_time_ms_at_least"] = Num(*ladder.back(), "time_ms");
        } else {
          for (std::size_t i = 0; i + 1 < ladder.size(); ++i) {
            const double e0 = Num(*ladder[i], m.c_str()), e1 = Num(*ladder[i + 1], m.c_str());
            const double t0 = Num(*ladder[i], "time_ms"), t1 = Num(*ladder[i + 1], "time_ms");
            if (!(best <= e0 && best >= e1) || !(e0 > 0 && e1 > 0 && t0 > 0 && t1 > 0)) continue;
            const double f = e0 == e1 ? 0.0 : (std::log(best) - std::log(e0)) / (std::log(e1) - std::log(e0));
            const double tr = std::exp(std::log(t0) + f * (std::log(t1) - std::log(t0)));
            entry["reference_time_ms"] = tr;
            text += fmt::format("; the ray tracer needs {:.3g} ms for the best of them", tr);
            break;
          }
        }
      }
      entry["text"] = text;
      equalTime.push_back(entry);
    }
  }

  // The run-record header (tool, version, build type) is the same for every shard of one build.
  nlohmann::json out = NewRunRecord("sweep");
  out.update({{"config", c.source},
              {"scene", c.scene},
              {"definition", c.definition},
              {"metric", m},
              {"grid_size", gridSize},
              {"hbao", hbao},
              {"reference", ref},
              {"pareto_hbao", pareto},
              {"equal_error", equal},
              {"equal_time", equalTime},
              {"noise_floors", noiseFloors.is_object() ? noiseFloors : nlohmann::json::object()}});
  if (noiseFloors.is_object() && !noiseFloors.empty()) out["reference_noise_floor"] = noiseFloors.begin().value();
  if (!origin.version.empty()) out["version"] = origin.version;
  const std::string version = out["version"].get<std::string>();
  out["config_hash"] = SweepConfigHash(c.source, version, origin.sceneHash);
  out["fingerprint"] = {{"aoval", version},
                        {"config", HashHex(Fnv1a64(c.source.dump().data(), c.source.dump().size()))},
                        {"scene", origin.sceneHash}};
  if (shard.second > 1) {
    nlohmann::json info = {{"index", shard.first}, {"count", shard.second}};
    if (!origin.executable.empty()) info["executable"] = origin.executable;
    if (!origin.configPath.empty()) info["config_path"] = origin.configPath;
    if (!origin.outDir.empty()) info["out"] = origin.outDir;
    if (origin.threads > 0) info["threads"] = origin.threads;
    out["shard"] = info;
  }
  return out;
}

nlohmann::json MergeSweeps(const std::vector<nlohmann::json>& shards, const std::vector<std::string>& paths,
                           const std::vector<std::string>& absentDirs) {
  AO_CHECK(shards.size() == paths.size());
  if (shards.empty()) {
    if (absentDirs.empty()) throw Error("sweep merge: no shard given");
    throw Error(
        fmt::format("sweep merge: none of the {} folder(s) holds a sweep.json (first: {}); every shard failed "
                    "or has not run",
                    absentDirs.size(), absentDirs.front()));
  }
  const nlohmann::json& first = shards.front();
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const nlohmann::json& s = shards[i];
    if (!s.is_object() || !s.contains("config") || !s.contains("grid_size") || !s.contains("hbao") ||
        !s.contains("reference"))
      throw Error(fmt::format("{}: not a sweep.json (needs config, grid_size, hbao, reference)", paths[i]));
    // Refuse mixtures: the hash covers the aoval version, the config and the scene's content.
    if (!s.contains("config_hash") || !s["config_hash"].is_string() || !s.contains("fingerprint"))
      throw Error(fmt::format("{}: no config_hash: written by an older aoval than {}; rerun that shard with this one",
                              paths[i], NewRunRecord("sweep")["version"].get<std::string>()));
    if (s["config_hash"] == first["config_hash"]) continue;
    const nlohmann::json &fa = s["fingerprint"], &fb = first["fingerprint"];
    const std::string why = fmt::format("config hash {} differs from {}'s {}", s["config_hash"].get<std::string>(),
                                        paths[0], first["config_hash"].get<std::string>());
    if (Str(fa, "aoval") != Str(fb, "aoval"))
      throw Error(fmt::format("{}: written by aoval {}, but {} by aoval {} ({}); run every shard with one build",
                              paths[i], Str(fa, "aoval"), paths[0], Str(fb, "aoval"), why));
    if (s["config"] != first["config"]) {
      const nlohmann::json patch = nlohmann::json::diff(first["config"], s["config"]);
      throw Error(fmt::format("{}: another sweep config ({}; first difference at config{})", paths[i], why,
                              patch.empty() ? std::string() : patch[0].value("path", std::string())));
    }
    if (Str(fa, "scene") != Str(fb, "scene"))
      throw Error(
          fmt::format("{}: a different scene ({}; scene hash {} vs {}): the scene's files changed between the "
                      "runs; rerun every shard",
                      paths[i], why, Str(fa, "scene"), Str(fb, "scene")));
    throw Error(fmt::format("{}: {}", paths[i], why));
  }
  for (std::size_t i = 0; i < shards.size(); ++i)
    if (shards[i]["grid_size"] != first["grid_size"])
      throw Error(fmt::format("{}: grid_size differs from {}", paths[i], paths[0]));
  const int count = first.contains("shard") ? first["shard"]["count"].get<int>() : 1;
  std::map<int, std::size_t> shardAt;  // shard index -> position in `shards`
  std::vector<nlohmann::json> records;
  nlohmann::json floors = nlohmann::json::object();
  std::set<int> seen;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const nlohmann::json& s = shards[i];
    const int k = s.contains("shard") ? s["shard"]["index"].get<int>() : 0;
    const int n = s.contains("shard") ? s["shard"]["count"].get<int>() : 1;
    if (n != count) throw Error(fmt::format("{}: shard count {} differs from {}'s {}", paths[i], n, paths[0], count));
    if (!shardAt.emplace(k, i).second)
      throw Error(fmt::format("{}: shard {}/{} given twice (also {})", paths[i], k, n, paths[shardAt[k]]));
    for (const char* kind : {"hbao", "reference"})
      for (const nlohmann::json& r : s[kind]) {
        const int idx = r["index"].get<int>();
        if (idx % n != k) throw Error(fmt::format("{}: point {} does not belong to shard {}/{}", paths[i], idx, k, n));
        if (!seen.insert(idx).second) throw Error(fmt::format("{}: point {} appears twice", paths[i], idx));
        records.push_back(r);
      }
    // Every shard computes the converged reference of its combinations identically (pure
    // function of scene, settings and seed); take the union.
    if (s.contains("noise_floors"))
      for (const auto& [key, v] : s["noise_floors"].items()) floors[key] = v;
  }
  // Missing shards, each with the command that reruns only it. The template is a shard whose
  // folder name carries its index (shard-3, 3), so the missing one's folder follows the pattern.
  if (int(shardAt.size()) < count) {
    const nlohmann::json* tmpl = nullptr;
    for (const auto& [k, i] : shardAt) {
      const nlohmann::json& info = shards[i]["shard"];
      const std::string out = Str(info, "out");
      const auto [pos, len] = LastNumber(out);
      if (!tmpl || (pos != std::string::npos && out.substr(pos, len) == std::to_string(k))) tmpl = &info;
    }
    std::vector<std::string> parts;
    for (int k = 0; k < count; ++k) {
      if (shardAt.count(k)) continue;
      std::string absent;
      for (const std::string& d : absentDirs) {
        const auto [pos, len] = LastNumber(d);
        if (pos != std::string::npos && d.substr(pos, len) == std::to_string(k)) absent = d;
      }
      const std::string outDir = absent.empty() ? "" : std::filesystem::absolute(absent).lexically_normal().string();
      parts.push_back(fmt::format(
          "shard {}/{} is missing{}; rerun only it with: {}", k, count,
          absent.empty() ? "" : fmt::format(" ({} holds no sweep.json: the task failed or has not finished)", absent),
          RerunCommand(*tmpl, k, outDir)));
    }
    std::string msg = "sweep merge: ";
    for (std::size_t i = 0; i < parts.size(); ++i) msg += (i ? "; " : "") + parts[i];
    throw Error(msg + "; then merge again");
  }
  const int grid = first["grid_size"].get<int>();
  for (int i = 0; i < grid; ++i)
    if (!seen.count(i))
      throw Error(
          fmt::format("{}: point {} of {} is missing from shard {}/{}; rerun only it with: {}",
                      paths[shardAt[i % count]], i, grid, i % count, count,
                      RerunCommand(shards[shardAt[i % count]].value("shard", nlohmann::json::object()), i % count)));
  const SweepConfig config = ParseSweepConfig(first["config"], paths[0] + " (config)");
  SweepConfig c = config;
  c.scene = first.value("scene", config.scene);
  SweepOrigin origin;
  origin.sceneHash = Str(first["fingerprint"], "scene");
  origin.version = Str(first["fingerprint"], "aoval");
  return AssembleSweep(c, records, floors, {0, 1}, grid, origin);
}

std::string SweepCsv(const nlohmann::json& sweep) {
  std::string csv =
      "index,kind,directions,steps,resolution,blur,radius,angle_bias_deg,spp,time_ms,time_ms_spread,rmse,mae,bias,p99_"
      "abs,ssim,noise_aware_mse\n";
  std::vector<const nlohmann::json*> all;
  for (const char* kind : {"hbao", "reference"})
    if (sweep.contains(kind))
      for (const nlohmann::json& r : sweep[kind]) all.push_back(&r);
  std::stable_sort(all.begin(), all.end(), [](const nlohmann::json* a, const nlohmann::json* b) {
    return (*a)["index"].get<int>() < (*b)["index"].get<int>();
  });
  auto n = [](const nlohmann::json& r, const char* k) {
    return r.contains(k) && r[k].is_number() ? fmt::format("{:.9g}", r[k].get<double>()) : std::string();
  };
  for (const nlohmann::json* p : all) {
    const nlohmann::json& r = *p;
    const bool h = r["kind"] == "hbao";
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r["index"].get<int>(),
                       r["kind"].get<std::string>(), h ? n(r, "directions") : "", h ? n(r, "steps") : "",
                       h ? r["resolution"].get<std::string>() : "", h ? (r["blur"].get<bool>() ? "1" : "0") : "",
                       n(r, "radius"), n(r, "angle_bias_deg"), h ? "" : n(r, "spp"), n(r, "time_ms"),
                       n(r, "time_ms_spread"), n(r, "rmse"), n(r, "mae"), n(r, "bias"), n(r, "p99_abs"), n(r, "ssim"),
                       n(r, "noise_aware_mse"));
  }
  return csv;
}

}  // namespace ao::report
