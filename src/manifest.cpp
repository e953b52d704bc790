// Scene manifests (DESIGN.md §4). Strict: unknown keys and values of the wrong type or range are
// errors naming the manifest and the key path, so a typo never silently falls back to a default.
#include "ao/core/manifest.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

#include "ao/core/ao_definition.h"
#include "ao/core/builtin.h"
#include "ao/core/constants.h"
#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "ao/core/memory.h"
#include "ao/core/run_record.h"

namespace ao {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Reads fields of one JSON object and refuses keys nobody asked for.
class Section {
 public:
  Section(const json& j, std::string origin, std::string where)
      : j_(j), origin_(std::move(origin)), where_(std::move(where)) {
    if (!j.is_object()) Fail(where_.empty() ? "the manifest" : where_, "must be an object");
  }
  ~Section() = default;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(fmt::format("{}: {}: {}", origin_, key, what));
  }
  std::string Path(const std::string& key) const { return where_.empty() ? key : where_ + "." + key; }
  const json* Get(const std::string& key) {
    seen_.push_back(key);
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  std::optional<double> Number(const std::string& key, double lo, double hi, bool allowInf = false) {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    double d;
    if (allowInf && v->is_string() && v->get<std::string>() == "inf")
      d = std::numeric_limits<double>::infinity();
    else if (!v->is_number())
      Fail(Path(key), allowInf ? "must be a number or \"inf\"" : "must be a number");
    else
      d = v->get<double>();
    if (!(d >= lo && d <= hi) && !(allowInf && std::isinf(d) && d > 0))
      Fail(Path(key), fmt::format("{} is outside [{}, {}]", d, lo, hi));
    return d;
  }
  std::optional<std::int64_t> Integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (!v->is_number_integer()) Fail(Path(key), "must be an integer");
    const std::int64_t i = v->is_number_unsigned() && v->get<std::uint64_t>() > std::uint64_t(INT64_MAX)
                               ? INT64_MAX
                               : v->get<std::int64_t>();
    if (i < lo || i > hi) Fail(Path(key), fmt::format("{} is outside [{}, {}]", i, lo, hi));
    return i;
  }
  std::optional<std::string> String(const std::string& key, std::initializer_list<const char*> allowed = {}) {
    const json* v = Get(key);
    if (!v) return std::nullopt;
    if (!v->is_string()) Fail(Path(key), "must be a string");
    std::string s = v->get<std::string>();
    if (allowed.size() == 0) return s;
    std::string list;
    for (const char* a : allowed) {
      if (s == a) return s;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    Fail(Path(key), fmt::format("'{}' is not one of {}", s, list));
  }
  glm::dvec3 Vec3(const std::string& key, glm::dvec3 fallback) {
    const json* v = Get(key);
    if (!v) return fallback;
    if (!v->is_array() || v->size() != 3) Fail(Path(key), "must be an array of 3 numbers");
    glm::dvec3 r;
    for (int i = 0; i < 3; ++i) {
      if (!(*v)[std::size_t(i)].is_number()) Fail(Path(key), "must be an array of 3 numbers");
      r[i] = (*v)[std::size_t(i)].get<double>();
      if (!std::isfinite(r[i])) Fail(Path(key), "must be finite");
    }
    return r;
  }
  // Call last: every key present must have been read.
  void Finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (std::find(seen_.begin(), seen_.end(), it.key()) == seen_.end()) Fail(Path(it.key()), "unknown key");
  }

 private:
  const json& j_;
  std::string origin_;
  std::string where_;
  std::vector<std::string> seen_;
};

Tristate ParseTristate(Section& s, const std::string& key) {
  const json* v = s.Get(key);
  if (!v) return Tristate::kAuto;
  if (v->is_boolean()) return v->get<bool>() ? Tristate::kOn : Tristate::kOff;
  if (v->is_string()) {
    const std::string t = v->get<std::string>();
    if (t == "auto") return Tristate::kAuto;
    if (t == "on") return Tristate::kOn;
    if (t == "off") return Tristate::kOff;
  }
  s.Fail(s.Path(key), "must be \"auto\", \"on\", \"off\", true or false");
}

