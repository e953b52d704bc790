// Region masks on a hand-built 16x12 G-buffer: depth edges, border band, thin geometry, depth bins.
#include "ao/report/regions.h"

#include <gtest/gtest.h>

#include <limits>

namespace ao::report {
namespace {

// Orthographic camera, 12 world units tall over 12 px: exactly 1 px per world unit.
// Background at depth 10; a 4x4 box at depth 5 (x 9..12, y 4..7); a 2 px wide pole at depth 4
// (x 3..4, y 2..9); one sky pixel at (15, 0).
GBuffer Scene() {
  Camera cam;
  cam.projection = Projection::kOrthographic;
  cam.orthoHeight = 12;
  cam.width = 16;
  cam.height = 12;
  GBuffer g;
  g.Allocate(cam, false);
  for (int y = 0; y < 12; ++y) {
    for (int x = 0; x < 16; ++x) {
      g.depth(x, y) = 10;
      g.id(x, y) = 0;
      if (x >= 9 && x <= 12 && y >= 4 && y <= 7) g.depth(x, y) = 5, g.id(x, y) = 1;
      if (x >= 3 && x <= 4 && y >= 2 && y <= 9) g.depth(x, y) = 4, g.id(x, y) = 2;
    }
  }
  g.depth(15, 0) = 0;
  g.id(15, 0) = -1;
  return g;
}

std::int64_t Count(const Mask& m) {
  std::int64_t n = 0;
  for (auto v : m.data) n += v != 0;
  return n;
}

const Region& Find(const std::vector<Region>& rs, const std::string& name) {
  for (const Region& r : rs)
    if (r.name == name) return r;
  ADD_FAILURE() << "no region " << name;
  return rs.front();
}

TEST(Regions, ValidMaskFromGBufferAndFromSpp) {
  const GBuffer g = Scene();
  Plane ones(16, 12, 1.0f);
  const Mask v = ValidMask(ones, ones, nullptr, &g);
  EXPECT_EQ(Count(v), 191);
  EXPECT_EQ(v(15, 0), 0);
  // Without a G-buffer: sky is where both are exactly 1 and spp == 0.
  Plane spp(16, 12, 64.0f);
  spp(2, 2) = 0;
  spp(3, 3) = 0;
  Plane test = ones;
  test(3, 3) = 0.9f;  // not exactly 1: stays valid
  const Mask v2 = ValidMask(test, ones, &spp, nullptr);
  EXPECT_EQ(Count(v2), 191);
  EXPECT_EQ(v2(2, 2), 0);
  EXPECT_EQ(v2(3, 3), 1);
  EXPECT_EQ(Count(ValidMask(test, ones, nullptr, nullptr)), 192);
}

TEST(Regions, DepthEdgesBothSidesAndSky) {
  const GBuffer g = Scene();
  const Mask e = DepthEdges(g, 0.1);
  EXPECT_EQ(e(8, 5), 1);   // background left of the box
  EXPECT_EQ(e(9, 5), 1);   // box's left column
  EXPECT_EQ(e(10, 5), 0);  // box interior
  EXPECT_EQ(e(0, 0), 0);
  EXPECT_EQ(e(14, 0), 1);  // beside the sky pixel
  EXPECT_EQ(e(15, 1), 1);  // below it
  EXPECT_EQ(e(15, 0), 0);  // sky itself is never an edge
  // A 2x jump (10 vs 5) is an edge at 0.1 and at 0.9 but not at 1.1 (|10-5|/5 = 1).
  EXPECT_EQ(DepthEdges(g, 1.1)(8, 5), 0);
  // Band of 1 px right of the box: edge pixels (12,5) and (13,5), band reaches (14,5) only.
  RegionSettings s;
  s.edgeBandPx = 1;
  const auto rs = ComputeRegions(ValidMask(Plane(16, 12, 0.5f), Plane(16, 12, 0.5f), nullptr, &g), &g, s);
  const Region& band = Find(rs, "depth_edges");
  EXPECT_TRUE(band.available);
  EXPECT_EQ(band.mask(14, 5), 1);
  EXPECT_EQ(band.mask(15, 5), 0);
  EXPECT_EQ(band.mask(15, 0), 0);  // sky is not valid
}

TEST(Regions, BorderBandFollowsProjectedRadius) {
  const GBuffer g = Scene();
  const Mask valid = ValidMask(Plane(16, 12, 0.5f), Plane(16, 12, 0.5f), nullptr, &g);
  RegionSettings s;
  s.radiusWorld = 2.5;  // 2.5 px: centres closer than 2.5 to an edge -> 2 outer rings
  // 192 pixels - interior 12 x 8 = 96 in the band, minus the sky pixel = 95.
  EXPECT_EQ(Count(Find(ComputeRegions(valid, &g, s), "border").mask), 95);
  s.radiusWorld = std::numeric_limits<double>::infinity();
  s.maxRadiusPx = 1.0;  // clamped to 1 px: the outer ring only, 2*16 + 2*10 - 1 = 51
  EXPECT_EQ(Count(Find(ComputeRegions(valid, &g, s), "border").mask), 51);
}

TEST(Regions, ThinIsThePoleOnly) {
  const GBuffer g = Scene();
  const Mask valid = ValidMask(Plane(16, 12, 0.5f), Plane(16, 12, 0.5f), nullptr, &g);
  RegionSettings s;
  const auto rs = ComputeRegions(valid, &g, s);
  const Region& thin = Find(rs, "thin");
  // The pole's rows are 2-px runs not touching the border; the 4-px gap and box are wider; runs
  // touching the image border (e.g. x 0..2) are never thin.
  EXPECT_EQ(Count(thin.mask), 16);
  EXPECT_EQ(thin.mask(3, 5), 1);
  EXPECT_EQ(thin.mask(4, 9), 1);
  EXPECT_EQ(thin.mask(0, 5), 0);
  s.thinMaxPx = 4;  // now the 4-wide gap between pole and box, and the box itself, count too
  const auto rs4 = ComputeRegions(valid, &g, s);
  const Region& thin4 = Find(rs4, "thin");
  EXPECT_EQ(thin4.mask(6, 5), 1);
  EXPECT_EQ(thin4.mask(10, 5), 1);
}

TEST(Regions, DepthBinsByNearestRankQuantiles) {
  const GBuffer g = Scene();
  const Mask valid = ValidMask(Plane(16, 12, 0.5f), Plane(16, 12, 0.5f), nullptr, &g);
  RegionSettings s;
  s.depthBins = 2;
  // 191 depths: 16 x 4, 16 x 5, 159 x 10. Median rank ceil(95.5) = 96 -> 10, so bin 1 =
  // [4, 10] holds everything and bin 2 = (10, 10] is empty (reported with 0 pixels).
  auto rs = ComputeRegions(valid, &g, s);
  EXPECT_EQ(Count(Find(rs, "depth_bin_1").mask), 191);
  EXPECT_EQ(Count(Find(rs, "depth_bin_2").mask), 0);
  EXPECT_TRUE(Find(rs, "depth_bin_2").available);
  // 16 bins: q_1 = rank ceil(191/16) = 12 -> 4: bin 1 = [4,4] = the pole (16 pixels).
  s.depthBins = 16;
  rs = ComputeRegions(valid, &g, s);
  EXPECT_EQ(Count(Find(rs, "depth_bin_1").mask), 16);
  EXPECT_DOUBLE_EQ(Find(rs, "depth_bin_1").depthMax, 4.0);
}

TEST(Regions, WithoutGBufferOnlyAll) {
  Plane a(8, 8, 0.5f);
  const auto rs = ComputeRegions(ValidMask(a, a, nullptr, nullptr), nullptr, RegionSettings{});
  ASSERT_EQ(rs.size(), 8u);  // all, depth_edges, border, thin, 4 depth bins
  EXPECT_TRUE(rs[0].available);
  for (std::size_t i = 1; i < rs.size(); ++i) EXPECT_FALSE(rs[i].available) << rs[i].name;
}

TEST(Regions, SettingsValidated) {
  RegionSettings s;
  s.depthBins = 0;
  EXPECT_THROW(s.Validate(), Error);
  s = RegionSettings{};
  s.edgeRelativeJump = -1;
  EXPECT_THROW(s.Validate(), Error);
}

}  // namespace
}  // namespace ao::report
