// Region masks: depth-edge bands, border band, thin geometry, depth bins (definitions in regions.h).
#include "ao/report/regions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ao::report {
namespace {

bool Connected(const GBuffer& g, int x0, int y0, int x1, int y1, double jump) {
  if (g.IsSky(x0, y0) || g.IsSky(x1, y1)) return false;
  const double a = g.depth(x0, y0);
  const double b = g.depth(x1, y1);
  return std::abs(a - b) <= jump * std::min(a, b);
}

// Separable square dilation: out(p) = 1 iff some in(q) = 1 with Chebyshev |p - q| <= k.
Mask Dilate(const Mask& in, int k) {
  const int w = in.width;
  const int h = in.height;
  Mask tmp(w, h, 0), out(w, h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!in(x, y)) continue;
      for (int xx = std::max(0, x - k); xx <= std::min(w - 1, x + k); ++xx) tmp(xx, y) = 1;
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!tmp(x, y)) continue;
      for (int yy = std::max(0, y - k); yy <= std::min(h - 1, y + k); ++yy) out(x, yy) = 1;
    }
  }
  return out;
}

Mask And(const Mask& a, const Mask& b) {
  Mask out(a.width, a.height, 0);
  for (std::size_t i = 0; i < a.data.size(); ++i) out.data[i] = (a.data[i] && b.data[i]) ? 1 : 0;
  return out;
}

}  // namespace

void RegionSettings::Validate() const {
  if (!(edgeRelativeJump > 0) || !std::isfinite(edgeRelativeJump))
    throw Error(fmt::format("regions.edge_relative_jump: {} is not a finite value > 0", edgeRelativeJump));
  if (edgeBandPx < 0 || edgeBandPx > 256)
    throw Error(fmt::format("regions.edge_band_px: {} is outside [0, 256]", edgeBandPx));
  if (!(radiusWorld > 0)) throw Error(fmt::format("regions.radius: {} is not > 0", radiusWorld));
  if (!(maxRadiusPx >= 1) || !std::isfinite(maxRadiusPx))
    throw Error(fmt::format("regions.max_radius_px: {} is not a finite value >= 1", maxRadiusPx));
  if (thinMaxPx < 1 || thinMaxPx > 64)
    throw Error(fmt::format("regions.thin_max_px: {} is outside [1, 64]", thinMaxPx));
  if (depthBins < 1 || depthBins > 16) throw Error(fmt::format("regions.depth_bins: {} is outside [1, 16]", depthBins));
}

Mask ValidMask(const Plane& test, const Plane& reference, const Plane* referenceSpp, const GBuffer* gbuffer) {
  AO_CHECK(test.SameSize(reference));
  Mask valid(test.width, test.height, 1);
  if (gbuffer) {
    AO_CHECK(gbuffer->id.SameSize(test));
    for (int y = 0; y < test.height; ++y)
      for (int x = 0; x < test.width; ++x) valid(x, y) = gbuffer->IsSky(x, y) ? 0 : 1;
    return valid;
  }
  if (!referenceSpp) return valid;
  AO_CHECK(referenceSpp->SameSize(test));
  for (int y = 0; y < test.height; ++y)
    for (int x = 0; x < test.width; ++x)
      if (test(x, y) == 1.0f && reference(x, y) == 1.0f && (*referenceSpp)(x, y) == 0.0f) valid(x, y) = 0;
  return valid;
}

Mask DepthEdges(const GBuffer& g, double jump) {
  const int w = g.Width();
  const int h = g.Height();
  Mask edges(w, h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (g.IsSky(x, y)) continue;
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int i = 0; i < 4; ++i) {
        if (nx[i] < 0 || ny[i] < 0 || nx[i] >= w || ny[i] >= h) continue;
        if (!Connected(g, x, y, nx[i], ny[i], jump)) edges(x, y) = 1;
      }
    }
  }
  return edges;
}

