// Shared test helpers.
#include "support.h"

#include <filesystem>

namespace ao::test {

std::string SharedScenes() { return AO_SHARED_SCENES; }
std::string SourceDir() { return AO_SOURCE_DIR; }
std::string AovalExe() { return std::string(AO_BINARY_DIR) + "/tools/aoval/aoval"; }

std::string ScratchDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(AO_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace ao::test
