// obj_loader: Wavefront OBJ + MTL to ao::Scene through tinyobjloader (triangulated), one mesh per
// (shape, material) with compacted vertices; MTL `map_d` becomes an alpha mask. Indices and values
// are validated here, since tinyobjloader only warns about out-of-range indices.
#include <fmt/format.h>
#include <tiny_obj_loader.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "loader_util.h"

namespace ao {
namespace {

namespace fs = std::filesystem;

using loader_detail::RepairNormals;
using loader_detail::Warn;

// Reads `mtllib` files relative to the OBJ's folder and remembers which folder each material came
// from (map_d paths are relative to their MTL) and which MTL files were missing.
class MtlReader : public tinyobj::MaterialReader {
 public:
  explicit MtlReader(fs::path objDir) : objDir_(std::move(objDir)) {}

  bool operator()(const std::string& matId, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* matMap, std::string* warn, std::string* err) override {
    const fs::path path = objDir_ / fs::path(matId);
    std::ifstream in(path);
    if (!in) {
      missing_.push_back(path.string());
      return false;
    }
    tinyobj::LoadMtl(matMap, materials, &in, warn, err);
    folderOf_.resize(materials->size(), path.parent_path());
    mtlOf_.resize(materials->size(), path.string());
    return true;
  }

  const std::vector<std::string>& Missing() const { return missing_; }
  const fs::path& FolderOf(std::size_t material) const { return folderOf_.at(material); }
  const std::string& MtlOf(std::size_t material) const { return mtlOf_.at(material); }

 private:
  fs::path objDir_;
  std::vector<std::string> missing_;
  std::vector<fs::path> folderOf_;
  std::vector<std::string> mtlOf_;
};

// (position, normal, texcoord) index triple identifying one output vertex; -1 = absent.
struct CornerKey {
  int v, n, t;
  bool operator==(const CornerKey& o) const { return v == o.v && n == o.n && t == o.t; }
};
struct CornerHash {
  std::size_t operator()(const CornerKey& k) const {
    // 64-bit mix of the three indices (constants from splitmix64).
    std::uint64_t h = std::uint64_t(std::uint32_t(k.v)) * 0x9E3779B97F4A7C15ull;
    h ^= (std::uint64_t(std::uint32_t(k.n)) + 0xBF58476D1CE4E5B9ull + (h << 6) + (h >> 2));
    h ^= (std::uint64_t(std::uint32_t(k.t)) * 0x94D049BB133111EBull + (h << 6) + (h >> 2));
    return std::size_t(h);
  }
};

// One (shape, material) group under construction.
struct Group {
  int material = -1;
  bool wantUv = false;
  bool allNormals = true;
  std::vector<CornerKey> corners;  // 3 per triangle, in face order
};

// tinyobjloader reads a coordinate written as `nan`, `inf` or any other word as 0: refuse every
// v/vn/vt value that is not a finite number, with its line, before tinyobjloader sees the file.
// (Values that overflow a float are found later as non-finite vertices.)
void CheckObjNumbers(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (std::int64_t n = 1; std::getline(in, line); ++n) {
    const std::size_t hash = line.find('#');
    std::istringstream words(hash == std::string::npos ? line : line.substr(0, hash));
    std::string tag;
    if (!(words >> tag) || (tag != "v" && tag != "vn" && tag != "vt")) continue;
    for (std::string w; words >> w;) {
      char* end = nullptr;
      const double v = std::strtod(w.c_str(), &end);
      const bool number = end != w.c_str() && *end == '\0';
      // strtod reads "nan" and "inf" as numbers; only a finite value or an overflow passes here.
      if (!number || std::isnan(v) || (std::isinf(v) && w.find_first_of("iI") != std::string::npos))
        throw Error(fmt::format("{}:{}: {} value '{}' is not a finite number", path, n, tag, w));
    }
  }
}

bool Finite3(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

}  // namespace

Scene LoadObj(const std::string& path) {
  if (!fs::is_regular_file(path)) throw Error(fmt::format("{}: file not found", path));
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot open file", path));
  CheckObjNumbers(path);

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> objMaterials;
  std::string warn, err;
  MtlReader mtl(fs::path(path).parent_path());
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &objMaterials, &warn, &err, &in, &mtl,
                                   /*triangulate=*/true, /*default_vcols_fallback=*/false);
  auto firstLine = [](const std::string& s) {
    const std::size_t nl = s.find('\n');
    return nl == std::string::npos ? s : s.substr(0, nl);
  };
  if (!ok || !err.empty())
    throw Error(fmt::format("{}: {}", path, err.empty() ? "tinyobjloader could not parse the file" : firstLine(err)));
  if (!mtl.Missing().empty())
    throw Error(fmt::format("{}: material library {} not found", path, mtl.Missing().front()));
  if (!warn.empty()) {
    std::size_t lines = 0;
    for (char c : warn) lines += c == '\n';
    Warn(fmt::format("{}: {}{}", path, firstLine(warn), lines > 1 ? fmt::format(" (and {} more)", lines - 1) : ""));
  }

