// glTF loader tests: small models written by the tests themselves (JSON with base64 data-URI
// buffers, and .glb files assembled here), checked against hand-computed triangles, world
// positions, cameras and materials; plus the real 2 Cylinder Engine from ../shared/scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "support.h"

namespace ao {
namespace {

using nlohmann::json;

constexpr int kByte = 5120, kUByte = 5121, kUShort = 5123, kUInt = 5125, kFloat = 5126;

std::string Base64(const std::vector<std::uint8_t>& data) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < data.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t(data[i]) << 16) | (std::uint32_t(data[i + 1]) << 8) | data[i + 2];
    for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
  }
  if (i + 1 == data.size()) {
    const std::uint32_t v = std::uint32_t(data[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == data.size()) {
    const std::uint32_t v = (std::uint32_t(data[i]) << 16) | (std::uint32_t(data[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// Assembles a glTF document with one binary buffer.
class GltfBuilder {
 public:
  GltfBuilder() {
    doc_["asset"] = {{"version", "2.0"}};
    for (const char* k :
         {"accessors", "bufferViews", "meshes", "nodes", "materials", "textures", "images", "samplers", "cameras"})
      doc_[k] = json::array();
  }

  template <class T>
  int View(const std::vector<T>& values, int stride = 0) {
    Align();
    const std::size_t offset = bin_.size();
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(values.data());
    bin_.insert(bin_.end(), bytes, bytes + values.size() * sizeof(T));
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}};
    if (stride > 0) v["byteStride"] = stride;
    doc_["bufferViews"].push_back(v);
    return int(doc_["bufferViews"].size()) - 1;
  }
  int Accessor(int view, int componentType, const char* type, std::size_t count, std::size_t byteOffset = 0,
               bool normalized = false) {
    json a = {{"bufferView", view},
              {"componentType", componentType},
              {"type", type},
              {"count", count},
              {"byteOffset", byteOffset}};
    if (normalized) a["normalized"] = true;
    doc_["accessors"].push_back(a);
    return int(doc_["accessors"].size()) - 1;
  }
  int Vec3(const std::vector<float>& xyz) { return Accessor(View(xyz), kFloat, "VEC3", xyz.size() / 3); }
  int Vec2(const std::vector<float>& uv) { return Accessor(View(uv), kFloat, "VEC2", uv.size() / 2); }
  template <class T>
  int Indices(const std::vector<T>& idx, int componentType) {
    return Accessor(View(idx), componentType, "SCALAR", idx.size());
  }
  int Mesh(json primitives) {
    doc_["meshes"].push_back({{"primitives", primitives}});
    return int(doc_["meshes"].size()) - 1;
  }
  int Node(json node) {
    doc_["nodes"].push_back(node);
    return int(doc_["nodes"].size()) - 1;
  }
  void SceneRoots(json roots) {
    doc_["scenes"] = json::array({{{"nodes", roots}}});
    doc_["scene"] = 0;
  }
  json& Doc() { return doc_; }
  std::vector<std::uint8_t>& Bin() { return bin_; }

  // .gltf with the buffer as a base64 data URI.
  std::string WriteGltf(const std::string& path) {
    json d = doc_;
    d["buffers"] =
        json::array({{{"byteLength", bin_.size()}, {"uri", "data:application/octet-stream;base64," + Base64(bin_)}}});
    std::ofstream(path) << d.dump(1);
    return path;
  }
  // .glb: 12-byte header, JSON chunk (space-padded), BIN chunk (zero-padded); glTF 2.0 spec 4.4.
  std::string WriteGlb(const std::string& path) {
    json d = doc_;
    Align();
    d["buffers"] = json::array({{{"byteLength", bin_.size()}}});
    std::string text = d.dump();
    while (text.size() % 4 != 0) text += ' ';
    std::vector<std::uint8_t> out;
    auto u32 = [&out](std::uint32_t v) {
      for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(v >> (8 * k)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(std::uint32_t(12 + 8 + text.size() + 8 + bin_.size()));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    u32(std::uint32_t(bin_.size()));
    u32(0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin_.begin(), bin_.end());
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
    return path;
  }

 private:
  void Align() {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
  }
  json doc_;
  std::vector<std::uint8_t> bin_;
};

// A unit quad in the xy plane: 4 vertices, triangles (0,1,2) and (0,2,3).
const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};

std::vector<glm::uvec3> Tris(std::initializer_list<glm::uvec3> t) { return t; }

TEST(LoaderGltf, EveryIndexTypeAndNonIndexed) {
  const std::string dir = test::ScratchDir("loader_gltf_index_types");
  GltfBuilder b;
  const int pos = b.Vec3(kQuad);
  const int i8 = b.Indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}, kUByte);
  const int i16 = b.Indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}, kUShort);
  const int i32 = b.Indices(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}, kUInt);
  const int flat = b.Vec3({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0});
  b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", i8}},
          {{"attributes", {{"POSITION", pos}}}, {"indices", i16}},
          {{"attributes", {{"POSITION", pos}}}, {"indices", i32}},
          {{"attributes", {{"POSITION", flat}}}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/index_types.gltf"));
  ASSERT_EQ(s.meshes.size(), 4u);
  ASSERT_EQ(s.instances.size(), 4u);
  for (int m = 0; m < 3; ++m) {
    EXPECT_EQ(s.meshes[m].triangles, Tris({{0, 1, 2}, {0, 2, 3}})) << "primitive " << m;
    ASSERT_EQ(s.meshes[m].positions.size(), 4u);
    EXPECT_EQ(s.meshes[m].positions[2], glm::vec3(1, 1, 0));
  }
  EXPECT_EQ(s.meshes[3].triangles, Tris({{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(s.meshes[3].positions[4], glm::vec3(1, 1, 0));
  EXPECT_EQ(s.TriangleCount(), 8u);
}

TEST(LoaderGltf, StripAndFanGiveTheSpecTriangleOrder) {
  const std::string dir = test::ScratchDir("loader_gltf_strip_fan");
  GltfBuilder b;
  const int pos = b.Vec3({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0});
  const int idx = b.Indices(std::vector<std::uint16_t>{4, 3, 2, 1, 0}, kUShort);
  b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"mode", 5}},
          {{"attributes", {{"POSITION", pos}}}, {"mode", 6}},
          {{"attributes", {{"POSITION", pos}}}, {"mode", 5}, {"indices", idx}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/strip_fan.gltf"));
  ASSERT_EQ(s.meshes.size(), 3u);
  // glTF 2.0 spec 3.7.2.1: strip p_i = {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}, fan p_i = {v_{i+1}, v_{i+2}, v_0}.
  EXPECT_EQ(s.meshes[0].triangles, Tris({{0, 1, 2}, {1, 3, 2}, {2, 3, 4}}));
  EXPECT_EQ(s.meshes[1].triangles, Tris({{1, 2, 0}, {2, 3, 0}, {3, 4, 0}}));
  EXPECT_EQ(s.meshes[2].triangles, Tris({{4, 3, 2}, {3, 1, 2}, {2, 1, 0}}));
}

TEST(LoaderGltf, InterleavedStrideOffsetAndNormalizedAttributes) {
  const std::string dir = test::ScratchDir("loader_gltf_stride");
  GltfBuilder b;
  // Interleaved: position (3 floats) then normal (3 floats), 24-byte stride.
  const std::vector<float> inter = {0, 0, 0, 0, 0, 2, 1, 0, 0, 0, 0, 3, 0, 1, 0, 0, 0, 0.5f};
  const int view = b.View(inter, 24);
  const int pos = b.Accessor(view, kFloat, "VEC3", 3, 0);
  const int nrm = b.Accessor(view, kFloat, "VEC3", 3, 12);
  // Normalised signed bytes as in KHR_mesh_quantization: -127 -> -1 and -128 clamps to -1.
  const int qpos =
      b.Accessor(b.View(std::vector<std::int8_t>{127, 0, 0, 0, -128, 0, 0, 0, 64, 0}), kByte, "VEC3", 3, 0, true);
  b.Doc()["extensionsUsed"] = {"KHR_mesh_quantization"};
  b.Doc()["extensionsRequired"] = {"KHR_mesh_quantization"};
  b.Mesh({{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}}, {{"attributes", {{"POSITION", qpos}}}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGlb(dir + "/stride.glb"));
  ASSERT_EQ(s.meshes.size(), 2u);
  const Mesh& m = s.meshes[0];
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(m.positions[2], glm::vec3(0, 1, 0));
  ASSERT_EQ(m.normals.size(), 3u);
  for (const glm::vec3& n : m.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));  // normalised on load
  const Mesh& q = s.meshes[1];
  EXPECT_EQ(q.positions[0], glm::vec3(1, 0, 0));
  EXPECT_EQ(q.positions[1], glm::vec3(0, -1, 0));
  EXPECT_EQ(q.positions[2], glm::vec3(0, 0, 64.0f / 127.0f));
}

glm::dvec3 World(const Scene& s, const Instance& inst, std::size_t v) {
  return glm::dvec3(inst.objectToWorld * glm::dvec4(glm::dvec3(s.meshes[std::size_t(inst.mesh)].positions[v]), 1.0));
}

void ExpectNear(const glm::dvec3& a, const glm::dvec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(LoaderGltf, HierarchyWithMatrixAndTrs) {
  const std::string dir = test::ScratchDir("loader_gltf_hierarchy");
  GltfBuilder b;
  const int pos = b.Vec3({1, 0, 0, 0, 1, 0, 0, 0, 1});
  b.Mesh({{{"attributes", {{"POSITION", pos}}}}});
  const double h = std::sqrt(0.5);
  // Child: T = (0.5, 0, 0), R = 90 deg about z, S = (1, 3, 1).
  const int child =
      b.Node({{"mesh", 0}, {"translation", {0.5, 0, 0}}, {"rotation", {0, 0, h, h}}, {"scale", {1, 3, 1}}});
  // Parent: uniform scale 2 then translation (1.25, -2, 3), as a column-major matrix.
  const int parent = b.Node({{"children", {child}}, {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1.25, -2, 3, 1}}});
  b.SceneRoots({parent});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/hierarchy.gltf"));
  ASSERT_EQ(s.instances.size(), 1u);
  // By hand: (1,0,0) -S-> (1,0,0) -R-> (0,1,0) -T-> (0.5,1,0) -parent-> (2.25, 0, 3).
  // (0,1,0) -S-> (0,3,0) -R-> (-3,0,0) -T-> (-2.5,0,0) -parent-> (-3.75, -2, 3).
  // (0,0,1) -> (0,0,1) -> (0,0,1) -> (0.5,0,1) -> (2.25, -2, 5).
  // Tolerance: the quaternion's sqrt(0.5) is rounded once in the JSON text (~1e-16 relative).
  ExpectNear(World(s, s.instances[0], 0), {2.25, 0, 3}, 1e-12);
  ExpectNear(World(s, s.instances[0], 1), {-3.75, -2, 3}, 1e-12);
  ExpectNear(World(s, s.instances[0], 2), {2.25, -2, 5}, 1e-12);
}

TEST(LoaderGltf, SharedMeshIsOneMeshWithTwoInstances) {
  const std::string dir = test::ScratchDir("loader_gltf_instances");
  GltfBuilder b;
  const int pos = b.Vec3(kQuad);
  const int idx = b.Indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}, kUShort);
  b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}});
  const int a = b.Node({{"mesh", 0}, {"name", "left"}, {"translation", {-3, 0, 0}}});
  const int c = b.Node({{"mesh", 0}, {"name", "right"}, {"translation", {3, 0, 0}}});
  b.SceneRoots({a, c});
  const Scene s = LoadGltf(b.WriteGlb(dir + "/instances.glb"));
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.instances.size(), 2u);
  EXPECT_EQ(s.instances[0].mesh, 0);
  EXPECT_EQ(s.instances[1].mesh, 0);
  EXPECT_EQ(s.instances[0].node, "left");
  EXPECT_EQ(s.TriangleCount(), 4u);
  ExpectNear(World(s, s.instances[0], 1), {-2, 0, 0}, 0.0);
  ExpectNear(World(s, s.instances[1], 1), {4, 0, 0}, 0.0);
}

