// Parameter sweeps (issue 5 item 3) without the renderers: config parsing, the grid and its
// deterministic sharding, assembling sweep.json (Pareto front, equal-error comparisons), merging
// shards, CSV. `aoval sweep` (tools/aoval/cmd_sweep.cpp) runs HBAO and the reference per point.
//
// Config (JSON, reports/sweeps/*.json; unknown keys are errors):
//   { "scene": "builtin:crease",            SCENE argument; relative paths resolve against the config
//     "resolution": [320, 240],             optional override of the scene's
//     "definition": "hbao",                 reference definition: "hbao" (default) | "cosine"
//     "metric": "rmse",                     error axis of the curves: rmse | mae | p99_abs | noise_aware_mse
//     "hbao": { "directions": [4, 8], "steps": [4, 8], "resolution": ["half", "full"],
//               "blur": [true, false], "radius": [1.0], "angle_bias_deg": [0],
//               "method": ["hbao", "gtao", "gtao-bitmask", "sao"], "thickness": [0.1, 1.0] },
//                                           radius optional (default: the scene's AO radius);
//                                           method: the screen-space methods (default hbao); GTAO
//                                           takes the directions as slices, SAO directions x steps
//                                           spiral samples (each product once); thickness: the
//                                           bitmask variant's axis (default: its own); only HBAO
//                                           has an angle bias, so the others run at the 0 entry
//     "reference": { "spp": [8, 32, 128], "converged_spp": 2048, "seed": 1 },
//     "timing": { "warmup": 1, "repeats": 5, "reference_repeats": 1 } }
//
// Grid: screen-space points first, in nested order radius, angle bias, method, thickness
// (gtao-bitmask), resolution, blur, steps, directions (directions fastest), then the reference
// ladder per (radius, angle bias), spp fastest. Point i
// belongs to shard i mod N (`--shard k/N` runs the points with i mod N == k).
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ao::report {

struct SweepConfig {
  nlohmann::json source;        // the config as parsed (recorded in sweep.json)
  std::string scene;            // resolved SCENE argument
  std::vector<int> resolution;  // empty or {w, h}
  std::string definition = "hbao";
  std::string metric = "rmse";
  std::vector<int> directions{6}, steps{6};
  std::vector<std::string> hbaoResolution{"half"};
  std::vector<bool> blur{true};
  std::vector<double> radius;  // empty: the scene's default
  std::vector<double> angleBiasDeg{0.0};
  std::vector<std::string> methods{"hbao"};  // hbao.method: hbao, gtao, gtao-bitmask, sao
  std::vector<double> thickness;             // hbao.thickness (gtao-bitmask); empty: its default
  std::vector<std::int64_t> spp{16, 64, 256};
  std::int64_t convergedSpp = 2048;
  std::uint64_t seed = 1;
  int warmup = 1, repeats = 5, referenceRepeats = 1;
};

// Throws ao::Error naming `path` and the key on unknown keys, wrong types or out-of-range values.
SweepConfig ParseSweepConfig(const nlohmann::json& json, const std::string& path);

struct SweepPoint {
  int index = 0;
  std::string kind;   // "hbao" | "reference"
  double radius = 0;  // world units; 0 = the scene's default (resolved by the runner)
  double angleBiasDeg = 0;
  int directions = 0, steps = 0;  // hbao
  std::string resolution;         // hbao: "full" | "half"
  bool blur = false;              // hbao
  std::int64_t spp = 0;           // reference
  std::string method = "hbao";    // hbao kind: the screen-space method (ao/hbao/hbao.h SsaoMethod names)
  int samples = 0;                // method "sao": spiral samples (directions and steps unused)
  double thickness = 0;           // method "gtao-bitmask": thickness, world units (0: the default)
};
std::vector<SweepPoint> EnumerateGrid(const SweepConfig& config);

// Key of a (radius, angle bias) combination in sweep.json's "noise_floors".
std::string NoiseFloorKey(double radiusWorld, double angleBiasDeg);

// Parses "k/N" (0 <= k < N); throws ao::Error.
std::pair<int, int> ParseShard(const std::string& text);

// The point's parameters as JSON (the keys of a sweep.json entry except results and times).
nlohmann::json PointJson(const SweepPoint& p);
// "HBAO", "GTAO", "GTAO bitmask", "SAO" for a method key of sweep.json.
std::string MethodLabel(const std::string& method);
// A screen-space point of sweep.json in words: "HBAO 6d x 6s half blur", "SAO 16 samples full".
std::string SweepPointName(const nlohmann::json& point);

// FNV-1a, 64 bit (Fowler, Noll and Vo; draft-eastlake-fnv-17, section 2), over `size` bytes,
// continuing from `hash`. Not cryptographic: it tells runs apart, it does not authenticate them.
constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
std::uint64_t Fnv1a64(const void* data, std::size_t size, std::uint64_t hash = kFnvOffset);
// 16 lower-case hex digits.
std::string HashHex(std::uint64_t hash);

// Where a sweep's results come from, recorded in sweep.json so that `sweep merge` can refuse a
// mixture and name the command that reruns a missing shard.
struct SweepOrigin {
  std::string sceneHash;   // HashHex of the loaded scene (geometry, camera, manifest); "" = unknown
  std::string version;     // aoval version that computed the points; "" = this build's
  std::string executable;  // shards: the aoval binary that ran (absolute), for the rerun command
  std::string configPath;  // shards: the config file (absolute)
  std::string outDir;      // shards: the --out folder (absolute)
  int threads = 0;         // shards: --threads (0 = not given)
};

// The hash of everything a sweep's quality fields depend on besides the code: the aoval version,
// the config (as parsed, description included) and the scene hash. sweep.json records it as
// "config_hash", with its parts under "fingerprint".
std::string SweepConfigHash(const nlohmann::json& configSource, const std::string& version,
                            const std::string& sceneHash);

// The command that runs shard k/N again, from a shard's recorded "shard" object: the same binary,
// threads and config, and `outDir` (when empty: the recorded folder with its last run of digits
// equal to its own index replaced by k, else "<folder for shard k>"). Arguments are shell-quoted.
std::string RerunCommand(const nlohmann::json& shardInfo, int k, const std::string& outDir = "");

// sweep.json from per-point records (PointJson + "time_ms", "time_ms_spread" + metrics), in any
// order: sorted by index, split into "hbao" and "reference", with "pareto_hbao" (indices of HBAO
// points no other HBAO point beats in both time and error, by time) and "equal_error" (per Pareto
// point, the reference time for the same error by log-log interpolation along its ladder).
// `noiseFloors`: {NoiseFloorKey(radius, bias): rms stderr of the converged reference}. Pure function: the
// same records give the same bytes. `shard` = {k, N} adds a "shard" key (omitted for 0/1) holding
// k, N and, from `origin`, how to rerun it; "config_hash" and "fingerprint" come from `origin`.
nlohmann::json AssembleSweep(const SweepConfig& config, const std::vector<nlohmann::json>& records,
                             const nlohmann::json& noiseFloors, std::pair<int, int> shard, int gridSize,
                             const SweepOrigin& origin = {});

// Joins shard outputs (each an AssembleSweep result with a "shard" key) into what the unsharded
// run writes (docs/cluster.md). `absentDirs`: folders given to the merge that hold no sweep.json
// (a failed or unfinished task). Throws ao::Error naming the file when a shard lacks a
// config_hash or was made by another aoval version, config or scene; when a shard is duplicated
// or holds a point of another shard; when shards are missing (each named, with its
// RerunCommand); or when a point is missing. Merging a merged sweep again is the identity.
nlohmann::json MergeSweeps(const std::vector<nlohmann::json>& shards, const std::vector<std::string>& paths,
                           const std::vector<std::string>& absentDirs = {});

// One line per point: index,kind,directions,steps,resolution,blur,radius,angle_bias_deg,spp,
// time_ms,time_ms_spread,rmse,mae,bias,p99_abs,ssim,noise_aware_mse.
std::string SweepCsv(const nlohmann::json& sweep);

// Median and spread (half the range) of repeated timings; {0, 0} when empty.
std::pair<double, double> MedianAndSpread(std::vector<double> timesMs);

}  // namespace ao::report
