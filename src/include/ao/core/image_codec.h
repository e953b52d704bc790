// Images other than aoval's float EXRs: PNG/JPEG/TGA/... decoding (mask textures), colour maps and
// PNG encoding (the report). All of it is OpenImageIO, which lives in the module library
// libaoval_oiio.so, opened on the first call here; nothing else in a process pays for it.
//
// The module is looked for, in order: at the path SetImageCodecModulePath gave (aoval
// --image-module) or else $AOVAL_OIIO_MODULE when set (and only there); beside the
// executable (/proc/self/exe), the installed layout; at the path where this build tree put it
// (test executables). When it cannot be loaded, every function here throws ao::Error
// "cannot load <path>: <reason>; PNG/JPEG textures and PNG output need it".
// Thread safety: every function may be called from any thread.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "ao/core/image.h"

namespace ao {

// The module's path, in place of $AOVAL_OIIO_MODULE and the search ("" restores them). Only a
// process that has not loaded the module yet can choose: the module, once loaded, stays.
void SetImageCodecModulePath(const std::string& path);

// The path of the module this process loaded (loading it if needed; throws as above).
std::string ImageCodecModulePath();

// An image opened for reading: subimage 0, MIP level 0. Errors throw ao::Error "<name>: <reason>".
class ImageReader {
 public:
  static ImageReader OpenFile(const std::string& path);
  // Encoded bytes (they must outlive the reader); `formatHint` is a file name whose extension
  // picks the decoder ("memory.png"); `name` is for messages.
  static ImageReader OpenMemory(const std::string& name, const std::string& formatHint, const unsigned char* data,
                                std::size_t size);
  ImageReader(ImageReader&&) noexcept;
  ImageReader& operator=(ImageReader&&) noexcept;
  ~ImageReader();

  int Width() const { return width_; }
  int Height() const { return height_; }
  int Depth() const { return depth_; }
  int Channels() const { return channels_; }
  int AlphaChannel() const { return alphaChannel_; }  // the channel the file calls alpha; -1 none
  // Reads `channel` (0 <= channel < Channels()) into Width() * Height() floats, row-major from the
  // top, converted to float as OpenImageIO does (8-bit 255 -> 1.0).
  void ReadChannel(int channel, float* out);

 private:
  struct Handle;
  ImageReader(std::string name, std::unique_ptr<Handle> handle);
  std::string name_;
  std::unique_ptr<Handle> handle_;
  int width_ = 0, height_ = 0, depth_ = 0, channels_ = 0, alphaChannel_ = -1;
};

// OpenImageIO's color_map of `unit` (values in [0, 1]) to linear RGB, 3 interleaved floats per
// pixel: by map name ("magma", "viridis", ...) or through linear RGB knots (3 floats each,
// evenly spaced over [0, 1]).
std::vector<float> ColorMap(const Plane& unit, const std::string& mapName);
std::vector<float> ColorMap(const Plane& unit, const std::vector<float>& knotsRgb);
// OpenImageIO's colorconvert "linear" -> "sRGB" of width * height RGB triples, in place.
void LinearToSrgb(std::vector<float>& rgb, int width, int height);
// An 8-bit PNG of width * height * channels interleaved floats in [0, 1] (clamped, rounded).
std::vector<unsigned char> EncodePng(const float* pixels, int width, int height, int channels);

}  // namespace ao
