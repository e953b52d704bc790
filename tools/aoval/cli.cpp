// RunCli: the whole command line in-process (cli.h).
#include "cli.h"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>

#include "ao/core/error.h"
#include "ao/core/image_codec.h"
#include "ao/core/memory.h"
#include "ao/core/parallel.h"
#include "ao/core/progress.h"
#include "ao/core/run_record.h"
#include "ao/hbao/hbao.h"
#include "commands.h"

namespace ao::cli {

namespace {

std::ostream* gOut = &std::cout;
std::ostream* gErr = &std::cerr;

// Restores the process-wide state a command may change, whatever happens.
struct Restore {
  double memoryLimit = MemoryLimitBytes();
  ~Restore() {
    gOut = &std::cout;
    gErr = &std::cerr;
    Progress::SetDisabled(false);
    SetMemoryLimitBytes(memoryLimit);
    SetImageCodecModulePath("");
    try {
      SelectSimdTarget("auto");
    } catch (...) {
    }
  }
};

}  // namespace

void RequireInput(const std::string& path, bool folder) {
  std::error_code ec;
  const bool ok = folder ? std::filesystem::is_directory(path, ec) : std::filesystem::is_regular_file(path, ec);
  if (ok) return;
  if (std::filesystem::exists(path, ec))
    throw Error(fmt::format("{}: {}", path, folder ? "not a folder" : "not a regular file"));
  throw Error(fmt::format("{}: no such {}", path, folder ? "folder" : "file"));
}

namespace {
std::string gExecutable;
}  // namespace

std::string ExecutablePath() {
  if (!gExecutable.empty()) return gExecutable;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("aoval") : exe.string();
}

void SetExecutablePath(const std::string& path) { gExecutable = path; }

std::ostream& Out() { return *gOut; }
std::ostream& Err() { return *gErr; }

int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Restore restore;
  gOut = &out;
  gErr = &err;
  CLI::App app{"aoval: measures screen-space ambient occlusion (HBAO) against a ray-traced ground truth"};
  app.require_subcommand(1);
  app.fallthrough();
  app.set_version_flag("--version", "aoval " + AovalVersion() + " (" + BuildType() + ")");
  GlobalOptions global;
  app.add_option("--threads", global.threads, "Worker threads (default: all cores); results do not depend on it")
      ->check(CLI::Range(1, 1024));
  app.add_option("--json", global.jsonPath, "Write the run's JSON record (settings, timings, results) to FILE");
  bool noProgress = false;
  app.add_flag("--no-progress", noProgress,
               "No progress bars on stderr (default: shown when it is a terminal, "
               "unless AOVAL_NO_PROGRESS is set)");
  double memoryLimitMb = 0.0;
  app.add_option("--memory-limit-mb", memoryLimitMb,
                 "Memory budget in MiB for the big allocations (default: AOVAL_MEMORY_LIMIT_MB, else half the RAM)")
      ->check(CLI::PositiveNumber);
  std::string imageModule;
  app.add_option("--image-module", imageModule,
                 "The OpenImageIO module, libaoval_oiio.so (default: AOVAL_OIIO_MODULE, else beside the executable)");
  RunFn run;
  AddScenesCommand(app, global, run);
  AddGbufferCommand(app, global, run);
  AddReferenceCommand(app, global, run);
  AddCompareCommand(app, global, run);
  AddReportCommand(app, global, run);
  AddCheckCommand(app, global, run);
  AddSweepCommand(app, global, run);
  AddHbaoCommand(app, global, run);
  AddRunCommand(app, global, run);

  // CLI11 wants argv[0] first, then the arguments in reverse.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    app.exit(e, out, err);
    return kExitUsage;
  }
  if (!run) return kExitUsage;
  if (noProgress) Progress::SetDisabled(true);
  if (memoryLimitMb > 0.0) SetMemoryLimitBytes(memoryLimitMb * 1024.0 * 1024.0);
  if (!imageModule.empty()) SetImageCodecModulePath(imageModule);
  int code = kExitOk;
  try {
    const int threads = global.threads > 0 ? global.threads : DefaultThreadCount();
    RunWithThreads(threads, [&] { code = run(); });
  } catch (const UsageError& e) {
    err << "aoval: " << e.what() << "\nRun with --help for more information.\n";
    return kExitUsage;
  } catch (const Error& e) {
    err << "aoval: " << e.what() << "\n";
    return kExitError;
  } catch (const std::bad_alloc&) {
    err << "aoval: out of memory\n";
    return kExitError;
  } catch (const std::exception& e) {
    err << "aoval: " << e.what() << "\n";
    return kExitError;
  }
  out.flush();
  return code;
}

}  // namespace ao::cli
