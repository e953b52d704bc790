// The few things only the real executable shows: the exit status the OS reports, stdout and
// stderr kept apart, the environment read at start-up, and what a killed run leaves behind. The
// other CLI tests call the commands in-process (tools/aoval/cli.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "ao/core/run_record.h"
#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

namespace fs = std::filesystem;

TEST(CliProcess, ExitCodesAndStreams) {
  const std::string dir = ScratchDir("cli_process_codes");
  AovalResult r = RunAovalProcess({"--help"});
  EXPECT_EQ(r.code, 0) << r.Describe();
  EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  r = RunAovalProcess({"scenes"});
  EXPECT_EQ(r.code, 0) << r.Describe();
  EXPECT_NE(r.out.find("builtin:demo"), std::string::npos);
  EXPECT_EQ(r.err, "") << "results go to stdout, nothing to stderr";
  r = RunAovalProcess({"gbuffer", "builtin:plane", "--out", dir + "/g.exr", "--resolution", "0x5"});
  EXPECT_EQ(r.code, 2) << r.Describe();
  EXPECT_NE(r.err.find("Run with --help"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  r = RunAovalProcess({"compare", dir + "/missing.exr", dir + "/missing.exr"});
  EXPECT_EQ(r.code, 1) << r.Describe();
  EXPECT_EQ(r.err.rfind("aoval: ", 0), 0u) << r.err;
  EXPECT_EQ(Listing(dir), std::set<std::string>{});
}

// The executable names the commit it was built from (cmake/build_id.cmake), in --version and in
// every record; the library alone (these in-process tests) keeps the bare project version.
TEST(CliProcess, VersionNamesTheCommit) {
  const std::string dir = ScratchDir("cli_process_version");
  const std::string bare = NewRunRecord("test")["version"];
  AovalResult r = RunAovalProcess({"--version"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  ASSERT_EQ(r.out.rfind("aoval " + bare, 0), 0u) << r.out;
  const std::string version = r.out.substr(6, r.out.find(' ', 6) - 6);
  const AovalResult git = RunProgram({"/usr/bin/git", "-C", AO_SOURCE_DIR, "rev-parse", "--short=12", "HEAD"});
  if (git.code == 0) {  // a source tree without git builds a bare version
    const std::string head = git.out.substr(0, git.out.find('\n'));
    EXPECT_EQ(version.rfind(bare + "+" + head, 0), 0u) << version << " vs HEAD " << head;
  }
  r = RunAovalProcess(
      {"--json", dir + "/g.json", "gbuffer", "builtin:plane", "--resolution", "8x8", "--out", dir + "/g.exr"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  EXPECT_EQ(ReadJson(dir + "/g.json")["version"], version);
}

TEST(CliProcess, EnvironmentFallbacks) {
  // AOVAL_MEMORY_LIMIT_MB is read at start-up when --memory-limit-mb is not given.
  const std::string dir = ScratchDir("cli_process_env");
  const AovalResult r = RunAovalProcess(
      {"gbuffer", "builtin:plane", "--resolution", "4096x4096", "--out", dir + "/g.exr"}, {"AOVAL_MEMORY_LIMIT_MB=16"});
  EXPECT_EQ(r.code, 1) << r.Describe();
  EXPECT_NE(r.err.find("budget"), std::string::npos) << r.err;
  EXPECT_EQ(Listing(dir), std::set<std::string>{});
}

TEST(CliProcess, KilledRunLeavesNoResultsAndTheNextRunCleansUp) {
  // A run killed part-way (here by SIGKILL after 1.5 s, while its references trace) has written
  // only into its temporary folder: DIR does not appear. The next run into DIR removes that
  // temporary (its process is gone) and leaves exactly DIR.
  const std::string dir = ScratchDir("cli_process_kill");
  const std::string out = dir + "/results";
  const std::vector<std::string> args = {
      "run", "builtin:demo", "--resolution", "160x120", "--spp", "4096", "--repeats", "1", "--out", out};
  const AovalResult killed = RunAovalProcess(args, {}, 1.5);
  ASSERT_TRUE(killed.timedOut) << "the run finished before it could be killed: " << killed.Describe();
  EXPECT_FALSE(fs::exists(out));
  const std::set<std::string> left = Listing(dir);
  ASSERT_EQ(left.size(), 1u) << "the killed run's temporary folder";
  EXPECT_EQ(left.begin()->rfind(".results.tmp", 0), 0u) << *left.begin();
  const AovalResult next =
      RunAovalProcess({"run", "builtin:plane", "--resolution", "16x12", "--spp", "8", "--repeats", "1", "--out", out});
  ASSERT_EQ(next.code, 0) << next.Describe();
  EXPECT_EQ(Listing(dir), std::set<std::string>{"results"});
}

}  // namespace
}  // namespace ao::test
