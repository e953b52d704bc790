// Colour-mapped error images encoded to PNG in memory with OpenImageIO, through the module that
// ao/core/image_codec.h opens on first use.
#include "ao/report/error_maps.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "ao/core/exr_io.h"
#include "ao/core/image_codec.h"

namespace ao::report {
namespace {

// IEC 61966-2-1 sRGB decoding, used once to turn the palette's sRGB knots into the linear values
// color_map interpolates (OpenImageIO's own maps are stored linear too).
float SrgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// ColorBrewer RdBu (Brewer, colorbrewer2.org), 5 of its 11-class knots, blue -> white -> red:
// #053061 #4393c3 #f7f7f7 #d6604d #67001f.
std::vector<float> DivergingKnots() {
  const float srgb[5][3] = {
      {0x05, 0x30, 0x61}, {0x43, 0x93, 0xc3}, {0xf7, 0xf7, 0xf7}, {0xd6, 0x60, 0x4d}, {0x67, 0x00, 0x1f}};
  std::vector<float> knots;
  for (const auto& k : srgb)
    for (float c : k) knots.push_back(SrgbToLinear(c / 255.0f));
  return knots;
}

constexpr float kInvalidGreyLinear = 0.21586f;  // sRGB 128/255 decoded: neutral mid grey

// unit in [0,1] per pixel -> colour map (linear) -> invalid grey -> sRGB -> PNG.
Bytes MapToPng(const Plane& unit, const Mask* valid, bool diverging) {
  const int w = unit.width;
  const int h = unit.height;
  AO_CHECK(w > 0 && h > 0);
  std::vector<float> rgb = diverging ? ColorMap(unit, DivergingKnots()) : ColorMap(unit, std::string(kAbsColorMap));
  if (valid) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (!(*valid)(x, y)) {
          float* p = &rgb[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3];
          p[0] = p[1] = p[2] = kInvalidGreyLinear;
        }
  }
  LinearToSrgb(rgb, w, h);
  return EncodePng(rgb.data(), w, h, 3);
}

}  // namespace

Bytes SignedErrorPng(const Plane& e, const Mask& valid, double scale) {
  AO_CHECK(e.SameSize(valid) && scale > 0);
  Plane unit(e.width, e.height);
  for (std::size_t i = 0; i < e.data.size(); ++i)
    unit.data[i] = float(std::clamp(0.5 + double(e.data[i]) / (2.0 * scale), 0.0, 1.0));
  return MapToPng(unit, &valid, true);
}

Bytes AbsErrorPng(const Plane& a, const Mask& valid, double scale) {
  AO_CHECK(a.SameSize(valid) && scale > 0);
  Plane unit(a.width, a.height);
  for (std::size_t i = 0; i < a.data.size(); ++i) unit.data[i] = float(std::clamp(double(a.data[i]) / scale, 0.0, 1.0));
  return MapToPng(unit, &valid, false);
}

Bytes AccessibilityPng(const Plane& a) {
  AO_CHECK(a.width > 0 && a.height > 0);
  std::vector<float> grey(a.data.size());
  for (std::size_t i = 0; i < grey.size(); ++i) grey[i] = std::clamp(a.data[i], 0.0f, 1.0f);
  return EncodePng(grey.data(), a.width, a.height, 1);
}

Bytes ColourBarPng(bool signedMap, int widthPx, int heightPx) {
  AO_CHECK(widthPx >= 2 && heightPx >= 1);
  Plane unit(widthPx, heightPx);
  for (int y = 0; y < heightPx; ++y)
    for (int x = 0; x < widthPx; ++x) unit(x, y) = float(x) / float(widthPx - 1);
  return MapToPng(unit, nullptr, signedMap);
}

void WriteBinaryFile(const std::string& path, const Bytes& bytes) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.close();
    if (!out) throw Error(fmt::format("{}: write failed", path));
  });
}

Bytes ReadBinaryFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace ao::report