  Scene scene;
  scene.source = path;
  // Materials: OBJ has no notion of sidedness, so every material is double-sided; map_d masks
  // with the cutoff 0.5 that glTF uses by default.
  std::map<std::string, int> textureOf;
  for (std::size_t i = 0; i < objMaterials.size(); ++i) {
    const tinyobj::material_t& om = objMaterials[i];
    Material m;
    m.name = om.name;
    m.doubleSided = true;
    if (!om.alpha_texname.empty()) {
      std::string rel = om.alpha_texname;
      for (char& c : rel)
        if (c == '\\') c = '/';  // MTL files written on Windows
      const fs::path texPath = fs::path(rel).is_absolute() ? fs::path(rel) : mtl.FolderOf(i) / rel;
      auto it = textureOf.find(texPath.string());
      if (it == textureOf.end()) {
        AlphaTexture tex;
        try {
          tex = LoadAlphaTexture(texPath.string());
        } catch (const Error& e) {
          throw Error(fmt::format("{}: {}: material '{}': map_d: {}", path, mtl.MtlOf(i), om.name, e.what()));
        }
        tex.wrapRepeat = true;  // MTL's default (-clamp off)
        it = textureOf.emplace(texPath.string(), int(scene.textures.size())).first;
        scene.textures.push_back(std::move(tex));
      }
      m.alphaMode = AlphaMode::kMask;
      m.alphaCutoff = 0.5f;
      m.alphaTexture = it->second;
      m.texCoordSet = 0;
    }
    scene.materials.push_back(std::move(m));
  }

