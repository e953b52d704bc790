// libFuzzer harness: G-buffer EXR reader (a user's own G-buffer). Must load or throw ao::Error.
#include <cstdint>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/gbuffer.h"
#include "ao/core/memory.h"
#include "fuzz_util.h"

// Decoding in the calling thread keeps the fuzzer fast (no hand-over to OpenEXR's worker pool).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ao::SetExrThreads(0);
  // Headers claiming gigapixel images are refused by the budget, as they would be on a small machine.
  ao::SetMemoryLimitBytes(64.0 * 1024 * 1024);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = ao::fuzz::WriteInput(data, size, ".exr");
  try {
    (void)ao::ReadGBuffer(path);
  } catch (const ao::Error&) {
  }
  return 0;
}