TEST(LoaderGltf, CamerasOnTransformedNodes) {
  const std::string dir = test::ScratchDir("loader_gltf_cameras");
  GltfBuilder b;
  b.Mesh({{{"attributes", {{"POSITION", b.Vec3(kQuad)}}},
           {"indices", b.Indices(std::vector<std::uint8_t>{0, 1, 2}, kUByte)}}});
  b.Doc()["cameras"] = {
      {{"type", "perspective"},
       {"name", "persp"},
       {"perspective", {{"yfov", 0.7}, {"aspectRatio", 1.5}, {"znear", 0.1}}}},
      {{"type", "orthographic"}, {"orthographic", {{"xmag", 3.0}, {"ymag", 1.5}, {"znear", 0.1}, {"zfar", 100.0}}}}};
  const double h = std::sqrt(0.5);
  // Rotation 90 deg about +y maps the view direction -z to -x; the scale of 2 must not leak in.
  const int cam0 =
      b.Node({{"camera", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, h, 0, h}}, {"scale", {2, 2, 2}}});
  const int cam1 = b.Node({{"camera", 1}, {"translation", {0, 0, 4}}});
  const int root = b.Node({{"children", {cam0, cam1}}, {"translation", {10, 0, 0}}});
  b.SceneRoots({b.Node({{"mesh", 0}}), root});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/cameras.gltf"));
  ASSERT_EQ(s.cameras.size(), 2u);
  const ModelCamera& p = s.cameras[0];
  EXPECT_EQ(p.name, "persp");
  EXPECT_EQ(p.projection, Projection::kPerspective);
  EXPECT_DOUBLE_EQ(p.yfovRad, 0.7);
  ASSERT_TRUE(p.aspect.has_value());
  EXPECT_DOUBLE_EQ(*p.aspect, 1.5);
  ExpectNear(glm::dvec3(p.cameraToWorld[3]), {11, 2, 3}, 1e-12);
  ExpectNear(-glm::dvec3(p.cameraToWorld[2]), {-1, 0, 0}, 1e-12);  // view direction
  ExpectNear(glm::dvec3(p.cameraToWorld[1]), {0, 1, 0}, 1e-12);    // up
  ExpectNear(glm::dvec3(p.cameraToWorld[0]), {0, 0, -1}, 1e-12);   // right = up x back
  const ModelCamera& o = s.cameras[1];
  EXPECT_EQ(o.projection, Projection::kOrthographic);
  EXPECT_DOUBLE_EQ(o.orthoHeight, 3.0);  // 2 * ymag
  ASSERT_TRUE(o.aspect.has_value());
  EXPECT_DOUBLE_EQ(*o.aspect, 2.0);  // xmag / ymag
  ExpectNear(glm::dvec3(o.cameraToWorld[3]), {10, 0, 4}, 0.0);
  ExpectNear(-glm::dvec3(o.cameraToWorld[2]), {0, 0, -1}, 0.0);
}

