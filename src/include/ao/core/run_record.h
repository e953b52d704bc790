// The JSON record every command can write (DESIGN.md §3): settings, resolved SIMD target, thread
// count, build type, version, seed, timings and results.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace ao {

// aoval's version: the project's (CMake's PROJECT_VERSION), then "+<commit>" once the executable
// has named the commit it was built from (SetBuildCommit; tools/aoval/main.cpp, from
// cmake/build_id.cmake), e.g. "0.1.0+1a2b3c4d5e6f" or "0.1.0+1a2b3c4d5e6f.dirty". Sweep shards
// of two builds hash apart (sweep.h). In-process callers (the tests) keep the bare version.
std::string AovalVersion();
void SetBuildCommit(const std::string& commit);
// CMake's build type of this build ("Release", "RelWithDebInfo", ...).
std::string BuildType();

// A JSON object pre-filled with {"tool": "aoval", "version", "build_type", "command"}.
nlohmann::json NewRunRecord(const std::string& command);

// Writes `record` pretty-printed, atomically. Non-finite numbers are refused (AO_CHECK): they
// would serialise as null and hide a bug.
void WriteJson(const std::string& path, const nlohmann::json& record);

// Parses a JSON file: the one reader of every JSON input (manifests, sweep configs, baselines,
// metrics, sweep shards). Throws ao::Error "<path>: not valid JSON: ... line L, column C: ..." on
// a syntax error (NaN and Infinity literals included) or a number overflowing a double, and names
// the file when it cannot be read. Duplicate keys are accepted, the last one winning.
nlohmann::json ReadJson(const std::string& path);

// Milliseconds on a monotonic clock since an arbitrary origin.
double NowMs();

}  // namespace ao
