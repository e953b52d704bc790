// Shared test helpers.
#include "support.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace ao::test {

std::string SharedScenes() { return AO_SHARED_SCENES; }
std::string SourceDir() { return AO_SOURCE_DIR; }
std::string AovalExe() { return std::string(AO_BINARY_DIR) + "/tools/aoval/aoval"; }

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