std::vector<Region> ComputeRegions(const Mask& valid, const GBuffer* g, const RegionSettings& s) {
  s.Validate();
  const int w = valid.width;
  const int h = valid.height;
  std::vector<Region> regions;
  auto add = [&](std::string name, std::string description) -> Region& {
    Region r;
    r.name = std::move(name);
    r.description = std::move(description);
    r.mask = Mask(w, h, 0);
    regions.push_back(std::move(r));
    return regions.back();
  };
  Region& all = add("all", "every non-sky pixel");
  all.available = true;
  all.mask = valid;
  add("depth_edges", fmt::format("within {} px of a depth jump > {:g}x or of sky", s.edgeBandPx, s.edgeRelativeJump));
  add("border", "closer to the image border than the projected AO radius");
  add("thin", fmt::format("continuous surface at most {} px wide or tall", s.thinMaxPx));
  for (int b = 1; b <= s.depthBins; ++b)
    add(fmt::format("depth_bin_{}", b), fmt::format("depth quantile bin {} of {}", b, s.depthBins));
  if (!g) {
    for (Region& r : regions)
      if (r.name != "all") r.description += " (needs a G-buffer)";
    return regions;
  }
  AO_CHECK(g->Width() == w && g->Height() == h);

  // `regions` no longer grows, so references into it stay valid.
  Region& rEdges = regions[1];
  Region& rBorder = regions[2];
  Region& rThin = regions[3];

  rEdges.available = true;
  rEdges.mask = And(Dilate(DepthEdges(*g, s.edgeRelativeJump), s.edgeBandPx), valid);

  rBorder.available = true;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!valid(x, y) || g->IsSky(x, y)) continue;
      const double z = g->depth(x, y);
      double radiusPx = s.maxRadiusPx;
      if (std::isfinite(s.radiusWorld) && z > 0) radiusPx = s.radiusWorld * g->camera.PixelsPerUnit(z);
      radiusPx = std::clamp(radiusPx, 1.0, s.maxRadiusPx);
      const double toBorder = std::min({x + 0.5, y + 0.5, w - (x + 0.5), h - (y + 0.5)});
      if (toBorder < radiusPx) rBorder.mask(x, y) = 1;
    }
  }

  // Thin: maximal runs of connected pixels along rows and columns; a run that touches the image
  // border may continue off-screen and is never thin.
  rThin.available = true;
  for (int y = 0; y < h; ++y) {
    int x = 0;
    while (x < w) {
      if (g->IsSky(x, y)) {
        ++x;
        continue;
      }
      int end = x;
      while (end + 1 < w && Connected(*g, end, y, end + 1, y, s.edgeRelativeJump)) ++end;
      if (end - x + 1 <= s.thinMaxPx && x > 0 && end < w - 1)
        for (int i = x; i <= end; ++i) rThin.mask(i, y) = valid(i, y);
      x = end + 1;
    }
  }
  for (int x = 0; x < w; ++x) {
    int y = 0;
    while (y < h) {
      if (g->IsSky(x, y)) {
        ++y;
        continue;
      }
      int end = y;
      while (end + 1 < h && Connected(*g, x, end, x, end + 1, s.edgeRelativeJump)) ++end;
      if (end - y + 1 <= s.thinMaxPx && y > 0 && end < h - 1)
        for (int i = y; i <= end; ++i) rThin.mask(x, i) = valid(x, i);
      y = end + 1;
    }
  }

  // Depth bins: boundaries are nearest-rank quantiles q_b = P(100 b / N) of the valid depths;
  // bin b holds depths in (q_{b-1}, q_b], bin 1 also its lower end.
  std::vector<double> depths;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (valid(x, y) && !g->IsSky(x, y)) depths.push_back(g->depth(x, y));
  if (!depths.empty()) {
    std::vector<double> bounds{*std::min_element(depths.begin(), depths.end())};
    for (int b = 1; b <= s.depthBins; ++b) bounds.push_back(NearestRankPercentile(depths, 100.0 * b / s.depthBins));
    for (int b = 1; b <= s.depthBins; ++b) {
      Region& r = regions[std::size_t(3 + b)];
      r.available = true;
      r.depthMin = bounds[std::size_t(b - 1)];
      r.depthMax = bounds[std::size_t(b)];
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          if (!valid(x, y) || g->IsSky(x, y)) continue;
          const double z = g->depth(x, y);
          const bool above = b == 1 ? z >= r.depthMin : z > r.depthMin;
          if (above && z <= r.depthMax) r.mask(x, y) = 1;
        }
      }
    }
  } else {
    for (int b = 1; b <= s.depthBins; ++b) regions[std::size_t(3 + b)].available = true;
  }
  return regions;
}

}  // namespace ao::report
