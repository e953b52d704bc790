// Errors and checks: ao::Error for bad input or environment, AO_CHECK/AO_DCHECK for bugs.
#pragma once

#include <stdexcept>
#include <string>

namespace ao {

// Thrown only by load, parse, validate and I/O code. The message names the file, field or line
// it is about; the executable's main() prints "aoval: <message>" and exits with an ExitCode.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A command-line usage error found by the command itself (an option's value it interprets, a
// missing option that depends on others): the CLI prints it with a pointer to --help and exits
// kExitUsage, as for the errors CLI11 finds.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message) : Error(message) {}
};

// Process exit codes, documented in the README.
enum ExitCode : int {
  kExitOk = 0,          // success
  kExitError = 1,       // runtime or input error (ao::Error)
  kExitUsage = 2,       // command-line usage error
  kExitRegression = 3,  // `aoval check` found a metric worse than its baseline
};

// Prints "file:line: check failed: expr" to stderr and aborts. Used by AO_CHECK.
[[noreturn]] void CheckFailed(const char* file, int line, const char* expr);

}  // namespace ao

// Always-on check for programming errors (never for bad input: throw ao::Error for that).
#define AO_CHECK(cond) ((cond) ? static_cast<void>(0) : ::ao::CheckFailed(__FILE__, __LINE__, #cond))

// Debug-only check for hot loops.
#ifdef NDEBUG
#define AO_DCHECK(cond) static_cast<void>(0)
#else
#define AO_DCHECK(cond) AO_CHECK(cond)
#endif
