// Sweep bookkeeping: config validation, grid order, shards, Pareto front, equal-error text, merge,
// and the sharded `aoval sweep` run merged against the unsharded one.
#include "ao/report/sweep.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "ao/core/error.h"
#include "ao/core/exr_io.h"
#include "ao/core/run_record.h"
#include "ao/report/report.h"
#include "cli_support.h"
#include "support.h"

namespace ao::report {
namespace {
namespace fs = std::filesystem;

nlohmann::json Config() {
  return {{"scene", "builtin:demo"},
          {"hbao",
           {{"directions", {2, 4}}, {"steps", {2, 8}}, {"resolution", {"full"}}, {"blur", {false}}, {"radius", {1.0}}}},
          {"reference", {{"spp", {8, 32}}, {"converged_spp", 256}}}};
}

// Integer lists take JSON integers only: 2.5 was once read as 2 (get<int> truncates), true as 1,
// and 2^32 + 2 wrapped to 2. Every refusal names the config file and the key.
TEST(Sweep, IntegerListsRefuseNonIntegers) {
  struct Case {
    const char* section;
    const char* key;
    nlohmann::json value;
  };
  const std::vector<Case> cases = {
      {"hbao", "directions", {2.5}},     {"hbao", "directions", {4, 2.0}},  {"hbao", "steps", {true}},
      {"hbao", "steps", {4294967298LL}}, {"reference", "spp", {16.5}},      {"reference", "spp", {-1}},
      {"", "resolution", {8, 6.5}},      {"hbao", "radius", {true}},        {"hbao", "blur", {1}},
      {"hbao", "resolution", {1}},       {"reference", "spp", {1LL << 31}},
  };
  for (const Case& c : cases) {
    nlohmann::json bad = Config();
    (*c.section ? bad[c.section][c.key] : bad[c.key]) = c.value;
    const std::string key = *c.section ? std::string(c.section) + "." + c.key : std::string(c.key);
    try {
      ParseSweepConfig(bad, "dir/c.json");
      ADD_FAILURE() << key << " = " << c.value.dump() << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("dir/c.json: " + key + ": ", 0), 0u) << e.what();
    }
  }
  nlohmann::json good = Config();
  good["hbao"]["directions"] = {1, 256};
  good["reference"]["spp"] = {8, (1LL << 31) - 1};  // the reference's limit, inclusive
  const SweepConfig c = ParseSweepConfig(good, "c.json");
  EXPECT_EQ(c.directions, (std::vector<int>{1, 256}));
  EXPECT_EQ(c.spp, (std::vector<std::int64_t>{8, (std::int64_t(1) << 31) - 1}));
  // timing values are integers in range, compared before narrowing.
  good["timing"] = {{"repeats", 4294967297LL}};
  EXPECT_THROW(ParseSweepConfig(good, "c.json"), Error);
}

// Records with made-up times and errors: HBAO time = d*s/8 ms, error = 0.2/sqrt(d*s), except the
// 2d x 8s point (index 2), given error 0.08: slower and worse than 4d x 2s (1 ms, 0.0707).
// Reference: time = 10 spp ms, error = 0.5/sqrt(spp).
std::vector<nlohmann::json> Records(const SweepConfig& c) {
  std::vector<nlohmann::json> r;
  for (const SweepPoint& p : EnumerateGrid(c)) {
    nlohmann::json j = PointJson(p);
    if (p.kind == "hbao") {
      j["time_ms"] = p.directions * p.steps / 8.0;
      j["rmse"] = p.index == 2 ? 0.08 : 0.2 / std::sqrt(double(p.directions * p.steps));
    } else {
      j["time_ms"] = 10.0 * double(p.spp);         // 80 ms, 320 ms
      j["rmse"] = 0.5 / std::sqrt(double(p.spp));  // 0.1768, 0.0884
    }
    j["time_ms_spread"] = 0.0;
    r.push_back(j);
  }
  return r;
}

TEST(Sweep, ConfigValidationNamesKeys) {
  EXPECT_NO_THROW(ParseSweepConfig(Config(), "c.json"));
  nlohmann::json bad = Config();
  bad["hbao"]["direction"] = {1};
  try {
    ParseSweepConfig(bad, "c.json");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c.json: hbao.direction: unknown key"), std::string::npos) << e.what();
  }
  bad = Config();
  bad["reference"]["spp"] = {4};
  EXPECT_THROW(ParseSweepConfig(bad, "c.json"), Error);
  bad = Config();
  bad["hbao"]["resolution"] = {"quarter"};
  EXPECT_THROW(ParseSweepConfig(bad, "c.json"), Error);
  // Relative scene paths resolve against the config's folder.
  nlohmann::json rel = Config();
  rel["scene"] = "../scenes/x.json";
  EXPECT_EQ(ParseSweepConfig(rel, "/a/reports/c.json").scene, "/a/scenes/x.json");
}

TEST(Sweep, GridOrderAndShards) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const auto g = EnumerateGrid(c);
  ASSERT_EQ(g.size(), 6u);  // 2 directions x 2 steps, then 2 ladder points
  EXPECT_EQ(g[0].directions, 2);
  EXPECT_EQ(g[1].directions, 4);  // directions fastest
  EXPECT_EQ(g[2].steps, 8);
  EXPECT_EQ(g[4].kind, "reference");
  EXPECT_EQ(g[5].spp, 32);
  EXPECT_EQ(ParseShard("1/3"), std::make_pair(1, 3));
  EXPECT_THROW(ParseShard("3/3"), Error);
  EXPECT_THROW(ParseShard("a/3"), Error);
  EXPECT_THROW(ParseShard("1/3x"), Error);
  EXPECT_EQ(MedianAndSpread({3, 1, 2, 10}), std::make_pair(2.5, 4.5));
}

