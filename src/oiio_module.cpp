// libaoval_oiio.so: the AoOiioApi of oiio_module.h over OpenImageIO. The only code that includes
// OpenImageIO headers; everything here catches its own exceptions (none may cross the C ABI).
#include "oiio_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

struct AoOiioReader {
  std::unique_ptr<OIIO::Filesystem::IOMemReader> memory;  // only for openMemory; outlives `input`
  std::unique_ptr<OIIO::ImageInput> input;
};

namespace {

// A fixed buffer, not a std::string: LeakSanitizer does not scan the thread-local storage of a
// dlopen()ed library, so a heap string held only there would be reported as a leak. Messages
// longer than the buffer are cut.
thread_local char gLastError[2048];

int Fail(const std::string& message) {
  const std::size_t n = std::min(message.size(), sizeof(gLastError) - 1);
  std::memcpy(gLastError, message.data(), n);
  gLastError[n] = '\0';
  return 0;
}

// Runs fn, turning any exception (OpenImageIO's own, bad_alloc) into a failure.
template <class Fn>
int Guard(Fn&& fn) {
  try {
    gLastError[0] = '\0';
    return fn();
  } catch (const std::exception& e) {
    return Fail(e.what());
  } catch (...) {
    return Fail("unknown exception in OpenImageIO");
  }
}

const char* LastError() { return gLastError; }

AoOiioReader* OpenFile(const char* path) {
  AoOiioReader* result = nullptr;
  Guard([&] {
    auto reader = std::make_unique<AoOiioReader>();
    reader->input = OIIO::ImageInput::open(path);
    if (!reader->input) return Fail(OIIO::geterror());
    result = reader.release();
    return 1;
  });
  return result;
}

AoOiioReader* OpenMemory(const char* formatHint, const unsigned char* data, size_t size) {
  AoOiioReader* result = nullptr;
  Guard([&] {
    auto reader = std::make_unique<AoOiioReader>();
    reader->memory = std::make_unique<OIIO::Filesystem::IOMemReader>(data, size);
    reader->input = OIIO::ImageInput::open(formatHint, nullptr, reader->memory.get());
    if (!reader->input) return Fail(OIIO::geterror());
    result = reader.release();
    return 1;
  });
  return result;
}

void Info(const AoOiioReader* reader, AoOiioImageInfo* info) {
  const OIIO::ImageSpec& spec = reader->input->spec();
  info->width = spec.width;
  info->height = spec.height;
  info->depth = spec.depth;
  info->channels = spec.nchannels;
  info->alphaChannel = spec.alpha_channel;
}

int ReadChannel(AoOiioReader* reader, int channel, float* out) {
  return Guard([&] {
    if (!reader->input->read_image(0, 0, channel, channel + 1, OIIO::TypeDesc::FLOAT, out))
      return Fail(reader->input->geterror());
    return 1;
  });
}

void Close(AoOiioReader* reader) {
  if (!reader) return;
  try {
    if (reader->input) reader->input->close();
  } catch (...) {
  }
  delete reader;
}

int ColorMap(const float* unit, int width, int height, const char* mapName, const float* knots, int knotCount,
             float* rgb) {
  return Guard([&] {
    // The source is only read; ImageBuf wraps the caller's memory without copying it.
    const OIIO::ImageBuf src(OIIO::ImageSpec(width, height, 1, OIIO::TypeDesc::FLOAT), const_cast<float*>(unit));
    OIIO::ImageBuf mapped = mapName ? OIIO::ImageBufAlgo::color_map(src, 0, mapName)
                                    : OIIO::ImageBufAlgo::color_map(
                                          src, 0, knotCount, 3, OIIO::cspan<float>(knots, std::size_t(knotCount) * 3));
    if (mapped.has_error()) return Fail("color_map failed: " + mapped.geterror());
    if (!mapped.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, rgb))
      return Fail("color_map failed: " + mapped.geterror());
    return 1;
  });
}

int LinearToSrgb(float* rgb, int width, int height) {
  return Guard([&] {
    const OIIO::ImageBuf src(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT), rgb);
    OIIO::ImageBuf srgb;
    if (!OIIO::ImageBufAlgo::colorconvert(srgb, src, "linear", "sRGB"))
      return Fail("linear -> sRGB conversion failed: " + srgb.geterror());
    if (!srgb.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, rgb))
      return Fail("linear -> sRGB conversion failed: " + srgb.geterror());
    return 1;
  });
}

int EncodePng(const float* pixels, int width, int height, int channels, AoOiioSink sink, void* context) {
  return Guard([&] {
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto out = OIIO::ImageOutput::create("png", &proxy);
    if (!out) return Fail("cannot create a PNG encoder: " + OIIO::geterror());
    const OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
    if (!out->open("memory.png", spec) || !out->write_image(OIIO::TypeDesc::FLOAT, pixels) || !out->close())
      return Fail("PNG encoding failed: " + out->geterror());
    sink(context, bytes.data(), bytes.size());
    return 1;
  });
}

const AoOiioApi kApi = {
    AO_OIIO_ABI_VERSION, LastError, OpenFile, OpenMemory, Info, ReadChannel, Close, ColorMap, LinearToSrgb, EncodePng,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const AoOiioApi* aoval_oiio_api(void) { return &kApi; }
