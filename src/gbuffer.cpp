// G-buffer EXR: channels Z, N.*, P.*, id (+ Ns.*), camera in the header (DESIGN.md §3).
// Matrices go in as OpenEXR's row-vector convention, which has the same memory order as GLM's
// column-major column-vector matrices, so the 16 floats are copied straight across.
#include "ao/core/gbuffer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/memory.h"

namespace ao {

void GBuffer::Allocate(const Camera& cam, bool withShading) {
  camera = cam;
  const int w = cam.width, h = cam.height;
  depth = Plane(w, h, 0.0f);
  nx = ny = nz = px = py = pz = Plane(w, h, 0.0f);
  if (withShading)
    snx = sny = snz = Plane(w, h, 0.0f);
  else
    snx = sny = snz = Plane();
  id = IdPlane(w, h, -1);
}

namespace {

constexpr const char* kAoRadiusAttribute = "aoval:aoRadius";

std::vector<float> ToFloats(const glm::dmat4& m) {
  std::vector<float> v(16);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) v[std::size_t(c * 4 + r)] = float(m[c][r]);
  return v;
}

glm::dmat4 FromFloats(const std::vector<float>& v) {
  glm::dmat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = double(v[std::size_t(c * 4 + r)]);
  return m;
}

// Removes scale from the rotation part so cameraToWorld stays rigid after float round trips.
glm::dmat4 Orthonormalise(glm::dmat4 m) {
  glm::dvec3 x(m[0]), y(m[1]), z(m[2]);
  z = glm::normalize(z);
  x = glm::normalize(x - glm::dot(x, z) * z);
  y = glm::cross(z, x);
  m[0] = glm::dvec4(x, 0.0);
  m[1] = glm::dvec4(y, 0.0);
  m[2] = glm::dvec4(z, 0.0);
  return m;
}

}  // namespace

void WriteGBuffer(const std::string& path, const GBuffer& g) {
  const int w = g.Width(), h = g.Height();
  AO_CHECK(w == g.camera.width && h == g.camera.height);
  ChannelImage img;
  img.width = w;
  img.height = h;
  img.Add("Z", g.depth);
  img.Add("N.X", g.nx);
  img.Add("N.Y", g.ny);
  img.Add("N.Z", g.nz);
  img.Add("P.X", g.px);
  img.Add("P.Y", g.py);
  img.Add("P.Z", g.pz);
  Plane idf(w, h);
  // Float holds every integer id up to 2^24 exactly; larger ids are rare and only alias.
  for (std::size_t i = 0; i < idf.data.size(); ++i) idf.data[i] = float(g.id.data[i]);
  img.Add("id", std::move(idf));
  if (g.HasShadingNormals()) {
    img.Add("Ns.X", g.snx);
    img.Add("Ns.Y", g.sny);
    img.Add("Ns.Z", g.snz);
  }
  float minDepth = std::numeric_limits<float>::infinity(), maxDepth = 0.0f;
  for (std::size_t i = 0; i < g.depth.data.size(); ++i) {
    if (g.id.data[i] < 0) continue;
    minDepth = std::min(minDepth, g.depth.data[i]);
    maxDepth = std::max(maxDepth, g.depth.data[i]);
  }
  if (!(maxDepth > 0.0f)) minDepth = 0.1f, maxDepth = 1000.0f;
  const double nearClip = 0.5 * double(minDepth), farClip = 2.0 * double(maxDepth);
  const glm::dmat4 worldToCamera = g.camera.WorldToCamera();
  img.matrixAttributes["worldToCamera"] = ToFloats(worldToCamera);
  img.matrixAttributes["worldToNDC"] = ToFloats(g.camera.ProjectionMatrix(nearClip, farClip) * worldToCamera);
  img.stringAttributes["aoval:projection"] =
      g.camera.projection == Projection::kPerspective ? "perspective" : "orthographic";
  img.floatAttributes["aoval:yfovRad"] = float(g.camera.yfovRad);
  img.floatAttributes["aoval:orthoHeight"] = float(g.camera.orthoHeight);
  if (g.aoRadiusWorld) img.floatAttributes[kAoRadiusAttribute] = float(*g.aoRadiusWorld);
  img.stringAttributes["aoval:camera"] =
      "view space right-handed, looking down -z; Z = linear depth; sky: id = -1, Z = 0";
  WriteExr(path, img);
}

