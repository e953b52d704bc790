// Every file under ../shared/scenes/gltf-invalid is loaded in-process: it is either refused with an
// ao::Error naming the file (and, for the files listed below, the stated problem) or loads with the
// stated result. The table matches docs/loaders.md; files added later are covered by the walk.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "support.h"

namespace ao {
namespace {

struct Expectation {
  bool loads;
  std::string message;    // refused: a substring of the error
  std::size_t triangles;  // loads: triangle count after instancing
};

// Keep in step with the table in docs/loaders.md.
const std::map<std::string, Expectation>& Table() {
  static const std::map<std::string, Expectation> table = {
      {"wrongTypes/badArray.gltf", {false, "scenes[0] has no triangles", 0}},
      {"wrongTypes/badExtension.gltf", {true, "", 12}},
      {"wrongTypes/badNumber.gltf", {true, "", 12}},
      {"wrongTypes/badObject.gltf", {true, "", 12}},
      {"wrongTypes/badString.gltf", {true, "", 12}},
      {"wrongTypes/badUint.gltf", {true, "", 12}},
      {"SchemaFailures/sceneWrongType.gltf", {false, "File not found : BoxTextured0.bin", 0}},
      {"IndexOutOfRange/IndexOutOfRange.gltf",
       {false, "meshes[0].primitives[0]: index 255 out of range (24 vertices)", 0}},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf",
       {false, "meshes[0].primitives[0]: index 65535 out of range (24 vertices)", 0}},
      {"MissingBin/BoxTextured.gltf", {false, "File not found : BoxTextured0.bin", 0}},
      {"IncorrectVertexArrays/Cube.gltf",
       {false, "meshes[1].primitives[0]: 35 vertices is not a multiple of 3 for TRIANGLES", 0}},
      {"RecursiveNodes/RecursiveNodes.gltf", {false, "nodes[0]: recursive node hierarchy", 0}},
      {"TestNoRootNode/NoScene.gltf", {false, "the file has no scene", 0}},
      {"TestNoRootNode/SceneWithoutNodes.gltf", {false, "scenes[0] has no nodes", 0}},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
       {false, "meshes[0].primitives[0]: POSITION[0] = (-inf, -0.5, 0.5) is not finite", 0}},
      {"BoxBadNormals-glTF-Binary/BoxBadNormals.glb", {true, "", 12}},
      {"issue_3269/texcoord_crash.gltf", {true, "", 10}},
      {"BoxTextured-glTF/BoxTextured.gltf", {true, "", 12}},
  };
  return table;
}

std::string Folder() { return test::SharedScenes() + "/gltf-invalid"; }

TEST(GltfInvalid, EveryFileIsRefusedOrLoadsAsDocumented) {
  namespace fs = std::filesystem;
  if (!fs::exists(Folder())) GTEST_SKIP() << Folder() << " is absent";
  std::size_t seen = 0, listed = 0;
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(Folder())) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& path : files) {
    ++seen;
    const std::string rel = fs::relative(path, Folder()).generic_string();
    SCOPED_TRACE(rel);
    const auto it = Table().find(rel);
    bool loaded = false;
    std::string message;
    Scene scene;
    try {
      scene = LoadModel(path.string());
      loaded = true;
    } catch (const Error& e) {
      message = e.what();
    }
    if (!loaded) {
      EXPECT_NE(message.find(path.filename().string()), std::string::npos) << message;
    }
    if (it == Table().end()) continue;  // a new file: refused with its name, or loads; never crashes
    ++listed;
    const Expectation& want = it->second;
    ASSERT_EQ(loaded, want.loads) << message;
    if (want.loads) {
      EXPECT_EQ(scene.TriangleCount(), want.triangles);
      for (const Mesh& m : scene.meshes)
        for (const glm::vec3& p : m.positions) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z));
    } else {
      EXPECT_NE(message.find(want.message), std::string::npos) << message;
    }
  }
  EXPECT_EQ(listed, Table().size()) << "a file in the table is missing from " << Folder();
  EXPECT_GE(seen, listed);
}

TEST(GltfInvalid, BadNormalsBecomeUnitNormals) {
  const std::string path = Folder() + "/BoxBadNormals-glTF-Binary/BoxBadNormals.glb";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const Scene s = LoadGltf(path);
  std::size_t normals = 0;
  for (const Mesh& m : s.meshes)
    for (const glm::vec3& n : m.normals) {
      ++normals;
      ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
      EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);  // float normalisation rounding
    }
  EXPECT_GT(normals, 0u);
}

}  // namespace
}  // namespace ao
