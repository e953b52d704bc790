// Float EXR I/O through OpenImageIO, and atomic writes (temporary name in the target folder, then
// rename), so a failed run never leaves a truncated file behind.
#include "ao/core/exr_io.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "ao/core/error.h"
#include "ao/core/memory.h"

namespace ao {

namespace fs = std::filesystem;

const Plane* ChannelImage::Find(const std::string& name) const {
  for (const auto& [n, p] : channels)
    if (n == name) return &p;
  return nullptr;
}

void ChannelImage::Add(const std::string& name, Plane plane) {
  AO_CHECK(plane.width == width && plane.height == height);
  channels.emplace_back(name, std::move(plane));
}

void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  static std::atomic<int> counter{0};
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw Error(fmt::format("{}: folder {} does not exist", path, dir.string()));
  // Keep the extension last so format detection by name (OpenImageIO) still works.
  const fs::path tmp = dir / fmt::format(".{}.tmp{}-{}{}", target.stem().string(), int(getpid()), counter++,
                                         target.extension().string());
  try {
    write(tmp.string());
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw Error(fmt::format("{}: cannot rename temporary file into place: {}", path, ec.message()));
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void WriteTextFile(const std::string& path, const std::string& text) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(fmt::format("{}: write failed", path));
  });
}

std::string ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(fmt::format("{}: no such file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteExr(const std::string& path, const ChannelImage& image) {
  AO_CHECK(image.width > 0 && image.height > 0 && !image.channels.empty());
  const int nch = int(image.channels.size());
  OIIO::ImageSpec spec(image.width, image.height, nch, OIIO::TypeDesc::FLOAT);
  spec.channelnames.clear();
  for (const auto& [name, plane] : image.channels) {
    AO_CHECK(plane.width == image.width && plane.height == image.height);
    spec.channelnames.push_back(name);
  }
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  spec.attribute("compression", "zip");
  for (const auto& [k, v] : image.stringAttributes) spec.attribute(k, v);
  for (const auto& [k, v] : image.floatAttributes) spec.attribute(k, v);
  for (const auto& [k, v] : image.matrixAttributes) {
    AO_CHECK(v.size() == 16);
    spec.attribute(k, OIIO::TypeMatrix44, v.data());
  }
  std::vector<float> interleaved(std::size_t(image.width) * std::size_t(image.height) * std::size_t(nch));
  for (int c = 0; c < nch; ++c) {
    const Plane& p = image.channels[std::size_t(c)].second;
    for (std::size_t i = 0; i < p.data.size(); ++i) interleaved[i * std::size_t(nch) + std::size_t(c)] = p.data[i];
  }
  WriteAtomically(path, [&](const std::string& tmp) {
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw Error(fmt::format("{}: cannot create an EXR writer: {}", path, OIIO::geterror()));
    if (!out->open(tmp, spec)) throw Error(fmt::format("{}: cannot open for writing: {}", path, out->geterror()));
    if (!out->write_image(OIIO::TypeDesc::FLOAT, interleaved.data()))
      throw Error(fmt::format("{}: write failed: {}", path, out->geterror()));
    if (!out->close()) throw Error(fmt::format("{}: close failed: {}", path, out->geterror()));
  });
}


namespace {

// Walks the OpenEXR header(s) and refuses attributes whose declared size runs past the end of the
// file. OpenEXR 3.1 allocates whatever size a header declares before noticing the file is too
// short, so a corrupt or truncated header could otherwise cost gigabytes before it fails.
// Files that are not EXR pass through untouched (OpenImageIO reports those).
void CheckExrHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  in.seekg(0, std::ios::end);
  const std::int64_t fileSize = std::int64_t(in.tellg());
  in.seekg(0);
  unsigned char magic[8];
  if (!in.read(reinterpret_cast<char*>(magic), 8)) return;
  if (!(magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01)) return;
  const bool longNames = (magic[5] & 0x04) != 0;
  const bool multiPart = (magic[5] & 0x10) != 0;
  const std::size_t maxName = longNames ? 255 : 31;
  auto readString = [&](std::string& out) {
    out.clear();
    char c;
    while (in.get(c)) {
      if (c == '\0') return true;
      out.push_back(c);
      if (out.size() > maxName) throw Error(fmt::format("{}: corrupt EXR header (attribute name too long)", path));
    }
    throw Error(fmt::format("{}: truncated EXR header", path));
  };
  for (int part = 0; part < 4096; ++part) {
    std::string name, type;
    int attributes = 0;
    while (true) {
      readString(name);
      if (name.empty()) break;
      readString(type);
      unsigned char sz[4];
      if (!in.read(reinterpret_cast<char*>(sz), 4)) throw Error(fmt::format("{}: truncated EXR header", path));
      const std::int64_t size = std::int64_t(std::int32_t(std::uint32_t(sz[0]) | std::uint32_t(sz[1]) << 8 |
                                                          std::uint32_t(sz[2]) << 16 | std::uint32_t(sz[3]) << 24));
      const std::int64_t here = std::int64_t(in.tellg());
      if (size < 0 || size > fileSize - here)
        throw Error(fmt::format("{}: corrupt or truncated EXR header (attribute '{}' claims {} bytes, {} remain)", path,
                                name, size, fileSize - here));
      if (name == "dataWindow" && type == "box2i" && size == 16) {
        // Refuse absurd windows here: OpenEXR sizes its line buffers from them on open.
        unsigned char b[16];
        if (!in.read(reinterpret_cast<char*>(b), 16)) throw Error(fmt::format("{}: truncated EXR header", path));
        auto i32 = [&](int o) {
          return std::int64_t(std::int32_t(std::uint32_t(b[o]) | std::uint32_t(b[o + 1]) << 8 |
                                           std::uint32_t(b[o + 2]) << 16 | std::uint32_t(b[o + 3]) << 24));
        };
        const std::int64_t w = i32(8) - i32(0) + 1, h = i32(12) - i32(4) + 1;
        if (w < 1 || h < 1 || w > 65536 || h > 65536)
          throw Error(fmt::format("{}: EXR data window {}x{} is empty or absurd", path, w, h));
        CheckMemory(2.0 * double(w) * double(h) * 4.0, fmt::format("{} ({}x{})", path, w, h));
      } else {
        in.seekg(size, std::ios::cur);
      }
      ++attributes;
    }
    if (!multiPart || attributes == 0) return;
  }
}

}  // namespace

