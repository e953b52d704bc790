// gltf_loader: glTF 2.0 (.gltf, .glb) to ao::Scene through tinygltf. tinygltf parses the JSON and
// buffers; every index, accessor range, node link and value is validated here before use, so a
// malformed file is refused with a message naming the file and the element, never read out of
// bounds. Images are kept encoded and only masks' base-colour textures are decoded (OpenImageIO).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <map>
#include <string>
#include <utility>
#include <vector>

// tinygltf is a shared library here; the header only declares. Its stb image hooks are not used
// (we install our own image loader), so don't reference them.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "loader_util.h"

namespace ao {
namespace {

// Extensions whose absence of support cannot change geometry, visibility or the mask: a file that
// requires them still loads. KHR_mesh_quantization only widens accessor component types, which
// ReadComponent handles in general.
constexpr std::array<const char*, 4> kAcceptedRequiredExtensions = {
    "KHR_mesh_quantization", "KHR_materials_unlit", "KHR_materials_emissive_strength", "KHR_lights_punctual"};

// Guards against node graphs that are acyclic but exponentially shared (a node reachable along
// 2^60 paths): no real model comes near 16M node visits, and each visit may add instances.
constexpr std::size_t kMaxNodeVisits = std::size_t(1) << 24;
// Deeper hierarchies than this are refused rather than risking the stack in the recursive walk.
constexpr int kMaxNodeDepth = 1024;
// An accessor without a buffer view is all zeros and costs no file bytes, so its count is the only
// bound on what we allocate; 2^24 elements is far beyond any real zero-initialised attribute.
constexpr std::size_t kMaxZeroAccessorCount = std::size_t(1) << 24;

using loader_detail::Warn;

// Joins tinygltf's newline-separated messages into one line.
std::string OneLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ';';
  return s;
}

// tinygltf image callback: keep the encoded bytes (URIs and data URIs) and decode nothing. Images
// in buffer views are read later from the validated view, because tinygltf hands us a pointer into
// the buffer without checking the view's range.
bool KeepEncodedImage(tinygltf::Image* image, const int /*imageIndex*/, std::string* /*err*/, std::string* /*warn*/,
                      int /*reqWidth*/, int /*reqHeight*/, const unsigned char* bytes, int size, void* /*user*/) {
  image->as_is = true;
  if (image->bufferView < 0 && bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

int ComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

int ComponentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;  // INT and DOUBLE are not valid glTF 2.0 vertex data
  }
}

// A validated accessor: element i starts at base + i*stride and lies inside its buffer. base is
// null for an accessor without a buffer view (all zeros, per the glTF spec).
struct AccessorView {
  const unsigned char* base = nullptr;
  std::size_t stride = 0;
  std::size_t count = 0;
  int componentType = 0;
  int components = 0;
  bool normalized = false;
};

// Reads component c of element i as float, applying glTF's normalisation rules
// (glTF 2.0 spec, section 3.11 "Animations"/"Accessor data": signed max(c/(2^(n-1)-1), -1)).
float ReadComponent(const AccessorView& v, std::size_t i, int c) {
  if (v.base == nullptr) return 0.0f;
  const unsigned char* p = v.base + i * v.stride + std::size_t(c) * std::size_t(ComponentSize(v.componentType));
  switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto x = static_cast<std::int8_t>(*p);
      return v.normalized ? std::max(float(x) / 127.0f, -1.0f) : float(x);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return v.normalized ? float(*p) / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t x;
      std::memcpy(&x, p, 2);
      return v.normalized ? std::max(float(x) / 32767.0f, -1.0f) : float(x);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t x;
      std::memcpy(&x, p, 2);
      return v.normalized ? float(x) / 65535.0f : float(x);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t x;
      std::memcpy(&x, p, 4);
      return v.normalized ? float(double(x) / 4294967295.0) : float(x);
    }
    default:
      return 0.0f;  // excluded by Loader::View
  }
}

std::uint32_t ReadIndex(const AccessorView& v, std::size_t i) {
  if (v.base == nullptr) return 0;
  const unsigned char* p = v.base + i * v.stride;
  switch (v.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t x;
      std::memcpy(&x, p, 2);
      return x;
    }
    default: {
      std::uint32_t x;
      std::memcpy(&x, p, 4);
      return x;
    }
  }
}

