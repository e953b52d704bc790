// aoval as a library: every command callable in-process. main.cpp is RunCli over argv; the tests
// call RunCli directly (no process, no start-up), and a few still run the executable for what
// only a process shows (exit status from the OS, a signal, nothing left behind after a crash).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "ao/core/error.h"

namespace ao::cli {

// Runs `aoval args...` (args = argv[1..]) in this process: parses, runs the chosen command under
// the thread limit, writes its results to `out` and its messages to `err`, and returns the exit
// code of docs/errors.md (0 ok, 1 input or runtime error, 2 usage, 3 regression). Not reentrant:
// one call at a time per process (the streams and the SIMD target choice are process-wide; both
// are restored on return).
int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The streams of the RunCli call in progress (std::cout / std::cerr outside one). Commands print
// their results to Out(); messages go to Err().
std::ostream& Out();
std::ostream& Err();

// The aoval executable that commands name in what they print for the user to run again (a sweep
// shard's rerun command): /proc/self/exe by default; an in-process caller (a test binary) sets the
// real executable's path.
std::string ExecutablePath();
void SetExecutablePath(const std::string& path);

// Throws ao::Error "<path>: no such file" (an input error, exit 1) unless `path` is a regular
// file (`folder` = true: a folder). Commands call it before any work for every input path.
void RequireInput(const std::string& path, bool folder = false);

// Interprets an option's value with `parse`: an ao::Error it throws is a usage error (exit 2),
// its message prefixed with `option` unless it names one already.
template <class F>
auto ParseOption(const char* option, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const UsageError&) {
    throw;
  } catch (const Error& e) {
    const std::string m = e.what();
    throw UsageError(m.rfind("--", 0) == 0 ? m : std::string(option) + ": " + m);
  }
}

}  // namespace ao::cli
