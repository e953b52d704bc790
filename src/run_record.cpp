// JSON run records and file helpers.
#include "ao/core/run_record.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"

#ifndef AO_VERSION
#define AO_VERSION "0.0.0"
#endif
#ifndef AO_BUILD_TYPE
#define AO_BUILD_TYPE "unknown"
#endif

namespace ao {

namespace {
std::string gCommit;
}  // namespace

std::string AovalVersion() { return gCommit.empty() ? std::string(AO_VERSION) : AO_VERSION "+" + gCommit; }

void SetBuildCommit(const std::string& commit) { gCommit = commit; }

std::string BuildType() { return AO_BUILD_TYPE; }

nlohmann::json NewRunRecord(const std::string& command) {
  nlohmann::json j;
  j["tool"] = "aoval";
  j["version"] = AovalVersion();
  j["build_type"] = BuildType();
  j["command"] = command;
  return j;
}

namespace {
bool AllFinite(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured())
    for (const auto& v : j)
      if (!AllFinite(v)) return false;
  return true;
}
}  // namespace

void WriteJson(const std::string& path, const nlohmann::json& record) {
  AO_CHECK(AllFinite(record));
  WriteTextFile(path, record.dump(2) + "\n");
}

nlohmann::json ReadJson(const std::string& path) {
  const std::string text = ReadTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for numbers such as 1e400 that overflow a double.
    throw Error(fmt::format("{}: not valid JSON: {}", path, e.what()));
  }
}

double NowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace ao
