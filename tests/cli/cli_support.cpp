// End-to-end helpers for the CLI tests (see cli_support.h): posix_spawn without a shell, output
// captured in temporary files, a wall-clock limit that turns a hang into a test failure.
#include "cli_support.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "support.h"

extern char** environ;

namespace ao::test {

namespace fs = std::filesystem;

std::string AovalResult::Describe() const {
  std::ostringstream s;
  s << "exit " << code;
  if (signal) s << " (signal " << signal << ")";
  if (timedOut) s << " (timed out)";
  s << "\n--- stderr ---\n" << err << "--- stdout ---\n" << out;
  return s.str();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::set<std::string> Listing(const std::string& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

bool HasSanitizerReport(const std::string& err) {
  return err.find("Sanitizer") != std::string::npos || err.find("runtime error:") != std::string::npos;
}

AovalResult RunAoval(const std::vector<std::string>& args, const std::vector<std::string>& env, double timeoutS) {
  // Unique capture files per call: tests in one executable run one after another, but several
  // CTest processes share the scratch root.
  static int counter = 0;
  const fs::path root = fs::path(AO_BINARY_DIR) / "test-scratch";
  std::error_code mk;
  fs::create_directories(root, mk);
  const fs::path capture = root / ("capture-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  const std::string outPath = capture.string() + ".out", errPath = capture.string() + ".err";

  std::vector<std::string> argStore;
  argStore.push_back(AovalExe());
  argStore.insert(argStore.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argStore) argv.push_back(a.data());
  argv.push_back(nullptr);

  std::vector<std::string> envStore;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    bool overridden = kv.rfind("AOVAL_NO_PROGRESS=", 0) == 0;
    for (const std::string& add : env) overridden |= kv.substr(0, kv.find('=') + 1) == add.substr(0, add.find('=') + 1);
    if (!overridden) envStore.push_back(kv);
  }
  envStore.push_back("AOVAL_NO_PROGRESS=1");
  envStore.insert(envStore.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (std::string& e : envStore) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argStore[0].c_str(), &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  AovalResult r;
  if (rc != 0) {
    r.err = std::string("posix_spawn failed: ") + std::strerror(rc);
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutS);
  int status = 0;
  while (true) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);  // only the child this call started
      waitpid(pid, &status, 0);
      r.timedOut = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!r.timedOut && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = ReadFile(outPath);
  r.err = ReadFile(errPath);
  std::error_code ec;
  fs::remove(outPath, ec);
  fs::remove(errPath, ec);
  return r;
}

}  // namespace ao::test