// Writes a 4x2 RGBA PNG whose alpha is (k*32 + 7)/255 at texel k (row-major from the top).
std::vector<float> WriteMaskPng(const std::string& path) {
  std::vector<std::uint8_t> px(4 * 2 * 4);
  std::vector<float> alpha(8);
  for (int k = 0; k < 8; ++k) {
    px[4 * k + 0] = std::uint8_t(200);
    px[4 * k + 1] = std::uint8_t(10 * k);
    px[4 * k + 2] = std::uint8_t(0);
    px[4 * k + 3] = std::uint8_t(k * 32 + 7);
    alpha[std::size_t(k)] = float(k * 32 + 7) / 255.0f;
  }
  test::WritePng8(path, 4, 2, 4, px);
  return alpha;
}

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

// Builds a model with a MASK material (texture on TEXCOORD_1, clamp sampler, cutoff 0.3, factor
// alpha 0.8) and a primitive with no material; the PNG is referenced, in a buffer view or a data URI.
enum class ImageSource { kFile, kBufferView, kDataUri };

GltfBuilder MaskModel(const std::string& png, ImageSource source) {
  GltfBuilder b;
  const int pos = b.Vec3(kQuad);
  const int uv0 = b.Vec2({0, 0, 0, 0, 0, 0, 0, 0});
  const int uv1 = b.Accessor(b.View(std::vector<std::uint16_t>{0, 0, 65535, 0, 65535, 32768, 0, 65535}), kUShort,
                             "VEC2", 4, 0, true);
  const int idx = b.Indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}, kUByte);
  b.Mesh({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}},
           {"indices", idx},
           {"material", 0}},
          {{"attributes", {{"POSITION", pos}}}, {"indices", idx}}});
  b.Doc()["materials"] = {
      {{"name", "leaves"},
       {"alphaMode", "MASK"},
       {"alphaCutoff", 0.3},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {1, 1, 1, 0.8}}, {"baseColorTexture", {{"index", 0}, {"texCoord", 1}}}}}}};
  b.Doc()["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
  b.Doc()["textures"] = {{{"sampler", 0}, {"source", 0}}};
  if (source == ImageSource::kBufferView) {
    const int view = b.View(ReadBytes(png));
    b.Doc()["images"] = {{{"bufferView", view}, {"mimeType", "image/png"}}};
  } else if (source == ImageSource::kDataUri) {
    b.Doc()["images"] = {{{"uri", "data:image/png;base64," + Base64(ReadBytes(png))}}};
  } else {
    b.Doc()["images"] = {{{"uri", std::filesystem::path(png).filename().string()}}};
  }
  b.SceneRoots({b.Node({{"mesh", 0}})});
  return b;
}