// Rigid part of a transform: origin kept, the view axis (z) and up (y) orthonormalised in that
// order so the camera looks where the node's -z points; scale and shear are removed.
bool RemoveScale(const glm::dmat4& m, glm::dmat4* rigid) {
  const glm::dvec3 z0(m[2]);
  const glm::dvec3 y0(m[1]);
  if (!(glm::length(z0) > 0.0)) return false;
  const glm::dvec3 z = glm::normalize(z0);
  const glm::dvec3 yPerp = y0 - glm::dot(y0, z) * z;
  if (!(glm::length(yPerp) > 1e-12 * glm::length(y0)) || !(glm::length(y0) > 0.0)) return false;
  const glm::dvec3 y = glm::normalize(yPerp);
  const glm::dvec3 x = glm::cross(y, z);
  *rigid = glm::dmat4(glm::dvec4(x, 0.0), glm::dvec4(y, 0.0), glm::dvec4(z, 0.0), m[3]);
  return true;
}

bool AllFinite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

class Loader {
 public:
  Loader(std::string file, const tinygltf::Model& model) : file_(std::move(file)), model_(model) {}

  Scene Run() {
    CheckExtensions();
    scene_.source = file_;
    if (model_.scenes.empty()) Fail("the file has no scene");
    int sceneIndex = model_.defaultScene;
    if (sceneIndex >= int(model_.scenes.size()))
      Fail(fmt::format("scene {} does not exist ({} scenes)", sceneIndex, model_.scenes.size()));
    if (sceneIndex < 0) sceneIndex = 0;  // glTF leaves the choice to the application
    const tinygltf::Scene& s = model_.scenes[std::size_t(sceneIndex)];
    if (s.nodes.empty()) Fail(fmt::format("scenes[{}] has no nodes", sceneIndex));
    onPath_.assign(model_.nodes.size(), 0);
    for (std::size_t i = 0; i < s.nodes.size(); ++i) {
      const int n = s.nodes[i];
      if (n < 0 || n >= int(model_.nodes.size()))
        Fail(fmt::format("scenes[{}].nodes[{}]: node {} does not exist", sceneIndex, i, n));
      VisitNode(n, glm::dmat4(1.0), 0);
    }
    if (skippedPrimitives_ > 0)
      Warn(fmt::format("{}: skipped {} primitive(s) without triangles (points or lines), first {}", file_,
                       skippedPrimitives_, firstSkipped_));
    if (scene_.TriangleCount() == 0) Fail(fmt::format("scenes[{}] has no triangles", sceneIndex));
    return std::move(scene_);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw Error(fmt::format("{}: {}", file_, what)); }

  void CheckExtensions() const {
    for (const std::string& ext : model_.extensionsRequired) {
      const bool accepted = std::find(kAcceptedRequiredExtensions.begin(), kAcceptedRequiredExtensions.end(), ext) !=
                            kAcceptedRequiredExtensions.end();
      if (!accepted) {
        if (ext == "KHR_draco_mesh_compression")
          Fail(
              "requires KHR_draco_mesh_compression (Draco-compressed meshes are not supported; "
              "decompress the file first, e.g. with gltf-transform)");
        Fail(fmt::format("requires unsupported extension {}", ext));
      }
    }
  }

