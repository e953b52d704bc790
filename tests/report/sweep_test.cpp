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

int RunAoval(const std::string& args) {
  const int status = std::system((test::AovalExe() + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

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
  ASSERT_EQ(RunAoval("--threads 2 sweep " + cfg + " --out " + d + "/whole"), 0);
  ASSERT_EQ(RunAoval("--threads 1 sweep " + cfg + " --out " + d + "/s0 --shard 0/2"), 0);
  ASSERT_EQ(RunAoval("--threads 2 sweep " + cfg + " --out " + d + "/s1 --shard 1/2"), 0);
  ASSERT_EQ(RunAoval("sweep merge " + d + "/s1 " + d + "/s0 --out " + d + "/merged"), 0);
  const nlohmann::json whole = ReadJson(d + "/whole/sweep.json");
  const nlohmann::json merged = ReadJson(d + "/merged/sweep.json");
  EXPECT_EQ(whole["hbao"].size(), 4u);
  EXPECT_EQ(whole["reference"].size(), 3u);
  EXPECT_EQ(WithoutTimes(merged).dump(2), WithoutTimes(whole).dump(2));
  // Merging the merged output again is the identity, byte for byte, timings included.
  ASSERT_EQ(RunAoval("sweep merge " + d + "/merged --out " + d + "/again"), 0);
  EXPECT_EQ(ReadTextFile(d + "/again/sweep.json"), ReadTextFile(d + "/merged/sweep.json"));
  EXPECT_TRUE(fs::is_regular_file(d + "/merged/sweep.csv"));
  EXPECT_NE(RunAoval("sweep merge " + d + "/s0 --out " + d + "/bad"), 0);  // shard 1 missing
  // The reference ladder's error must fall with spp (the converged reference is independent).
  const auto& ladder = whole["reference"];
  EXPECT_GT(ladder[0]["rmse"].get<double>(), ladder[2]["rmse"].get<double>());
  ASSERT_EQ(RunAoval("report " + d + "/merged --out " + d + "/r.html"), 0);
  EXPECT_NE(ReadTextFile(d + "/r.html").find("<path class=\"series\""), std::string::npos);
}

}  // namespace
}  // namespace ao::report
