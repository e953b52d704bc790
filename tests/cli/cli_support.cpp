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

#include "cli.h"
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

namespace {

// posix_spawn of argStore[0] with `env` merged into this process's environment; `ownGroup` puts
// the child in a new process group, killed as a whole on timeout.
AovalResult Spawn(std::vector<std::string> argStore, const std::vector<std::string>& env, double timeoutS,
                  bool ownGroup) {
  // Unique capture files per call: tests in one executable run one after another, but several
  // CTest processes share the scratch root.
  static int counter = 0;
  const fs::path root = fs::path(AO_BINARY_DIR) / "test-scratch";
  std::error_code mk;
  fs::create_directories(root, mk);
  const fs::path capture = root / ("capture-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  const std::string outPath = capture.string() + ".out", errPath = capture.string() + ".err";

  std::vector<char*> argv;
  for (std::string& a : argStore) argv.push_back(a.data());
  argv.push_back(nullptr);

  std::vector<std::string> envStore;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    bool overridden = false;
    for (const std::string& add : env) overridden |= kv.substr(0, kv.find('=') + 1) == add.substr(0, add.find('=') + 1);
    if (!overridden) envStore.push_back(kv);
  }
  envStore.insert(envStore.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (std::string& e : envStore) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  if (ownGroup) {
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);  // a new group whose id is the child's pid
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argStore[0].c_str(), &actions, &attr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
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
      kill(ownGroup ? -pid : pid, SIGKILL);  // only the child this call started (and its group)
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

}  // namespace

AovalResult RunAoval(const std::vector<std::string>& args, const std::vector<std::string>& env, double timeoutS) {
  // In-process (ao::cli::RunCli) unless the environment asks for what only a process can give:
  // AOVAL_MEMORY_LIMIT_MB becomes --memory-limit-mb; any other variable (e.g. AOVAL_OIIO_MODULE,
  // read once per process) needs a fresh process.
  std::vector<std::string> global;
  for (const std::string& e : env) {
    const std::string memory = "AOVAL_MEMORY_LIMIT_MB=";
    if (e.rfind(memory, 0) == 0) {
      global.insert(global.end(), {"--memory-limit-mb", e.substr(memory.size())});
    } else if (e.rfind("AOVAL_NO_PROGRESS=", 0) != 0) {
      return RunAovalProcess(args, env, timeoutS);
    }
  }
  std::vector<std::string> all = global;
  all.push_back("--no-progress");
  all.insert(all.end(), args.begin(), args.end());
  std::ostringstream out, err;
  AovalResult r;
  ao::cli::SetExecutablePath(AovalExe());  // what a sweep prints to rerun a shard must be aoval
  r.code = ao::cli::RunCli(all, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

int RunAovalLine(const std::string& line) {
  std::vector<std::string> argv;
  std::istringstream words(line);
  for (std::string w; words >> w;) {
    if (w.rfind(">", 0) == 0) break;
    argv.push_back(w);
  }
  return RunAoval(argv).code;
}

AovalResult RunAovalProcess(const std::vector<std::string>& args, const std::vector<std::string>& env,
                            double timeoutS) {
  std::vector<std::string> argStore{AovalExe()};
  argStore.insert(argStore.end(), args.begin(), args.end());
  std::vector<std::string> envAll{"AOVAL_NO_PROGRESS=1"};
  envAll.insert(envAll.end(), env.begin(), env.end());
  return Spawn(std::move(argStore), envAll, timeoutS, false);
}

AovalResult RunProgram(const std::vector<std::string>& argv, const std::vector<std::string>& env, double timeoutS) {
  if (argv.empty()) {
    AovalResult r;
    r.err = "RunProgram: empty argv";
    return r;
  }
  return Spawn(argv, env, timeoutS, true);
}

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string rest = path;
  while (true) {
    const std::size_t colon = rest.find(':');
    const std::string dir = rest.substr(0, colon);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && access(candidate.c_str(), X_OK) == 0) return candidate.string();
    if (colon == std::string::npos) break;
    rest = rest.substr(colon + 1);
  }
  return "";
}

}  // namespace ao::test