  void VisitNode(int n, const glm::dmat4& parent, int depth) {
    const std::string where = fmt::format("nodes[{}]", n);
    if (onPath_[std::size_t(n)])
      Fail(fmt::format("{}: recursive node hierarchy (the node is its own ancestor)", where));
    if (depth > kMaxNodeDepth) Fail(fmt::format("{}: node hierarchy deeper than {} levels", where, kMaxNodeDepth));
    if (++nodeVisits_ > kMaxNodeVisits)
      Fail(fmt::format("node graph expands to more than {} node visits (nodes shared along too many paths)",
                       kMaxNodeVisits));
    const tinygltf::Node& node = model_.nodes[std::size_t(n)];
    const glm::dmat4 world = parent * LocalTransform(node, where);
    if (!AllFinite(world)) Fail(fmt::format("{}: world transform is not finite", where));
    const std::string label = node.name.empty() ? where : node.name;

    if (node.mesh >= 0) {
      if (node.mesh >= int(model_.meshes.size())) Fail(fmt::format("{}: mesh {} does not exist", where, node.mesh));
      const tinygltf::Mesh& mesh = model_.meshes[std::size_t(node.mesh)];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        const int m = MeshFor(node.mesh, int(p));
        if (m >= 0) scene_.instances.push_back(Instance{m, world, label});
      }
    } else if (node.mesh < -1) {
      Fail(fmt::format("{}: mesh {} does not exist", where, node.mesh));
    }
    if (node.camera >= 0)
      AddCamera(node.camera, world, where);
    else if (node.camera < -1)
      Fail(fmt::format("{}: camera {} does not exist", where, node.camera));

