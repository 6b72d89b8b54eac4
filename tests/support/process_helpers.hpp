// Test support for the multi-process tests (graph_*, dds_*, bag_*): temporary directories, reading
// a file, the build's bin directory, child environments on a given DDS domain, child processes
// started with posix_spawn and waited for with a timeout (SIGINT, then SIGKILL, to the child's pid
// only), and this test binary re-run as a child running one of its own tests.
//
// Header-only; every test executable includes it in one translation unit.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace corvus::test {

using SteadyClock = std::chrono::steady_clock;

// ---- files --------------------------------------------------------------------------------------

// The directory of this test executable: the build's bin directory, where the `corvus` binaries
// are.
inline std::filesystem::path bin_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path();
}

// The `corvus` executable of this build.
inline std::string corvus_exe() {
  return (bin_dir() / "corvus").string();
}

// A fresh directory `<temp>/<prefix>XXXXXX`, removed with its contents at scope exit.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(std::string_view prefix) {
    std::string templ =
        (std::filesystem::temp_directory_path() / (std::string(prefix) + "XXXXXX")).string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// The whole file (empty if it cannot be read).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- environments -------------------------------------------------------------------------------

// This process's environment without the variables named in `unset`, then `set` ("NAME=value")
// appended.
inline std::vector<std::string> environment(const std::vector<std::string>& unset = {},
                                            const std::vector<std::string>& set = {}) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    bool drop = false;
    for (const std::string& name : unset) drop = drop || entry.rfind(name + "=", 0) == 0;
    if (!drop) env.push_back(entry);
  }
  env.insert(env.end(), set.begin(), set.end());
  return env;
}

// This process's environment on DDS domain `domain`: CORVUS_DOMAIN_ID (and the variables in
// `also_unset`) replaced.
inline std::vector<std::string> domain_environment(int domain,
                                                   std::vector<std::string> also_unset = {}) {
  also_unset.insert(also_unset.begin(), "CORVUS_DOMAIN_ID");
  return environment(also_unset, {"CORVUS_DOMAIN_ID=" + std::to_string(domain)});
}

// ---- spawning -----------------------------------------------------------------------------------

// Where a child's stdout and stderr go: a file (created, or truncated), or this process's
// (nullopt); `err_to_out` sends stderr where stdout goes.
struct Stdio {
  std::optional<std::filesystem::path> out;
  std::optional<std::filesystem::path> err;
  bool err_to_out = false;
};

// posix_spawn of `args[0]` with `args` and `env`. The pid, or -1 with the error in `*error` (a
// failure to set up the redirections is a test failure).
inline pid_t spawn(std::vector<std::string> args, std::vector<std::string> env, const Stdio& stdio,
                   int* error = nullptr) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  EXPECT_EQ(::posix_spawn_file_actions_init(&actions), 0);
  constexpr int kFlags = O_WRONLY | O_CREAT | O_TRUNC;
  if (stdio.out) {
    EXPECT_EQ(::posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdio.out->c_str(),
                                                 kFlags, 0644),
              0);
  }
  if (stdio.err_to_out) {
    EXPECT_EQ(::posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO), 0);
  } else if (stdio.err) {
    EXPECT_EQ(::posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stdio.err->c_str(),
                                                 kFlags, 0644),
              0);
  }
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), envp.data());
  ::posix_spawn_file_actions_destroy(&actions);
  if (error != nullptr) *error = rc;
  return rc == 0 ? pid : -1;
}

