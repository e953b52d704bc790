// EXR and G-buffer I/O: round trips, camera in the header, refusal of bad files, atomic writes.
#include "ao/core/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfStringAttribute.h>
#include <ImfTiledOutputFile.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <half.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "ao/core/error.h"
#include "ao/core/gbuffer.h"
#include "support.h"

namespace ao {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

GBuffer SyntheticGBuffer(Projection proj) {
  Camera cam = Camera::LookAt({0.3, 2.1, 1.7}, {0, 0, 0}, {0, 1, 0});
  cam.projection = proj;
  cam.width = 9, cam.height = 7;
  cam.yfovRad = 0.9;
  cam.orthoHeight = 2.3;
  GBuffer g;
  g.Allocate(cam, true);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) {
      if (x == 0 && y == 0) continue;  // one sky pixel
      const float d = 1.0f + 0.1f * float(x) + 0.05f * float(y);
      const glm::dvec3 p = cam.ViewPosition(x + 0.5, y + 0.5, d);
      g.depth(x, y) = d;
      g.px(x, y) = float(p.x), g.py(x, y) = float(p.y), g.pz(x, y) = float(p.z);
      g.nz(x, y) = 1.0f;
      g.snz(x, y) = 1.0f;
      g.id(x, y) = y * 9 + x;
    }
  return g;
}

TEST(ExrIo, GBufferRoundTripKeepsChannelsAndCamera) {
  const std::string dir = test::ScratchDir("exr_gbuffer");
  for (Projection proj : {Projection::kPerspective, Projection::kOrthographic}) {
    const GBuffer g = SyntheticGBuffer(proj);
    WriteGBuffer(dir + "/g.exr", g);
    const GBuffer r = ReadGBuffer(dir + "/g.exr");
    EXPECT_EQ(r.camera.projection, proj);
    EXPECT_NEAR(r.camera.yfovRad, g.camera.yfovRad, 1e-6);
    EXPECT_NEAR(r.camera.orthoHeight, g.camera.orthoHeight, 1e-6);
    EXPECT_NEAR(glm::length(r.camera.Eye() - g.camera.Eye()), 0.0, 1e-5);
    EXPECT_EQ(r.depth.data, g.depth.data);
    EXPECT_EQ(r.pz.data, g.pz.data);
    EXPECT_EQ(r.id.data, g.id.data);
    EXPECT_TRUE(r.HasShadingNormals());
    EXPECT_TRUE(r.IsSky(0, 0));
  }
}

TEST(ExrIo, UserGBufferWithOnlyStandardAttributesRecoversTheCamera) {
  const std::string dir = test::ScratchDir("exr_user");
  const GBuffer g = SyntheticGBuffer(Projection::kPerspective);
  ChannelImage img;
  img.width = 9, img.height = 7;
  img.Add("Z", g.depth);
  std::vector<float> w2c(16), w2n(16);
  const glm::dmat4 a = g.camera.WorldToCamera(), b = g.camera.ProjectionMatrix(0.1, 100.0) * a;
  for (int i = 0; i < 16; ++i)
    w2c[std::size_t(i)] = float(a[i / 4][i % 4]), w2n[std::size_t(i)] = float(b[i / 4][i % 4]);
  img.matrixAttributes["worldToCamera"] = w2c;
  img.matrixAttributes["worldToNDC"] = w2n;
  WriteExr(dir + "/user.exr", img);
  const GBuffer r = ReadGBuffer(dir + "/user.exr");
  EXPECT_NEAR(r.camera.yfovRad, 0.9, 1e-5);
  // P reconstructed from Z and the camera; N reconstructed as a face normal facing the camera.
  EXPECT_NEAR(r.pz(4, 3), -g.depth(4, 3), 1e-6);
  EXPECT_NEAR(r.px(4, 3), g.px(4, 3), 1e-5);
  const glm::dvec3 n(r.nx(4, 3), r.ny(4, 3), r.nz(4, 3));
  EXPECT_NEAR(glm::length(n), 1.0, 1e-5);
  EXPECT_GT(glm::dot(n, -glm::dvec3(r.px(4, 3), r.py(4, 3), r.pz(4, 3))), 0.0);
}

