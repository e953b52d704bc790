// The `aoval` executable's documented exit codes for usage (docs/errors.md): --help on every
// subcommand exits 0 with usage text; no subcommand, unknown options, missing required arguments
// and out-of-range option values exit 2 and write nothing.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

using Args = std::vector<std::string>;

TEST(CliUsage, HelpOnEverySubcommandExitsZeroWithUsage) {
  const std::vector<Args> helps = {{"--help"},          {"scenes", "--help"},  {"gbuffer", "--help"},
                                   {"reference", "--help"}, {"hbao", "--help"}, {"compare", "--help"},
                                   {"report", "--help"}, {"check", "--help"},  {"sweep", "--help"},
                                   {"sweep", "merge", "--help"}, {"run", "--help"}};
  for (const Args& a : helps) {
    const AovalResult r = RunAoval(a);
    EXPECT_EQ(r.code, 0) << a[0] << " " << r.Describe();
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << a[0] << " " << r.Describe();
    if (a.size() > 1) {
      EXPECT_NE(r.out.find(a[0]), std::string::npos) << "usage names the subcommand " << a[0];
    }
    EXPECT_FALSE(HasSanitizerReport(r.err)) << r.err;
  }
  // The top-level help lists every subcommand.
  const AovalResult top = RunAoval({"--help"});
  for (const char* sub : {"scenes", "gbuffer", "reference", "hbao", "compare", "report", "check", "sweep", "run"})
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
}

TEST(CliUsage, ScenesListsTheBuiltins) {
  const AovalResult r = RunAoval({"scenes"});
  ASSERT_EQ(r.code, 0) << r.Describe();
  for (const char* name : {"plane", "crease", "parallel_plane", "wall", "sphere", "heightfield", "box_room", "demo"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
}

// Each case: arguments that are a usage error; nothing may be written into the scratch folder.
TEST(CliUsage, UsageErrorsExitTwoAndWriteNothing) {
  const std::string dir = ScratchDir("cli_usage");
  const std::string out = dir + "/out.exr";
  const std::string gb = dir + "/gb.exr";
  // A valid G-buffer, so that the only thing wrong in the hbao cases is the option.
  ASSERT_EQ(RunAoval({"gbuffer", "builtin:crease", "--resolution", "16x12", "--out", gb}).code, 0);
  const std::vector<std::pair<Args, std::string>> cases = {
      {{}, "subcommand"},
      {{"bogus"}, ""},
      {{"gbuffer"}, "SCENE"},
      {{"gbuffer", "builtin:plane"}, "--out"},
      {{"gbuffer", "builtin:plane", "--out", out, "--bogus"}, "--bogus"},
      {{"--threads", "0", "gbuffer", "builtin:plane", "--out", out}, "--threads"},
      {{"gbuffer", "builtin:plane", "--out", out, "--threads", "0"}, "--threads"},
      {{"gbuffer", "builtin:plane", "--out", out, "--threads", "two"}, "--threads"},
      {{"gbuffer", "builtin:plane", "--out", out, "--threads", "5000"}, "--threads"},
      {{"reference", "builtin:plane", "--out", out, "--spp", "lots"}, "--spp"},
      {{"hbao", gb, "--out", out, "--directions", "0"}, "--directions"},
      {{"hbao", gb, "--out", out, "--steps", "2000"}, "--steps"},
      {{"hbao", gb, "--out", out, "--repeat", "0"}, "--repeat"},
      {{"hbao", gb}, "--out"},
      {{"compare", gb}, "reference"},
      {{"compare", dir + "/missing.exr", gb}, "missing.exr"},
      {{"compare", gb, gb, "--radius", "-1"}, "--radius"},
      {{"check", dir}, "--baseline"},
      {{"check", "--baseline", dir + "/b.json"}, "metrics"},
      {{"sweep", "--out", dir + "/s"}, "CONFIG"},
      {{"sweep", "merge", "--out", dir + "/s"}, "shards"},
      {{"report"}, "dir"},
      {{"report", dir + "/no_such_folder"}, "no_such_folder"},
      {{"run", "builtin:plane"}, "--out"},
      {{"run", "builtin:plane", "--out", dir + "/r", "--repeats", "0"}, "--repeats"},
      {{"run", "builtin:plane", "--out", dir + "/r", "--baseline", dir + "/missing.json"}, "missing.json"},
  };
  for (const auto& [args, needle] : cases) {
    std::string line;
    for (const std::string& a : args) line += a + " ";
    const AovalResult r = RunAoval(args);
    EXPECT_EQ(r.code, 2) << line << r.Describe();
    EXPECT_NE(r.err.find(needle), std::string::npos) << line << ": stderr should mention '" << needle << "'\n" << r.err;
    EXPECT_FALSE(HasSanitizerReport(r.err)) << line << r.err;
    EXPECT_EQ(Listing(dir), (std::set<std::string>{"gb.exr"})) << line << ": a usage error wrote something";
  }
}

}  // namespace
}  // namespace ao::test