ChannelImage ReadExr(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(fmt::format("{}: no such file", path));
  CheckExrHeader(path);
  // OpenImageIO refuses oversized headers itself before OpenEXR allocates for them.
  OIIO::attribute("limits:imagesize_MB", int(std::min(MemoryLimitBytes() / 1048576.0, 1e9)));
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw Error(fmt::format("{}: not a readable image: {}", path, OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1)
    throw Error(fmt::format("{}: empty image ({}x{}, {} channels)", path, spec.width, spec.height, spec.nchannels));
  // Twice the floats: the interleaved read buffer plus the planes it is split into.
  const double bytes = 2.0 * double(spec.width) * double(spec.height) * double(spec.nchannels) * 4.0;
  if (spec.width > 65536 || spec.height > 65536 || spec.nchannels > 64)
    throw Error(fmt::format("{}: absurd image size {}x{} with {} channels", path, spec.width, spec.height,
                            spec.nchannels));
  CheckMemory(bytes, fmt::format("{} ({}x{}, {} channels)", path, spec.width, spec.height, spec.nchannels));
  if (spec.depth > 1 || spec.deep) throw Error(fmt::format("{}: volume or deep images are not supported", path));
  ChannelImage image;
  image.width = spec.width;
  image.height = spec.height;
  const int nch = spec.nchannels;
  std::vector<float> interleaved(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(nch));
  if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, interleaved.data()))
    throw Error(fmt::format("{}: cannot read pixels (truncated or corrupt?): {}", path, in->geterror()));
  for (int c = 0; c < nch; ++c) {
    Plane p(spec.width, spec.height);
    for (std::size_t i = 0; i < p.data.size(); ++i) p.data[i] = interleaved[i * std::size_t(nch) + std::size_t(c)];
    std::string name = c < int(spec.channelnames.size()) ? spec.channelnames[std::size_t(c)] : fmt::format("ch{}", c);
    image.channels.emplace_back(std::move(name), std::move(p));
  }
  for (const OIIO::ParamValue& pv : spec.extra_attribs) {
    const std::string name = pv.name().string();
    if (pv.type() == OIIO::TypeString) {
      image.stringAttributes[name] = pv.get_string();
    } else if (pv.type() == OIIO::TypeFloat) {
      image.floatAttributes[name] = pv.get_float();
    } else if (pv.type() == OIIO::TypeMatrix44) {
      const float* m = static_cast<const float*>(pv.data());
      image.matrixAttributes[name] = std::vector<float>(m, m + 16);
    }
  }
  in->close();
  return image;
}

AoImage CropAoImage(const AoImage& image, int x0, int y0, int w, int h) {
  AO_CHECK(x0 >= 0 && y0 >= 0 && w >= 0 && h >= 0 && x0 + w <= image.accessibility.width &&
           y0 + h <= image.accessibility.height);
  const auto crop = [&](const Plane& p) {
    if (p.empty()) return Plane();
    Plane out(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) out(x, y) = p(x0 + x, y0 + y);
    return out;
  };
  AoImage out;
  out.accessibility = crop(image.accessibility);
  out.stdError = crop(image.stdError);
  out.spp = crop(image.spp);
  out.attributes = image.attributes;
  return out;
}

void WriteAoExr(const std::string& path, const AoImage& image) {
  const Plane& y = image.accessibility;
  ChannelImage out;
  out.width = y.width;
  out.height = y.height;
  for (float v : y.data) AO_CHECK(std::isfinite(v));
  out.Add("Y", y);
  if (!image.stdError.empty()) out.Add("stderr", image.stdError);
  if (!image.spp.empty()) out.Add("spp", image.spp);
  for (const auto& [k, v] : image.attributes) out.stringAttributes["aoval:" + k] = v;
  WriteExr(path, out);
}

AoImage ReadAoExr(const std::string& path) {
  ChannelImage in = ReadExr(path);
  const Plane* y = in.Find("Y");
  if (!y) throw Error(fmt::format("{}: no channel Y (accessibility)", path));
  AoImage out;
  out.accessibility = *y;
  if (const Plane* e = in.Find("stderr")) out.stdError = *e;
  if (const Plane* s = in.Find("spp")) out.spp = *s;
  auto checkFinite = [&](const Plane& p, const char* ch) {
    for (int yy = 0; yy < p.height; ++yy)
      for (int x = 0; x < p.width; ++x)
        if (!std::isfinite(p(x, yy)))
          throw Error(fmt::format("{}: channel {} is not finite at pixel ({}, {})", path, ch, x, yy));
  };
  checkFinite(out.accessibility, "Y");
  if (!out.stdError.empty()) checkFinite(out.stdError, "stderr");
  for (const auto& [k, v] : in.stringAttributes)
    if (k.rfind("aoval:", 0) == 0) out.attributes[k.substr(6)] = v;
  return out;
}

}  // namespace ao