TEST(ExrIo, NanDepthIsRefusedWithThePixel) {
  const std::string dir = test::ScratchDir("exr_nan");
  GBuffer g = SyntheticGBuffer(Projection::kPerspective);
  g.depth(3, 2) = std::nanf("");
  WriteGBuffer(dir + "/nan.exr", g);
  try {
    ReadGBuffer(dir + "/nan.exr");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("nan.exr"));
    EXPECT_THAT(e.what(), HasSubstr("(3, 2)"));
  }
}

TEST(ExrIo, InfiniteDepthIsSky) {
  const std::string dir = test::ScratchDir("exr_inf");
  GBuffer g = SyntheticGBuffer(Projection::kPerspective);
  g.depth(5, 5) = std::numeric_limits<float>::infinity();
  g.id(5, 5) = 3;
  ChannelImage img;
  img.width = 9, img.height = 7;
  img.Add("Z", g.depth);
  WriteGBuffer(dir + "/inf.exr", g);
  const GBuffer r = ReadGBuffer(dir + "/inf.exr");
  EXPECT_TRUE(r.IsSky(5, 5));
  EXPECT_EQ(r.depth(5, 5), 0.0f);
}

TEST(ExrIo, BadFilesAreRefusedWithTheirName) {
  const std::string dir = test::ScratchDir("exr_bad");
  WriteTextFile(dir + "/empty.exr", "");
  WriteTextFile(dir + "/text.exr", "this is not an image");
  for (const char* f : {"empty.exr", "text.exr", "missing.exr"}) {
    try {
      ReadExr(dir + "/" + f);
      FAIL() << f;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(f));
    }
  }
  // Truncated: a valid EXR cut in half.
  const GBuffer g = SyntheticGBuffer(Projection::kPerspective);
  WriteGBuffer(dir + "/whole.exr", g);
  const std::string bytes = ReadTextFile(dir + "/whole.exr");
  WriteTextFile(dir + "/cut.exr", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(ReadGBuffer(dir + "/cut.exr"), Error);
  // A G-buffer needs Z.
  AoImage ao;
  ao.accessibility = Plane(4, 4, 1.0f);
  WriteAoExr(dir + "/ao.exr", ao);
  EXPECT_THROW(ReadGBuffer(dir + "/ao.exr"), Error);
}

TEST(ExrIo, FailedWriteLeavesNoFile) {
  const std::string dir = test::ScratchDir("exr_atomic");
  EXPECT_THROW(WriteAtomically(dir + "/out.txt",
                               [](const std::string& tmp) {
                                 WriteTextFile(tmp, "partial");
                                 throw Error("simulated failure");
                               }),
               Error);
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++files;
  EXPECT_EQ(files, 0);
  EXPECT_THROW(WriteTextFile(dir + "/no/such/folder/x.txt", "x"), Error);
}

TEST(ExrIo, AoImageRoundTrip) {
  const std::string dir = test::ScratchDir("exr_ao");
  AoImage ao;
  ao.accessibility = Plane(5, 3, 0.25f);
  ao.stdError = Plane(5, 3, 0.01f);
  ao.spp = Plane(5, 3, 64.0f);
  ao.attributes["definition"] = "hbao";
  WriteAoExr(dir + "/ref.exr", ao);
  const AoImage r = ReadAoExr(dir + "/ref.exr");
  EXPECT_EQ(r.accessibility.data, ao.accessibility.data);
  EXPECT_EQ(r.stdError.data, ao.stdError.data);
  EXPECT_EQ(r.spp.data, ao.spp.data);
  EXPECT_EQ(r.attributes.at("definition"), "hbao");
}

