// The `aoval` executable's documented exit codes for usage (docs/errors.md): --help on every
// subcommand exits 0 with usage text; no subcommand, unknown options, missing required arguments
// and out-of-range option values exit 2 and write nothing.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "support.h"

namespace ao::test {
namespace {

using Args = std::vector<std::string>;

TEST(CliUsage, HelpOnEverySubcommandExitsZeroWithUsage) {
  const std::vector<Args> helps = {
      {"--help"},          {"scenes", "--help"},         {"gbuffer", "--help"}, {"reference", "--help"},
      {"hbao", "--help"},  {"compare", "--help"},        {"report", "--help"},  {"check", "--help"},
      {"sweep", "--help"}, {"sweep", "merge", "--help"}, {"run", "--help"}};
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
      {{"hbao", gb, "--out", out, "--repeats", "0"}, "--repeat"},
      {{"hbao", gb}, "--out"},
      {{"compare", gb}, "reference"},
      {{"compare", gb, gb, "--radius", "-1"}, "--radius"},
      {{"check", dir}, "--baseline"},
      {{"check", "--baseline", dir + "/b.json"}, "metrics"},
      {{"sweep", "--out", dir + "/s"}, "CONFIG"},
      {{"sweep", "merge", "--out", dir + "/s"}, "shards"},
      {{"report"}, "dir"},
      {{"run", "builtin:plane"}, "--out"},
      {{"run", "builtin:plane", "--out", dir + "/r", "--repeats", "0"}, "--repeats"},
      // Values the command interprets itself are usage errors too (issue 12: one rule).
      {{"gbuffer", "builtin:plane", "--out", out, "--resolution", "0x5"}, "0x5"},
      {{"gbuffer", "builtin:plane", "--out", out, "--resolution", "100000x100000"}, "100000x100000"},
      {{"gbuffer", "builtin:plane", "--out", out, "--resolution", "64"}, "--resolution"},
      {{"reference", "builtin:plane", "--out", out, "--spp", "1000000000000"}, "--spp"},
      {{"reference", "builtin:plane", "--out", out, "--spp", "0"}, "--spp"},
      {{"reference", "builtin:plane", "--out", out, "--radius", "-2"}, "--radius"},
      {{"reference", "builtin:plane", "--out", out, "--definition", "exact"}, "exact"},
      {{"reference", "builtin:plane", "--out", out, "--falloff", "cubic"}, "--falloff"},
      {{"reference", "builtin:plane", "--out", out, "--sampler", "sobol"}, "--sampler"},
      {{"reference", "builtin:plane", "--resolution", "8x8"}, "--out"},
      {{"reference", "builtin:plane", "--out", out, "--guard-band", "3"}, "--guard-band"},
      {{"reference", gb, "--out", out}, "--occluders depth-layer"},
      {{"run", "builtin:plane", "--out", dir + "/run", "--radius", "zero"}, "--radius"},
      {{"run", "builtin:plane", "--out", dir + "/run", "--simd", "neon"}, "--simd"},
      {{"hbao", gb, "--out", out, "--falloff", "cubic"}, "--falloff"},
      {{"hbao", gb, "--out", out, "--resolution", "quarter"}, "--resolution"},
      {{"hbao", gb, "--out", out, "--simd", "neon"}, "--simd"},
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

// docs/errors.md's table of exit codes, row by row: the documentation and the commands agree.
TEST(CliUsage, ErrorsDocTableMatches) {
  const std::string dir = ScratchDir("cli_errors_doc");
  const std::string gb = dir + "/gb.exr";
  ASSERT_EQ(RunAoval({"gbuffer", "builtin:crease", "--resolution", "16x12", "--out", gb}).code, 0);
  const std::string doc = ReadFile(SourceDir() + "/docs/errors.md");
  const std::size_t begin = doc.find("<!-- exit-code-table -->"), end = doc.find("<!-- /exit-code-table -->");
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  std::istringstream lines(doc.substr(begin, end - begin));
  int rows = 0;
  for (std::string line; std::getline(lines, line);) {
    // | `aoval ARGS` | CODE |
    const std::size_t a = line.find("| `aoval"), b = line.find('`', a + 3);
    if (a != 0 || b == std::string::npos) continue;
    std::istringstream words(line.substr(a + 3, b - a - 3));
    Args args;
    std::string w;
    words >> w;  // "aoval"
    while (words >> w) {
      for (const auto& [from, to] :
           {std::pair<std::string, std::string>{"DIR", dir}, {"GB", gb}, {"DATA", SourceDir() + "/tests/cli/data"}})
        if (w.rfind(from, 0) == 0) w = to + w.substr(from.size());
      args.push_back(w);
    }
    const int expected = std::stoi(line.substr(line.find('|', b) + 1));
    const AovalResult r = RunAoval(args);
    EXPECT_EQ(r.code, expected) << line << "\n" << r.Describe();
    if (expected != 0) {
      EXPECT_FALSE(r.err.empty()) << line << ": a failure must say why";
    }
    ++rows;
  }
  EXPECT_GE(rows, 30) << "the table in docs/errors.md was not found or not parsed";
  std::set<std::string> left = Listing(dir);
  left.erase("gb.exr");
  EXPECT_EQ(left, std::set<std::string>{}) << "a failing row left files behind";
}

}  // namespace
}  // namespace ao::test