// Falloffs compared as the functions they define: linear is power:1.
bool SameFalloff(Falloff a, Falloff b) {
  for (Falloff* f : {&a, &b}) {
    if (f->kind == Falloff::Kind::kLinear) f->kind = Falloff::Kind::kPower, f->power = 1.0;
    if (f->kind != Falloff::Kind::kPower) f->power = 1.0;
  }
  return a.kind == b.kind && a.power == b.power;
}
bool SameFalloff(const std::string& a, const std::string& b) {
  return SameFalloff(Falloff::Parse(a), Falloff::Parse(b));
}

std::string NumberText(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("inf"); }

}  // namespace

std::string ManifestDefinitionName(const Manifest& m) {
  const AoSpec& a = m.ao;
  if (a.definition) return *a.definition;
  // The hbao definition takes the HBAO run's falloff, bias and radius (hbao.*, else ao.*), so an
  // ao key differs from it only where the hbao section sets another value.
  const HbaoSpec& h = m.hbao;
  const bool differs = (a.weighting && *a.weighting != "uniform") ||
                       (a.falloff && h.falloff && !SameFalloff(*a.falloff, *h.falloff)) ||
                       (a.angleBiasDeg && h.angleBiasDeg && *a.angleBiasDeg != *h.angleBiasDeg) ||
                       (a.radius && h.radius && *a.radius != *h.radius);
  return differs ? "custom" : "hbao";
}

void CheckAoKeys(const Manifest& m, const std::string& name, const std::string& chosenBy) {
  const AoSpec& a = m.ao;
  const HbaoSpec& h = m.hbao;
  const std::string origin = m.path.empty() ? m.model : m.path;
  if (name != "hbao" && name != "cosine" && name != "mentalray" && name != "custom")
    throw Error(fmt::format("definition '{}' is not one of hbao, cosine, mentalray, custom", name));
  const std::string def =
      chosenBy.empty() ? fmt::format("definition {}", name) : fmt::format("definition {} (from {})", name, chosenBy);
  auto fail = [&](const char* key, const std::string& value, const std::string& why) {
    // A key a command-line option set (tools/aoval/overlay.h): the command line is what is wrong.
    const auto by = m.setBy.find(std::string("ao.") + key);
    if (by != m.setBy.end())
      throw UsageError(fmt::format("{} {} (ao.{}) conflicts with {}, {}", by->second, value, key, def, why));
    throw Error(fmt::format("{}: ao.{}: {} conflicts with {}, {}", origin, key, value, def, why));
  };
  if (!a.definition && chosenBy.empty()) {
    // Without a definition these two would silently turn hbao into a cone; say which one is meant.
    auto mentalrayOnly = [&](const char* key) {
      const auto by = m.setBy.find(std::string("ao.") + key);
      if (by != m.setBy.end())
        throw UsageError(fmt::format(
            "{}: a mentalray parameter, but no definition; add --definition mentalray or custom", by->second));
      throw Error(fmt::format(
          "{}: ao.{}: a mentalray parameter, but no ao.definition; set ao.definition to mentalray or custom", origin,
          key));
    };
    if (a.spread) mentalrayOnly("spread");
    if (a.falloffExponent) mentalrayOnly("falloff_exponent");
  }
  if (name == "custom") {  // honours every ao key; falloff_exponent is power:p, so the two must agree
    if (a.falloff && a.falloffExponent) {
      Falloff power;
      power.kind = Falloff::Kind::kPower;
      power.power = *a.falloffExponent;
      if (!SameFalloff(Falloff::Parse(*a.falloff), power))
        fail("falloff", *a.falloff,
             fmt::format("where ao.falloff_exponent = {} means power:{}; give one of them", NumberText(power.power),
                         NumberText(power.power)));
    }
    return;
  }
  const std::string weighting = name == "hbao" ? "uniform" : "cosine";
  if (a.weighting && *a.weighting != weighting)
    fail("weighting", *a.weighting, fmt::format("which is {}; remove the key or use definition custom", weighting));
  if (name != "mentalray") {
    const std::string why =
        "which has no such parameter (mentalray and custom have); remove the key or use definition custom";
    if (a.spread) fail("spread", NumberText(*a.spread), why);
    if (a.falloffExponent) fail("falloff_exponent", NumberText(*a.falloffExponent), why);
  }
  if (name == "hbao") {
    // hbao uses the HBAO run's falloff, bias and radius: an ao value may only repeat hbao.*'s.
    const std::string why = "which uses the HBAO run's {} (hbao.{} = {}); remove one of them or use definition custom";
    if (a.falloff && h.falloff && !SameFalloff(*a.falloff, *h.falloff))
      fail("falloff", *a.falloff, fmt::format(fmt::runtime(why), "falloff", "falloff", *h.falloff));
    if (a.angleBiasDeg && h.angleBiasDeg && *a.angleBiasDeg != *h.angleBiasDeg)
      fail("angle_bias_deg", NumberText(*a.angleBiasDeg),
           fmt::format(fmt::runtime(why), "angle bias", "angle_bias_deg", NumberText(*h.angleBiasDeg)));
    if (a.radius && h.radius && *a.radius != *h.radius)
      fail("radius", NumberText(*a.radius), fmt::format(fmt::runtime(why), "radius", "radius", NumberText(*h.radius)));
    return;
  }
  // cosine and mentalray: a fixed falloff and no bias.
  Falloff fixed;
  std::string falloffWhy = "which has no falloff; set hbao.falloff for HBAO's, or use definition custom";
  if (name == "mentalray") {
    fixed.kind = Falloff::Kind::kPower;
    fixed.power = a.falloffExponent.value_or(kMentalRayDefaultFalloffExponent);
    falloffWhy =
        fmt::format("whose falloff is power:p with p = ao.falloff_exponent ({}); set that, or use definition custom",
                    NumberText(fixed.power));
  }
  if (a.falloff && !SameFalloff(Falloff::Parse(*a.falloff), fixed)) fail("falloff", *a.falloff, falloffWhy);
  if (a.angleBiasDeg && *a.angleBiasDeg != 0.0)
    fail("angle_bias_deg", NumberText(*a.angleBiasDeg),
         "which has no angle bias; set hbao.angle_bias_deg for HBAO's, or use definition custom");
}

