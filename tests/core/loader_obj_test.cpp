// OBJ/MTL loader and alpha-texture tests: files written by the tests (map_d RGBA mask, vertex
// compaction, material split, refusals), and the real Crytek Sponza and Stanford bunny.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "support.h"

namespace ao {
namespace {

// Writes a w x h image with `channels` 8-bit channels; channel c of texel k is (k*29 + c*5 + 3) % 256.
void WriteImage(const std::string& path, int w, int h, int channels) {
  std::vector<std::uint8_t> px(std::size_t(w * h * channels));
  for (int k = 0; k < w * h; ++k)
    for (int c = 0; c < channels; ++c) px[std::size_t(k * channels + c)] = std::uint8_t((k * 29 + c * 5 + 3) % 256);
  test::WritePng8(path, w, h, channels, px);
}
float Expected(int k, int c) { return float((k * 29 + c * 5 + 3) % 256) / 255.0f; }

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Two objects. "panel" has a quad (one face, triangulated) with material "leaf" (map_d RGBA in a
// subfolder, relative to the MTL) and a triangle with "stone" reusing two of its positions; "post"
// has one triangle and no material.
const char* kObj = R"(# test model
mtllib mats/model.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
o panel
usemtl leaf
f 1/1/1 2/2/1 3/3/1 4/4/1
usemtl stone
f 2/2/1 5/1/1 3/3/1
o post
usemtl
f -5/1 -4/2 -1/3
)";
const char* kMtl = R"(newmtl leaf
Kd 1 1 1
map_d tex/leaf.png
newmtl stone
Kd 0.5 0.5 0.5
)";

std::string WriteModel(const std::string& dir) {
  std::filesystem::create_directories(dir + "/mats/tex");
  WriteText(dir + "/model.obj", kObj);
  WriteText(dir + "/mats/model.mtl", kMtl);
  WriteImage(dir + "/mats/tex/leaf.png", 3, 2, 4);
  return dir + "/model.obj";
}

TEST(LoaderObj, MaterialSplitCompactionAndMask) {
  const std::string dir = test::ScratchDir("loader_obj_model");
  const Scene s = LoadObj(WriteModel(dir));
  ASSERT_EQ(s.meshes.size(), 3u);  // (panel, leaf), (panel, stone), (post, none)
  ASSERT_EQ(s.instances.size(), 3u);
  for (const Instance& inst : s.instances) EXPECT_EQ(inst.objectToWorld, glm::dmat4(1.0));
  ASSERT_EQ(s.materials.size(), 2u);

  const Mesh& leaf = s.meshes[0];
  ASSERT_GE(leaf.material, 0);
  EXPECT_EQ(s.materials[std::size_t(leaf.material)].name, "leaf");
  EXPECT_EQ(leaf.positions.size(), 4u);  // the quad's 6 corners share 4 vertices
  ASSERT_EQ(leaf.triangles.size(), 2u);
  EXPECT_EQ(leaf.positions[leaf.triangles[1].z], glm::vec3(0, 1, 0));
  ASSERT_EQ(leaf.uvs.size(), 4u);
  // v is flipped: vt (1, 1) of position 3 becomes (1, 0), the top row of the image.
  for (std::size_t i = 0; i < 4; ++i) {
    if (leaf.positions[i] == glm::vec3(1, 1, 0)) {
      EXPECT_EQ(leaf.uvs[i], glm::vec2(1, 0));
    }
    if (leaf.positions[i] == glm::vec3(0, 0, 0)) {
      EXPECT_EQ(leaf.uvs[i], glm::vec2(0, 1));
    }
  }
  ASSERT_EQ(leaf.normals.size(), 4u);
  EXPECT_EQ(leaf.normals[0], glm::vec3(0, 0, 1));

  const Material& lm = s.materials[std::size_t(leaf.material)];
  EXPECT_TRUE(lm.IsMasked());
  EXPECT_FLOAT_EQ(lm.alphaCutoff, 0.5f);
  EXPECT_TRUE(lm.doubleSided);
  ASSERT_EQ(lm.alphaTexture, 0);
  ASSERT_EQ(s.textures.size(), 1u);
  const AlphaTexture& t = s.textures[0];
  ASSERT_EQ(t.width, 3);
  ASSERT_EQ(t.height, 2);
  for (int k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(t.alpha[std::size_t(k)], Expected(k, 3)) << "texel " << k;

  const Mesh& stone = s.meshes[1];
  EXPECT_EQ(s.materials[std::size_t(stone.material)].name, "stone");
  EXPECT_FALSE(s.materials[std::size_t(stone.material)].IsMasked());
  EXPECT_TRUE(s.materials[std::size_t(stone.material)].doubleSided);
  EXPECT_EQ(stone.positions.size(), 3u);
  EXPECT_TRUE(stone.uvs.empty());  // only masks need texture coordinates

  const Mesh& post = s.meshes[2];
  EXPECT_EQ(post.material, -1);
  ASSERT_EQ(post.triangles.size(), 1u);
  EXPECT_EQ(post.positions[post.triangles[0].x], glm::vec3(0, 0, 0));  // relative index -5
  EXPECT_EQ(post.positions[post.triangles[0].z], glm::vec3(2, 0, 0));
  EXPECT_TRUE(post.normals.empty());

  EXPECT_EQ(s.TriangleCount(), 4u);
  EXPECT_TRUE(s.HasAlphaMasks());
  EXPECT_FALSE(s.HasSingleSided());
  EXPECT_EQ(LoadModel(dir + "/model.obj").TriangleCount(), 4u);
}

TEST(LoaderObj, RefusesWhatItCannotHandle) {
  const std::string dir = test::ScratchDir("loader_obj_refused");
  test::ExpectModelRefused(dir + "/absent.obj", "file not found");
  WriteText(dir + "/range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  test::ExpectModelRefused(dir + "/range.obj", "vertex 9 out of range (3 vertices)");
  WriteText(dir + "/nrange.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n");
  test::ExpectModelRefused(dir + "/nrange.obj", "normal 2 out of range (1 normals)");
  WriteText(dir + "/inf.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n");
  test::ExpectModelRefused(dir + "/inf.obj", "vertex 2 is not finite");
  // tinyobjloader would read these words as 0: refused with their line.
  WriteText(dir + "/nan.obj", "v 0 0 0\nv 1 0 0\n# a comment: nan here is fine\nv 0 nan 0\nf 1 2 3\n");
  test::ExpectModelRefused(dir + "/nan.obj", "nan.obj:4: v value 'nan' is not a finite number");
  WriteText(dir + "/infword.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 -inf\nf 1//1 2//1 3//1\n");
  test::ExpectModelRefused(dir + "/infword.obj", "infword.obj:4: vn value '-inf' is not a finite number");
  WriteText(dir + "/word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 x\nf 1/1 2/1 3/1\n");
  test::ExpectModelRefused(dir + "/word.obj", "word.obj:4: vt value 'x' is not a finite number");
  WriteText(dir + "/empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n");
  test::ExpectModelRefused(dir + "/empty.obj", "no triangles");
  WriteText(dir + "/nomtl.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  test::ExpectModelRefused(dir + "/nomtl.obj", "gone.mtl not found");
  WriteText(dir + "/notex.obj", "mtllib notex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl m\nf 1/1 2/1 3/1\n");
  WriteText(dir + "/notex.mtl", "newmtl m\nmap_d missing.png\n");
  test::ExpectModelRefused(dir + "/notex.obj", "missing.png");
  WriteText(dir + "/novt.obj", "mtllib novt.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  WriteText(dir + "/novt.mtl", "newmtl m\nmap_d m.png\n");
  WriteImage(dir + "/m.png", 2, 2, 4);
  test::ExpectModelRefused(dir + "/novt.obj", "has no texture coordinates");
  WriteText(dir + "/zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n");
  test::ExpectModelRefused(dir + "/zero.obj", "zero.obj");
}

TEST(LoaderObj, ZeroNormalsAreReplaced) {
  const std::string dir = test::ScratchDir("loader_obj_normals");
  WriteText(dir + "/n.obj", "v 0 0 0\nv 2 0 0\nv 0 3 0\nvn 0 0 0\nvn 0 0 5\nf 1//1 2//2 3//1\n");
  testing::internal::CaptureStderr();
  const Scene s = LoadObj(dir + "/n.obj");
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(s.meshes.size(), 1u);
  for (const glm::vec3& n : s.meshes[0].normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  EXPECT_NE(err.find("aoval: warning: " + dir + "/n.obj: "), std::string::npos) << err;
  EXPECT_NE(err.find(": 2 zero-length or non-finite normal(s) replaced by face normals"), std::string::npos) << err;
}

TEST(AlphaTexture, ChannelRoles) {
  const std::string dir = test::ScratchDir("loader_alpha_roles");
  WriteImage(dir + "/gray.png", 2, 3, 1);
  WriteImage(dir + "/ga.png", 2, 3, 2);
  WriteImage(dir + "/rgb.png", 2, 3, 3);
  const AlphaTexture gray = LoadAlphaTexture(dir + "/gray.png");
  const AlphaTexture ga = LoadAlphaTexture(dir + "/ga.png");
  const AlphaTexture rgb = LoadAlphaTexture(dir + "/rgb.png");
  ASSERT_EQ(gray.alpha.size(), 6u);
  ASSERT_EQ(ga.alpha.size(), 6u);
  ASSERT_EQ(rgb.alpha.size(), 6u);
  for (int k = 0; k < 6; ++k) {
    EXPECT_FLOAT_EQ(gray.alpha[std::size_t(k)], Expected(k, 0));  // one channel: that channel
    EXPECT_FLOAT_EQ(ga.alpha[std::size_t(k)], Expected(k, 1));    // gray + alpha: the alpha
    EXPECT_EQ(rgb.alpha[std::size_t(k)], 1.0f);                   // no alpha: opaque
  }
  std::ifstream in(dir + "/ga.png", std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), {});
  const AlphaTexture mem = LoadAlphaTextureFromMemory("ga#memory", bytes.data(), bytes.size());
  EXPECT_EQ(mem.alpha, ga.alpha);
  EXPECT_EQ(mem.name, "ga#memory");
  const unsigned char junk[] = {1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_THROW(LoadAlphaTextureFromMemory("junk", junk, sizeof(junk)), Error);
  EXPECT_THROW(LoadAlphaTexture(dir + "/absent.png"), Error);
}

TEST(LoaderObj, RealSponza) {
  const std::string path = test::SharedScenes() + "/crytek-sponza/sponza.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const Scene s = LoadObj(path);
  EXPECT_EQ(s.TriangleCount(), 279163u);  // ../shared/scenes/README.md
  EXPECT_TRUE(s.HasAlphaMasks());
  EXPECT_EQ(s.textures.size(), 2u);  // leaf and chain
  for (const Mesh& m : s.meshes) {
    const bool masked = m.material >= 0 && s.materials[std::size_t(m.material)].IsMasked();
    EXPECT_EQ(m.uvs.size(), masked ? m.positions.size() : 0u) << m.name;
  }
}

TEST(LoaderObj, RealBunny) {
  const std::string path = test::SharedScenes() + "/stanford-bunny/stanford-bunny.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  const Scene s = LoadObj(path);
  EXPECT_EQ(s.TriangleCount(), 69451u);
  EXPECT_FALSE(s.HasAlphaMasks());
}

}  // namespace
}  // namespace ao