// The exit code of a wait status: the exit status, or 128 + N if killed by signal N.
inline int exit_code_of(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// A child process of this test. Never left running: the destructor sends SIGINT, then SIGKILL
// `kill_grace` later, to its pid only.
class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> args, std::vector<std::string> env, const Stdio& stdio,
               std::chrono::milliseconds kill_grace)
      : stdio_(stdio), kill_grace_(kill_grace) {
    const std::string exe = args.at(0);
    start_ = SteadyClock::now();
    int rc = 0;
    pid_ = spawn(std::move(args), std::move(env), stdio, &rc);
    if (pid_ < 0) ADD_FAILURE() << "posix_spawn " << exe << ": " << std::strerror(rc);
  }
  ~ChildProcess() {
    if (running()) {
      interrupt();
      (void)wait(kill_grace_);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0 && !exit_code_; }
  SteadyClock::time_point start() const { return start_; }
  void interrupt() const {
    if (running()) ::kill(pid_, SIGINT);
  }
  bool timed_out() const { return timed_out_; }
  // From the spawn to the exit, once waited for.
  double wall_s() const { return wall_s_; }
  // What it wrote so far to the files of its Stdio (empty for an inherited stream).
  std::string out() const { return stdio_.out ? read_file(*stdio_.out) : std::string(); }
  std::string err() const {
    if (stdio_.err_to_out) return out();
    return stdio_.err ? read_file(*stdio_.err) : std::string();
  }

  // The exit code (128 + N if killed by signal N); -1 if it never started or waitpid failed. If
  // it is still running at `deadline`: SIGINT, and SIGKILL kill_grace later.
  int wait_until(SteadyClock::time_point deadline) {
    using namespace std::chrono_literals;
    if (exit_code_) return *exit_code_;
    if (pid_ <= 0) return -1;
    int status = 0;
    bool interrupted = false;
    bool killed = false;
    while (true) {
      const pid_t w = ::waitpid(pid_, &status, WNOHANG);
      if (w == pid_) break;
      if (w < 0 && errno != EINTR) {
        ADD_FAILURE() << "waitpid: " << std::strerror(errno);
        return -1;
      }
      const auto now = SteadyClock::now();
      if (!interrupted && now > deadline) {
        timed_out_ = true;
        ::kill(pid_, SIGINT);
        interrupted = true;
      } else if (interrupted && !killed && now > deadline + kill_grace_) {
        ::kill(pid_, SIGKILL);
        killed = true;
      }
      std::this_thread::sleep_for(10ms);
    }
    wall_s_ = std::chrono::duration<double>(SteadyClock::now() - start_).count();
    exit_code_ = exit_code_of(status);
    return *exit_code_;
  }
  // As wait_until, `timeout` from now.
  int wait(std::chrono::milliseconds timeout) { return wait_until(SteadyClock::now() + timeout); }
  // As wait_until, `timeout` from the spawn.
  int wait_from_start(std::chrono::milliseconds timeout) { return wait_until(start_ + timeout); }

 private:
  Stdio stdio_;
  std::chrono::milliseconds kill_grace_;
  pid_t pid_ = -1;
  SteadyClock::time_point start_;
  std::optional<int> exit_code_;
  bool timed_out_ = false;
  double wall_s_ = 0.0;
};

struct RunResult {
  int exit_code = -1;
  double wall_s = 0.0;
  bool timed_out = false;
};

// Runs a child to its exit, bounded by `timeout` from the spawn (then SIGINT, and SIGKILL
// `kill_grace` later, to its pid only).
inline RunResult run(std::vector<std::string> args, std::vector<std::string> env,
                     const Stdio& stdio, std::chrono::milliseconds timeout,
                     std::chrono::milliseconds kill_grace) {
  ChildProcess child(std::move(args), std::move(env), stdio, kill_grace);
  RunResult r;
  r.exit_code = child.wait_from_start(timeout);
  r.wall_s = child.wall_s();
  r.timed_out = child.timed_out();
  return r;
}

// ---- this test binary as a child ----------------------------------------------------------------

// This test binary re-run as a child running the tests `gtest_filter` selects, with `extra_env`
// ("NAME=value") added to this process's environment. Its stdout (gtest's banner, which would
// interleave with ours) goes to /dev/null, its stderr (failures) stays. The pid, or -1.
inline pid_t spawn_self(const std::string& gtest_filter,
                        const std::vector<std::string>& extra_env) {
  Stdio stdio;
  stdio.out = "/dev/null";
  return spawn({"/proc/self/exe", "--gtest_filter=" + gtest_filter}, environment({}, extra_env),
               stdio);
}

// What to do with a child still running when wait_status gives up.
enum class OnTimeout { leave_running, kill };

// The child's wait status, or nullopt after `timeout` (the child then left running, or SIGKILLed
// and reaped).
inline std::optional<int> wait_status(pid_t pid, std::chrono::milliseconds timeout,
                                      OnTimeout on_timeout = OnTimeout::leave_running) {
  using namespace std::chrono_literals;
  const auto end = SteadyClock::now() + timeout;
  while (SteadyClock::now() < end) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(10ms);
  }
  if (on_timeout == OnTimeout::kill) {
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
  }
  return std::nullopt;
}

}  // namespace corvus::test