  const std::size_t nv = attrib.vertices.size() / 3;
  const std::size_t nn = attrib.normals.size() / 3;
  const std::size_t nt = attrib.texcoords.size() / 2;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const tinyobj::mesh_t& sm = shapes[s].mesh;
    const std::string shapeName = shapes[s].name.empty() ? fmt::format("shape {}", s) : shapes[s].name;
    std::vector<Group> groups;
    std::map<int, std::size_t> groupOf;  // material -> group, in order of first use
    std::size_t offset = 0;
    for (std::size_t f = 0; f < sm.num_face_vertices.size(); ++f) {
      const std::size_t fv = sm.num_face_vertices[f];
      if (offset + fv > sm.indices.size()) throw Error(fmt::format("{}: {}: face {} is truncated", path, shapeName, f));
      int matId = f < sm.material_ids.size() ? sm.material_ids[f] : -1;
      if (matId < 0 || matId >= int(scene.materials.size())) matId = -1;
      auto g = groupOf.find(matId);
      if (g == groupOf.end()) {
        g = groupOf.emplace(matId, groups.size()).first;
        Group ng;
        ng.material = matId;
        ng.wantUv = matId >= 0 && scene.materials[std::size_t(matId)].alphaTexture >= 0;
        groups.push_back(std::move(ng));
      }
      Group& group = groups[g->second];
      std::vector<CornerKey> face(fv);
      for (std::size_t k = 0; k < fv; ++k) {
        const tinyobj::index_t& ix = sm.indices[offset + k];
        if (ix.vertex_index < 0 || std::size_t(ix.vertex_index) >= nv)
          throw Error(fmt::format("{}: {}: face {}: vertex {} out of range ({} vertices)", path, shapeName, f,
                                  ix.vertex_index + 1, nv));
        if (ix.normal_index >= 0 && std::size_t(ix.normal_index) >= nn)
          throw Error(fmt::format("{}: {}: face {}: normal {} out of range ({} normals)", path, shapeName, f,
                                  ix.normal_index + 1, nn));
        if (ix.texcoord_index >= 0 && std::size_t(ix.texcoord_index) >= nt)
          throw Error(fmt::format("{}: {}: face {}: texture coordinate {} out of range ({} given)", path, shapeName, f,
                                  ix.texcoord_index + 1, nt));
        if (!Finite3(&attrib.vertices[3 * std::size_t(ix.vertex_index)]))
          throw Error(fmt::format("{}: vertex {} is not finite", path, ix.vertex_index + 1));
        if (group.wantUv && ix.texcoord_index < 0)
          throw Error(fmt::format("{}: {}: face {} has no texture coordinates, but its material '{}' has a map_d mask",
                                  path, shapeName, f, scene.materials[std::size_t(matId)].name));
        if (ix.normal_index < 0) group.allNormals = false;
        face[k] = CornerKey{ix.vertex_index, ix.normal_index, group.wantUv ? ix.texcoord_index : -1};
      }
      // Faces arrive triangulated; a larger one (never produced by tinyobjloader with
      // triangulate on) would be fanned.
      for (std::size_t k = 1; k + 1 < fv; ++k) {
        group.corners.push_back(face[0]);
        group.corners.push_back(face[k]);
        group.corners.push_back(face[k + 1]);
      }
      offset += fv;
    }

    for (Group& group : groups) {
      if (group.corners.empty()) continue;
      Mesh mesh;
      mesh.name = group.material >= 0
                      ? fmt::format("{}/{}", shapeName, scene.materials[std::size_t(group.material)].name)
                      : shapeName;
      mesh.material = group.material;
      std::unordered_map<CornerKey, std::uint32_t, CornerHash> vertexOf;
      vertexOf.reserve(group.corners.size());
      std::vector<std::uint32_t> remap(group.corners.size());
      for (std::size_t c = 0; c < group.corners.size(); ++c) {
        CornerKey key = group.corners[c];
        if (!group.allNormals) key.n = -1;  // normals are all-or-nothing per mesh
        auto [it, inserted] = vertexOf.try_emplace(key, std::uint32_t(mesh.positions.size()));
        if (inserted) {
          const float* p = &attrib.vertices[3 * std::size_t(key.v)];
          mesh.positions.emplace_back(p[0], p[1], p[2]);
          if (group.allNormals) {
            const float* n = &attrib.normals[3 * std::size_t(key.n)];
            mesh.normals.emplace_back(n[0], n[1], n[2]);
          }
          if (group.wantUv) {
            const float* t = &attrib.texcoords[2 * std::size_t(key.t)];
            glm::vec2 uv(t[0], 1.0f - t[1]);  // OBJ's v grows upwards; AlphaTexture row 0 is the top
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = glm::vec2(0.0f);
            mesh.uvs.push_back(uv);
          }
        }
        remap[c] = it->second;
      }
      mesh.triangles.reserve(group.corners.size() / 3);
      for (std::size_t c = 0; c + 2 < remap.size(); c += 3)
        mesh.triangles.emplace_back(remap[c], remap[c + 1], remap[c + 2]);
      RepairNormals(&mesh, path, mesh.name);
      scene.instances.push_back(Instance{int(scene.meshes.size()), glm::dmat4(1.0), mesh.name});
      scene.meshes.push_back(std::move(mesh));
    }
  }
  if (scene.TriangleCount() == 0) throw Error(fmt::format("{}: the file has no triangles", path));
  return scene;
}

Scene LoadModel(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".gltf" || ext == ".glb") return LoadGltf(path);
  if (ext == ".obj") return LoadObj(path);
  throw Error(fmt::format("{}: unsupported model format '{}' (expected .gltf, .glb or .obj)", path, ext));
}

}  // namespace ao
