// The regression gate on the default scene (golden, with an update mode): `aoval run` on
// scenes/demo.json at 160x120 with 256 spp, then `aoval check` against reports/baselines/demo.json.
// AOVAL_UPDATE_BASELINES=1 rewrites the baseline instead (then review and commit it).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "ao/core/error.h"
#include "cli_support.h"
#include "support.h"

namespace {

using ao::test::RunAovalLine;

TEST(Gate, DefaultSceneWithinBaseline) {
  const std::string dir = ao::test::ScratchDir("report_gate") + "/run";
  // These settings must match the ones the baseline was made with (docs/report.md).
  ASSERT_EQ(RunAovalLine("run " + ao::test::SourceDir() + "/scenes/demo.json --out " + dir +
                         " --resolution 160x120 --spp 256 > /dev/null"),
            0);
  const std::string baseline = ao::test::SourceDir() + "/reports/baselines/demo.json";
  const char* update = std::getenv("AOVAL_UPDATE_BASELINES");
  if (update && std::string(update) == "1") {
    ASSERT_EQ(RunAovalLine("check " + dir + " --baseline " + baseline + " --update"), 0);
    GTEST_SKIP() << "baseline rewritten: " << baseline;
  }
  // Prints one line per regression (and per improvement) on failure.
  EXPECT_EQ(RunAovalLine("check " + dir + " --baseline " + baseline), ao::kExitOk);
}

}  // namespace
