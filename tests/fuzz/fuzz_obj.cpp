// libFuzzer harness: OBJ loader. Must load or throw ao::Error.
#include <cstdint>

#include "ao/core/error.h"
#include "ao/core/loaders.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = ao::fuzz::WriteInput(data, size, ".obj");
  try {
    (void)ao::LoadObj(path);
  } catch (const ao::Error&) {
  }
  return 0;
}