Manifest ParseManifest(const json& root, const std::string& origin, const std::string& baseDir) {
  Manifest m;
  m.path = origin;
  Section top(root, origin, "");
  if (auto d = top.String("description")) m.description = *d;
  const json* model = top.Get("model");
  const json* builtin = top.Get("builtin");
  if ((model != nullptr) == (builtin != nullptr))
    top.Fail("model/builtin", "exactly one of \"model\" and \"builtin\" is required");
  if (model) {
    if (!model->is_string() || model->get<std::string>().empty()) top.Fail("model", "must be a non-empty path string");
    const fs::path p(model->get<std::string>());
    m.model = (p.is_absolute() ? p : fs::path(baseDir) / p).lexically_normal().string();
  } else {
    if (builtin->is_string()) {
      m.builtinName = builtin->get<std::string>();
    } else {
      Section b(*builtin, origin, "builtin");
      auto name = b.String("name");
      if (!name) b.Fail("builtin.name", "is required");
      m.builtinName = *name;
      for (auto it = builtin->begin(); it != builtin->end(); ++it) {
        if (it.key() == "name") continue;
        b.Get(it.key());
        if (!it->is_number() || !std::isfinite(it->get<double>())) b.Fail("builtin." + it.key(), "must be a number");
        m.builtinParams[it.key()] = it->get<double>();
      }
      b.Finish();
    }
  }
  if (const json* cam = top.Get("camera")) {
    Section c(*cam, origin, "camera");
    if (const json* g = c.Get("gltf_camera")) {
      if (!g->is_number_unsigned()) c.Fail("camera.gltf_camera", "must be a non-negative integer");
      m.camera.kind = CameraSpec::Kind::kGltfCamera;
      m.camera.gltfCamera = int(std::min<std::uint64_t>(g->get<std::uint64_t>(), 1u << 30));
      c.Finish();
    } else {
      m.camera.kind = CameraSpec::Kind::kLookAt;
      const std::string type = c.String("type", {"perspective", "orthographic"}).value_or("perspective");
      m.camera.projection = type == "perspective" ? Projection::kPerspective : Projection::kOrthographic;
      if (!c.Get("eye")) c.Fail("camera.eye", "is required");
      if (!c.Get("target")) c.Fail("camera.target", "is required");
      m.camera.eye = c.Vec3("eye", {});
      m.camera.target = c.Vec3("target", {});
      m.camera.up = c.Vec3("up", {0, 1, 0});
      if (m.camera.projection == Projection::kPerspective) {
        m.camera.yfovDeg = c.Number("yfov_deg", 1e-3, 179.0).value_or(60.0);
      } else {
        m.camera.orthoHeight = c.Number("height", 1e-30, 1e30).value_or(2.0);
        if (!(m.camera.orthoHeight > 0)) c.Fail("camera.height", "must be positive");
      }
      c.Finish();
      // Validate now so the message names the manifest.
      try {
        Camera::LookAt(m.camera.eye, m.camera.target, m.camera.up);
      } catch (const Error& e) {
        throw Error(fmt::format("{}: {}", origin, e.what()));
      }
    }
  }
  if (const json* r = top.Get("resolution")) {
    if (!r->is_array() || r->size() != 2 || !(*r)[0].is_number_integer() || !(*r)[1].is_number_integer())
      top.Fail("resolution", "must be [width, height] integers");
    const std::int64_t w = (*r)[0].get<std::int64_t>(), h = (*r)[1].get<std::int64_t>();
    if (w < 1 || h < 1 || w > 16384 || h > 16384)
      top.Fail("resolution", fmt::format("{}x{} is outside 1..16384", w, h));
    m.resolution = std::array<int, 2>{int(w), int(h)};
  }
  if (const json* a = top.Get("ao")) {
    Section s(*a, origin, "ao");
    m.ao.definition = s.String("definition", {"hbao", "cosine", "mentalray", "custom"});
    m.ao.radius = s.Number("radius", 1e-30, 1e30, true);
    m.ao.falloff = s.String("falloff");
    if (m.ao.falloff) {
      try {
        Falloff::Parse(*m.ao.falloff);
      } catch (const Error& e) {
        s.Fail("ao.falloff", e.what());
      }
    }
    m.ao.weighting = s.String("weighting", {"uniform", "cosine"});
    m.ao.angleBiasDeg = s.Number("angle_bias_deg", 0.0, 89.999);
    m.ao.normals = s.String("normals", {"geometric", "shading"});
    m.ao.spread = s.Number("spread", 1e-6, 1.0);
    m.ao.falloffExponent = s.Number("falloff_exponent", 1e-6, 1e6);
    s.Finish();
  }
  if (const json* r = top.Get("reference")) {
    Section s(*r, origin, "reference");
    m.reference.spp = s.Integer("spp", 1, std::int64_t(1) << 24);
    m.reference.stderrTarget = s.Number("stderr_target", 1e-6, 1.0);
    m.reference.timeBudgetS = s.Number("time_budget_s", 1e-3, 1e7);
    if (auto seed = s.Integer("seed", 0, INT64_MAX)) m.reference.seed = std::uint64_t(*seed);
    s.Finish();
  }
  if (const json* h = top.Get("hbao")) {
    Section s(*h, origin, "hbao");
    if (auto v = s.Integer("directions", 1, 256)) m.hbao.directions = int(*v);
    if (auto v = s.Integer("steps", 1, 1024)) m.hbao.steps = int(*v);
    m.hbao.resolution = s.String("resolution", {"full", "half"});
    if (auto v = s.Integer("blur_radius", 0, 64)) m.hbao.blurRadius = int(*v);
    m.hbao.blurSharpness = s.Number("blur_sharpness", 0.0, 1e6);
    m.hbao.maxRadiusPx = s.Number("max_radius_px", 1e-3, 1e5);
    m.hbao.angleBiasDeg = s.Number("angle_bias_deg", 0.0, 89.999);
    m.hbao.falloff = s.String("falloff");
    if (m.hbao.falloff) {
      try {
        Falloff::Parse(*m.hbao.falloff);
      } catch (const Error& e) {
        s.Fail("hbao.falloff", e.what());
      }
    }
    m.hbao.radius = s.Number("radius", 1e-30, 1e30, true);
    m.hbao.normals = s.String("normals", {"gbuffer", "reconstruct"});
    m.hbao.tangent = s.String("tangent", {"gradient", "normal"});
    m.hbao.pattern = s.String("pattern");
    m.hbao.offscreen = s.String("offscreen", {"clamp", "unoccluded"});
    s.Finish();
  }
  if (const json* ms = top.Get("methods")) {
    const std::vector<std::string> known = {"hbao", "gtao", "gtao-bitmask", "sao"};
    if (!ms->is_array() || ms->empty())
      top.Fail("methods", "must be a non-empty list of method names (hbao, gtao, gtao-bitmask, sao)");
    for (const json& v : *ms) {
      const std::string name = v.is_string() ? v.get<std::string>() : v.dump();
      if (!v.is_string() || std::find(known.begin(), known.end(), name) == known.end())
        top.Fail("methods", fmt::format("'{}' is not one of hbao, gtao, gtao-bitmask, sao", name));
      if (std::find(m.methods.begin(), m.methods.end(), name) != m.methods.end())
        top.Fail("methods", fmt::format("'{}' is listed twice", name));
      m.methods.push_back(name);
    }
  }
  auto methodSection = [&](const char* key, MethodSpec& spec) {
    const json* j = top.Get(key);
    if (!j) return;
    Section s(*j, origin, key);
    const std::string k = key;
    HbaoSpec& c = spec.common;
    if (k != "sao") {
      if (auto v = s.Integer("directions", 1, 256)) c.directions = int(*v);
      if (auto v = s.Integer("steps", 1, 1024)) c.steps = int(*v);
    }
    c.resolution = s.String("resolution", {"full", "half"});
    if (auto v = s.Integer("blur_radius", 0, 64)) c.blurRadius = int(*v);
    c.blurSharpness = s.Number("blur_sharpness", 0.0, 1e6);
    c.maxRadiusPx = s.Number("max_radius_px", 1e-3, 1e5);
    c.radius = s.Number("radius", 1e-30, 1e30, true);
    c.normals = s.String("normals", {"gbuffer", "reconstruct"});
    c.tangent = s.String("tangent", {"gradient", "normal"});
    c.pattern = s.String("pattern");
    c.offscreen = s.String("offscreen", {"clamp", "unoccluded"});
    for (const char* only : {"angle_bias_deg", "falloff"})
      if (j->is_object() && j->contains(only))
        s.Fail(k + "." + only, "only HBAO has an angle bias and a falloff; the other methods take neither");
    if (k == "gtao_bitmask") {
      spec.thickness = s.Number("thickness", 1e-30, 1e30, true);
      if (auto v = s.Integer("sectors", 1, 32)) spec.sectors = int(*v);
    }
    if (k == "sao") {
      if (auto v = s.Integer("samples", 1, 1024)) spec.samples = int(*v);
      spec.spiralTurns = s.Number("spiral_turns", 1e-6, 1024.0);
      spec.bias = s.Number("bias", 0.0, 0.999999);
      spec.intensity = s.Number("intensity", 0.0, 100.0);
    }
    s.Finish();
  };
  methodSection("gtao", m.gtao);
  methodSection("gtao_bitmask", m.gtaoBitmask);
  methodSection("sao", m.sao);
  if (const json* e = top.Get("effects")) {
    Section s(*e, origin, "effects");
    m.effects.alphaMask = ParseTristate(s, "alpha_mask");
    m.effects.doubleSided = ParseTristate(s, "double_sided");
    m.effects.aoRaySides = s.String("ao_ray_sides", {"both", "front"}).value_or("both");
    s.Finish();
  }
  top.Finish();
  CheckAoKeys(m, ManifestDefinitionName(m), "");
  return m;
}

