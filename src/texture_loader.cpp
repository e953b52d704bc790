// texture_loader: reads the alpha channel of an image (file or encoded bytes in memory) through
// the OpenImageIO module (ao/core/image_codec.h), for alpha-masked materials. Refuses absurd sizes
// before allocating.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

#include "ao/core/error.h"
#include "ao/core/image_codec.h"
#include "ao/core/loaders.h"

namespace ao {
namespace {

// Largest accepted side: 16384 is the usual GPU texture limit; anything larger in a mask is almost
// certainly a corrupt header, and 16384^2 floats (1 GiB) is the most we are willing to allocate.
constexpr int kMaxTextureSide = 16384;

// Reads subimage 0, MIP level 0 of an opened image. The alpha channel is the one the spec's roles
// name (spec.alpha_channel); a one-channel image is its own alpha; otherwise alpha is 1.
AlphaTexture ReadAlpha(ImageReader& in, const std::string& name) {
  const int w = in.Width(), h = in.Height(), nch = in.Channels();
  if (w <= 0 || h <= 0 || nch <= 0)
    throw Error(fmt::format("{}: image has no pixels ({}x{}, {} channels)", name, w, h, nch));
  if (w > kMaxTextureSide || h > kMaxTextureSide || in.Depth() > 1)
    throw Error(fmt::format("{}: image of {}x{}x{} texels exceeds the {}x{} limit for masks", name, w, h, in.Depth(),
                            kMaxTextureSide, kMaxTextureSide));
  AlphaTexture tex;
  tex.name = name;
  tex.width = w;
  tex.height = h;
  const std::size_t count = std::size_t(w) * std::size_t(h);
  int channel = in.AlphaChannel();
  if (channel < 0 || channel >= nch) channel = nch == 1 ? 0 : -1;
  if (channel < 0) {
    tex.alpha.assign(count, 1.0f);
    return tex;
  }
  tex.alpha.resize(count);
  in.ReadChannel(channel, tex.alpha.data());
  // HDR formats can store anything: a non-finite alpha becomes a hole, the rest is clamped.
  for (float& a : tex.alpha) a = std::isfinite(a) ? std::clamp(a, 0.0f, 1.0f) : 0.0f;
  return tex;
}

// A file name whose extension lets OpenImageIO pick a reader for bytes without a file name:
// sniffed from the signature, else taken from `name`.
std::string FormatHint(const std::string& name, const unsigned char* data, std::size_t size) {
  static const unsigned char kPng[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  static const unsigned char kJpeg[] = {0xff, 0xd8, 0xff};
  if (size >= sizeof(kPng) && std::memcmp(data, kPng, sizeof(kPng)) == 0) return "memory.png";
  if (size >= sizeof(kJpeg) && std::memcmp(data, kJpeg, sizeof(kJpeg)) == 0) return "memory.jpg";
  if (size >= 4 && std::memcmp(data, "\x76\x2f\x31\x01", 4) == 0) return "memory.exr";
  if (size >= 2 && std::memcmp(data, "BM", 2) == 0) return "memory.bmp";
  const std::string ext = std::filesystem::path(name).extension().string();
  if (!ext.empty()) return "memory" + ext;
  return "";
}

}  // namespace

AlphaTexture LoadAlphaTexture(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(fmt::format("{}: image file not found", path));
  ImageReader in = ImageReader::OpenFile(path);
  return ReadAlpha(in, path);
}

AlphaTexture LoadAlphaTextureFromMemory(const std::string& name, const unsigned char* data, std::size_t size) {
  if (data == nullptr || size == 0) throw Error(fmt::format("{}: image data is empty", name));
  const std::string hint = FormatHint(name, data, size);
  if (hint.empty()) throw Error(fmt::format("{}: unrecognised image format", name));
  ImageReader in = ImageReader::OpenMemory(name, hint, data, size);
  return ReadAlpha(in, name);
}

}  // namespace ao
