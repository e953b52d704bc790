// Float EXR I/O through OpenEXR's C++ API (Imf), and atomic writes (temporary name in the target
// folder, then rename), so a failed run never leaves a truncated file behind.
#include "ao/core/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMatrixAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfOutputFile.h>
#include <ImfPartType.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "ao/core/error.h"
#include "ao/core/memory.h"
#include "ao/core/parallel.h"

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
  // Keep the extension last so tools that pick a format by name still can.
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

namespace {

std::once_flag gExrThreadsOnce;

// OpenEXR's worker pool: DefaultThreadCount() threads unless SetExrThreads chose first.
void InitExrThreads() {
  std::call_once(gExrThreadsOnce, [] { Imf::setGlobalThreadCount(DefaultThreadCount()); });
}

// Attributes every EXR header has, or that describe its layout: OpenEXR writes them itself, so
// they are not user attributes (and have other types than string, float and matrix).
bool IsStructuralAttribute(const std::string& name) {
  static const char* const kNames[] = {
      "channels", "compression", "dataWindow",       "displayWindow",      "lineOrder",
      "tiles",    "type",        "pixelAspectRatio", "screenWindowCenter", "screenWindowWidth",
      "name",     "version",     "chunkCount",       "maxSamplesPerPixel"};
  for (const char* n : kNames)
    if (name == n) return true;
  return false;
}

}  // namespace

void SetExrThreads(int threads) {
  AO_CHECK(threads >= 0);
  std::call_once(gExrThreadsOnce, [] {});
  Imf::setGlobalThreadCount(threads);
}

void WriteExr(const std::string& path, const ChannelImage& image) {
  AO_CHECK(image.width > 0 && image.height > 0 && !image.channels.empty());
  InitExrThreads();
  Imf::Header header(image.width, image.height);
  header.compression() = Imf::ZIP_COMPRESSION;  // zlib over blocks of 16 scan lines
  Imf::FrameBuffer frame;
  const std::size_t rowBytes = std::size_t(image.width) * sizeof(float);
  for (const auto& [name, plane] : image.channels) {
    AO_CHECK(plane.width == image.width && plane.height == image.height && !name.empty());
    AO_CHECK(header.channels().findChannel(name) == nullptr);  // names are unique
    header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    // OpenEXR only reads through the slice when writing.
    frame.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(plane.data.data())),
                                  sizeof(float), rowBytes));
  }
  for (const auto& [k, v] : image.stringAttributes) {
    AO_CHECK(!IsStructuralAttribute(k));
    header.insert(k, Imf::StringAttribute(v));
  }
  for (const auto& [k, v] : image.floatAttributes) {
    AO_CHECK(!IsStructuralAttribute(k));
    header.insert(k, Imf::FloatAttribute(v));
  }
  for (const auto& [k, v] : image.matrixAttributes) {
    AO_CHECK(v.size() == 16 && !IsStructuralAttribute(k));
    Imath::M44f m;
    for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = v[std::size_t(i)];
    header.insert(k, Imf::M44fAttribute(m));
  }
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) throw Error(fmt::format("{}: cannot open for writing", path));
    try {
      Imf::StdOFStream stream(os, tmp.c_str());
      // The file's offset table is written when `out` is destroyed; a failure there only shows in
      // the stream's state, checked below.
      Imf::OutputFile out(stream, header);
      out.setFrameBuffer(frame);
      out.writePixels(image.height);
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}: write failed: {}", path, e.what()));
    }
    os.close();
    if (!os) throw Error(fmt::format("{}: write failed", path));
  });
}

namespace {

// Walks the OpenEXR header(s) and refuses attributes whose declared size runs past the end of the
// file. OpenEXR 3.1 allocates whatever size a header declares before noticing the file is too
// short, so a corrupt or truncated header could otherwise cost gigabytes before it fails.
// Files that are not EXR are refused here too.
void CheckExrHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open for reading", path));
  in.seekg(0, std::ios::end);
  const std::int64_t fileSize = std::int64_t(in.tellg());
  in.seekg(0);
  unsigned char magic[8];
  if (!in.read(reinterpret_cast<char*>(magic), 8) ||
      !(magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01))
    throw Error(fmt::format("{}: not a readable image: {}", path,
                            fileSize == 0 ? "the file is empty" : "not an OpenEXR file (no EXR signature)"));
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
  InitExrThreads();
  try {
    // Part 0 of a multi-part file, as other readers take the first subimage.
    Imf::MultiPartInputFile file(path.c_str());
    const Imf::Header& header = file.header(0);
    if (header.hasType() && (header.type() == Imf::DEEPSCANLINE || header.type() == Imf::DEEPTILE))
      throw Error(fmt::format("{}: volume or deep images are not supported", path));
    const Imath::Box2i dw = header.dataWindow();
    const std::int64_t width = std::int64_t(dw.max.x) - dw.min.x + 1, height = std::int64_t(dw.max.y) - dw.min.y + 1;
    int nch = 0;
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) ++nch;
    if (width < 1 || height < 1 || nch < 1)
      throw Error(fmt::format("{}: empty image ({}x{}, {} channels)", path, width, height, nch));
    if (width > 65536 || height > 65536 || nch > 64)
      throw Error(fmt::format("{}: absurd image size {}x{} with {} channels", path, width, height, nch));
    // The planes are the only allocation: OpenEXR converts and writes into them directly.
    const double bytes = double(width) * double(height) * double(nch) * 4.0;
    CheckMemory(bytes, fmt::format("{} ({}x{}, {} channels)", path, width, height, nch));
    ChannelImage image;
    image.width = int(width);
    image.height = int(height);
    Imf::FrameBuffer frame;
    image.channels.reserve(std::size_t(nch));
    for (auto c = header.channels().begin(); c != header.channels().end(); ++c) {
      if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
        throw Error(fmt::format("{}: channel {} is subsampled ({}x{}); not supported", path, c.name(),
                                c.channel().xSampling, c.channel().ySampling));
      image.channels.emplace_back(c.name(), Plane(image.width, image.height));
      // Slice::Make offsets the base pointer by the data window's origin without pointer overflow.
      frame.insert(c.name(), Imf::Slice::Make(Imf::FLOAT, image.channels.back().second.data.data(), dw, sizeof(float),
                                              std::size_t(width) * sizeof(float)));
    }
    try {
      Imf::InputPart part(file, 0);
      part.setFrameBuffer(frame);
      part.readPixels(dw.min.y, dw.max.y);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}: cannot read pixels (truncated or corrupt?): {}", path, e.what()));
    }
    for (auto a = header.begin(); a != header.end(); ++a) {
      const std::string name = a.name();
      if (IsStructuralAttribute(name)) continue;
      const Imf::Attribute& attr = a.attribute();
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&attr)) {
        image.stringAttributes[name] = s->value();
      } else if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&attr)) {
        image.floatAttributes[name] = f->value();
      } else if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&attr)) {
        std::vector<float> v(16);
        for (int i = 0; i < 16; ++i) v[std::size_t(i)] = m->value()[i / 4][i % 4];
        image.matrixAttributes[name] = std::move(v);
      } else if (const auto* d = dynamic_cast<const Imf::M44dAttribute*>(&attr)) {
        std::vector<float> v(16);
        for (int i = 0; i < 16; ++i) v[std::size_t(i)] = float(d->value()[i / 4][i % 4]);
        image.matrixAttributes[name] = std::move(v);
      }
    }
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {  // Iex exceptions, and bad_alloc from a corrupt header
    throw Error(fmt::format("{}: not a readable image: {}", path, e.what()));
  }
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