TEST(Sweep, ParetoAndEqualError) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const nlohmann::json s = AssembleSweep(c, Records(c), {{"radius 1, bias 0 deg", 0.01}}, {0, 1}, 6);
  // HBAO points: 0 (2d,2s) t 0.5 e 0.1; 1 (4d,2s) t 1 e 0.0707; 2 (2d,8s) t 2 e 0.08;
  // 3 (4d,8s) t 4 e 0.0354. Point 2 is dominated by point 1; the front by time is 0, 1, 3.
  EXPECT_EQ(s["pareto_hbao"], nlohmann::json({0, 1, 3}));
  ASSERT_EQ(s["equal_error"].size(), 3u);
  // Point 0, error 0.1: the ladder goes 0.1768 @ 80 ms -> 0.0884 @ 320 ms; in log-log that is a
  // straight line of slope -2, so error 0.1 needs 80 * (0.1768/0.1)^2 = 80 * 3.125 = 250 ms.
  EXPECT_NEAR(s["equal_error"][0]["reference_time_ms"].get<double>(), 250.0, 1e-9);
  // Points 1 and 3 (0.0707, 0.0354) are below the ladder's end: only a lower bound.
  EXPECT_EQ(s["equal_error"][1]["reference_time_ms_at_least"], 320.0);
  EXPECT_EQ(s["equal_error"][2]["reference_time_ms_at_least"], 320.0);
  EXPECT_EQ(s["reference_noise_floor"], 0.01);
  EXPECT_FALSE(s.contains("shard"));
  const std::string csv = SweepCsv(s);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  // The report draws 2 HBAO lines (2 and 8 steps), the ladder, and the floor.
  const std::string svg = LogLogPlotSvg(SweepPlot(s));
  std::size_t n = 0, pos = 0;
  while ((pos = svg.find("<path class=\"series\"", pos)) != std::string::npos) ++n, ++pos;
  EXPECT_EQ(n, 3u);
}

TEST(Sweep, MergeOfShardsEqualsWholeByteForByte) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const auto recs = Records(c);
  const nlohmann::json floors = {{"radius 1, bias 0 deg", 0.01}};
  const nlohmann::json whole = AssembleSweep(c, recs, floors, {0, 1}, 6);
  std::vector<nlohmann::json> shards;
  for (int k = 0; k < 4; ++k) {
    std::vector<nlohmann::json> part;
    for (const auto& r : recs)
      if (r["index"].get<int>() % 4 == k) part.push_back(r);
    shards.push_back(AssembleSweep(c, part, floors, {k, 4}, 6));
  }
  const nlohmann::json merged = MergeSweeps({shards[2], shards[0], shards[3], shards[1]}, {"s2", "s0", "s3", "s1"});
  EXPECT_EQ(merged.dump(2), whole.dump(2));
  EXPECT_THROW(MergeSweeps({shards[0], shards[1], shards[2]}, {"a", "b", "c"}), Error);  // shard 3 missing
  EXPECT_THROW(MergeSweeps({shards[0], shards[0], shards[1], shards[2]}, {"a", "b", "c", "d"}), Error);
}

