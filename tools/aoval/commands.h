// The aoval subcommands. Each AddXCommand registers its options on `app` and, when the
// subcommand is chosen, stores its body in `run`; main() runs it under the thread limit.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace ao::cli {

struct GlobalOptions {
  int threads = 0;       // 0: all hardware threads
  std::string jsonPath;  // --json FILE: the run's JSON record
};

using RunFn = std::function<int()>;

void AddScenesCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddGbufferCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddReferenceCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddCompareCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddReportCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddCheckCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddSweepCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddHbaoCommand(CLI::App& app, GlobalOptions& global, RunFn& run);
void AddRunCommand(CLI::App& app, GlobalOptions& global, RunFn& run);

}  // namespace ao::cli
