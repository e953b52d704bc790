// Pixel regions the metrics are reported for (issue 5 item 1): the valid (non-sky) pixels, depth-
// discontinuity bands, the screen-border band, thin geometry and depth bins. docs/report.md
// repeats these definitions for users.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "ao/core/gbuffer.h"
#include "ao/report/metrics.h"

namespace ao::report {

struct RegionSettings {
  static constexpr double kUnknownRadius = std::numeric_limits<double>::infinity();

  double edgeRelativeJump = 0.1;        // default 0.1, range (0, inf): 4-neighbours p, q form a depth
                                        // edge when |z_p - z_q| / min(z_p, z_q) exceeds it, or q is sky
  int edgeBandPx = 4;                   // default 4 px, range [0, 256]: band = valid pixels within this
                                        // Chebyshev distance of an edge pixel (halos reach about here)
  double radiusWorld = kUnknownRadius;  // AO radius R, world units, > 0; default +inf (unknown):
                                        // the border band is then maxRadiusPx wide
  double maxRadiusPx = 64.0;            // default 64 px, range [1, inf): clamp of the projected radius, as
                                        // HBAO clamps its screen-space radius
  int thinMaxPx = 3;                    // default 3 px, range [1, 64]: thin = a continuous run (no edge, no
                                        // sky) of at most this many pixels, horizontally or vertically, not
                                        // touching the image border
  int depthBins = 4;                    // default 4, range [1, 16]: bins of equal pixel count by depth
  void Validate() const;                // throws ao::Error naming the field
};

struct Region {
  std::string name;         // JSON key: "all", "depth_edges", "border", "thin", "depth_bin_1".."N"
  std::string description;  // one line for tables
  bool available = false;   // false when it needs a G-buffer and none was given (mask all 0)
  Mask mask;                // subset of the valid mask
  double depthMin = 0;      // depth bins only: the bin is (depthMin, depthMax], first bin closed
  double depthMax = 0;
};

// Valid pixels (metrics ignore the rest). With a G-buffer: id >= 0. Without: every pixel except
// those where test == 1, reference == 1 and the reference's spp == 0 (sky as the reference
// writes it); without an spp plane every pixel is valid.
Mask ValidMask(const Plane& test, const Plane& reference, const Plane* referenceSpp, const GBuffer* gbuffer);

// Depth-edge pixels per RegionSettings::edgeRelativeJump (exposed for tests).
Mask DepthEdges(const GBuffer& gbuffer, double relativeJump);

// The regions in a fixed order: all, depth_edges, border, thin, depth_bin_1..N. Without a
// G-buffer only `all` is available. Sizes must match; the G-buffer's camera gives pixels per unit.
std::vector<Region> ComputeRegions(const Mask& valid, const GBuffer* gbuffer, const RegionSettings& settings);

}  // namespace ao::report