// Shards of Config() with a recorded origin: folder /runs/shard-K, 1 thread.
std::vector<nlohmann::json> Shards(const SweepConfig& c, int n, SweepOrigin origin) {
  const auto recs = Records(c);
  std::vector<nlohmann::json> shards;
  for (int k = 0; k < n; ++k) {
    std::vector<nlohmann::json> part;
    for (const auto& r : recs)
      if (r["index"].get<int>() % n == k) part.push_back(r);
    origin.outDir = "/runs/shard-" + std::to_string(k);
    shards.push_back(AssembleSweep(c, part, {{"radius 1, bias 0 deg", 0.01}}, {k, n}, 6, origin));
  }
  return shards;
}

SweepOrigin Origin() {
  SweepOrigin o;
  o.sceneHash = "00000000000000aa";
  o.executable = "/opt/aoval/bin/aoval";
  o.configPath = "/cfg/my sweep.json";  // a space: the rerun command must quote it
  o.threads = 1;
  return o;
}

std::string MergeError(const std::vector<nlohmann::json>& shards, const std::vector<std::string>& paths,
                       const std::vector<std::string>& absent = {}) {
  try {
    MergeSweeps(shards, paths, absent);
  } catch (const Error& e) {
    return e.what();
  }
  return "(merged without error)";
}

TEST(SweepMerge, RecordsConfigHashAndFingerprint) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const auto shards = Shards(c, 2, Origin());
  ASSERT_TRUE(shards[0].contains("config_hash"));
  EXPECT_EQ(shards[0]["config_hash"], shards[1]["config_hash"]);
  EXPECT_EQ(shards[0]["fingerprint"]["scene"], "00000000000000aa");
  EXPECT_EQ(shards[0]["fingerprint"]["aoval"], NewRunRecord("sweep")["version"]);
  EXPECT_EQ(shards[0]["shard"]["out"], "/runs/shard-0");
  // The hash changes with each of its parts.
  const std::string h = SweepConfigHash(c.source, "1.0", "aa");
  EXPECT_EQ(h.size(), 16u);
  EXPECT_NE(h, SweepConfigHash(c.source, "1.1", "aa"));
  EXPECT_NE(h, SweepConfigHash(c.source, "1.0", "ab"));
  nlohmann::json other = c.source;
  other["reference"]["seed"] = 2;
  EXPECT_NE(h, SweepConfigHash(other, "1.0", "aa"));
  // FNV-1a 64 test vectors (draft-eastlake-fnv-17, appendix C): "" and "a".
  EXPECT_EQ(HashHex(Fnv1a64("", 0)), "cbf29ce484222325");
  EXPECT_EQ(HashHex(Fnv1a64("a", 1)), "af63dc4c8601ec8c");
  // The merged sweep carries the same hash as an unsharded run of the same inputs.
  SweepOrigin whole;
  whole.sceneHash = "00000000000000aa";
  EXPECT_EQ(MergeSweeps(shards, {"a", "b"})["config_hash"],
            AssembleSweep(c, Records(c), {}, {0, 1}, 6, whole)["config_hash"]);
  EXPECT_FALSE(MergeSweeps(shards, {"a", "b"}).contains("shard"));
}

TEST(SweepMerge, RefusesOtherConfigVersionOrScene) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const auto good = Shards(c, 2, Origin());
  nlohmann::json otherJson = Config();
  otherJson["reference"]["converged_spp"] = 512;
  const auto otherConfig = Shards(ParseSweepConfig(otherJson, "c.json"), 2, Origin());
  std::string e = MergeError({good[0], otherConfig[1]}, {"s0/sweep.json", "s1/sweep.json"});
  EXPECT_NE(e.find("s1/sweep.json: another sweep config"), std::string::npos) << e;
  EXPECT_NE(e.find("config/reference/converged_spp"), std::string::npos) << e;
  EXPECT_NE(e.find("s0/sweep.json's"), std::string::npos) << e;

  SweepOrigin scene = Origin();
  scene.sceneHash = "00000000000000bb";
  e = MergeError({good[0], Shards(c, 2, scene)[1]}, {"s0/sweep.json", "s1/sweep.json"});
  EXPECT_NE(e.find("s1/sweep.json: a different scene"), std::string::npos) << e;
  EXPECT_NE(e.find("00000000000000bb vs 00000000000000aa"), std::string::npos) << e;

  SweepOrigin version = Origin();
  version.version = "9.9.9";
  e = MergeError({good[0], Shards(c, 2, version)[1]}, {"s0/sweep.json", "s1/sweep.json"});
  EXPECT_NE(e.find("s1/sweep.json: written by aoval 9.9.9, but s0/sweep.json by aoval"), std::string::npos) << e;

  nlohmann::json old = good[1];
  old.erase("config_hash");
  e = MergeError({good[0], old}, {"s0/sweep.json", "s1/sweep.json"});
  EXPECT_NE(e.find("s1/sweep.json: no config_hash"), std::string::npos) << e;
}

