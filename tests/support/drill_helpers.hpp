// Test support for the drills of the node graph (graph_drill_test, graph_small_body_test): the
// launcher's node children found through /proc, a killer that SIGKILLs one of them (by command
// name, only a child of the launcher, once) when the mission's clock passes a step, and the
// launch of a drill file with its log.
//
// Header-only; include it in one translation unit of a test executable.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/process_helpers.hpp"

namespace corvus::test {

inline void write_text_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

// `pid`'s parent and command name from /proc/<pid>/stat ("pid (comm) state ppid ..."); nullopt if
// it is gone or a zombie.
struct ProcStat {
  pid_t ppid = -1;
  std::string comm;
};
inline std::optional<ProcStat> proc_stat(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(in, text)) return std::nullopt;
  const std::size_t open = text.find('(');
  const std::size_t close = text.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return std::nullopt;
  std::istringstream rest(text.substr(close + 1));
  char state = '?';
  ProcStat s;
  rest >> state >> s.ppid;
  if (!rest || state == 'Z' || state == 'X') return std::nullopt;
  s.comm = text.substr(open + 1, close - open - 1);
  return s;
}

// The live child of `parent` named `comm`, or -1.
inline pid_t find_child(pid_t parent, const std::string& comm) {
  std::error_code ec;
  for (const std::filesystem::directory_entry& e :
       std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    const std::optional<ProcStat> s = proc_stat(pid);
    if (s && s->ppid == parent && s->comm == comm) return pid;
  }
  return -1;
}

// `corvus launch FILE --summary SUMMARY [extra...]` on `domain`, its stdout and stderr in `log`.
// The destructor never leaves it running: SIGINT, then SIGKILL 10 s later, to the launcher only.
inline ChildProcess start_launch(const std::filesystem::path& file,
                                 const std::filesystem::path& summary,
                                 const std::filesystem::path& log, int domain,
                                 const std::vector<std::string>& extra = {}) {
  using namespace std::chrono_literals;
  Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  std::vector<std::string> args = {corvus_exe(), "launch", file.string(), "--summary",
                                   summary.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return ChildProcess(std::move(args), domain_environment(domain, {"CORVUS_NODE_PATH"}), stdio,
                      10s);
}

// Kills the launcher's child named `comm` (once) when the clock passes `kill_step`. The pid is
// looked up before the mission starts (a lockstep step takes about a millisecond: scanning /proc
// from the callback would let the mission run on past the kill step); the callback re-checks it
// is still that child, then kills it.
struct NodeKiller {
  NodeKiller(std::string comm_, std::int64_t kill_step_) : comm(std::move(comm_)), at(kill_step_) {}
  const std::string comm;
  const std::int64_t at;
  std::atomic<pid_t> launcher{-1};
  std::atomic<pid_t> node{-1};
  std::atomic<bool> armed{true};
  std::atomic<pid_t> killed_pid{-1};
  std::atomic<std::int64_t> kill_step{-1};
  std::string error;  // written before kill_step is published, read after the launch
  SteadyClock::time_point killed_at;

  // Waits (up to `timeout`) for the launcher's child to exist and remembers its pid.
  void find(std::chrono::milliseconds timeout) {
    using namespace std::chrono_literals;
    for (const auto until = SteadyClock::now() + timeout; SteadyClock::now() < until;) {
      const pid_t pid = find_child(launcher.load(), comm);
      if (pid > 0) {
        node = pid;
        return;
      }
      std::this_thread::sleep_for(5ms);
    }
  }

  void on_clock(std::int64_t step) {
    if (step < at || !armed.exchange(false)) return;
    pid_t pid = node.load();
    const std::optional<ProcStat> s = pid > 0 ? proc_stat(pid) : std::nullopt;
    if (!s || s->ppid != launcher.load() || s->comm != comm)
      pid = find_child(launcher.load(), comm);
    if (pid <= 0) {
      error = "no " + comm + " child of the launcher at step " + std::to_string(step);
    } else if (::kill(pid, SIGKILL) != 0) {
      error = std::string("kill: ") + std::strerror(errno);
    } else {
      killed_at = SteadyClock::now();
      killed_pid = pid;
    }
    kill_step = step;
  }
};

}  // namespace corvus::test
