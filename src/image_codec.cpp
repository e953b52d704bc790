// image_codec: opens libaoval_oiio.so on first use (image_codec.h says where it is looked for) and
// wraps its C interface (oiio_module.h) in C++ that throws ao::Error.
#include "ao/core/image_codec.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <utility>

#include "ao/core/error.h"
#include "oiio_module.h"

namespace ao {
namespace {

namespace fs = std::filesystem;

struct Module {
  std::string path;
  const AoOiioApi* api = nullptr;
};

std::mutex gPathMutex;
std::string gPath;  // SetImageCodecModulePath's, "" = the search

std::vector<std::string> CandidatePaths() {
  {
    const std::lock_guard<std::mutex> lock(gPathMutex);
    if (!gPath.empty()) return {gPath};
  }
  if (const char* env = std::getenv("AOVAL_OIIO_MODULE"); env != nullptr && *env != '\0') return {env};
  std::vector<std::string> paths;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back((exe.parent_path() / AO_OIIO_MODULE_NAME).string());
  paths.push_back(AO_OIIO_MODULE_BUILD_PATH);
  return paths;
}

Module Load() {
  const std::vector<std::string> candidates = CandidatePaths();
  // The first candidate that exists; when none does, dlopen's "No such file" for the first.
  Module m;
  m.path = candidates.front();
  for (const std::string& c : candidates) {
    std::error_code ec;
    if (fs::exists(c, ec)) {
      m.path = c;
      break;
    }
  }
  const auto fail = [&](const std::string& reason) {
    return Error(fmt::format("cannot load {}: {}; PNG/JPEG textures and PNG output need it", m.path, reason));
  };
  // RTLD_LAZY: binding the ~260 libraries' symbols up front would cost more than their use;
  // RTLD_LOCAL: OpenImageIO's symbols stay out of the global namespace of the process.
  void* handle = dlopen(m.path.c_str(), RTLD_LAZY | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* reason = dlerror();
    throw fail(reason != nullptr ? reason : "dlopen failed");
  }
  const auto entry = reinterpret_cast<AoOiioEntryPoint>(dlsym(handle, AO_OIIO_ENTRY_POINT));
  if (entry == nullptr) {
    dlclose(handle);
    throw fail("it has no " AO_OIIO_ENTRY_POINT " symbol");
  }
  m.api = entry();
  if (m.api == nullptr || m.api->abiVersion != AO_OIIO_ABI_VERSION) {
    const int version = m.api != nullptr ? m.api->abiVersion : -1;
    dlclose(handle);
    throw fail(fmt::format("interface version {}, this program needs {}", version, AO_OIIO_ABI_VERSION));
  }
  return m;  // never closed: OpenImageIO keeps threads and static state until exit
}

const Module& GetModule() {
  static const Module module = Load();  // thread-safe; a throw leaves it to be retried by the next call
  return module;
}

}  // namespace

void SetImageCodecModulePath(const std::string& path) {
  const std::lock_guard<std::mutex> lock(gPathMutex);
  gPath = path;
}

namespace {

// The module's message for the last failure in this thread, or `fallback` when it gave none.
std::string LastError(const AoOiioApi& api, const char* fallback) {
  std::string message = api.lastError();
  return message.empty() ? fallback : message;
}

void Sink(void* context, const unsigned char* bytes, std::size_t size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  out->insert(out->end(), bytes, bytes + size);
}

std::vector<float> ColorMapImpl(const Plane& unit, const char* mapName, const std::vector<float>* knots) {
  AO_CHECK(unit.width > 0 && unit.height > 0);
  const AoOiioApi& api = *GetModule().api;
  std::vector<float> rgb(unit.data.size() * 3);
  const float* k = knots ? knots->data() : nullptr;
  const int knotCount = knots ? int(knots->size() / 3) : 0;
  if (!api.colorMap(unit.data.data(), unit.width, unit.height, mapName, k, knotCount, rgb.data()))
    throw Error(LastError(api, "color_map failed"));
  return rgb;
}

}  // namespace

std::string ImageCodecModulePath() { return GetModule().path; }

struct ImageReader::Handle {
  const AoOiioApi* api = nullptr;
  AoOiioReader* reader = nullptr;
  ~Handle() {
    if (api != nullptr) api->close(reader);
  }
};

ImageReader::ImageReader(std::string name, std::unique_ptr<Handle> handle)
    : name_(std::move(name)), handle_(std::move(handle)) {
  AoOiioImageInfo info{};
  handle_->api->info(handle_->reader, &info);
  width_ = info.width;
  height_ = info.height;
  depth_ = info.depth;
  channels_ = info.channels;
  alphaChannel_ = info.alphaChannel;
}

ImageReader::ImageReader(ImageReader&&) noexcept = default;
ImageReader& ImageReader::operator=(ImageReader&&) noexcept = default;
ImageReader::~ImageReader() = default;

ImageReader ImageReader::OpenFile(const std::string& path) {
  auto handle = std::make_unique<Handle>();
  try {
    handle->api = GetModule().api;
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", path, e.what()));
  }
  handle->reader = handle->api->openFile(path.c_str());
  if (handle->reader == nullptr) throw Error(fmt::format("{}: {}", path, LastError(*handle->api, "cannot read image")));
  return ImageReader(path, std::move(handle));
}

ImageReader ImageReader::OpenMemory(const std::string& name, const std::string& formatHint, const unsigned char* data,
                                    std::size_t size) {
  auto handle = std::make_unique<Handle>();
  try {
    handle->api = GetModule().api;
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", name, e.what()));
  }
  handle->reader = handle->api->openMemory(formatHint.c_str(), data, size);
  if (handle->reader == nullptr)
    throw Error(fmt::format("{}: {}", name, LastError(*handle->api, "cannot decode image")));
  return ImageReader(name, std::move(handle));
}

void ImageReader::ReadChannel(int channel, float* out) {
  AO_CHECK(handle_ && channel >= 0 && channel < channels_);
  if (!handle_->api->readChannel(handle_->reader, channel, out))
    throw Error(fmt::format("{}: {}", name_, LastError(*handle_->api, "could not read pixels")));
}

std::vector<float> ColorMap(const Plane& unit, const std::string& mapName) {
  return ColorMapImpl(unit, mapName.c_str(), nullptr);
}

std::vector<float> ColorMap(const Plane& unit, const std::vector<float>& knotsRgb) {
  AO_CHECK(knotsRgb.size() >= 6 && knotsRgb.size() % 3 == 0);
  return ColorMapImpl(unit, nullptr, &knotsRgb);
}

void LinearToSrgb(std::vector<float>& rgb, int width, int height) {
  AO_CHECK(width > 0 && height > 0 && rgb.size() == std::size_t(width) * std::size_t(height) * 3);
  const AoOiioApi& api = *GetModule().api;
  if (!api.linearToSrgb(rgb.data(), width, height)) throw Error(LastError(api, "linear -> sRGB conversion failed"));
}

std::vector<unsigned char> EncodePng(const float* pixels, int width, int height, int channels) {
  AO_CHECK(pixels != nullptr && width > 0 && height > 0 && channels >= 1 && channels <= 4);
  const AoOiioApi& api = *GetModule().api;
  std::vector<unsigned char> bytes;
  if (!api.encodePng(pixels, width, height, channels, Sink, &bytes)) throw Error(LastError(api, "PNG encoding failed"));
  return bytes;
}

}  // namespace ao
