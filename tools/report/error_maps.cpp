// Colour-mapped error images encoded to PNG in memory with OpenImageIO.
#include "ao/report/error_maps.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "ao/core/exr_io.h"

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

Bytes EncodePng(const OIIO::ImageBuf& buf) {
  Bytes bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  auto out = OIIO::ImageOutput::create("png", &proxy);
  if (!out) throw Error(fmt::format("cannot create a PNG encoder: {}", OIIO::geterror()));
  OIIO::ImageSpec spec(buf.spec().width, buf.spec().height, buf.spec().nchannels, OIIO::TypeDesc::UINT8);
  if (!out->open("memory.png", spec) || !out->write_image(OIIO::TypeDesc::FLOAT, buf.localpixels()) || !out->close())
    throw Error(fmt::format("PNG encoding failed: {}", out->geterror()));
  return bytes;
}

// unit in [0,1] per pixel -> colour map (linear) -> invalid grey -> sRGB -> PNG.
Bytes MapToPng(const Plane& unit, const Mask* valid, bool diverging) {
  const int w = unit.width;
  const int h = unit.height;
  AO_CHECK(w > 0 && h > 0);
  OIIO::ImageBuf src(OIIO::ImageSpec(w, h, 1, OIIO::TypeDesc::FLOAT));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) src.setpixel(x, y, &unit(x, y), 1);
  OIIO::ImageBuf mapped;
  if (diverging) {
    const std::vector<float> knots = DivergingKnots();
    mapped = OIIO::ImageBufAlgo::color_map(src, 0, int(knots.size() / 3), 3, knots);
  } else {
    mapped = OIIO::ImageBufAlgo::color_map(src, 0, kAbsColorMap);
  }
  if (mapped.has_error()) throw Error(fmt::format("color_map failed: {}", mapped.geterror()));
  if (valid) {
    const float grey[3] = {kInvalidGreyLinear, kInvalidGreyLinear, kInvalidGreyLinear};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (!(*valid)(x, y)) mapped.setpixel(x, y, grey, 3);
  }
  OIIO::ImageBuf srgb;
  if (!OIIO::ImageBufAlgo::colorconvert(srgb, mapped, "linear", "sRGB"))
    throw Error(fmt::format("linear -> sRGB conversion failed: {}", srgb.geterror()));
  return EncodePng(srgb);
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
  OIIO::ImageBuf buf(OIIO::ImageSpec(a.width, a.height, 1, OIIO::TypeDesc::FLOAT));
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      const float v = std::clamp(a(x, y), 0.0f, 1.0f);
      buf.setpixel(x, y, &v, 1);
    }
  }
  return EncodePng(buf);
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
