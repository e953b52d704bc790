// libFuzzer harness: G-buffer EXR reader (a user's own G-buffer). Must load or throw ao::Error.
#include <cstdint>

#include <OpenImageIO/imageio.h>

#include "ao/core/error.h"
#include "ao/core/gbuffer.h"
#include "ao/core/memory.h"
#include "fuzz_util.h"

// OpenEXR's worker pool costs a thread start-up per file; one thread keeps the fuzzer fast.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  OIIO::attribute("threads", 1);
  OIIO::attribute("exr_threads", 1);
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