TEST(SweepMerge, MissingShardsAreNamedWithTheirRerunCommand) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const auto s = Shards(c, 4, Origin());
  // Shard 1's folder exists but holds no sweep.json (the task failed); shard 3 was not given.
  const std::string e = MergeError({s[0], s[2]}, {"a", "c"}, {"/runs/shard-1"});
  EXPECT_NE(e.find("shard 1/4 is missing (/runs/shard-1 holds no sweep.json: the task failed or has not finished); "
                   "rerun only it with: /opt/aoval/bin/aoval --threads 1 sweep '/cfg/my sweep.json' --shard 1/4 "
                   "--out /runs/shard-1"),
            std::string::npos)
      << e;
  // Shard 3's folder follows the pattern of the recorded ones (shard-K).
  EXPECT_NE(e.find("shard 3/4 is missing; rerun only it with: /opt/aoval/bin/aoval --threads 1 sweep '/cfg/my "
                   "sweep.json' --shard 3/4 --out /runs/shard-3"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find("shard 0/4 is missing"), std::string::npos) << e;
  // Nothing present at all.
  EXPECT_NE(MergeError({}, {}, {"x/0", "x/1"}).find("none of the 2 folder(s) holds a sweep.json"), std::string::npos);
  // A recorded folder without the index in its name: a placeholder, never a wrong folder.
  nlohmann::json info = s[0]["shard"];
  info["out"] = "/runs/first";
  EXPECT_EQ(RerunCommand(info, 2),
            "/opt/aoval/bin/aoval --threads 1 sweep '/cfg/my sweep.json' --shard 2/4 --out "
            "<folder for shard 2>");
  info["config_path"] = "/it's.json";
  EXPECT_NE(RerunCommand(info, 2, "/o").find("'/it'\\''s.json'"), std::string::npos) << RerunCommand(info, 2, "/o");
}

TEST(SweepMerge, IsIdempotent) {
  const SweepConfig c = ParseSweepConfig(Config(), "c.json");
  const auto s = Shards(c, 3, Origin());
  const nlohmann::json merged = MergeSweeps(s, {"a", "b", "c"});
  EXPECT_EQ(MergeSweeps({merged}, {"m"}).dump(2), merged.dump(2));
  EXPECT_EQ(MergeSweeps({s[2], s[1], s[0]}, {"c", "b", "a"}).dump(2), merged.dump(2));
  const std::string e = MergeError({s[0], s[1], s[1], s[2]}, {"a", "b", "b2", "c"});
  EXPECT_NE(e.find("b2: shard 1/3 given twice (also b)"), std::string::npos) << e;
}

using ao::test::RunAovalLine;

// Removes what depends on measured time (documented: merge equals the unsharded run except the
// measured times and what is derived from them).
nlohmann::json WithoutTimes(nlohmann::json s) {
  for (const char* kind : {"hbao", "reference"})
    for (auto& r : s[kind]) r.erase("time_ms"), r.erase("time_ms_spread");
  s.erase("pareto_hbao");
  s.erase("equal_error");
  return s;
}

