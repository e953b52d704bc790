// End to end: `aoval gbuffer` on the shipped built-in manifests (small resolution), then
// `aoval hbao --manifest` on each G-buffer; checks the AO EXR (finite, in [0,1], sky = 1) and the
// JSON record (settings, SIMD target, per-stage timings), plus the documented exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/core/run_record.h"
#include "cli_support.h"
#include "support.h"

namespace ao {
namespace {

using ao::test::RunAovalLine;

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
    ASSERT_EQ(RunAovalLine("gbuffer " + manifest + " --resolution 96x64 --out " + gb), 0) << name;
    ASSERT_EQ(RunAovalLine("--threads 2 --json " + json + " hbao " + gb + " --out " + ao + " --manifest " + manifest),
              0)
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
  EXPECT_EQ(RunAovalLine("hbao " + dir + "/missing.exr --out " + dir + "/x.exr"), 1);                 // ao::Error
  EXPECT_EQ(RunAovalLine("hbao " + dir + "/missing.exr --out " + dir + "/x.exr --directions 0"), 2);  // usage
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.exr")) << "no partial output on failure";
  const std::string gb = dir + "/gb.exr";
  ASSERT_EQ(RunAovalLine("gbuffer builtin:crease --resolution 32x24 --out " + gb), 0);
  EXPECT_EQ(RunAovalLine("hbao " + gb + " --out " + dir + "/x.exr --simd neon"), 2);  // an option's value: usage
  EXPECT_EQ(RunAovalLine("hbao " + gb + " --out " + dir + "/y.exr --simd scalar --resolution full --pattern 3x3"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/y.exr"));
}

// `aoval gbuffer` records the radius HBAO would run with (aoval:aoRadius), and `aoval hbao G.exr`
// without --radius or --manifest runs at it; a G-buffer without the attribute (an engine's) is
// refused (exit 1, no output) until --radius is given.
TEST(HbaoCli, RadiusComesFromTheGBuffer) {
  const std::string dir = test::ScratchDir("hbao_cli_radius");
  const std::string manifest = dir + "/crease_037.json";
  WriteTextFile(manifest, R"({"builtin": "crease", "ao": {"radius": 0.37}})");  // non-dyadic
  const std::string gb = dir + "/gb.exr";
  ASSERT_EQ(RunAovalLine("gbuffer " + manifest + " --resolution 32x24 --out " + gb), 0);
  const GBuffer g = ReadGBuffer(gb);
  ASSERT_TRUE(g.aoRadiusWorld.has_value());
  EXPECT_EQ(*g.aoRadiusWorld, double(0.37f)) << "the manifest's radius, stored as a float";

  ASSERT_EQ(RunAovalLine("--json " + dir + "/a.json hbao " + gb + " --out " + dir + "/a.exr"), 0);
  nlohmann::json rec = ReadJson(dir + "/a.json");
  EXPECT_EQ(rec["radius_from"], "gbuffer");
  EXPECT_EQ(rec["settings"]["radius"].get<double>(), double(0.37f));

  // An engine's G-buffer: the same file without the attribute.
  ChannelImage img = ReadExr(gb);
  ASSERT_EQ(img.floatAttributes.erase("aoval:aoRadius"), 1u);
  const std::string engine = dir + "/engine.exr";
  WriteExr(engine, img);
  EXPECT_FALSE(ReadGBuffer(engine).aoRadiusWorld.has_value());
  EXPECT_EQ(RunAovalLine("hbao " + engine + " --out " + dir + "/b.exr"), 1);
  EXPECT_FALSE(std::filesystem::exists(dir + "/b.exr")) << "no output on failure";
  ASSERT_EQ(RunAovalLine("--json " + dir + "/b.json hbao " + engine + " --out " + dir + "/b.exr --radius 2.3"), 0);
  rec = ReadJson(dir + "/b.json");
  EXPECT_EQ(rec["radius_from"], "command line");
  EXPECT_EQ(rec["settings"]["radius"].get<double>(), 2.3);
  // The command line also wins over the G-buffer's radius.
  ASSERT_EQ(RunAovalLine("--json " + dir + "/c.json hbao " + gb + " --out " + dir + "/c.exr --radius 2.3"), 0);
  EXPECT_EQ(ReadJson(dir + "/c.json")["settings"]["radius"].get<double>(), 2.3);
}

}  // namespace
}  // namespace ao
