// Determinism at the executable level: `aoval gbuffer`, `aoval hbao` and `aoval reference` give
// bit-identical pixels for --threads 1 and --threads 3 (pixel data compared through ao::ReadExr,
// since EXR headers may carry a date).
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "ao/core/exr_io.h"
#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

void ExpectSamePixels(const std::string& a, const std::string& b) {
  const ChannelImage x = ReadExr(a), y = ReadExr(b);
  ASSERT_EQ(x.width, y.width);
  ASSERT_EQ(x.height, y.height);
  ASSERT_EQ(x.channels.size(), y.channels.size());
  for (std::size_t c = 0; c < x.channels.size(); ++c) {
    ASSERT_EQ(x.channels[c].first, y.channels[c].first);
    const std::vector<float>& p = x.channels[c].second.data;
    const std::vector<float>& q = y.channels[c].second.data;
    ASSERT_EQ(p.size(), q.size());
    // Bitwise, so that -0 vs 0 or a different NaN payload would also show.
    EXPECT_EQ(std::memcmp(p.data(), q.data(), p.size() * sizeof(float)), 0)
        << a << " vs " << b << ": channel " << x.channels[c].first << " differs";
  }
}

TEST(CliDeterminism, ThreadCountDoesNotChangeOutputs) {
  const std::string dir = ScratchDir("cli_determinism");
  for (const char* t : {"1", "3"}) {
    const std::string s = t;
    const std::string gb = dir + "/gb" + s + ".exr";
    AovalResult r = RunAoval({"--threads", t, "gbuffer", "builtin:demo", "--resolution", "61x37", "--out", gb});
    ASSERT_EQ(r.code, 0) << r.Describe();
    // HBAO on one G-buffer (gb1), so only HBAO's own thread count varies; full and half res.
    for (const char* res : {"full", "half"}) {
      r = RunAoval(
          {"--threads", t, "hbao", dir + "/gb1.exr", "--resolution", res, "--out", dir + "/hbao_" + res + s + ".exr"});
      ASSERT_EQ(r.code, 0) << r.Describe();
    }
    r = RunAoval({"reference", "builtin:demo", "--resolution", "29x17", "--spp", "16", "--threads", t, "--out",
                  dir + "/ref" + s + ".exr"});
    ASSERT_EQ(r.code, 0) << r.Describe();
  }
  ExpectSamePixels(dir + "/gb1.exr", dir + "/gb3.exr");
  ExpectSamePixels(dir + "/hbao_full1.exr", dir + "/hbao_full3.exr");
  ExpectSamePixels(dir + "/hbao_half1.exr", dir + "/hbao_half3.exr");
  ExpectSamePixels(dir + "/ref1.exr", dir + "/ref3.exr");
}

}  // namespace
}  // namespace ao::test