Manifest LoadManifest(const std::string& path) {
  const json j = ReadJson(path);
  const fs::path dir = fs::path(path).parent_path();
  return ParseManifest(j, path, dir.empty() ? "." : dir.string());
}

namespace {
std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

Manifest ManifestFromArgument(const std::string& scene) {
  if (scene.rfind("builtin:", 0) == 0) {
    Manifest m;
    // Parse name and parameters now (MakeBuiltinFromSpec validates them on resolve).
    const std::string rest = scene.substr(8);
    m.builtinName = rest.substr(0, rest.find('?'));
    m.path = scene;
    m.description = scene;
    return m;
  }
  const std::string ext = Lower(fs::path(scene).extension().string());
  if (ext == ".json") return LoadManifest(scene);
  if (ext == ".gltf" || ext == ".glb" || ext == ".obj") {
    std::error_code ec;
    if (!fs::is_regular_file(scene, ec)) throw Error(fmt::format("{}: no such file", scene));
    Manifest m;
    m.model = scene;
    return m;
  }
  throw Error(fmt::format("{}: SCENE must be a manifest (.json), a model (.gltf, .glb, .obj) or builtin:NAME", scene));
}

std::array<int, 2> ParseResolution(const std::string& text) {
  const std::size_t x = text.find('x');
  auto parse = [&](const std::string& s) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      throw Error(fmt::format("resolution '{}' is not WxH", text));
    return std::stoi(s);
  };
  if (x == std::string::npos) throw Error(fmt::format("resolution '{}' is not WxH", text));
  const int w = parse(text.substr(0, x)), h = parse(text.substr(x + 1));
  if (w < 1 || h < 1 || w > 16384 || h > 16384) throw Error(fmt::format("resolution {} is outside 1..16384", text));
  return {w, h};
}

