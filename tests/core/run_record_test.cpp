// ReadJson, the one reader of JSON files (manifests, sweep configs, baselines, metrics, shards):
// a refusal names the file and, for a syntax error, the line and column.
#include "ao/core/run_record.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "ao/core/error.h"
#include "support.h"

namespace ao {
namespace {

std::string Refusal(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  try {
    ReadJson(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ReadJson, RefusalsNameTheFileAndThePosition) {
  const std::string dir = test::ScratchDir("read_json");
  const std::string bad = dir + "/bad.json";
  const std::string syntax = Refusal(bad, "{\n  \"a\": 1,\n  \"b\": [2,, 3]\n}\n");
  EXPECT_EQ(syntax.rfind(bad + ": not valid JSON: ", 0), 0u) << syntax;
  EXPECT_NE(syntax.find("line 3, column "), std::string::npos) << syntax;
  // Not JSON, though other writers emit them: NaN and Infinity literals.
  for (const char* text : {"{\"a\": NaN}", "{\"a\": Infinity}", "[1e400]", ""}) {
    const std::string m = Refusal(bad, text);
    EXPECT_EQ(m.rfind(bad + ": not valid JSON: ", 0), 0u) << text << ": " << m;
  }
  const std::string missing = dir + "/missing.json";
  try {
    ReadJson(missing);
    ADD_FAILURE() << "a missing file was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ao
