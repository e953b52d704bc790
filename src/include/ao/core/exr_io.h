// Multichannel float EXR I/O (OpenEXR, private to the core) and atomic file writing.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "ao/core/image.h"

namespace ao {

// A set of equally sized named float planes with string/float/matrix header attributes. The
// attributes are the file's own; the ones that describe its layout (channels, compression,
// dataWindow, displayWindow, lineOrder, pixelAspectRatio, screenWindow*, tiles and the multi-part
// ones) are neither read nor accepted for writing.
struct ChannelImage {
  int width = 0;
  int height = 0;
  std::vector<std::pair<std::string, Plane>> channels;  // in file order (OpenEXR sorts by name)
  std::map<std::string, std::string> stringAttributes;
  std::map<std::string, float> floatAttributes;
  std::map<std::string, std::vector<float>> matrixAttributes;  // 16 floats, Imath row-vector order

  const Plane* Find(const std::string& name) const;  // nullptr when absent
  void Add(const std::string& name, Plane plane);    // AO_CHECKs the size
};

// Writes a scan-line float EXR (ZIP compression, no date or other header of its own) atomically.
// Throws ao::Error on failure.
void WriteExr(const std::string& path, const ChannelImage& image);

// Reads every channel of an EXR (part 0 of a multi-part file; half, float or uint converted to
// float; scan lines or tiles, MIP level 0). Throws ao::Error naming the file when it cannot be
// opened, is not an EXR, is empty, deep, subsampled, truncated, or has an absurd size.
// Attributes kept: string, float, and 4x4 float (or double, converted) matrices.
ChannelImage ReadExr(const std::string& path);

// Worker threads OpenEXR uses to (de)compress in later ReadExr/WriteExr calls: 0 = in the calling
// thread. Default DefaultThreadCount() (what OpenImageIO used before, whatever --threads says).
// Results do not depend on it. Call before any EXR I/O (the fuzzers do).
void SetExrThreads(int threads);

// The AO image every AO producer writes: channel Y (accessibility in [0,1]) and, for the
// reference, `stderr` (standard error of the mean) and `spp` (samples used).
struct AoImage {
  Plane accessibility;                            // Y
  Plane stdError;                                 // empty unless a reference
  Plane spp;                                      // empty unless a reference
  std::map<std::string, std::string> attributes;  // written as aoval:<key>
};
void WriteAoExr(const std::string& path, const AoImage& image);
// The w x h window of `image` whose top-left pixel is (x0, y0) (inside the image), every plane
// that is present; attributes copied.
AoImage CropAoImage(const AoImage& image, int x0, int y0, int w, int h);
AoImage ReadAoExr(const std::string& path);  // requires Y; throws ao::Error on NaN

// Calls write(tmpPath) to produce the file under a temporary name in the target's folder, then
// renames it to `path`. On any exception the temporary is removed and the exception rethrown, so
// a failed run never leaves a partial file.
void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write);
void WriteTextFile(const std::string& path, const std::string& text);  // atomically
std::string ReadTextFile(const std::string& path);                     // throws ao::Error naming the file

}  // namespace ao