GBuffer ReadGBuffer(const std::string& path) {
  const ChannelImage img = ReadExr(path);
  const Plane* z = img.Find("Z");
  if (!z) z = img.Find("depth.Z");
  if (!z) throw Error(fmt::format("{}: no Z channel (linear depth); not a G-buffer", path));

  Camera cam;
  cam.width = img.width;
  cam.height = img.height;
  auto w2c = img.matrixAttributes.find("worldToCamera");
  if (w2c == img.matrixAttributes.end()) throw Error(fmt::format("{}: header has no worldToCamera matrix", path));
  const glm::dmat4 worldToCamera = FromFloats(w2c->second);
  for (float v : w2c->second)
    if (!std::isfinite(v)) throw Error(fmt::format("{}: worldToCamera is not finite", path));
  cam.cameraToWorld = Orthonormalise(glm::inverse(worldToCamera));
  auto proj = img.stringAttributes.find("aoval:projection");
  if (proj != img.stringAttributes.end()) {
    if (proj->second == "perspective")
      cam.projection = Projection::kPerspective;
    else if (proj->second == "orthographic")
      cam.projection = Projection::kOrthographic;
    else
      throw Error(fmt::format("{}: aoval:projection '{}' is not perspective or orthographic", path, proj->second));
    auto f = img.floatAttributes.find("aoval:yfovRad");
    auto o = img.floatAttributes.find("aoval:orthoHeight");
    if (f != img.floatAttributes.end()) cam.yfovRad = f->second;
    if (o != img.floatAttributes.end()) cam.orthoHeight = o->second;
  } else {
    auto w2n = img.matrixAttributes.find("worldToNDC");
    if (w2n == img.matrixAttributes.end())
      throw Error(
          fmt::format("{}: header has neither aoval:projection nor worldToNDC; cannot recover the camera", path));
    const glm::dmat4 p = FromFloats(w2n->second) * glm::inverse(worldToCamera);
    if (std::abs(p[2][3] + 1.0) < 1e-3 && std::abs(p[3][3]) < 1e-3) {
      cam.projection = Projection::kPerspective;
      cam.yfovRad = 2.0 * std::atan(1.0 / p[1][1]);
    } else {
      cam.projection = Projection::kOrthographic;
      cam.orthoHeight = 2.0 / p[1][1];
    }
  }
  cam.Validate(path.c_str());

  GBuffer g;
  const Plane* nch[3] = {img.Find("N.X"), img.Find("N.Y"), img.Find("N.Z")};
  const Plane* pch[3] = {img.Find("P.X"), img.Find("P.Y"), img.Find("P.Z")};
  const Plane* sch[3] = {img.Find("Ns.X"), img.Find("Ns.Y"), img.Find("Ns.Z")};
  const Plane* idp = img.Find("id");
  const bool haveN = nch[0] && nch[1] && nch[2];
  const bool haveP = pch[0] && pch[1] && pch[2];
  const bool haveS = sch[0] && sch[1] && sch[2];
  // The file's planes stay while the G-buffer's 11 (+3 shading) planes are filled.
  CheckMemory(4.0 * double(img.width) * double(img.height) * double(img.channels.size() + 14),
              fmt::format("{} ({}x{}) G-buffer", path, img.width, img.height));
  g.Allocate(cam, haveS);
  if (auto r = img.floatAttributes.find(kAoRadiusAttribute); r != img.floatAttributes.end()) {
    if (!(r->second > 0.0f))
      throw Error(fmt::format("{}: {} {} must be positive (or inf)", path, kAoRadiusAttribute, r->second));
    g.aoRadiusWorld = double(r->second);
  }
  const int w = img.width, h = img.height;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float d = (*z)(x, y);
      if (std::isnan(d)) throw Error(fmt::format("{}: Z is NaN at pixel ({}, {})", path, x, y));
      // Ids are integers stored as float (exact to 2^24); NaN or one beyond int32 cannot be cast.
      if (idp && !((*idp)(x, y) >= -2147483648.0f && (*idp)(x, y) < 2147483648.0f))
        throw Error(fmt::format("{}: id is not a finite integer at pixel ({}, {})", path, x, y));
      const bool sky = !(d > 0.0f) || std::isinf(d) || (idp && (*idp)(x, y) < 0.0f);
      if (sky) continue;
      g.depth(x, y) = d;
      g.id(x, y) = idp ? std::int32_t((*idp)(x, y)) : 0;
      glm::dvec3 p =
          haveP ? glm::dvec3((*pch[0])(x, y), (*pch[1])(x, y), (*pch[2])(x, y)) : cam.ViewPosition(x + 0.5, y + 0.5, d);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error(fmt::format("{}: P is not finite at pixel ({}, {})", path, x, y));
      g.px(x, y) = float(p.x), g.py(x, y) = float(p.y), g.pz(x, y) = float(p.z);
      if (haveN) {
        const float n[3] = {(*nch[0])(x, y), (*nch[1])(x, y), (*nch[2])(x, y)};
        for (float c : n)
          if (!std::isfinite(c)) throw Error(fmt::format("{}: N is not finite at pixel ({}, {})", path, x, y));
        g.nx(x, y) = n[0], g.ny(x, y) = n[1], g.nz(x, y) = n[2];
      }
      if (haveS) {
        const float n[3] = {(*sch[0])(x, y), (*sch[1])(x, y), (*sch[2])(x, y)};
        for (float c : n)
          if (!std::isfinite(c)) throw Error(fmt::format("{}: Ns is not finite at pixel ({}, {})", path, x, y));
        g.snx(x, y) = n[0], g.sny(x, y) = n[1], g.snz(x, y) = n[2];
      }
    }
  }
  if (!haveN) {
    // Face normals from the screen-space derivatives of P, using the smaller one-sided difference
    // on each axis so depth edges do not bend them.
    auto at = [&](int x, int y) { return glm::dvec3(g.px(x, y), g.py(x, y), g.pz(x, y)); };
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        if (g.IsSky(x, y)) continue;
        const glm::dvec3 c = at(x, y);
        auto pick = [&](int ax, int ay, int bx, int by) {
          const bool okA = ax >= 0 && ax < w && ay >= 0 && ay < h && !g.IsSky(ax, ay);
          const bool okB = bx >= 0 && bx < w && by >= 0 && by < h && !g.IsSky(bx, by);
          const glm::dvec3 da = okA ? c - at(ax, ay) : glm::dvec3(0.0);
          const glm::dvec3 db = okB ? at(bx, by) - c : glm::dvec3(0.0);
          if (okA && (!okB || glm::length(da) <= glm::length(db))) return da;
          return db;
        };
        const glm::dvec3 du = pick(x - 1, y, x + 1, y);
        const glm::dvec3 dv = pick(x, y - 1, x, y + 1);
        glm::dvec3 n = glm::cross(dv, du);  // y grows down, so dv x du points towards +z for a facing plane
        const double len = glm::length(n);
        n = len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
        if (glm::dot(n, -c) < 0.0) n = -n;
        g.nx(x, y) = float(n.x), g.ny(x, y) = float(n.y), g.nz(x, y) = float(n.z);
      }
    }
  }
  return g;
}

}  // namespace ao
