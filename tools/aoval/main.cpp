// aoval: how wrong is screen-space ambient occlusion, where, and what would accuracy cost.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "ao/core/error.h"
#include "ao/core/parallel.h"
#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"aoval: measures screen-space ambient occlusion (HBAO) against a ray-traced ground truth"};
  app.require_subcommand(1);
  app.fallthrough();
  ao::cli::GlobalOptions global;
  app.add_option("--threads", global.threads, "Worker threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(1, 1024));
  app.add_option("--json", global.jsonPath, "Write the run's JSON record (settings, timings, results) to FILE");
  ao::cli::RunFn run;
  ao::cli::AddScenesCommand(app, global, run);
  ao::cli::AddGbufferCommand(app, global, run);
  ao::cli::AddReferenceCommand(app, global, run);
  ao::cli::AddCompareCommand(app, global, run);
  ao::cli::AddReportCommand(app, global, run);
  ao::cli::AddCheckCommand(app, global, run);
  ao::cli::AddSweepCommand(app, global, run);
  ao::cli::AddHbaoCommand(app, global, run);
  ao::cli::AddRunCommand(app, global, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return ao::kExitUsage;
  }
  if (!run) return ao::kExitUsage;
  int code = ao::kExitOk;
  try {
    const int threads = global.threads > 0 ? global.threads : ao::DefaultThreadCount();
    ao::RunWithThreads(threads, [&] { code = run(); });
  } catch (const ao::Error& e) {
    std::fprintf(stderr, "aoval: %s\n", e.what());
    return ao::kExitError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "aoval: out of memory\n");
    return ao::kExitError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aoval: %s\n", e.what());
    return ao::kExitError;
  }
  return code;
}
