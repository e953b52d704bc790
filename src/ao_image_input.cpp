// AO images from other tools (ao_image_input.h).
#include "ao/core/ao_image_input.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "ao/core/error.h"
#include "ao/core/image_codec.h"

namespace ao {

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// IEC 61966-2-1: the sRGB encoding's inverse.
float SrgbToLinear(float v) { return v <= 0.04045f ? v / 12.92f : float(std::pow((double(v) + 0.055) / 1.055, 2.4)); }

void CheckUnitRange(const std::string& path, const std::string& channel, Plane& p) {
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      float& v = p(x, y);
      if (!std::isfinite(v) || v < -1e-6f || v > 1.0f + 1e-6f)
        throw Error(fmt::format("{}: channel {} holds {} at pixel ({}, {}); accessibility must be in [0, 1]", path,
                                channel, v, x, y));
      v = std::clamp(v, 0.0f, 1.0f);
    }
}

}  // namespace

AoTransfer ParseAoTransfer(const std::string& text, const char* option) {
  if (text == "linear") return AoTransfer::kLinear;
  if (text == "srgb") return AoTransfer::kSrgb;
  throw UsageError(fmt::format("{} '{}' must be linear or srgb", option, text));
}

AoImage ReadAoInput(const std::string& path, const AoInputOptions& o) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  if (ext == ".exr") {
    const std::string channel = o.channel.empty() ? "Y" : o.channel;
    const ChannelImage in = ReadExr(path);
    const Plane* p = in.Find(channel);
    if (p == nullptr) {
      std::string names;
      for (const auto& [name, plane] : in.channels) names += (names.empty() ? "" : ", ") + name;
      throw Error(
          fmt::format("{}: no channel '{}' (the file has: {}); name the one that holds accessibility with "
                      "--test-channel/--reference-channel",
                      path, channel, names));
    }
    if (channel == "Y") return ReadAoExr(path);  // aoval's own: stderr, spp and attributes too
    AoImage out;
    out.accessibility = *p;
    CheckUnitRange(path, o.channel, out.accessibility);
    return out;
  }
  if (o.transfer == AoTransfer::kUnstated)
    throw UsageError(
        fmt::format("{}: a {} file does not say how its values encode accessibility; state it with "
                    "--transfer linear (the stored value is A) or --transfer srgb",
                    path, ext.empty() ? std::string("non-EXR") : ext.substr(1)));
  ImageReader reader = ImageReader::OpenFile(path);
  if (reader.Depth() > 1) throw Error(fmt::format("{}: a volume image, not an AO image", path));
  int channel = 0;
  const std::string c = o.channel;
  if (c == "R" || c == "r" || c == "Y" || c.empty())
    channel = 0;
  else if (c == "G" || c == "g")
    channel = 1;
  else if (c == "B" || c == "b")
    channel = 2;
  else if (c == "A" || c == "a")
    channel = reader.AlphaChannel() >= 0 ? reader.AlphaChannel() : reader.Channels();
  else
    throw UsageError(fmt::format("{}: channel '{}' must be R, G, B, A or Y for a {} file", path, c, ext.substr(1)));
  if (channel >= reader.Channels())
    throw UsageError(fmt::format("{}: no channel {} (the file has {} channel(s))", path, c, reader.Channels()));
  AoImage out;
  out.accessibility = Plane(reader.Width(), reader.Height());
  reader.ReadChannel(channel, out.accessibility.data.data());
  if (o.transfer == AoTransfer::kSrgb)
    for (float& v : out.accessibility.data) v = SrgbToLinear(v);
  CheckUnitRange(path, c.empty() ? "Y" : c, out.accessibility);
  out.attributes["transfer"] = o.transfer == AoTransfer::kSrgb ? "srgb" : "linear";
  return out;
}

}  // namespace ao
