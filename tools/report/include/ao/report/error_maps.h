// Error-map and preview images as PNG bytes: signed error on a diverging colour map, absolute error
// on a sequential one (OpenImageIO color_map, linear -> sRGB before 8-bit PNG), AO previews.
#pragma once

#include <string>
#include <vector>

#include "ao/report/metrics.h"

namespace ao::report {

using Bytes = std::vector<unsigned char>;

// Fixed colour scales, so maps of different runs compare by eye. Stated in every metrics JSON
// ("error_maps") and in the report's legends.
inline constexpr double kDefaultSignedScale = 0.25;  // signed map spans [-0.25, +0.25] accessibility
inline constexpr double kDefaultAbsScale = 0.25;     // absolute map spans [0, 0.25]
inline constexpr const char* kSignedColorMap = "blue-white-red (ColorBrewer RdBu knots)";
inline constexpr const char* kAbsColorMap = "magma";

// Signed error e = test - reference: e = -scale is dark blue (test too dark: too much occlusion,
// e.g. halos), 0 white, +scale dark red (test too open); clamped beyond. Pixels with valid == 0
// are neutral grey (sRGB 128). Sizes must match; scale > 0.
Bytes SignedErrorPng(const Plane& signedError, const Mask& valid, double scale);
// |e| on magma: 0 black, >= scale pale yellow; invalid pixels neutral grey.
Bytes AbsErrorPng(const Plane& absError, const Mask& valid, double scale);
// Accessibility preview: grey level = A (no transfer curve, as engines display AO buffers).
Bytes AccessibilityPng(const Plane& accessibility);
// A horizontal colour bar (left = -scale or 0, right = +scale) for legends; `signedMap` picks the map.
Bytes ColourBarPng(bool signedMap, int widthPx, int heightPx);

// Writes bytes atomically (ao::WriteAtomically). Throws ao::Error on failure.
void WriteBinaryFile(const std::string& path, const Bytes& bytes);
// Reads a whole file; throws ao::Error naming it.
Bytes ReadBinaryFile(const std::string& path);

}  // namespace ao::report
