// `aoval compare` on AO images as other tools write them (issue 12): a named channel of a
// renderer's multilayer EXR (Blender Cycles writes its AO pass as ViewLayer.AO.R), and PNGs from an
// engine with their transfer function stated.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ao/core/exr_io.h"
#include "ao/core/image_codec.h"
#include "ao/core/run_record.h"
#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

using ::testing::HasSubstr;

// A 24 x 16 accessibility ramp whose values are exact in 8 bits (k / 255).
Plane Ramp() {
  Plane p(24, 16);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) p(x, y) = float((x * 16 + y * 7) % 256) / 255.0f;
  return p;
}

double RmseOf(const std::string& json) { return ReadJson(json)["regions"]["all"]["rmse"].get<double>(); }

TEST(CompareInputs, MultilayerExrChannel) {
  const std::string dir = ScratchDir("compare_inputs_exr");
  AoImage ref;
  ref.accessibility = Ramp();
  WriteAoExr(dir + "/ref.exr", ref);
  // What a Cycles multilayer render holds: other passes beside the AO one, none named Y.
  ChannelImage render;
  render.width = 24;
  render.height = 16;
  Plane other(24, 16);
  render.Add("ViewLayer.Combined.R", other);
  render.Add("ViewLayer.AO.R", Ramp());
  render.Add("ViewLayer.AO.G", Ramp());
  WriteExr(dir + "/render.exr", render);
  AovalResult r = RunAoval({"--json", dir + "/c.json", "compare", dir + "/render.exr", dir + "/ref.exr",
                            "--test-channel", "ViewLayer.AO.R"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_EQ(RmseOf(dir + "/c.json"), 0.0) << "the same values, read from the named channel";
  // Without the channel: aoval's Y is not in the input (exit 1), and the message lists what is.
  r = RunAoval({"compare", dir + "/render.exr", dir + "/ref.exr"});
  EXPECT_EQ(r.code, 1) << r.Describe();
  EXPECT_THAT(r.err, HasSubstr("no channel 'Y'"));
  EXPECT_THAT(r.err, HasSubstr("ViewLayer.AO.R"));
  // A channel that is not accessibility (a colour pass above 1) is refused, naming the pixel.
  Plane hot(24, 16);
  for (float& v : hot.data) v = 3.5f;
  render.Add("ViewLayer.Emit.R", hot);
  WriteExr(dir + "/render2.exr", render);
  r = RunAoval({"compare", dir + "/render2.exr", dir + "/ref.exr", "--test-channel", "ViewLayer.Emit.R"});
  EXPECT_EQ(r.code, 1) << r.Describe();
  EXPECT_THAT(r.err, HasSubstr("must be in [0, 1]"));
}

TEST(CompareInputs, PngWithItsTransferFunction) {
  const std::string dir = ScratchDir("compare_inputs_png");
  const Plane ramp = Ramp();
  AoImage ref;
  ref.accessibility = ramp;
  WriteAoExr(dir + "/ref.exr", ref);
  // Linear: the PNG stores A itself; 8 bits hold k/255 exactly, so the error is float rounding.
  std::vector<unsigned char> png = EncodePng(ramp.data.data(), 24, 16, 1);
  WriteFile(dir + "/linear.png", std::string(png.begin(), png.end()));
  AovalResult r =
      RunAoval({"--json", dir + "/l.json", "compare", dir + "/linear.png", dir + "/ref.exr", "--transfer", "linear"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_LE(RmseOf(dir + "/l.json"), 1e-7);
  // The same bytes read as sRGB decode to other values: A = ((v + 0.055) / 1.055)^2.4 (or v / 12.92),
  // so the comparison against the linear truth is wrong by the curve's gap (RMS ~0.1 over a ramp).
  r = RunAoval({"--json", dir + "/s.json", "compare", dir + "/linear.png", dir + "/ref.exr", "--transfer", "srgb"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_GT(RmseOf(dir + "/s.json"), 0.05);
  // An sRGB-encoded PNG of the ramp, read as sRGB, comes back within the 8-bit step of the
  // encoding (the curve's steepest slope 12.92 maps half a code, 1/510, to at most 0.0025 in A near
  // 0; the RMS over the ramp is far below).
  std::vector<float> enc(ramp.data.size());
  for (std::size_t i = 0; i < enc.size(); ++i) {
    const double a = ramp.data[i];
    enc[i] = float(a <= 0.0031308 ? 12.92 * a : 1.055 * std::pow(a, 1.0 / 2.4) - 0.055);
  }
  png = EncodePng(enc.data(), 24, 16, 1);
  WriteFile(dir + "/srgb.png", std::string(png.begin(), png.end()));
  r = RunAoval({"--json", dir + "/t.json", "compare", dir + "/srgb.png", dir + "/ref.exr", "--transfer", "srgb"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_LE(RmseOf(dir + "/t.json"), 0.0025);
  // An 8-bit file carries no tag that says which: it must be stated (exit 2).
  r = RunAoval({"compare", dir + "/linear.png", dir + "/ref.exr"});
  EXPECT_EQ(r.code, 2) << r.Describe();
  EXPECT_THAT(r.err, HasSubstr("--transfer"));
  EXPECT_EQ(RunAoval({"compare", dir + "/linear.png", dir + "/ref.exr", "--transfer", "gamma"}).code, 2);
  EXPECT_EQ(
      RunAoval({"compare", dir + "/linear.png", dir + "/ref.exr", "--transfer", "linear", "--test-channel", "B"}).code,
      2)
      << "a one-channel PNG has no B";
}

}  // namespace
}  // namespace ao::test
