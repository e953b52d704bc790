// libFuzzer harness: glTF loader on .gltf (JSON) and .glb (binary) input. Must load or throw
// ao::Error; never crash, leak or trip a sanitizer.
#include <cstdint>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool binary = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
  const std::string path = ao::fuzz::WriteInput(data, size, binary ? ".glb" : ".gltf");
  try {
    (void)ao::LoadGltf(path);
  } catch (const ao::Error&) {
  }
  return 0;
}
