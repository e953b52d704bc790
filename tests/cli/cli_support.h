// End-to-end helpers for the CLI tests: run the built `aoval` with arguments (no shell), capture
// its exit code, stdout and stderr, and inspect what it left in a folder.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

namespace ao::test {

struct AovalResult {
  int code = -1;   // exit code; -1 when killed by a signal or timed out
  int signal = 0;  // the signal that ended it, else 0
  bool timedOut = false;
  std::string out, err;
  // A one-line description for assertion messages.
  std::string Describe() const;
};

// Runs aoval with `args` (argv[1..]) in this process (ao::cli::RunCli, no start-up cost), with
// progress off. `env` may set AOVAL_MEMORY_LIMIT_MB (passed as --memory-limit-mb); any other
// variable runs it as a process instead (RunAovalProcess). In-process, `timeoutS` is not enforced
// (ctest's timeout is) and a sanitizer report ends the test process itself.
AovalResult RunAoval(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                     double timeoutS = 120.0);

// RunAoval on one line of arguments split at spaces (no quoting), a trailing "> ..." dropped
// (tests written as shell lines); returns the exit code.
int RunAovalLine(const std::string& line);

// Runs the built aoval executable: for what only a process shows (the OS exit status, a signal,
// the environment read at start-up, files left after the process ends). `env` adds NAME=VALUE
// pairs (AOVAL_NO_PROGRESS=1 is always set). A run longer than `timeoutS` is killed and reported
// as timedOut (a hang).
AovalResult RunAovalProcess(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                            double timeoutS = 120.0);

// Runs any program: `argv[0]` is its path (no PATH search, no shell), `env` adds or replaces
// NAME=VALUE pairs of this process's environment. The child gets a process group of its own, and
// on timeout the whole group is killed, so helpers it started (a browser's renderers) go too.
AovalResult RunProgram(const std::vector<std::string>& argv, const std::vector<std::string>& env = {},
                       double timeoutS = 120.0);

// The first executable `name` in a folder of $PATH, or "" when there is none.
std::string FindOnPath(const std::string& name);

// Files and folders directly in `dir` (names only), so a test can assert that a failed run left
// nothing behind: no output, no temporary.
std::set<std::string> Listing(const std::string& dir);

void WriteFile(const std::string& path, const std::string& bytes);
std::string ReadFile(const std::string& path);

// True when stderr carries a sanitizer report (ASan, UBSan, LSan): never acceptable.
bool HasSanitizerReport(const std::string& err);

}  // namespace ao::test
