// libFuzzer harness: manifest parsing. Any input must either parse or throw ao::Error.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "ao/core/error.h"
#include "ao/core/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  try {
    ao::Manifest m = ao::ParseManifest(j, "fuzz.json", "/nonexistent");
    // Built-ins are cheap to build at a tiny resolution; models would read the disk.
    if (!m.builtinName.empty()) {
      m.builtinParams.erase("grid");    // keep the heightfield small
      m.builtinParams.erase("slices");  // and the sphere
      (void)ao::ResolveScene(m, std::array<int, 2>{4, 3});
    }
  } catch (const ao::Error&) {
  }
  return 0;
}
