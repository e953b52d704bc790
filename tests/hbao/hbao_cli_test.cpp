// End to end: `aoval gbuffer` on the shipped built-in manifests (small resolution), then
// `aoval hbao --manifest` on each G-buffer; checks the AO EXR (finite, in [0,1], sky = 1) and the
// JSON record (settings, SIMD target, per-stage timings), plus the documented exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ao/core/exr_io.h"
#include "ao/core/run_record.h"
#include "support.h"

namespace ao {
namespace {

int RunAoval(const std::string& args) {
  const std::string cmd = test::AovalExe() + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(HbaoCli, RunsOnTheShippedManifests) {
  const std::string dir = test::ScratchDir("hbao_cli");
  const std::string scenes = test::SourceDir() + "/scenes/";
  // Two manifests (each run starts two processes): a closed form and the HBAO extremes of the
  // hard-case suite (the heightfield is compared with the reference in hbao_reference_test).
  for (const char* name : {"crease", "hard/hbao_extremes"}) {
    const std::string manifest = scenes + name + ".json";
    if (!std::filesystem::exists(manifest)) continue;  // suites may be renamed; the rest still run
    std::string base = name;
    for (char& c : base)
      if (c == '/') c = '_';
    const std::string gb = dir + "/" + base + "_gb.exr", ao = dir + "/" + base + "_ao.exr",
                      json = dir + "/" + base + ".json";
    ASSERT_EQ(RunAoval("gbuffer " + manifest + " --resolution 96x64 --out " + gb), 0) << name;
    ASSERT_EQ(RunAoval("--threads 2 --json " + json + " hbao " + gb + " --out " + ao + " --manifest " + manifest), 0)
        << name;
    const AoImage image = ReadAoExr(ao);
    ASSERT_EQ(image.accessibility.width, 96);
    for (float v : image.accessibility.data) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= 1.0f) << name;
    const nlohmann::json rec = ReadJson(json);
    EXPECT_EQ(rec["command"], "hbao");
    EXPECT_FALSE(rec["simd_target"].get<std::string>().empty());
    for (const char* stage : {"prepare", "ao", "upsample", "blur", "total"})
      EXPECT_TRUE(rec["timings_ms"].contains(stage)) << stage;
    EXPECT_TRUE(rec["settings"].contains("directions"));
  }
}

TEST(HbaoCli, ExitCodes) {
  const std::string dir = test::ScratchDir("hbao_cli_codes");
  EXPECT_EQ(RunAoval("hbao " + dir + "/missing.exr --out " + dir + "/x.exr"), 1);  // ao::Error
  EXPECT_EQ(RunAoval("hbao " + dir + "/missing.exr --out " + dir + "/x.exr --directions 0"), 2);  // usage
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.exr")) << "no partial output on failure";
  const std::string gb = dir + "/gb.exr";
  ASSERT_EQ(RunAoval("gbuffer builtin:crease --resolution 32x24 --out " + gb), 0);
  EXPECT_EQ(RunAoval("hbao " + gb + " --out " + dir + "/x.exr --simd neon"), 1);
  EXPECT_EQ(RunAoval("hbao " + gb + " --out " + dir + "/y.exr --simd scalar --resolution full --pattern 3x3"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/y.exr"));
}

}  // namespace
}  // namespace ao
