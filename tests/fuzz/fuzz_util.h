// Shared helpers for the libFuzzer harnesses: the input goes to a private temporary file so the
// real file-based loaders (and their error paths) are what gets fuzzed.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace ao::fuzz {

// Writes data to /dev/shm (or /tmp) under a per-process name with the given extension and
// returns the path. The file is overwritten on each call.
inline std::string WriteInput(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string dir = [] {
    return access("/dev/shm", W_OK) == 0 ? std::string("/dev/shm") : std::string("/tmp");
  }();
  const std::string path = dir + "/aoval-fuzz-" + std::to_string(getpid()) + ext;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace ao::fuzz
