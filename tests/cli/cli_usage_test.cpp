// The `aoval` executable's documented exit codes for usage (docs/errors.md): --help on every
// subcommand exits 0 with usage text; no subcommand, unknown options, missing required arguments
// and out-of-range option values exit 2 and write nothing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ao/core/run_record.h"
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

TEST(CliUsage, VersionExitsZero) {
  const AovalResult r = RunAoval({"--version"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "aoval " + AovalVersion() + " (" + BuildType() + ")\n");
  EXPECT_EQ(r.err, "");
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
      // Options are manifest keys (tools/aoval/overlay.h) under the manifest's rules, and a
      // conflict they make names the option.
      {{"reference", "builtin:plane", "--out", out, "--definition", "cosine", "--falloff", "quadratic"}, "--falloff"},
      {{"reference", "builtin:plane", "--out", out, "--definition", "hbao", "--weighting", "cosine"}, "--weighting"},
      {{"reference", "builtin:plane", "--out", out, "--spread", "0.5"}, "--spread"},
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

// One mechanism for every command (tools/aoval/overlay.h): an option replaces its manifest key,
// every other key of the manifest stays, and a method's own section is read for that method.
TEST(CliOverlay, OptionsReplaceTheirManifestKeysAndKeepTheRest) {
  const std::string dir = ScratchDir("cli_overlay");
  const std::string gb = dir + "/gb.exr";
  const std::string manifest = dir + "/m.json";
  ASSERT_EQ(RunAoval({"gbuffer", "builtin:crease", "--resolution", "24x16", "--out", gb}).code, 0);
  WriteFile(manifest, R"({"builtin": "crease", "ao": {"radius": 0.5},
      "hbao": {"steps": 3, "directions": 5, "blur_radius": 2},
      "gtao": {"steps": 2}, "reference": {"spp": 16, "seed": 9}})");
  auto hbao = [&](Args extra) {
    Args args = {"--json", dir + "/h.json", "hbao", gb, "--out", dir + "/h.exr", "--manifest", manifest};
    args.insert(args.end(), extra.begin(), extra.end());
    const AovalResult r = RunAoval(args);
    EXPECT_EQ(r.code, 0) << r.Describe();
    return ReadJson(dir + "/h.json");
  };
  nlohmann::json rec = hbao({});
  EXPECT_EQ(rec["settings"]["steps"], 3);
  EXPECT_EQ(rec["settings"]["directions"], 5);
  EXPECT_EQ(rec["radius_from"], "manifest");
  rec = hbao({"--steps", "4", "--radius", "0.25"});
  EXPECT_EQ(rec["settings"]["steps"], 4) << "the option wins over hbao.steps";
  EXPECT_EQ(rec["settings"]["directions"], 5) << "the keys no option names stay the manifest's";
  EXPECT_EQ(rec["settings"]["blur_radius"], 2);
  EXPECT_EQ(rec["settings"]["radius"], 0.25);
  EXPECT_EQ(rec["radius_from"], "command line");
  rec = hbao({"--method", "gtao"});
  EXPECT_EQ(rec["settings"]["steps"], 2) << "gtao reads its own section";
  rec = hbao({"--method", "gtao", "--steps", "7"});
  EXPECT_EQ(rec["settings"]["steps"], 7) << "a pipeline option applies to whichever method runs";

  auto reference = [&](Args extra) {
    Args args = {"--json", dir + "/r.json", "reference", manifest, "--resolution", "8x6", "--out", dir + "/r.exr"};
    args.insert(args.end(), extra.begin(), extra.end());
    const AovalResult r = RunAoval(args);
    EXPECT_EQ(r.code, 0) << r.Describe();
    return ReadJson(dir + "/r.json");
  };
  rec = reference({});
  EXPECT_EQ(rec["settings"]["spp"], 16);
  EXPECT_EQ(rec["settings"]["seed"], 9);
  EXPECT_EQ(rec["definition"]["name"], "hbao");
  EXPECT_EQ(rec["resolution"], nlohmann::json({8, 6}));
  rec = reference({"--spp", "24", "--falloff", "none"});
  EXPECT_EQ(rec["settings"]["spp"], 24);
  EXPECT_EQ(rec["settings"]["seed"], 9);
  // ao.falloff without hbao.falloff is HBAO's falloff too, so the hbao definition follows it.
  EXPECT_EQ(rec["definition"]["name"], "hbao");
  EXPECT_EQ(rec["definition"]["falloff"], "none");
  // ao.weighting cosine without a definition: the manifest's rule makes it custom, hbao's
  // values (its falloff, quadratic) for the rest.
  rec = reference({"--weighting", "cosine"});
  EXPECT_EQ(rec["definition"]["name"], "custom");
  EXPECT_EQ(rec["definition"]["weighting"], "cosine");
  EXPECT_EQ(rec["definition"]["falloff"], "quadratic");
  rec = reference({"--definition", "cosine", "--radius", "0.75"});
  EXPECT_EQ(rec["definition"]["name"], "cosine");
  EXPECT_EQ(rec["definition"]["radius"], 0.75);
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