ResolvedScene ResolveScene(const Manifest& manifest, std::optional<std::array<int, 2>> resolution) {
  ResolvedScene out;
  out.manifest = manifest;
  const std::string origin = manifest.path.empty() ? manifest.model : manifest.path;
  Camera cam;
  bool haveCamera = false;
  // Errors about a manifest file's builtin or model also name the manifest.
  const bool fromFile = !manifest.path.empty() && manifest.path.rfind("builtin:", 0) != 0;
  auto named = [&](auto&& make) {
    try {
      return make();
    } catch (const Error& e) {
      if (!fromFile) throw;
      throw Error(fmt::format("{}: {}", manifest.path, e.what()));
    }
  };
  if (!manifest.builtinName.empty()) {
    BuiltinScene b = named([&] {
      return manifest.path.rfind("builtin:", 0) == 0 ? MakeBuiltinFromSpec(manifest.path)
                                                     : MakeBuiltin(manifest.builtinName, manifest.builtinParams);
    });
    out.scene = std::move(b.scene);
    out.defaultRadiusWorld = b.radiusWorld;
    cam = b.camera;
    haveCamera = true;
  } else {
    out.scene = named([&] { return LoadModel(manifest.model); });
    const double diag = out.scene.WorldBounds().Diagonal();
    if (!(diag > 0.0) || !std::isfinite(diag))
      throw Error(fmt::format("{}: the model's bounds are empty or not finite", manifest.model));
    out.defaultRadiusWorld = 0.05 * diag;  // 5% of the diagonal: local contact shadows, not sky visibility
  }
  const CameraSpec& cs = manifest.camera;
  if (cs.kind == CameraSpec::Kind::kLookAt) {
    const int w = cam.width, h = cam.height;
    cam = Camera::LookAt(cs.eye, cs.target, cs.up);
    cam.width = w, cam.height = h;
    cam.projection = cs.projection;
    cam.yfovRad = cs.yfovDeg * kPi / 180.0;
    cam.orthoHeight = cs.orthoHeight;
    haveCamera = true;
  } else if (cs.kind == CameraSpec::Kind::kGltfCamera) {
    if (cs.gltfCamera >= int(out.scene.cameras.size()))
      throw Error(fmt::format("{}: camera.gltf_camera {} does not exist (the model has {} cameras)", origin,
                              cs.gltfCamera, out.scene.cameras.size()));
    const ModelCamera& mc = out.scene.cameras[std::size_t(cs.gltfCamera)];
    cam.cameraToWorld = mc.cameraToWorld;
    cam.projection = mc.projection;
    cam.yfovRad = mc.yfovRad;
    cam.orthoHeight = mc.orthoHeight;
    haveCamera = true;
  } else if (!haveCamera && !out.scene.cameras.empty()) {
    const ModelCamera& mc = out.scene.cameras.front();
    cam.cameraToWorld = mc.cameraToWorld;
    cam.projection = mc.projection;
    cam.yfovRad = mc.yfovRad;
    cam.orthoHeight = mc.orthoHeight;
    haveCamera = true;
  }
  if (!haveCamera) {
    // Frame the bounds: look at the centre from above and in front, 45 degrees fov.
    const Bounds b = out.scene.WorldBounds();
    const glm::dvec3 c = b.Centre();
    const double d = b.Diagonal();
    const int w = cam.width, h = cam.height;
    cam = Camera::LookAt(c + d * glm::dvec3(0.35, 0.45, 0.9), c, {0, 1, 0});
    cam.width = w, cam.height = h;
    cam.yfovRad = 45.0 * kPi / 180.0;
  }
  if (manifest.resolution) cam.width = (*manifest.resolution)[0], cam.height = (*manifest.resolution)[1];
  if (resolution) cam.width = (*resolution)[0], cam.height = (*resolution)[1];
  cam.Validate(origin.c_str());
  // Rendering this camera holds at least the G-buffer (11 floats a pixel), the primary hits and
  // the EXR write buffers; 32 floats a pixel bound them. Refused here, before any command allocates.
  CheckMemory(32.0 * 4.0 * double(cam.width) * double(cam.height),
              fmt::format("{}: {}x{} image", origin, cam.width, cam.height));
  out.camera = cam;
  return out;
}

}  // namespace ao
