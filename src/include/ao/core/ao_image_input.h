// AO images as other tools write them, for `aoval compare`: a named channel of any EXR (a
// renderer's multilayer file, e.g. Blender Cycles' `ViewLayer.AO.R`), or a channel of a PNG, TIFF,
// JPEG or TGA from an engine, decoded with its stated transfer function. Values are taken as
// accessibility A in [0, 1] (1 = open).
#pragma once

#include <string>

#include "ao/core/exr_io.h"

namespace ao {

enum class AoTransfer { kUnstated, kLinear, kSrgb };

struct AoInputOptions {
  // EXR: the channel's full name (default "Y", aoval's own). Other formats: "R", "G", "B", "A" or
  // "Y"/"" for the first channel.
  std::string channel = "Y";
  // How a non-EXR file's values encode A: kLinear (the stored value is A) or kSrgb (the stored
  // value is sRGB-encoded, decoded by the IEC 61966-2-1 curve). Required for non-EXR files: an
  // 8-bit AO buffer carries no tag that says which one an engine wrote. Ignored for EXR (linear).
  AoTransfer transfer = AoTransfer::kUnstated;
};

// Reads `path` as an AO image. EXR: as ReadAoExr when the channel is "Y" (stderr, spp and aoval
// attributes kept), else only the named channel. Throws ao::UsageError when a non-EXR file's
// transfer is unstated or its channel letter is unknown, and ao::Error naming the file when it
// cannot be read, lacks the channel (the message lists the file's channels), or a value is not
// finite or outside [0, 1] (beyond 1e-6: a renderer's float rounding).
AoImage ReadAoInput(const std::string& path, const AoInputOptions& options);

// "linear" | "srgb"; throws ao::UsageError naming `option`.
AoTransfer ParseAoTransfer(const std::string& text, const char* option);

}  // namespace ao