    onPath_[std::size_t(n)] = 1;
    for (std::size_t c = 0; c < node.children.size(); ++c) {
      const int child = node.children[c];
      if (child < 0 || child >= int(model_.nodes.size()))
        Fail(fmt::format("{}.children[{}]: node {} does not exist", where, c, child));
      VisitNode(child, world, depth + 1);
    }
    onPath_[std::size_t(n)] = 0;
  }

  // The node's matrix, or T * R * S (glTF 2.0 spec, 3.5.2 "Transformations"), in double.
  glm::dmat4 LocalTransform(const tinygltf::Node& node, const std::string& where) const {
    glm::dmat4 local(1.0);
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16) Fail(fmt::format("{}.matrix has {} values, not 16", where, node.matrix.size()));
      local = glm::make_mat4(node.matrix.data());  // column-major, as glTF stores it
    } else {
      glm::dvec3 t(0.0), s(1.0);
      glm::dquat r(1.0, 0.0, 0.0, 0.0);
      if (!node.translation.empty()) {
        if (node.translation.size() != 3)
          Fail(fmt::format("{}.translation has {} values, not 3", where, node.translation.size()));
        t = glm::dvec3(node.translation[0], node.translation[1], node.translation[2]);
      }
      if (!node.rotation.empty()) {
        if (node.rotation.size() != 4)
          Fail(fmt::format("{}.rotation has {} values, not 4", where, node.rotation.size()));
        // glTF stores (x, y, z, w); glm's constructor takes (w, x, y, z).
        r = glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        const double len = glm::length(r);
        if (!(len > 0.0) || !std::isfinite(len)) Fail(fmt::format("{}.rotation is not a valid quaternion", where));
        r = r / len;  // exporters write unit quaternions to ~1e-7; renormalise in double
      }
      if (!node.scale.empty()) {
        if (node.scale.size() != 3) Fail(fmt::format("{}.scale has {} values, not 3", where, node.scale.size()));
        s = glm::dvec3(node.scale[0], node.scale[1], node.scale[2]);
      }
      local = glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(r) * glm::scale(glm::dmat4(1.0), s);
    }
    if (!AllFinite(local)) Fail(fmt::format("{}: transform is not finite", where));
    return local;
  }

  void AddCamera(int c, const glm::dmat4& world, const std::string& where) {
    if (c >= int(model_.cameras.size())) Fail(fmt::format("{}: camera {} does not exist", where, c));
    const tinygltf::Camera& cam = model_.cameras[std::size_t(c)];
    const std::string cw = fmt::format("cameras[{}]", c);
    ModelCamera mc;
    mc.name = cam.name.empty() ? cw : cam.name;
    if (!RemoveScale(world, &mc.cameraToWorld))
      Fail(fmt::format("{}: the transform of the node carrying {} is singular", where, cw));
    if (cam.type == "perspective") {
      mc.projection = Projection::kPerspective;
      mc.yfovRad = cam.perspective.yfov;
      if (!(mc.yfovRad > 0.0 && mc.yfovRad < glm::pi<double>()))
        Fail(fmt::format("{}.perspective.yfov = {} is outside (0, pi)", cw, mc.yfovRad));
      if (std::isfinite(cam.perspective.aspectRatio) && cam.perspective.aspectRatio > 0.0)
        mc.aspect = cam.perspective.aspectRatio;
    } else if (cam.type == "orthographic") {
      mc.projection = Projection::kOrthographic;
      const double xmag = std::fabs(cam.orthographic.xmag), ymag = std::fabs(cam.orthographic.ymag);
      if (!(ymag > 0.0 && std::isfinite(ymag)))
        Fail(fmt::format("{}.orthographic.ymag = {} must be finite and non-zero", cw, cam.orthographic.ymag));
      mc.orthoHeight = 2.0 * ymag;  // ymag is the half height (glTF 2.0 spec, 3.10.3)
      if (xmag > 0.0 && std::isfinite(xmag)) mc.aspect = xmag / ymag;
    } else {
      Fail(fmt::format("{}.type '{}' is neither perspective nor orthographic", cw, cam.type));
    }
    scene_.cameras.push_back(std::move(mc));
  }

  // Validates `count` elements of `elemSize` bytes at `byteOffset` in bufferViews[view] and returns
  // a pointer to the first; *stride gets the view's byteStride (or elemSize when tightly packed,
  // or always when `packed`, as sparse arrays are).
  const unsigned char* Span(int view, std::size_t byteOffset, std::size_t count, std::size_t elemSize, bool packed,
                            std::size_t* stride, const std::string& aw) const {
    if (view < 0 || view >= int(model_.bufferViews.size()))
      Fail(fmt::format("{}: bufferView {} does not exist", aw, view));
    const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(view)];
    const std::string bw = fmt::format("bufferViews[{}]", view);
    if (bv.buffer < 0 || bv.buffer >= int(model_.buffers.size()))
      Fail(fmt::format("{}: buffer {} does not exist", bw, bv.buffer));
    const std::vector<unsigned char>& data = model_.buffers[std::size_t(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
      Fail(fmt::format("{}: bytes [{}, {}) lie outside buffers[{}] ({} bytes)", bw, bv.byteOffset,
                       std::uint64_t(bv.byteOffset) + bv.byteLength, bv.buffer, data.size()));
    *stride = (bv.byteStride != 0 && !packed) ? bv.byteStride : elemSize;
    if (*stride < elemSize)
      Fail(fmt::format("{}: byteStride {} is smaller than one element ({} bytes)", bw, *stride, elemSize));
    if (count > 0) {
      // Compared by division so that a huge count cannot wrap the product around.
      const bool fits = byteOffset <= bv.byteLength && elemSize <= bv.byteLength - byteOffset &&
                        count - 1 <= (bv.byteLength - byteOffset - elemSize) / *stride;
      if (!fits)
        Fail(fmt::format("{}: {} elements of {} bytes from byte {} do not fit in {} ({} bytes)", aw, count, elemSize,
                         byteOffset, bw, bv.byteLength));
    }
    return data.data() + bv.byteOffset + byteOffset;
  }

  // Validates accessor `a` for reading elements of `expectedType`. Sparse accessors are
  // materialised once into a dense copy (glTF 2.0 spec, 3.6.2.3 "Sparse accessors").
  AccessorView View(int a, int expectedType, const std::string& where) {
    if (a < 0 || a >= int(model_.accessors.size())) Fail(fmt::format("{}: accessor {} does not exist", where, a));
    const tinygltf::Accessor& acc = model_.accessors[std::size_t(a)];
    const std::string aw = fmt::format("{} (accessors[{}])", where, a);
    if (acc.type != expectedType)
      Fail(fmt::format("{}: type {} where {} components are expected", aw, ComponentCount(acc.type),
                       ComponentCount(expectedType)));
    const int compSize = ComponentSize(acc.componentType);
    if (compSize == 0) Fail(fmt::format("{}: unsupported componentType {}", aw, acc.componentType));
    AccessorView v;
    v.count = acc.count;
    v.componentType = acc.componentType;
    v.components = ComponentCount(expectedType);
    v.normalized = acc.normalized;
    const std::size_t elemSize = std::size_t(compSize) * std::size_t(v.components);
    if (acc.bufferView < 0) {  // zeros
      if (v.count > kMaxZeroAccessorCount)
        Fail(fmt::format("{}: {} elements without a bufferView exceed the limit of {}", aw, v.count,
                         kMaxZeroAccessorCount));
    } else {
      v.base = Span(acc.bufferView, acc.byteOffset, v.count, elemSize, false, &v.stride, aw);
    }
    if (!acc.sparse.isSparse) return v;

    auto cached = dense_.find(a);
    if (cached == dense_.end()) {
      std::vector<unsigned char> dense(v.count * elemSize, 0);
      for (std::size_t i = 0; v.base != nullptr && i < v.count; ++i)
        std::memcpy(dense.data() + i * elemSize, v.base + i * v.stride, elemSize);
      const auto& sp = acc.sparse;
      if (sp.count < 0 || std::size_t(sp.count) > v.count)
        Fail(fmt::format("{}: sparse.count {} exceeds the accessor's {} elements", aw, sp.count, v.count));
      const int idxType = sp.indices.componentType;
      if (idxType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && idxType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          idxType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        Fail(fmt::format("{}: sparse.indices.componentType {} is not an unsigned integer type", aw, idxType));
      AccessorView iv;
      iv.componentType = idxType;
      iv.count = std::size_t(sp.count);
      iv.base = Span(sp.indices.bufferView, std::size_t(std::max(sp.indices.byteOffset, 0)), iv.count,
                     std::size_t(ComponentSize(idxType)), true, &iv.stride, aw + ".sparse.indices");
      std::size_t valueStride = 0;
      const unsigned char* values = Span(sp.values.bufferView, std::size_t(std::max(sp.values.byteOffset, 0)), iv.count,
                                         elemSize, true, &valueStride, aw + ".sparse.values");
      for (std::size_t k = 0; k < iv.count; ++k) {
        const std::uint32_t target = ReadIndex(iv, k);
        if (target >= v.count) Fail(fmt::format("{}: sparse index {} out of range ({} elements)", aw, target, v.count));
        std::memcpy(dense.data() + std::size_t(target) * elemSize, values + k * valueStride, elemSize);
      }
      cached = dense_.emplace(a, std::move(dense)).first;
    }
    v.base = cached->second.data();
    v.stride = elemSize;
    if (v.count == 0) v.base = nullptr;
    return v;
  }

  // Material index for glTF material g (-1: glTF's default material, single-sided and opaque).
  int MaterialFor(int g, const std::string& where) {
    auto it = materialOf_.find(g);
    if (it != materialOf_.end()) return it->second;
    Material m;
    if (g < 0) {
      m.name = "default";
      m.doubleSided = false;  // glTF 2.0 spec, 3.9.6: the default material is single-sided
    } else {
      if (g >= int(model_.materials.size())) Fail(fmt::format("{}: material {} does not exist", where, g));
      const tinygltf::Material& gm = model_.materials[std::size_t(g)];
      const std::string mw = fmt::format("materials[{}]", g);
      m.name = gm.name.empty() ? mw : gm.name;
      m.doubleSided = gm.doubleSided;
      if (gm.alphaMode == "OPAQUE")
        m.alphaMode = AlphaMode::kOpaque;
      else if (gm.alphaMode == "MASK")
        m.alphaMode = AlphaMode::kMask;
      else if (gm.alphaMode == "BLEND")
        m.alphaMode = AlphaMode::kBlend;
      else
        Fail(fmt::format("{}.alphaMode '{}' is not OPAQUE, MASK or BLEND", mw, gm.alphaMode));
      if (!std::isfinite(gm.alphaCutoff) || gm.alphaCutoff < 0.0)
        Fail(fmt::format("{}.alphaCutoff = {} must be finite and >= 0", mw, gm.alphaCutoff));
      m.alphaCutoff = float(gm.alphaCutoff);
      const std::vector<double>& f = gm.pbrMetallicRoughness.baseColorFactor;
      if (f.size() != 4)
        Fail(fmt::format("{}.pbrMetallicRoughness.baseColorFactor has {} values, not 4", mw, f.size()));
      if (!std::isfinite(f[3])) Fail(fmt::format("{}.pbrMetallicRoughness.baseColorFactor alpha is not finite", mw));
      m.baseAlpha = float(std::clamp(f[3], 0.0, 1.0));
      const tinygltf::TextureInfo& ti = gm.pbrMetallicRoughness.baseColorTexture;
      // Only a mask needs its texture: opaque and blended materials are opaque to rays.
      if (m.alphaMode == AlphaMode::kMask && ti.index >= 0) {
        const std::string tw = mw + ".pbrMetallicRoughness.baseColorTexture";
        if (ti.texCoord < 0) Fail(fmt::format("{}.texCoord = {} is negative", tw, ti.texCoord));
        m.texCoordSet = ti.texCoord;
        m.alphaTexture = TextureFor(ti.index, tw);
        if (ti.extensions.count("KHR_texture_transform") != 0)
          Warn(fmt::format("{}: {}: KHR_texture_transform is ignored for the alpha mask", file_, tw));
      } else if (ti.index < -1) {
        Fail(fmt::format("{}.pbrMetallicRoughness.baseColorTexture.index {} does not exist", mw, ti.index));
      }
    }
    const int index = int(scene_.materials.size());
    scene_.materials.push_back(std::move(m));
    materialOf_[g] = index;
    return index;
  }

  // Decodes the alpha of textures[t] once per texture.
  int TextureFor(int t, const std::string& where) {
    auto it = textureOf_.find(t);
    if (it != textureOf_.end()) return it->second;
    if (t >= int(model_.textures.size())) Fail(fmt::format("{}: texture {} does not exist", where, t));
    const tinygltf::Texture& tex = model_.textures[std::size_t(t)];
    const std::string tw = fmt::format("textures[{}]", t);
    if (tex.source < 0 || tex.source >= int(model_.images.size()))
      Fail(fmt::format("{}: image {} does not exist (extension-only image sources are not supported)", tw, tex.source));
    bool repeat = true;
    if (tex.sampler >= 0) {
      if (tex.sampler >= int(model_.samplers.size()))
        Fail(fmt::format("{}: sampler {} does not exist", tw, tex.sampler));
      const tinygltf::Sampler& s = model_.samplers[std::size_t(tex.sampler)];
      const bool clampS = s.wrapS == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
      const bool clampT = s.wrapT == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
      // AlphaTexture has one wrap mode for both axes, and no mirroring.
      repeat = !(clampS && clampT);
      if (clampS != clampT || s.wrapS == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ||
          s.wrapT == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT)
        Warn(fmt::format("{}: samplers[{}]: wrap modes ({}, {}) approximated by {} on both axes", file_, tex.sampler,
                         s.wrapS, s.wrapT, repeat ? "repeat" : "clamp-to-edge"));
    }
    const int im = tex.source;
    const tinygltf::Image& image = model_.images[std::size_t(im)];
    const std::string iw = fmt::format("images[{}]", im);
    AlphaTexture alpha;
    if (image.bufferView >= 0) {
      if (image.bufferView >= int(model_.bufferViews.size()))
        Fail(fmt::format("{}: bufferView {} does not exist", iw, image.bufferView));
      const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(image.bufferView)];
      if (bv.buffer < 0 || bv.buffer >= int(model_.buffers.size()))
        Fail(fmt::format("{}: buffer {} does not exist", iw, bv.buffer));
      const std::vector<unsigned char>& data = model_.buffers[std::size_t(bv.buffer)].data;
      if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
        Fail(fmt::format("{}: bufferViews[{}] lies outside its buffer", iw, image.bufferView));
      alpha = LoadAlphaTextureFromMemory(fmt::format("{}#{}", file_, iw), data.data() + bv.byteOffset, bv.byteLength);
    } else if (!image.image.empty()) {
      const bool dataUri = image.uri.empty();  // tinygltf records uri only for external files
      const std::string name =
          dataUri ? fmt::format("{}#{}", file_, iw) : fmt::format("{}#{} ({})", file_, iw, image.uri);
      alpha = LoadAlphaTextureFromMemory(name, image.image.data(), image.image.size());
    } else {
      Fail(fmt::format("{}: image '{}' is missing or empty", iw, image.uri));
    }
    alpha.wrapRepeat = repeat;
    const int index = int(scene_.textures.size());
    scene_.textures.push_back(std::move(alpha));
    textureOf_[t] = index;
    return index;
  }

  // Scene mesh for (mesh, primitive), built on first use; -1 if the primitive has no triangles.
  int MeshFor(int mi, int pi) {
    const auto key = std::make_pair(mi, pi);
    auto it = meshOf_.find(key);
    if (it != meshOf_.end()) return it->second;
    const int index = BuildMesh(mi, pi);
    meshOf_[key] = index;
    return index;
  }

  int BuildMesh(int mi, int pi) {
    const tinygltf::Mesh& gmesh = model_.meshes[std::size_t(mi)];
    const tinygltf::Primitive& prim = gmesh.primitives[std::size_t(pi)];
    const std::string where = fmt::format("meshes[{}].primitives[{}]", mi, pi);
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;  // spec default: 4
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN)
        Fail(fmt::format("{}: unknown mode {}", where, mode));
      if (skippedPrimitives_++ == 0) firstSkipped_ = where;
      return -1;
    }
    if (prim.extensions.count("KHR_draco_mesh_compression") != 0)
      Fail(fmt::format("{}: Draco-compressed primitives are not supported", where));
    if (!prim.targets.empty() && skippedMorph_++ == 0)
      Warn(fmt::format("{}: {}: morph targets are ignored (the base shape is used)", file_, where));

    auto attribute = [&](const std::string& name) {
      auto a = prim.attributes.find(name);
      return a == prim.attributes.end() ? -2 : a->second;
    };
    const int posAcc = attribute("POSITION");
    if (posAcc == -2) Fail(fmt::format("{}: no POSITION attribute", where));
    const AccessorView pos = View(posAcc, TINYGLTF_TYPE_VEC3, where + ".attributes.POSITION");
    const std::size_t nv = pos.count;
    if (nv > std::size_t(UINT32_MAX)) Fail(fmt::format("{}: {} vertices exceed 32-bit indices", where, nv));

    Mesh mesh;
    mesh.name = (gmesh.name.empty() ? fmt::format("meshes[{}]", mi) : gmesh.name) + fmt::format("#{}", pi);
    mesh.material = MaterialFor(prim.material, where);
    mesh.positions.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const glm::vec3 p(ReadComponent(pos, i, 0), ReadComponent(pos, i, 1), ReadComponent(pos, i, 2));
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        Fail(fmt::format("{}: POSITION[{}] = ({}, {}, {}) is not finite", where, i, p.x, p.y, p.z));
      mesh.positions[i] = p;
    }

    // Triangles: glTF 2.0 spec, 3.7.2.1 "Topology types" gives the exact vertex order per mode.
    std::vector<std::uint32_t> idx;
    if (prim.indices >= 0) {
      const AccessorView iv = View(prim.indices, TINYGLTF_TYPE_SCALAR, where + ".indices");
      if (iv.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          iv.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          iv.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        Fail(fmt::format("{}.indices: componentType {} is not an unsigned integer type", where, iv.componentType));
      idx.resize(iv.count);
      for (std::size_t i = 0; i < iv.count; ++i) {
        idx[i] = ReadIndex(iv, i);
        if (idx[i] >= nv) Fail(fmt::format("{}: index {} out of range ({} vertices)", where, idx[i], nv));
      }
    } else if (prim.indices < -1) {
      Fail(fmt::format("{}.indices: accessor {} does not exist", where, prim.indices));
    } else {
      idx.resize(nv);
      for (std::size_t i = 0; i < nv; ++i) idx[i] = std::uint32_t(i);
    }
    const std::size_t n = idx.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (n % 3 != 0)
        Fail(fmt::format("{}: {} {} is not a multiple of 3 for TRIANGLES", where, n,
                         prim.indices >= 0 ? "indices" : "vertices"));
      mesh.triangles.reserve(n / 3);
      for (std::size_t i = 0; i + 2 < n; i += 3) mesh.triangles.emplace_back(idx[i], idx[i + 1], idx[i + 2]);
    } else if (n >= 3) {
      mesh.triangles.reserve(n - 2);
      for (std::size_t i = 0; i + 2 < n; ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)  // {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
          mesh.triangles.emplace_back(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]);
        else  // fan: {v_{i+1}, v_{i+2}, v_0}
          mesh.triangles.emplace_back(idx[i + 1], idx[i + 2], idx[0]);
      }
    }

    const int nrmAcc = attribute("NORMAL");
    if (nrmAcc != -2) {
      const AccessorView nrm = View(nrmAcc, TINYGLTF_TYPE_VEC3, where + ".attributes.NORMAL");
      if (nrm.count != nv) Fail(fmt::format("{}: NORMAL has {} elements, POSITION has {}", where, nrm.count, nv));
      mesh.normals.resize(nv);
      for (std::size_t i = 0; i < nv; ++i)
        mesh.normals[i] = glm::vec3(ReadComponent(nrm, i, 0), ReadComponent(nrm, i, 1), ReadComponent(nrm, i, 2));
      loader_detail::RepairNormals(&mesh, file_, where);
    }

    const Material& mat = scene_.materials[std::size_t(mesh.material)];
    if (mat.IsMasked() && mat.alphaTexture >= 0) {
      const std::string set = fmt::format("TEXCOORD_{}", mat.texCoordSet);
      const int uvAcc = attribute(set);
      if (uvAcc == -2)
        Fail(fmt::format("{}: material '{}' masks with {}, which the primitive lacks", where, mat.name, set));
      const AccessorView uv = View(uvAcc, TINYGLTF_TYPE_VEC2, where + ".attributes." + set);
      if (uv.count != nv) Fail(fmt::format("{}: {} has {} elements, POSITION has {}", where, set, uv.count, nv));
      mesh.uvs.resize(nv);
      for (std::size_t i = 0; i < nv; ++i) {
        glm::vec2 t(ReadComponent(uv, i, 0), ReadComponent(uv, i, 1));
        if (!std::isfinite(t.x) || !std::isfinite(t.y)) t = glm::vec2(0.0f);
        mesh.uvs[i] = t;
      }
    }
    // Other attributes must agree in length too; a shorter one signals a damaged file.
    for (const auto& [name, a] : prim.attributes) {
      if (a < 0 || a >= int(model_.accessors.size()))
        Fail(fmt::format("{}.attributes.{}: accessor {} does not exist", where, name, a));
      if (model_.accessors[std::size_t(a)].count != nv)
        Fail(fmt::format("{}: {} has {} elements, POSITION has {}", where, name, model_.accessors[std::size_t(a)].count,
                         nv));
    }

    const int index = int(scene_.meshes.size());
    scene_.meshes.push_back(std::move(mesh));
    return index;
  }

  std::string file_;
  const tinygltf::Model& model_;
  Scene scene_;
  std::vector<std::uint8_t> onPath_;
  std::size_t nodeVisits_ = 0;
  std::map<std::pair<int, int>, int> meshOf_;
  std::map<int, int> materialOf_;
  std::map<int, int> textureOf_;
  std::map<int, std::vector<unsigned char>> dense_;  // materialised sparse accessors
  std::size_t skippedPrimitives_ = 0;
  std::string firstSkipped_;
  std::size_t skippedMorph_ = 0;
};

}  // namespace

Scene LoadGltf(const std::string& path) {
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw Error(fmt::format("{}: cannot open file", path));
  char magic[4] = {0, 0, 0, 0};
  probe.read(magic, 4);
  probe.close();
  const bool binary = std::memcmp(magic, "glTF", 4) == 0;

  tinygltf::TinyGLTF gltf;
  gltf.SetImageLoader(&KeepEncodedImage, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    ok =
        binary ? gltf.LoadBinaryFromFile(&model, &err, &warn, path) : gltf.LoadASCIIFromFile(&model, &err, &warn, path);
  } catch (const std::exception& e) {
    throw Error(fmt::format("{}: {}", path, e.what()));
  }
  if (!ok) {
    if (err.empty()) err = "tinygltf could not parse the file";
    throw Error(fmt::format("{}: {}", path, OneLine(err)));
  }
  if (!warn.empty()) Warn(fmt::format("{}: {}", path, OneLine(warn)));
  return Loader(path, model).Run();
}

}  // namespace ao
