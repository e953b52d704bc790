// Inputs the fuzzers once choked on (tests/fuzz/regressions/<harness>/), replayed in-process:
// each must load or throw ao::Error naming the file, within a small memory budget (before the
// EXR header pre-check, OpenEXR allocated whatever these corrupt headers declared).
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>

#include "ao/core/error.h"
#include "ao/core/gbuffer.h"
#include "ao/core/loaders.h"
#include "ao/core/manifest.h"
#include "ao/core/memory.h"
#include "ao/core/run_record.h"
#include "support.h"

namespace ao {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryRecordedInputLoadsOrIsRefused) {
  const std::map<std::string, std::function<void(const std::string&)>> harnesses = {
      {"gbuffer", [](const std::string& p) { (void)ReadGBuffer(p); }},
      {"gltf", [](const std::string& p) { (void)LoadGltf(p); }},
      {"obj", [](const std::string& p) { (void)LoadObj(p); }},
      {"manifest", [](const std::string& p) { (void)LoadManifest(p); }},
  };
  const double oldBudget = MemoryLimitBytes();
  SetMemoryLimitBytes(64.0 * 1024 * 1024);  // as the fuzzers run: a corrupt header must not cost more
  int count = 0;
  const fs::path root = fs::path(test::SourceDir()) / "tests" / "fuzz" / "regressions";
  for (const auto& [name, load] : harnesses) {
    if (!fs::is_directory(root / name)) continue;
    for (const auto& e : fs::directory_iterator(root / name)) {
      SCOPED_TRACE(e.path().string());
      try {
        load(e.path().string());
      } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find(e.path().filename().string()), std::string::npos) << err.what();
      }
      ++count;
    }
  }
  SetMemoryLimitBytes(oldBudget);
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace ao