void CheckMaskScene(const Scene& s, const std::vector<float>& alpha) {
  ASSERT_EQ(s.meshes.size(), 2u);
  ASSERT_EQ(s.materials.size(), 2u);
  const Material& m = s.materials[std::size_t(s.meshes[0].material)];
  EXPECT_EQ(m.name, "leaves");
  EXPECT_TRUE(m.IsMasked());
  EXPECT_FLOAT_EQ(m.alphaCutoff, 0.3f);
  EXPECT_FLOAT_EQ(m.baseAlpha, 0.8f);
  EXPECT_EQ(m.texCoordSet, 1);
  EXPECT_FALSE(m.doubleSided);  // glTF default
  ASSERT_EQ(s.textures.size(), 1u);
  ASSERT_EQ(m.alphaTexture, 0);
  const AlphaTexture& t = s.textures[0];
  EXPECT_EQ(t.width, 4);
  EXPECT_EQ(t.height, 2);
  EXPECT_FALSE(t.wrapRepeat);
  ASSERT_EQ(t.alpha.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_FLOAT_EQ(t.alpha[k], alpha[k]) << "texel " << k;
  // The mesh carries TEXCOORD_1 (normalised u16), not TEXCOORD_0.
  const Mesh& mesh = s.meshes[0];
  ASSERT_EQ(mesh.uvs.size(), 4u);
  EXPECT_EQ(mesh.uvs[2], glm::vec2(1.0f, 32768.0f / 65535.0f));
  EXPECT_EQ(mesh.uvs[3], glm::vec2(0.0f, 1.0f));
  // Bottom-right texel (3, 1) through the clamp sampler.
  EXPECT_FLOAT_EQ(t.Sample(1.5f, 0.9f), alpha[7]);
  // The primitive without a material gets glTF's default material: opaque, single-sided.
  const Material& d = s.materials[std::size_t(s.meshes[1].material)];
  EXPECT_FALSE(d.IsMasked());
  EXPECT_FALSE(d.doubleSided);
  EXPECT_TRUE(s.meshes[1].uvs.empty());
  EXPECT_TRUE(s.HasAlphaMasks());
  EXPECT_TRUE(s.HasSingleSided());
}

TEST(LoaderGltf, MaskMaterialWithExternalPng) {
  const std::string dir = test::ScratchDir("loader_gltf_mask_file");
  const std::vector<float> alpha = WriteMaskPng(dir + "/mask.png");
  GltfBuilder b = MaskModel(dir + "/mask.png", ImageSource::kFile);
  CheckMaskScene(LoadGltf(b.WriteGltf(dir + "/mask.gltf")), alpha);
}

TEST(LoaderGltf, MaskMaterialWithPngInGlbBufferView) {
  const std::string dir = test::ScratchDir("loader_gltf_mask_glb");
  const std::vector<float> alpha = WriteMaskPng(dir + "/mask.png");
  GltfBuilder b = MaskModel(dir + "/mask.png", ImageSource::kBufferView);
  const std::string glb = b.WriteGlb(dir + "/mask.glb");
  std::filesystem::remove(dir + "/mask.png");  // must not be needed
  CheckMaskScene(LoadGltf(glb), alpha);
}

TEST(LoaderGltf, MaskMaterialWithPngDataUri) {
  const std::string dir = test::ScratchDir("loader_gltf_mask_uri");
  const std::vector<float> alpha = WriteMaskPng(dir + "/mask.png");
  GltfBuilder b = MaskModel(dir + "/mask.png", ImageSource::kDataUri);
  const std::string gltf = b.WriteGltf(dir + "/mask.gltf");
  std::filesystem::remove(dir + "/mask.png");  // must not be needed
  CheckMaskScene(LoadGltf(gltf), alpha);
}

TEST(LoaderGltf, DoubleSidedAndOpaqueMaterialsNeedNoTexture) {
  const std::string dir = test::ScratchDir("loader_gltf_double");
  GltfBuilder b;
  const int pos = b.Vec3(kQuad);
  b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"mode", 6}, {"material", 0}}});
  // An opaque material whose texture image is missing: the texture is never needed.
  b.Doc()["materials"] = {{{"doubleSided", true}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  b.Doc()["textures"] = {{{"source", 0}}};
  b.Doc()["images"] = {{{"uri", "absent.png"}}};
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/double.gltf"));
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_TRUE(s.materials[0].doubleSided);
  EXPECT_FALSE(s.HasSingleSided());
  EXPECT_FALSE(s.HasAlphaMasks());
  EXPECT_TRUE(s.textures.empty());
}

// Expects LoadGltf(path) to throw ao::Error whose message has the file name and `what`.
TEST(LoaderGltf, RefusesWhatItCannotHandle) {
  const std::string dir = test::ScratchDir("loader_gltf_refused");
  auto base = [] {
    GltfBuilder b;
    b.Mesh({{{"attributes", {{"POSITION", b.Vec3(kQuad)}}}, {"mode", 6}}});
    b.SceneRoots({b.Node({{"mesh", 0}})});
    return b;
  };
  {
    GltfBuilder b = base();
    b.Doc()["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    b.Doc()["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    test::ExpectModelRefused(b.WriteGltf(dir + "/draco.gltf"), "KHR_draco_mesh_compression");
  }
  {
    GltfBuilder b = base();
    b.Doc()["extensionsRequired"] = {"EXT_meshopt_compression"};
    test::ExpectModelRefused(b.WriteGltf(dir + "/meshopt.gltf"), "unsupported extension EXT_meshopt_compression");
  }
  {
    GltfBuilder b = base();
    const int idx = b.View(std::vector<std::uint8_t>{9});
    const int val = b.View(std::vector<float>{5, 6, 7});
    b.Doc()["accessors"][0]["sparse"] = {
        {"count", 1}, {"indices", {{"bufferView", idx}, {"componentType", kUByte}}}, {"values", {{"bufferView", val}}}};
    test::ExpectModelRefused(b.WriteGltf(dir + "/sparse.gltf"), "sparse index 9 out of range (4 elements)");
  }
  {
    GltfBuilder b;
    const int pos = b.Vec3(kQuad);
    b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"mode", 0}}, {{"attributes", {{"POSITION", pos}}}, {"mode", 1}}});
    b.SceneRoots({b.Node({{"mesh", 0}})});
    test::ExpectModelRefused(b.WriteGltf(dir + "/points.gltf"), "has no triangles");
  }
  {
    GltfBuilder b;
    const int pos = b.Vec3(kQuad);
    b.Mesh({{{"attributes", {{"POSITION", pos}, {"NORMAL", b.Vec3({0, 0, 1, 0, 0, 1, 0, 0, 1})}}}, {"mode", 6}}});
    b.SceneRoots({b.Node({{"mesh", 0}})});
    test::ExpectModelRefused(b.WriteGltf(dir + "/counts.gltf"), "NORMAL has 3 elements, POSITION has 4");
  }
  {
    GltfBuilder b = base();
    b.Doc()["accessors"][0]["count"] = 5;  // one element past the buffer view
    test::ExpectModelRefused(b.WriteGltf(dir + "/range.gltf"),
                             "5 elements of 12 bytes from byte 0 do not fit in bufferViews[0] (48 bytes)");
  }
  {
    GltfBuilder b = base();
    b.Doc()["nodes"][0]["children"] = {1};
    b.Node({{"children", {2}}});
    b.Node({{"children", {0}}});
    test::ExpectModelRefused(b.WriteGltf(dir + "/cycle.gltf"), "nodes[0]: recursive node hierarchy");
  }
  {
    GltfBuilder b = base();
    const std::vector<float> nan = {0, 0, 0, std::nanf(""), 0, 0, 1, 1, 0};
    b.Doc()["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = b.Vec3(nan);
    test::ExpectModelRefused(b.WriteGlb(dir + "/nan.glb"), "meshes[0].primitives[0]: POSITION[1]");
  }
  {
    GltfBuilder b = MaskModel(dir + "/absent.png", ImageSource::kFile);
    test::ExpectModelRefused(b.WriteGltf(dir + "/mask_missing.gltf"), "images[0]: image 'absent.png' is missing");
  }
  {
    const std::string png = dir + "/m.png";
    WriteMaskPng(png);
    GltfBuilder b = MaskModel(png, ImageSource::kFile);
    b.Doc()["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 2;
    test::ExpectModelRefused(b.WriteGltf(dir + "/mask_set.gltf"), "masks with TEXCOORD_2, which the primitive lacks");
  }
  {
    GltfBuilder b = base();
    b.Doc()["accessors"][0].erase("bufferView");  // all zeros, per the spec
    b.Doc()["accessors"][0]["count"] = std::size_t(1) << 30;
    test::ExpectModelRefused(b.WriteGltf(dir + "/zeros.gltf"), "elements without a bufferView exceed the limit");
  }
  test::ExpectModelRefused(dir + "/does_not_exist.gltf", "cannot open");
}

TEST(LoaderGltf, SparseAccessorsOverrideTheirBase) {
  const std::string dir = test::ScratchDir("loader_gltf_sparse");
  GltfBuilder b;
  const int pos = b.Vec3(kQuad);
  // Element 2 of the quad becomes (5, 6, 7); a second accessor with no base view is zeros with
  // elements 1 and 3 replaced (u16 indices).
  b.Doc()["accessors"][0]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", b.View(std::vector<std::uint8_t>{2})}, {"componentType", kUByte}}},
      {"values", {{"bufferView", b.View(std::vector<float>{5, 6, 7})}}}};
  b.Doc()["accessors"].push_back(
      {{"componentType", kFloat},
       {"type", "VEC3"},
       {"count", 4},
       {"sparse",
        {{"count", 2},
         {"indices", {{"bufferView", b.View(std::vector<std::uint16_t>{1, 3})}, {"componentType", kUShort}}},
         {"values", {{"bufferView", b.View(std::vector<float>{1, 0, 0, 0, 1, 0})}}}}}});
  b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"mode", 6}}, {{"attributes", {{"POSITION", 1}}}, {"mode", 6}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGlb(dir + "/sparse.glb"));
  ASSERT_EQ(s.meshes.size(), 2u);
  EXPECT_EQ(s.meshes[0].positions, std::vector<glm::vec3>({{0, 0, 0}, {1, 0, 0}, {5, 6, 7}, {0, 1, 0}}));
  EXPECT_EQ(s.meshes[1].positions, std::vector<glm::vec3>({{0, 0, 0}, {1, 0, 0}, {0, 0, 0}, {0, 1, 0}}));
}