TEST(ExrIo, AttributesRoundTripAndLayoutAttributesStayOut) {
  const std::string dir = test::ScratchDir("exr_attributes");
  ChannelImage img;
  img.width = 3, img.height = 2;
  img.Add("Y", Plane(3, 2, 0.5f));
  img.Add("A.b", Plane(3, 2, -2.0f));
  img.stringAttributes["aoval:note"] = "with spaces, UTF-8 \xc3\xa9 and \"quotes\"";
  img.stringAttributes["aoval:empty"] = "";
  img.floatAttributes["aoval:radius"] = 0.37f;
  std::vector<float> m(16);
  for (int i = 0; i < 16; ++i) m[std::size_t(i)] = float(i) - 7.5f;
  img.matrixAttributes["worldToCamera"] = m;
  WriteExr(dir + "/a.exr", img);
  const ChannelImage r = ReadExr(dir + "/a.exr");
  EXPECT_EQ(r.stringAttributes, img.stringAttributes);
  EXPECT_EQ(r.floatAttributes, img.floatAttributes);
  EXPECT_EQ(r.matrixAttributes, img.matrixAttributes);
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels[0].first, "A.b");  // file order: OpenEXR sorts channels by name
  EXPECT_EQ(r.Find("A.b")->data, img.Find("A.b")->data);
  EXPECT_EQ(r.Find("Y")->data, img.Find("Y")->data);
  // Written as ReadExr gives them back (no date or other header of the writer's own): byte-identical.
  WriteExr(dir + "/b.exr", r);
  EXPECT_EQ(ReadTextFile(dir + "/a.exr"), ReadTextFile(dir + "/b.exr"));
}

// What engines write: half-float channels, tiles and a data window that does not start at (0, 0).
TEST(ExrIo, ReadsHalfFloatTiledFilesWithAnOffsetDataWindow) {
  const std::string dir = test::ScratchDir("exr_half_tiled");
  const std::string path = dir + "/engine.exr";
  const int w = 5, h = 3;
  const Imath::Box2i dataWindow({10, 20}, {10 + w - 1, 20 + h - 1});
  Imf::Header header(Imath::Box2i({0, 0}, {31, 31}), dataWindow);
  header.channels().insert("Y", Imf::Channel(Imf::HALF));
  header.setTileDescription(Imf::TileDescription(2, 2, Imf::ONE_LEVEL));
  header.insert("aoval:producer", Imf::StringAttribute("engine"));
  std::vector<half> px(std::size_t(w * h));
  for (int i = 0; i < w * h; ++i) px[std::size_t(i)] = half(float(i) / 16.0f);
  {
    Imf::TiledOutputFile out(path.c_str(), header);
    Imf::FrameBuffer frame;
    frame.insert("Y", Imf::Slice::Make(Imf::HALF, px.data(), dataWindow));
    out.setFrameBuffer(frame);
    out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
  }
  const ChannelImage r = ReadExr(path);
  EXPECT_EQ(r.width, w);
  EXPECT_EQ(r.height, h);
  ASSERT_NE(r.Find("Y"), nullptr);
  for (int i = 0; i < w * h; ++i) EXPECT_EQ(r.Find("Y")->data[std::size_t(i)], float(i) / 16.0f) << i;
  EXPECT_EQ(r.stringAttributes.at("aoval:producer"), "engine");
  EXPECT_EQ(r.stringAttributes.count("compression"), 0u);
  EXPECT_EQ(r.floatAttributes.count("pixelAspectRatio"), 0u);
}

TEST(ExrIo, NotAnExrSaysSo) {
  const std::string dir = test::ScratchDir("exr_not");
  WriteTextFile(dir + "/text.exr", "this is not an image");
  try {
    ReadExr(dir + "/text.exr");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("text.exr: not a readable image"));
  }
}

// The point of reading EXRs through OpenEXR: a process that only handles EXRs never maps
// OpenImageIO (and the ~260 libraries it pulls in).
std::string ProcessMaps() {
  std::ifstream maps("/proc/self/maps");
  return std::string((std::istreambuf_iterator<char>(maps)), std::istreambuf_iterator<char>());
}

TEST(ExrIo, DoesNotLoadOpenImageIo) {
  if (ProcessMaps().find("libaoval_oiio") != std::string::npos)
    GTEST_SKIP() << "an earlier test in this process loaded the module";
  const std::string dir = test::ScratchDir("exr_no_oiio");
  AoImage ao;
  ao.accessibility = Plane(4, 4, 1.0f);
  WriteAoExr(dir + "/ao.exr", ao);
  (void)ReadAoExr(dir + "/ao.exr");
  const std::string text = ProcessMaps();
  ASSERT_NE(text.find("[stack]"), std::string::npos) << "cannot read /proc/self/maps";
  EXPECT_EQ(text.find("libOpenImageIO"), std::string::npos);
  EXPECT_EQ(text.find("libaoval_oiio"), std::string::npos);
}

}  // namespace
}  // namespace ao
