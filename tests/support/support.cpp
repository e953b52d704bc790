// Shared test helpers.
#include "support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "ao/core/error.h"
#include "ao/core/image_codec.h"
#include "ao/core/loaders.h"

namespace ao::test {

std::string SharedScenes() { return AO_SHARED_SCENES; }
std::string SourceDir() { return AO_SOURCE_DIR; }
std::string AovalExe() { return std::string(AO_BINARY_DIR) + "/tools/aoval/aoval"; }

void WritePng8(const std::string& path, int w, int h, int channels, const std::vector<std::uint8_t>& px) {
  ASSERT_EQ(px.size(), std::size_t(w) * std::size_t(h) * std::size_t(channels)) << path;
  // k / 255 converts back to exactly k (OpenImageIO rounds to nearest).
  std::vector<float> values(px.size());
  for (std::size_t i = 0; i < px.size(); ++i) values[i] = float(px[i]) / 255.0f;
  const std::vector<unsigned char> png = EncodePng(values.data(), w, h, channels);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  out.close();
  ASSERT_TRUE(out.good()) << "cannot write " << path;
}

std::size_t CountOf(const std::string& s, const std::string& what) {
  std::size_t n = 0, pos = 0;
  while ((pos = s.find(what, pos)) != std::string::npos) ++n, pos += what.size();
  return n;
}

void ExpectModelRefused(const std::string& path, const std::string& what) {
  try {
    LoadModel(path);
    ADD_FAILURE() << path << " loaded, expected an error containing '" << what << "'";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(std::filesystem::path(path).filename().string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

std::string ScratchDir(const std::string& name) {
  // Under the running test's own folder: ctest -j runs tests of one executable in parallel
  // processes, and two tests asking for the same name must not wipe each other's files.
  std::string owner = "no-test";
  if (const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info())
    owner = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : owner)
    if (c == '/') c = '_';
  const std::filesystem::path p = std::filesystem::path(AO_BINARY_DIR) / "test-scratch" / owner / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace ao::test