// The repair shared with the OBJ loader: a zero-length or NaN normal becomes the face normal (here
// -z, so the +z fallback cannot pass for it), a good one is normalised, and one warning names the
// file and the primitive.
TEST(LoaderGltf, ZeroAndNanNormalsAreReplacedByTheFaceNormal) {
  const std::string dir = test::ScratchDir("loader_gltf_normals");
  GltfBuilder b;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int pos = b.Vec3({0, 0, 0, 0, 1, 0, 1, 0, 0});  // cross(v1 - v0, v2 - v0) = -z
  const int nrm = b.Vec3({0, 0, 0, nan, 0, 0, 3, 0, 0});
  b.Mesh({{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const std::string path = b.WriteGltf(dir + "/normals.gltf");
  testing::internal::CaptureStderr();
  const Scene s = LoadGltf(path);
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.meshes[0].normals.size(), 3u);
  EXPECT_EQ(s.meshes[0].normals[0], glm::vec3(0, 0, -1));
  EXPECT_EQ(s.meshes[0].normals[1], glm::vec3(0, 0, -1));
  EXPECT_EQ(s.meshes[0].normals[2], glm::vec3(1, 0, 0));
  EXPECT_NE(err.find("aoval: warning: " + path + ": "), std::string::npos) << err;
  EXPECT_NE(err.find(": 2 zero-length or non-finite normal(s) replaced by face normals"), std::string::npos) << err;
}

TEST(LoaderGltf, AccessorWithoutBufferViewIsZeros) {
  const std::string dir = test::ScratchDir("loader_gltf_zeros");
  GltfBuilder b;
  b.Mesh({{{"attributes", {{"POSITION", b.Vec3(kQuad)}}}, {"mode", 6}}});
  b.Doc()["accessors"][0].erase("bufferView");
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/zeros.gltf"));
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.meshes[0].positions.size(), 4u);
  for (const glm::vec3& p : s.meshes[0].positions) EXPECT_EQ(p, glm::vec3(0.0f));
  EXPECT_EQ(s.TriangleCount(), 2u);  // zero-area triangles are kept
}

TEST(LoaderGltf, LinesAreSkippedBesideTriangles) {
  const std::string dir = test::ScratchDir("loader_gltf_lines");
  GltfBuilder b;
  const int pos = b.Vec3(kQuad);
  b.Mesh({{{"attributes", {{"POSITION", pos}}}, {"mode", 1}}, {{"attributes", {{"POSITION", pos}}}, {"mode", 6}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  const Scene s = LoadGltf(b.WriteGltf(dir + "/lines.gltf"));
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.TriangleCount(), 2u);
}

TEST(LoaderGltf, LoadModelDispatchesOnExtension) {
  const std::string dir = test::ScratchDir("loader_gltf_dispatch");
  GltfBuilder b;
  b.Mesh({{{"attributes", {{"POSITION", b.Vec3(kQuad)}}}, {"mode", 6}}});
  b.SceneRoots({b.Node({{"mesh", 0}})});
  EXPECT_EQ(LoadModel(b.WriteGltf(dir + "/upper.GLTF")).TriangleCount(), 2u);
  EXPECT_EQ(LoadModel(b.WriteGlb(dir + "/upper.GlB")).TriangleCount(), 2u);
  std::ofstream(dir + "/model.ply") << "ply\n";
  EXPECT_THROW(LoadModel(dir + "/model.ply"), Error);
}

TEST(LoaderGltf, RealTwoCylinderEngine) {
  const std::string path = test::SharedScenes() + "/2cylinder-engine/2CylinderEngine.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const Scene s = LoadGltf(path);
  EXPECT_EQ(s.TriangleCount(), 121496u);           // ../shared/scenes/README.md
  EXPECT_LT(s.meshes.size(), s.instances.size());  // instancing is kept
  EXPECT_FALSE(s.HasAlphaMasks());
  for (const Mesh& m : s.meshes)
    for (const glm::vec3& n : m.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f) << m.name;
}

}  // namespace
}  // namespace ao