TEST(SweepCli, ShardedMergedEqualsUnsharded) {
  const std::string d = test::ScratchDir("report_sweep");
  const std::string cfg = test::SourceDir() + "/reports/sweeps/smoke.json";
  ASSERT_EQ(RunAovalLine("--threads 2 sweep " + cfg + " --out " + d + "/whole"), 0);
  ASSERT_EQ(RunAovalLine("--threads 1 sweep " + cfg + " --out " + d + "/s0 --shard 0/2"), 0);
  ASSERT_EQ(RunAovalLine("--threads 2 sweep " + cfg + " --out " + d + "/s1 --shard 1/2"), 0);
  ASSERT_EQ(RunAovalLine("sweep merge " + d + "/s1 " + d + "/s0 --out " + d + "/merged"), 0);
  const nlohmann::json whole = ReadJson(d + "/whole/sweep.json");
  const nlohmann::json merged = ReadJson(d + "/merged/sweep.json");
  EXPECT_EQ(whole["hbao"].size(), 4u);
  EXPECT_EQ(whole["reference"].size(), 3u);
  EXPECT_EQ(WithoutTimes(merged).dump(2), WithoutTimes(whole).dump(2));
  // Merging the merged output again is the identity, byte for byte, timings included.
  ASSERT_EQ(RunAovalLine("sweep merge " + d + "/merged --out " + d + "/again"), 0);
  EXPECT_EQ(ReadTextFile(d + "/again/sweep.json"), ReadTextFile(d + "/merged/sweep.json"));
  EXPECT_TRUE(fs::is_regular_file(d + "/merged/sweep.csv"));
  EXPECT_NE(RunAovalLine("sweep merge " + d + "/s0 --out " + d + "/bad"), 0);  // shard 1 missing
  EXPECT_FALSE(fs::exists(d + "/bad"));
  // `merge DIR/* --out DIR/merged` a second time sees its own output and skips it.
  fs::create_directories(d + "/glob");
  fs::copy(d + "/s0", d + "/glob/s0");
  fs::copy(d + "/s1", d + "/glob/s1");
  ASSERT_EQ(RunAovalLine("sweep merge " + d + "/glob/s0 " + d + "/glob/s1 --out " + d + "/glob/merged"), 0);
  ASSERT_EQ(
      RunAovalLine("sweep merge " + d + "/glob/s0 " + d + "/glob/merged " + d + "/glob/s1 --out " + d + "/glob/merged"),
      0);
  EXPECT_EQ(ReadTextFile(d + "/glob/merged/sweep.json"), ReadTextFile(d + "/merged/sweep.json"));
  // The reference ladder's error must fall with spp (the converged reference is independent).
  const auto& ladder = whole["reference"];
  EXPECT_GT(ladder[0]["rmse"].get<double>(), ladder[2]["rmse"].get<double>());
  ASSERT_EQ(RunAovalLine("report " + d + "/merged --out " + d + "/r.html"), 0);
  EXPECT_NE(ReadTextFile(d + "/r.html").find("<path class=\"series\""), std::string::npos);
}

// A failed task leaves an empty folder: the merge names it with a command, and that command,
// run as printed, completes the sweep.
TEST(SweepCli, FailedShardIsRerunByTheCommandTheMergePrints) {
  const std::string d = test::ScratchDir("report_sweep_rerun");
  const std::string cfg = test::SourceDir() + "/reports/sweeps/smoke.json";
  // Both shards by the executable, as a cluster runs them: it names its commit in the shards'
  // version (cmake/build_id.cmake), which in-process runs do not, and the merge refuses a mixture.
  ASSERT_EQ(std::system((test::AovalExe() + " --threads 1 sweep " + cfg + " --out " + d +
                         "/shard-0 --shard 0/2 > /dev/null 2>&1")
                            .c_str()),
            0);
  fs::create_directories(d + "/shard-1");
  const std::string err = d + "/merge.err";
  const int status = std::system((test::AovalExe() + " sweep merge " + d + "/shard-0 " + d + "/shard-1 --out " + d +
                                  "/merged > /dev/null 2> " + err)
                                     .c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string msg = ReadTextFile(err);
  EXPECT_NE(msg.find("shard 1/2 is missing (" + d + "/shard-1 holds no sweep.json"), std::string::npos) << msg;
  const std::string marker = "rerun only it with: ";
  const std::size_t at = msg.find(marker);
  ASSERT_NE(at, std::string::npos) << msg;
  const std::string cmd = msg.substr(at + marker.size(), msg.find("; then merge again") - at - marker.size());
  EXPECT_NE(cmd.find("--threads 1 sweep " + cfg + " --shard 1/2 --out " + d + "/shard-1"), std::string::npos) << cmd;
  ASSERT_EQ(std::system((cmd + " > /dev/null 2>&1").c_str()), 0) << cmd;
  ASSERT_EQ(RunAovalLine("sweep merge " + d + "/shard-0 " + d + "/shard-1 --out " + d + "/merged"), 0);
  EXPECT_EQ(ReadJson(d + "/merged/sweep.json")["hbao"].size(), 4u);
}

}  // namespace
}  // namespace ao::report
