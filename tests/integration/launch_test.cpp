// corvus launch: launch-file checks (every refusal names the file and the key), the node
// parameter schema, and the process supervisor, driven with `process` nodes made of /bin/sh
// commands and with fake node executables (shell scripts named corvus-<kind>). Every test is
// bounded (a few seconds) and only ever signals processes it started.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/launch/child_process.hpp"
#include "nodes/launch/launch_file.hpp"
#include "nodes/launch/launch_report.hpp"
#include "nodes/launch/line_prefixer.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/launch/signal_pipe.hpp"
#include "nodes/launch/supervisor.hpp"
#include "nodes/launch/unique_fd.hpp"
#include "policy/launch_checks.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::launch {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// ---- helpers ------------------------------------------------------------------------------------

class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "corvus_launch_test.XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  std::string str(const std::string& rel = "") const { return (path_ / rel).string(); }

 private:
  fs::path path_;
};

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

void write_script(const fs::path& path, const std::string& body) {
  write_file(path, "#!/bin/sh\n" + body + "\n");
  fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// A file that stands in for the launcher's stdout or stderr.
class Capture {
 public:
  explicit Capture(const TempDir& dir, const std::string& name)
      : path_(dir.path() / name),
        fd_(::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600)) {
    if (!fd_) throw std::runtime_error("cannot create " + path_.string());
  }
  int fd() const { return fd_.get(); }
  std::string text() const { return read_text(path_); }

 private:
  fs::path path_;
  UniqueFd fd_;
};

NodeSpec sh_node(const std::string& name, const std::string& script) {
  NodeSpec n;
  n.name = name;
  n.kind = "process";
  n.argv = {"/bin/sh", "-c", script};
  return n;
}

struct RunResult {
  LaunchOutcome outcome;
  std::string out;
  std::string err;
  double elapsed_s = 0.0;
};

RunResult supervise(const TempDir& dir, std::vector<NodeSpec> nodes,
                    SupervisorOptions options = {}) {
  Capture out(dir, "stdout.txt");
  Capture err(dir, "stderr.txt");
  options.stdout_fd = out.fd();
  options.stderr_fd = err.fd();
  if (options.shm_directory == "/dev/shm") {
    // Tests never touch the real /dev/shm: a private directory stands in for it.
    fs::create_directories(dir.path() / "shm");
    options.shm_directory = dir.str("shm");
  }
  const auto t0 = Clock::now();
  RunResult r;
  {
    Supervisor supervisor(std::move(nodes), options);
    r.outcome = supervisor.run();
  }
  r.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.out = out.text();
  r.err = err.text();
  return r;
}

const NodeOutcome& node(const RunResult& r, const std::string& name) {
  for (const NodeOutcome& n : r.outcome.nodes) {
    if (n.name == name) return n;
  }
  throw std::runtime_error("no node " + name);
}

// True when `pid` is gone (not even a zombie of ours).
bool process_gone(pid_t pid) {
  return ::kill(pid, 0) != 0 && errno == ESRCH;
}

bool no_children_left() {
  int status = 0;
  return ::waitpid(-1, &status, WNOHANG) < 0 && errno == ECHILD;
}

pid_t read_pid(const fs::path& path) {
  const std::string text = read_text(path);
  return text.empty() ? -1 : static_cast<pid_t>(std::stol(text));
}

// ---- line prefixing -----------------------------------------------------------------------------

TEST(LinePrefixer, EmitsWholePrefixedLinesAcrossChunks) {
  std::vector<std::string> got;
  LinePrefixer p(
      "[n] ", [&](std::string_view l) { got.emplace_back(l); }, 8);
  p.feed("ab");
  p.feed("c\nde");
  p.feed("f\n\nxyz");
  EXPECT_EQ(got, (std::vector<std::string>{"[n] abc\n", "[n] def\n", "[n] \n"}));
  p.feed("0123456789");  // longer than 8 without a newline: passed on in pieces
  EXPECT_EQ(got.back(), "[n] xyz01234\n");
  p.finish();
  EXPECT_EQ(got.back(), "[n] 56789\n");
}

// ---- the supervisor -----------------------------------------------------------------------------

TEST(Supervisor, PrefixesEveryLineOfStdoutAndStderr) {
  TempDir dir;
  const RunResult r = supervise(
      dir, {sh_node("alpha", "printf 'one\\ntwo\\n'; printf 'oops\\n' >&2; printf 'partial'"),
            sh_node("beta", "echo hello")});
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason;
  const std::vector<std::string> out = lines_of(r.out);
  EXPECT_NE(std::find(out.begin(), out.end(), "[alpha] one"), out.end()) << r.out;
  EXPECT_NE(std::find(out.begin(), out.end(), "[alpha] two"), out.end()) << r.out;
  EXPECT_NE(std::find(out.begin(), out.end(), "[alpha] partial"), out.end()) << r.out;
  EXPECT_NE(std::find(out.begin(), out.end(), "[beta] hello"), out.end()) << r.out;
  EXPECT_EQ(out.size(), 4u) << r.out;
  EXPECT_NE(r.err.find("[alpha] oops\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("oops"), std::string::npos);
  for (const std::string& line : lines_of(r.err)) {
    EXPECT_TRUE(line.rfind("[alpha] ", 0) == 0 || line.rfind("[corvus launch] ", 0) == 0) << line;
  }
}

TEST(Supervisor, LinesOfConcurrentNodesNeverInterleave) {
  TempDir dir;
  // awk writes in large blocks, so lines reach the launcher cut at arbitrary points.
  const auto writer = [](char c) {
    return std::string("awk 'BEGIN { s = sprintf(\"%3000s\", \"\"); gsub(/ /, \"") + c +
           "\", s); for (i = 0; i < 400; i++) print s }'";
  };
  const RunResult r = supervise(
      dir, {sh_node("a", writer('a')), sh_node("b", writer('b')), sh_node("c", writer('c'))});
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason;
  int counts[3] = {0, 0, 0};
  for (const std::string& line : lines_of(r.out)) {
    ASSERT_EQ(line.size(), 4u + 3000u) << line.substr(0, 40);
    const char c = line[1];
    ASSERT_TRUE(c == 'a' || c == 'b' || c == 'c') << line.substr(0, 40);
    ASSERT_EQ(line.substr(0, 4), std::string("[") + c + "] ");
    ASSERT_EQ(line.find_first_not_of(c, 4), std::string::npos) << "interleaved line";
    ++counts[c - 'a'];
  }
  EXPECT_EQ(counts[0], 400);
  EXPECT_EQ(counts[1], 400);
  EXPECT_EQ(counts[2], 400);
}

TEST(Supervisor, PassesTheEnvironmentOfEachNode) {
  TempDir dir;
  NodeSpec n = sh_node("env", "echo \"$CORVUS_DOMAIN_ID $CORVUS_NODE_NAME $HOME\"");
  n.environment = {"CORVUS_DOMAIN_ID=77", "CORVUS_NODE_NAME=env"};
  SupervisorOptions o;
  o.environment = std::vector<std::string>{"HOME=/nowhere", "CORVUS_DOMAIN_ID=1"};
  const RunResult r = supervise(dir, {n}, o);
  EXPECT_EQ(r.out, "[env] 77 env /nowhere\n");
}

TEST(Supervisor, ChildrenInheritNoDescriptorsAndGetTheirOwnProcessGroup) {
  TempDir dir;
  // A descriptor of the launcher without close-on-exec must not reach the node.
  const int leaked = ::fcntl(STDERR_FILENO, F_DUPFD, 50);  // deliberately not F_DUPFD_CLOEXEC
  ASSERT_GE(leaked, 50);
  NodeSpec fds;
  fds.name = "fds";
  fds.argv = {"/bin/ls", "/proc/self/fd"};
  const RunResult r = supervise(dir, {fds, sh_node("group", "exec ps -o pgid= -p $$")});
  ::close(leaked);
  std::vector<std::string> listed;
  std::string pgid;
  for (const std::string& line : lines_of(r.out)) {
    if (line.rfind("[fds] ", 0) == 0) listed.push_back(line.substr(6));
    if (line.rfind("[group] ", 0) == 0) pgid = line.substr(line.find_first_not_of(' ', 8));
  }
  // 0, 1, 2, and the directory `ls` itself opened to list it.
  EXPECT_EQ(listed, (std::vector<std::string>{"0", "1", "2", "3"})) << r.out;
  EXPECT_EQ(pgid, std::to_string(node(r, "group").runs.at(0).pid)) << r.out;
}

TEST(Supervisor, RespawnsWithDelayUpToTheRetryLimit) {
  TempDir dir;
  NodeSpec flaky = sh_node("flaky", "echo run; exit 3");
  flaky.respawn = true;
  flaky.respawn_delay_s = 0.3;
  flaky.respawn_max_retries = 2;
  const RunResult r = supervise(dir, {flaky});
  const NodeOutcome& n = node(r, "flaky");
  ASSERT_EQ(n.runs.size(), 3u);
  EXPECT_EQ(n.restarts, 2);
  for (std::size_t i = 0; i + 1 < n.runs.size(); ++i) {
    const double gap = n.runs[i + 1].start_s - n.runs[i].end_s;
    EXPECT_GE(gap, 0.29) << "respawn " << i;
    EXPECT_LT(gap, 1.5) << "respawn " << i;
  }
  for (const RunRecord& run : n.runs) EXPECT_EQ(run.status.code, 3);
  EXPECT_TRUE(n.failed);
  EXPECT_NE(n.failure.find("respawn budget of 2 exhausted"), std::string::npos) << n.failure;
  EXPECT_EQ(r.outcome.exit_code, 1);
  EXPECT_NE(r.outcome.reason.find("flaky failed: exit 3"), std::string::npos) << r.outcome.reason;
  // Down between the runs, and after the last one until the end of the launch.
  ASSERT_EQ(n.downtime.size(), 3u);
  EXPECT_NEAR(n.downtime[0].second - n.downtime[0].first, 0.3, 0.5);
  EXPECT_EQ(lines_of(r.out),
            (std::vector<std::string>{"[flaky] run", "[flaky] run", "[flaky] run"}));
  EXPECT_NE(r.err.find("respawning in 0.3 s (respawn 2 of 2)"), std::string::npos) << r.err;
  EXPECT_LT(r.elapsed_s, 4.0);
}

// A respawn gets a participant id no node of the launch has had (Fast DDS 2.9 would otherwise
// recreate the killed participant's shared-memory port under its peers' feet); the first run
// takes the first free one, and a launch file's own choice is kept.
TEST(Supervisor, ARespawnedNodeGetsAFreshParticipantId) {
  TempDir dir;
  SupervisorOptions options;
  options.domain_id = 232;  // ids 32..62 fit its ports
  options.environment = std::vector<std::string>{"PATH=/usr/bin:/bin"};
  NodeSpec flaky = sh_node("flaky", "echo \"id=${CORVUS_DDS_PARTICIPANT_ID:-auto}\"; exit 3");
  flaky.respawn = true;
  flaky.respawn_delay_s = 0.05;
  flaky.respawn_max_retries = 2;
  NodeSpec chosen = sh_node("chosen", "echo \"id=$CORVUS_DDS_PARTICIPANT_ID\"; exit 3");
  chosen.environment = {"CORVUS_DDS_PARTICIPANT_ID=7"};
  chosen.respawn = true;
  chosen.respawn_delay_s = 0.05;
  chosen.respawn_max_retries = 1;
  const RunResult r = supervise(dir, {flaky, chosen}, options);
  std::vector<std::string> flaky_lines;
  std::vector<std::string> chosen_lines;
  for (const std::string& l : lines_of(r.out)) {
    if (l.rfind("[flaky] ", 0) == 0) flaky_lines.push_back(l.substr(8));
    if (l.rfind("[chosen] ", 0) == 0) chosen_lines.push_back(l.substr(9));
  }
  // The respawns count up from 32, the end of the profile's initial-peer range of ids; the node
  // with its own id takes none of them.
  EXPECT_EQ(flaky_lines, (std::vector<std::string>{"id=auto", "id=32", "id=33"}));
  EXPECT_EQ(chosen_lines, (std::vector<std::string>{"id=7", "id=7"}));
}

TEST(Supervisor, ANodeThatRecoversAfterARespawnIsNotAFailure) {
  TempDir dir;
  // First run: killed by SIGKILL (a crash); second run: finishes.
  NodeSpec n = sh_node("phoenix", "if [ -f " + dir.str("once") + " ]; then exit 0; fi; touch " +
                                      dir.str("once") + "; kill -KILL $$");
  n.respawn = true;
  n.respawn_delay_s = 0.1;
  const RunResult r = supervise(dir, {n});
  const NodeOutcome& o = node(r, "phoenix");
  ASSERT_EQ(o.runs.size(), 2u);
  EXPECT_EQ(o.runs[0].status.signal, SIGKILL);
  EXPECT_TRUE(o.runs[1].status.success());
  EXPECT_EQ(o.restarts, 1);
  EXPECT_FALSE(o.failed);
  ASSERT_EQ(o.downtime.size(), 1u);
  EXPECT_DOUBLE_EQ(o.downtime[0].first, o.runs[0].end_s);
  EXPECT_DOUBLE_EQ(o.downtime[0].second, o.runs[1].start_s);
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason;
}

// A host's share without the sim: its services (a discovery server, a recorder) are stopped,
// cleanly, once the nodes they serve have ended; a launch of services alone is not ended by that
// rule.
TEST(Supervisor, ServicesStopOnceTheNodesTheyServeHaveEnded) {
  TempDir dir;
  NodeSpec server = sh_node("discovery", "exec sleep 30");
  server.serves_others = true;
  const RunResult r =
      supervise(dir, {server, sh_node("nav", "sleep 0.3"), sh_node("shield", "sleep 0.5")});
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason;
  EXPECT_EQ(r.outcome.reason, "every node finished with exit 0");
  EXPECT_LT(r.elapsed_s, 5.0);
  const NodeOutcome& s = node(r, "discovery");
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_TRUE(s.runs[0].stopped_by_launcher);
  EXPECT_EQ(s.runs[0].strongest_signal_sent, SIGINT);
  EXPECT_FALSE(s.failed);
  EXPECT_GE(s.runs[0].end_s, node(r, "shield").runs[0].end_s);
}

TEST(Supervisor, OnExitShutdownStopsTheRest) {
  TempDir dir;
  NodeSpec mission = sh_node("mission", "sleep 0.3; echo done");
  mission.shutdown_on_exit = true;
  const RunResult r = supervise(
      dir, {mission, sh_node("worker", "exec sleep 30"), sh_node("shell", "sleep 30; echo never")});
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason;
  EXPECT_TRUE(r.outcome.mission_completed);
  EXPECT_EQ(r.outcome.reason, "mission complete: mission exited 0");
  for (const char* name : {"worker", "shell"}) {
    const NodeOutcome& n = node(r, name);
    ASSERT_EQ(n.runs.size(), 1u);
    EXPECT_TRUE(n.runs[0].stopped_by_launcher);
    EXPECT_EQ(n.runs[0].status.signal, SIGINT) << name;
    EXPECT_FALSE(n.failed) << n.failure;
    EXPECT_TRUE(n.downtime.empty());
  }
  EXPECT_EQ(r.out.find("never"), std::string::npos);
  EXPECT_LT(r.elapsed_s, 3.0);
  EXPECT_TRUE(no_children_left());
}

TEST(Supervisor, AFailedMissionIsANonZeroExitWithItsReason) {
  TempDir dir;
  NodeSpec mission = sh_node("sim", "exit 4");
  mission.shutdown_on_exit = true;
  const RunResult r = supervise(dir, {mission, sh_node("other", "exec sleep 30")});
  EXPECT_EQ(r.outcome.exit_code, 1);
  EXPECT_FALSE(r.outcome.mission_completed);
  EXPECT_EQ(r.outcome.reason, "mission failed: sim failed: exit 4");
  EXPECT_LT(r.elapsed_s, 3.0);
}

TEST(Supervisor, ANodeFailingWithoutRespawnFailsTheLaunchButNotTheMission) {
  TempDir dir;
  NodeSpec mission = sh_node("sim", "sleep 0.4");
  mission.shutdown_on_exit = true;
  const RunResult r = supervise(dir, {mission, sh_node("policy", "exit 2")});
  EXPECT_TRUE(r.outcome.mission_completed);
  EXPECT_EQ(r.outcome.exit_code, 1);
  EXPECT_EQ(r.outcome.reason, "node failed: policy failed: exit 2");
  EXPECT_TRUE(node(r, "policy").failed);
}

TEST(Supervisor, EscalatesSigintSigtermSigkillAndReapsEverything) {
  TempDir dir;
  NodeSpec mission = sh_node("mission", "sleep 0.2");
  mission.shutdown_on_exit = true;
  // Ignores SIGINT, dies of SIGTERM.
  NodeSpec deaf = sh_node("deaf", "trap '' INT; exec sleep 30");
  // Ignores both; its background child too (same process group).
  NodeSpec obstinate = sh_node("obstinate", "trap '' INT TERM; sleep 30 & echo $! > " +
                                                dir.str("child.pid") + "; wait; wait; wait");
  SupervisorOptions o;
  o.sigint_grace_s = 0.5;
  o.sigterm_grace_s = 0.5;
  const RunResult r = supervise(dir, {mission, deaf, obstinate}, o);

  const NodeOutcome& d = node(r, "deaf");
  const NodeOutcome& s = node(r, "obstinate");
  const double stop_at = node(r, "mission").runs.at(0).end_s;
  EXPECT_EQ(d.runs.at(0).status.signal, SIGTERM);
  EXPECT_EQ(s.runs.at(0).status.signal, SIGKILL);
  EXPECT_NEAR(d.runs[0].end_s - stop_at, 0.5, 0.35);
  EXPECT_NEAR(s.runs[0].end_s - stop_at, 1.0, 0.45);
  EXPECT_TRUE(d.failed);
  EXPECT_EQ(d.failure, "deaf did not stop on SIGINT within 0.5 s; killed by SIGTERM");
  EXPECT_TRUE(s.failed);
  EXPECT_NE(s.failure.find("obstinate did not stop on SIGINT within 0.5 s; killed by SIGKILL"),
            std::string::npos)
      << s.failure;
  EXPECT_TRUE(r.outcome.mission_completed);
  EXPECT_EQ(r.outcome.exit_code, 1);
  EXPECT_NE(r.err.find("sending SIGINT to deaf, obstinate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sending SIGTERM to deaf, obstinate"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sending SIGKILL to obstinate"), std::string::npos) << r.err;
  // Everything is gone and reaped, the nodes' own children included.
  EXPECT_TRUE(process_gone(d.runs[0].pid));
  EXPECT_TRUE(process_gone(s.runs[0].pid));
  const pid_t child = read_pid(dir.path() / "child.pid");
  ASSERT_GT(child, 0);
  EXPECT_TRUE(process_gone(child));
  EXPECT_TRUE(no_children_left());
  EXPECT_LT(r.elapsed_s, 4.0);
}

TEST(Supervisor, ASignalToTheLauncherStopsAndRepeatedOnesEscalate) {
  TempDir dir;
  const SignalPipe signals({SIGINT});
  // The node interrupts its parent (the launcher, here this test) three times, ignoring
  // SIGINT and SIGTERM itself: the second request skips to SIGTERM, the third to SIGKILL, long
  // before the 5 s graces.
  NodeSpec n = sh_node("caller",
                       "trap '' INT TERM; sleep 0.2; kill -INT $PPID; sleep 0.3; kill -INT $PPID; "
                       "sleep 0.3; kill -INT $PPID; sleep 30");
  SupervisorOptions o;
  o.stop_fd = signals.fd();
  o.sigint_grace_s = 5.0;
  o.sigterm_grace_s = 5.0;
  const RunResult r = supervise(dir, {n, sh_node("quiet", "exec sleep 30")}, o);
  EXPECT_EQ(r.outcome.interrupted_by, SIGINT);
  EXPECT_EQ(r.outcome.exit_code, 128 + SIGINT);
  EXPECT_EQ(r.outcome.reason, "interrupted by SIGINT");
  EXPECT_EQ(node(r, "caller").runs.at(0).status.signal, SIGKILL);
  EXPECT_EQ(node(r, "quiet").runs.at(0).status.signal, SIGINT);
  EXPECT_NE(r.err.find("received SIGINT again: escalating"), std::string::npos) << r.err;
  EXPECT_LT(r.elapsed_s, 3.0);
  EXPECT_TRUE(no_children_left());
}

TEST(Supervisor, KillsAndReapsWhatANodeLeavesInItsGroup) {
  TempDir dir;
  const RunResult r = supervise(
      dir, {sh_node("parent", "sleep 30 & echo $! > " + dir.str("left.pid") + "; exit 0")});
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason;
  const pid_t left = read_pid(dir.path() / "left.pid");
  ASSERT_GT(left, 0);
  EXPECT_TRUE(process_gone(left));
  EXPECT_TRUE(no_children_left());
  EXPECT_LT(r.elapsed_s, 3.0);
}

TEST(Supervisor, RemovesOnlyTheStaleSharedMemoryFilesOfItsRun) {
  TempDir dir;
  const fs::path shm = dir.path() / "shm";
  // Before the launch: a live segment of someone else (its lock held, as a running participant
  // holds it), a dead segment and a stale port of this domain, as a killed launch leaves them.
  write_file(shm / "fastrtps_aaaaaaaaaaaaaaaa", "x");
  write_file(shm / "fastrtps_aaaaaaaaaaaaaaaa_el", "");
  const int live_lock =
      ::open((shm / "fastrtps_aaaaaaaaaaaaaaaa_el").c_str(), O_RDONLY | O_CLOEXEC);
  ASSERT_GE(live_lock, 0);
  ASSERT_EQ(::flock(live_lock, LOCK_SH), 0);
  write_file(shm / "fastrtps_bbbbbbbbbbbbbbbb", "x");
  write_file(shm / "fastrtps_bbbbbbbbbbbbbbbb_el", "");
  // A respawn's participant id (32 and up) on domain 5.
  const std::string port = "fastrtps_port" + std::to_string(7400 + 250 * 5 + 10 + 2 * 40);
  write_file(shm / port, "x");
  write_file(shm / (port + "_el"), "");
  // The node leaves a segment behind when it is killed.
  const std::string seg = (shm / "fastrtps_0123456789abcdef").string();
  NodeSpec n = sh_node("crash", "echo x > " + seg + "; : > " + seg + "_el; kill -KILL $$");
  SupervisorOptions o;
  o.shm_directory = shm.string();
  o.domain_id = 5;
  const RunResult r = supervise(dir, {n}, o);
  EXPECT_FALSE(fs::exists(seg));
  EXPECT_FALSE(fs::exists(seg + "_el"));
  EXPECT_FALSE(fs::exists(shm / port));
  EXPECT_FALSE(fs::exists(shm / "fastrtps_bbbbbbbbbbbbbbbb"));
  EXPECT_TRUE(fs::exists(shm / "fastrtps_aaaaaaaaaaaaaaaa"));
  EXPECT_TRUE(fs::exists(shm / "fastrtps_aaaaaaaaaaaaaaaa_el"));
  ::close(live_lock);
  EXPECT_EQ(r.outcome.shm_removed.size(), 6u);
  EXPECT_NE(r.err.find("removed 4 stale Fast DDS shared-memory files before the start"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("removed 2 stale Fast DDS shared-memory files after crash was killed by "
                       "SIGKILL"),
            std::string::npos)
      << r.err;
}

TEST(Supervisor, ACrashLoopCleansItsSharedMemoryAsItGoes) {
  TempDir dir;
  const fs::path shm = dir.path() / "shm";
  fs::create_directories(shm);
  // Run i makes segment i and kills itself; it notes whether run i-1's segment is still there.
  const std::string script = "cd " + dir.str("") +
                             "; i=$(cat runs 2>/dev/null || echo 0); echo $((i + 1)) > runs; "
                             "if [ $i -gt 0 ] && [ -e " +
                             shm.string() +
                             "/fastrtps_000000000000000$((i - 1)) ]; then "
                             "echo $i >> leftovers; fi; s=" +
                             shm.string() +
                             "/fastrtps_000000000000000$i; "
                             "echo x > $s; : > ${s}_el; kill -KILL $$";
  NodeSpec n = sh_node("loop", script);
  n.respawn = true;
  n.respawn_max_retries = 4;
  SupervisorOptions o;
  o.shm_directory = shm.string();
  o.domain_id = 6;
  const RunResult r = supervise(dir, {n}, o);
  EXPECT_EQ(read_text(dir.path() / "runs"), "5\n");
  EXPECT_FALSE(fs::exists(dir.path() / "leftovers")) << read_text(dir.path() / "leftovers");
  EXPECT_TRUE(dds::list_fastdds_shm_files(shm.string()).empty());
  EXPECT_EQ(r.outcome.shm_removed.size(), 10u);
}

TEST(Supervisor, ANodeThatCannotStartStopsTheLaunch) {
  TempDir dir;
  NodeSpec bad;
  bad.name = "bad";
  bad.kind = "process";
  bad.argv = {dir.str("no-such-program")};
  const RunResult r = supervise(dir, {sh_node("first", "exec sleep 30"), bad});
  EXPECT_EQ(r.outcome.exit_code, 1);
  EXPECT_NE(r.outcome.reason.find("bad: cannot start: "), std::string::npos) << r.outcome.reason;
  EXPECT_NE(r.outcome.reason.find("No such file or directory"), std::string::npos);
  EXPECT_EQ(node(r, "first").runs.at(0).status.signal, SIGINT);
  EXPECT_LT(r.elapsed_s, 3.0);
}

TEST(Supervisor, StartDelayPostponesANode) {
  TempDir dir;
  NodeSpec late = sh_node("late", "echo late");
  late.start_delay_s = 0.4;
  const RunResult r = supervise(dir, {sh_node("early", "echo early"), late});
  EXPECT_GE(node(r, "late").runs.at(0).start_s, 0.39);
  EXPECT_LT(node(r, "early").runs.at(0).start_s, 0.2);
  EXPECT_EQ(r.out, "[early] early\n[late] late\n");
}

// ---- launch files -------------------------------------------------------------------------------

// A launch directory with fake node executables in bin/ and a policy file beside it.
class LaunchFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* kind : {"sim", "nav", "policy", "shield", "executive", "ground"})
      write_script(dir_.path() / "bin" / (std::string("corvus-") + kind), "exit 0");
    write_file(dir_.path() / "policies" / "p.yaml", "policy: fake\n");
    write_script(dir_.path() / "launch" / "tools" / "rogue.sh", "exit 0");
  }

  LaunchOptions options() const {
    LaunchOptions o;
    o.node_path = {dir_.str("bin")};
    o.corvus_executable = "/opt/corvus/bin/corvus";
    const char* path = std::getenv("PATH");
    o.search_path = path != nullptr ? path : "/usr/bin:/bin";
    o.check_scenario_node = policy::check_scenario_node;  // as `corvus launch` sets it
    return o;
  }

  std::string write_launch(const std::string& text, const std::string& name = "demo.yaml") {
    const fs::path p = dir_.path() / "launch" / name;
    write_file(p, text);
    return p.string();
  }

  // The one-line error of loading `text`.
  std::string refusal(const std::string& text, LaunchOptions o) {
    const std::string file = write_launch(text, "bad.yaml");
    try {
      (void)load_launch_description(file, o);
    } catch (const config::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      return what;
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return "";
  }
  std::string refusal(const std::string& text) { return refusal(text, options()); }

  TempDir dir_;
};

// A navigation node alone: its inputs come from outside the launch.
const char* const kNavInputs =
    "external_topics: [/sim/clock, /sim/measurement, /sim/resources, /sim/science, /sim/truth]\n";

const char* const kDemo = R"(launch: demo
domain_id: 17
external_topics: [/fsw/config, /nav/estimate]
parameters: {scenario: earth_imaging}
nodes:
  sim:
    node: sim
    parameters: {seed: 7, set: [spacecraft.mass_kg=300, "site=indian_ocean"]}
    on_exit: shutdown
  policy:
    node: policy
    parameters: {policy: ../policies/p.yaml}
    respawn: true
    respawn_delay: 1.5
    respawn_max_retries: 3
  ground:
    node: ground
    parameters: {outages: [{station: madrid, start_s: 100, duration_s: 600.5}]}
    start_delay: 2
  rogue:
    node: process
    parameters: {command: [tools/rogue.sh, --rate, "5"]}
  shell:
    node: process
    parameters: {command: [sh, -c, "exit 0"]}
)";

std::vector<std::string> params_of(const NodeSpec& n) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i + 1 < n.argv.size(); ++i) {
    if (n.argv[i] == "--param") out.push_back(n.argv[i + 1]);
  }
  return out;
}

TEST_F(LaunchFileTest, ResolvesEveryNodeIntoItsCommandLine) {
  const LaunchDescription d = load_launch_description(write_launch(kDemo), options());
  EXPECT_EQ(d.name, "demo");
  EXPECT_EQ(d.domain_id, 17);
  EXPECT_EQ(d.sigint_grace_s, 5.0);
  EXPECT_EQ(d.sigterm_grace_s, 3.0);
  ASSERT_EQ(d.nodes.size(), 5u);
  const NodeSpec& sim = d.nodes[0];
  EXPECT_EQ(sim.name, "sim");
  EXPECT_TRUE(sim.shutdown_on_exit);
  EXPECT_FALSE(sim.respawn);
  EXPECT_EQ(sim.argv, (std::vector<std::string>{dir_.str("bin/corvus-sim"),
                                                "--name",
                                                "sim",
                                                "--domain-id",
                                                "17",
                                                "--param",
                                                "scenario=earth_imaging",
                                                "--param",
                                                "seed=7",
                                                "--param",
                                                "mode=lockstep",
                                                "--param",
                                                "config_deadline_s=5",
                                                "--param",
                                                "watchdog_missed_configs=3",
                                                "--param",
                                                "set=spacecraft.mass_kg=300",
                                                "--param",
                                                "set=site=indian_ocean",
                                                "--param",
                                                "observers=0",
                                                "--param",
                                                "writers=sim:sim,policy:policy,ground:ground",
                                                "--param",
                                                "peers=policy,ground"}));
  const NodeSpec& policy = d.nodes[1];
  EXPECT_TRUE(policy.respawn);
  EXPECT_EQ(policy.respawn_delay_s, 1.5);
  EXPECT_EQ(policy.respawn_max_retries, 3);
  EXPECT_FALSE(policy.shutdown_on_exit);
  EXPECT_EQ(params_of(policy), (std::vector<std::string>{"scenario=earth_imaging", "observers=0",
                                                         "writers=sim:sim,policy:policy,ground:ground",
                                                         "policy=" + dir_.str("policies/p.yaml"),
                                                         "deterministic=true"}));
  const NodeSpec& ground = d.nodes[2];
  EXPECT_EQ(ground.start_delay_s, 2.0);
  EXPECT_EQ(
      params_of(ground),
      (std::vector<std::string>{"scenario=earth_imaging",
                                "writers=sim:sim,policy:policy,ground:ground",
                                "outages=[{station: madrid, start_s: 100, duration_s: 600.5}]"}));
  // Process nodes run their command, with no node arguments; a program with a '/' is relative
  // to the launch file, one without is searched in PATH.
  EXPECT_EQ(d.nodes[3].argv,
            (std::vector<std::string>{dir_.str("launch/tools/rogue.sh"), "--rate", "5"}));
  EXPECT_TRUE(fs::path(d.nodes[4].argv[0]).is_absolute());
  EXPECT_EQ(fs::path(d.nodes[4].argv[0]).filename(), "sh");
  for (const NodeSpec& n : d.nodes) {
    EXPECT_NE(std::find(n.environment.begin(), n.environment.end(), "CORVUS_DOMAIN_ID=17"),
              n.environment.end());
    EXPECT_NE(std::find(n.environment.begin(), n.environment.end(), "CORVUS_NODE_NAME=" + n.name),
              n.environment.end());
  }
}

TEST_F(LaunchFileTest, RelativePathsResolveAgainstTheLaunchFileNotTheWorkingDirectory) {
  write_file(dir_.path() / "launch" / "profiles" / "multi.xml", "<profiles/>");
  const std::string file = write_launch(R"(launch: rel
profile: profiles/multi.xml
external_topics: [/sim/clock, /nav/estimate]
nodes:
  policy: {node: policy, parameters: {scenario: earth_imaging, policy: ../policies/p.yaml}}
)");
  const fs::path cwd = fs::current_path();
  fs::current_path("/");
  LaunchDescription d;
  try {
    d = load_launch_description(file, options());
  } catch (...) {
    fs::current_path(cwd);
    throw;
  }
  fs::current_path(cwd);
  EXPECT_EQ(d.profile, dir_.str("launch/profiles/multi.xml"));
  const NodeSpec& p = d.nodes.at(0);
  EXPECT_NE(std::find(p.argv.begin(), p.argv.end(), "policy=" + dir_.str("policies/p.yaml")),
            p.argv.end());
  EXPECT_NE(std::find(p.argv.begin(), p.argv.end(), "--profile"), p.argv.end());
  EXPECT_NE(std::find(p.environment.begin(), p.environment.end(),
                      "CORVUS_DDS_PROFILE=" + dir_.str("launch/profiles/multi.xml")),
            p.environment.end());
  // A relative file that does not exist is named by its resolved path.
  EXPECT_EQ(refusal("launch: rel\nnodes:\n  policy: {node: policy, parameters: {scenario: "
                    "earth_imaging, policy: missing.yaml}}\n"),
            dir_.str("launch/bad.yaml") + ": nodes.policy.parameters.policy: no such file: " +
                dir_.str("launch/missing.yaml"));
}

TEST_F(LaunchFileTest, SetOverridesTheFile) {
  LaunchOptions o = options();
  o.sets = {"nodes.sim.parameters.seed=99", "domain_id=3", "nodes.policy.respawn_max_retries=1",
            "parameters.scenario=small_body", "nodes.sim.parameters.set=[mdp.observation=ekf]"};
  const LaunchDescription d = load_launch_description(write_launch(kDemo), o);
  EXPECT_EQ(d.domain_id, 3);
  const std::vector<std::string> sim = params_of(d.nodes[0]);
  EXPECT_NE(std::find(sim.begin(), sim.end(), "seed=99"), sim.end());
  EXPECT_NE(std::find(sim.begin(), sim.end(), "scenario=small_body"), sim.end());
  EXPECT_EQ(d.nodes[1].respawn_max_retries, 1);
  EXPECT_NE(d.resolved_yaml.find("seed: 99"), std::string::npos);

  const std::string file = write_launch(kDemo);
  const auto set_refusal = [&](const std::string& assignment) {
    LaunchOptions bad = options();
    bad.sets = {assignment};
    try {
      (void)load_launch_description(file, bad);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(set_refusal("nodes.sim.parameters.sed=1"),
            "--set nodes.sim.parameters.sed=1: unknown key 'nodes.sim.parameters.sed' in " + file);
  EXPECT_EQ(
      set_refusal("nodes.sim.parameters.seed=-1"),
      "--set nodes.sim.parameters.seed=-1: nodes.sim.parameters.seed: expected an integer in [0, "
      "18446744073709551615], got '-1'");
  // The sim's earth_imaging overrides do not exist in small_body: refused before anything runs.
  EXPECT_EQ(set_refusal("parameters.scenario=small_body"),
            file +
                ": nodes.sim.parameters.set: --set site=indian_ocean: unknown key 'site' in "
                "small_body.yaml");
  // small_body's navigation node must serve the observation every node flies.
  const std::string small_body = write_launch(
      "launch: sb\nparameters: {scenario: small_body, set: [mdp.observation=ekf_estimate]}\n"
      "nodes:\n  nav: {node: nav, parameters: {mode: truth}}\n",
      "sb.yaml");
  EXPECT_THROW(
      {
        try {
          (void)load_launch_description(small_body, options());
        } catch (const config::ConfigError& e) {
          EXPECT_EQ(std::string(e.what()),
                    small_body +
                        ": nodes.nav.parameters.mode: 'truth' does not serve "
                        "mdp.observation 'ekf_estimate' (it needs 'ekf', or 'auto')");
          throw;
        }
      },
      config::ConfigError);
  EXPECT_EQ(set_refusal("parameters.scenario=mars"),
            "--set parameters.scenario=mars: parameters.scenario: 'mars' is not one of: "
            "earth_imaging, small_body, low_thrust");
}

// The sim starts step 0 once its peers report running: by default every other corvus node of the
// launch (a `process` node has no heartbeat); a launch file may name fewer.
TEST_F(LaunchFileTest, TheSimWaitsForEveryOtherCorvusNodeUnlessTheFileNamesItsPeers) {
  const std::string head =
      "launch: peers\nparameters: {scenario: earth_imaging}\n"
      "external_topics: [/fsw/config, /policy/request]\nnodes:\n";
  const std::string others =
      "  nav: {node: nav}\n  shield: {node: shield}\n"
      "  rogue: {node: process, parameters: {command: [sh, -c, 'exit 0']}}\n";
  const auto sim_params = [&](const std::string& sim) {
    const LaunchDescription d =
        load_launch_description(write_launch(head + sim + others), options());
    return params_of(d.nodes.at(0));
  };
  EXPECT_EQ(sim_params("  sim: {node: sim, parameters: {seed: 1}}\n").back(), "peers=nav,shield");
  EXPECT_EQ(sim_params("  sim: {node: sim, parameters: {seed: 1, peers: shield}}\n").back(),
            "peers=shield");
  const std::vector<std::string> alone =
      params_of(load_launch_description(
                    write_launch(head + "  sim: {node: sim, parameters: {seed: 1}}\n"), options())
                    .nodes.at(0));
  EXPECT_EQ(std::count_if(alone.begin(), alone.end(),
                          [](const std::string& p) { return p.starts_with("peers="); }),
            0);
}

// A multi-host launch: each host starts its own share with its own profile (SHM and UDPv4 on the
// host's address alone; discovery by the server or announced to every host), the discovery
// server's host starts the server first; the sim still waits for the nodes of every host.
const char* const kTwoHosts = R"(launch: two
hosts:
  flight: {address: 10.1.0.1}
  simulation: {address: 10.1.0.2}
discovery: {mode: server, host: simulation, port: 12000}
external_topics: [/shield/command]
parameters: {scenario: earth_imaging}
nodes:
  nav: {node: nav, host: flight}
  executive: {node: executive, host: flight}
  sim: {node: sim, host: simulation, parameters: {seed: 1}}
)";

TEST_F(LaunchFileTest, EachHostStartsItsShareWithAProfileBoundToItsAddress) {
  LaunchOptions o = options();
  o.generated_dir = dir_.str("run");
  o.host = "flight";
  const LaunchDescription flight = load_launch_description(write_launch(kTwoHosts), o);
  EXPECT_EQ(flight.host, "flight");
  ASSERT_EQ(flight.nodes.size(), 2u);
  EXPECT_EQ(flight.nodes[0].name, "nav");
  EXPECT_EQ(flight.nodes[1].name, "executive");
  EXPECT_EQ(flight.profile, dir_.str("run/corvus_flight.xml"));
  ASSERT_EQ(flight.generated_files.size(), 1u);
  const std::string& xml = flight.generated_files[0].text;
  EXPECT_EQ(flight.generated_files[0].path, flight.profile);
  EXPECT_NE(xml.find("<interfaceWhiteList><address>10.1.0.1</address></interfaceWhiteList>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("<discoveryProtocol>CLIENT</discoveryProtocol>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<address>10.1.0.2</address><port>12000</port>"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("127.0.0.1"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("ulticast"), std::string::npos) << xml;
  for (const NodeSpec& n : flight.nodes) {
    EXPECT_NE(std::find(n.argv.begin(), n.argv.end(), flight.profile), n.argv.end()) << n.name;
  }

  o.host = "simulation";
  const LaunchDescription sim = load_launch_description(write_launch(kTwoHosts), o);
  ASSERT_EQ(sim.nodes.size(), 2u);
  EXPECT_EQ(sim.nodes[0].name, "discovery");
  EXPECT_TRUE(sim.nodes[0].serves_others);
  EXPECT_EQ(sim.nodes[0].argv.at(1), "-x");
  ASSERT_EQ(sim.generated_files.size(), 2u);
  EXPECT_EQ(sim.nodes[0].argv.at(2), sim.generated_files[1].path);
  const std::string& server = sim.generated_files[1].text;
  EXPECT_NE(server.find("<discoveryProtocol>SERVER</discoveryProtocol>"), std::string::npos);
  EXPECT_NE(server.find("<prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>"), std::string::npos);
  EXPECT_NE(server.find("<address>10.1.0.2</address><port>12000</port>"), std::string::npos);
  EXPECT_EQ(params_of(sim.nodes[1]).back(), "peers=nav,executive");  // every host's nodes

  // Peers: SIMPLE discovery announced to both hosts' addresses, no server.
  const std::string peers = std::string(kTwoHosts).replace(
      std::string(kTwoHosts).find("{mode: server, host: simulation, port: 12000}"), 45,
      "{mode: peers}");
  const LaunchDescription p = load_launch_description(write_launch(peers, "peers.yaml"), o);
  ASSERT_EQ(p.generated_files.size(), 1u);
  EXPECT_EQ(p.nodes.size(), 1u);
  EXPECT_NE(p.generated_files[0].text.find(
                "<initialPeersList><locator><udpv4><address>10.1.0.1</address></udpv4></locator>"
                "<locator><udpv4><address>10.1.0.2</address></udpv4></locator></initialPeersList>"),
            std::string::npos)
      << p.generated_files[0].text;
}

TEST_F(LaunchFileTest, AMultiHostLaunchRefusesWhatItCannotPlace) {
  LaunchOptions o = options();
  o.generated_dir = dir_.str("run");
  const std::string f = dir_.str("launch/bad.yaml") + ": ";
  EXPECT_EQ(refusal(kTwoHosts, o),
            f + "hosts: name this machine's share with --host (one of: flight, simulation)");
  o.host = "ground";
  EXPECT_EQ(refusal(kTwoHosts, o), "--host ground: " + dir_.str("launch/bad.yaml") +
                                       " has no such host (flight, simulation)");
  o.host = "flight";
  const auto with = [](std::string text, const std::string& from, const std::string& to) {
    return text.replace(text.find(from), from.size(), to);
  };
  EXPECT_EQ(refusal(with(kTwoHosts, "host: simulation, parameters", "host: lab, parameters"), o),
            f + "nodes.sim.host: 'lab' is not a host of this launch (flight, simulation)");
  EXPECT_EQ(refusal(with(kTwoHosts, "{node: nav, host: flight}", "{node: nav}"), o),
            f + "nodes.nav.host: missing required key");
  EXPECT_EQ(refusal(with(kTwoHosts, "10.1.0.1", "224.0.0.1"), o),
            f + "hosts.flight.address: expected a unicast IPv4 address, got '224.0.0.1'");
  EXPECT_EQ(refusal(with(kTwoHosts, "10.1.0.1", "10.1.0.2"), o),
            f + "hosts.simulation.address: 10.1.0.2 is also host flight's");
  EXPECT_EQ(refusal(with(kTwoHosts, "host: simulation, port", "host: moon, port"), o),
            f + "discovery.host: 'moon' is not a host of this launch (flight, simulation)");
  EXPECT_EQ(refusal(with(kTwoHosts, "mode: server", "mode: peers"), o),
            f + "discovery.host: allowed only with mode: server");
  LaunchOptions secured = o;
  secured.security_dir = dir_.str("keystore");
  EXPECT_EQ(refusal(kTwoHosts, secured),
            "--security: DDS Security cannot go through a discovery server with Fast DDS 2.9 (its "
            "secured clients abort); use discovery: {mode: peers}");
  o.summary_path = dir_.str("run.json");
  EXPECT_EQ(refusal(kTwoHosts, o), "--summary " + dir_.str("run.json") +
                                       ": the sim runs on host simulation, not flight: give "
                                       "--summary there");
  LaunchOptions single = options();
  single.host = "flight";
  EXPECT_EQ(refusal(kDemo, single),
            "--host flight: " + dir_.str("launch/bad.yaml") + " names no hosts");
}

// A `bridge` node is `corvus bridge` with its parameters as options, on the launch's domain; the
// sim does not wait for a heartbeat from it.
TEST_F(LaunchFileTest, ABridgeNodeIsTheCorvusBridgeVerbOnTheLaunchsDomain) {
  const LaunchDescription d = load_launch_description(
      write_launch("launch: live\ndomain_id: 42\nparameters: {scenario: earth_imaging}\n"
                   "external_topics: [/fsw/config, /policy/request]\nnodes:\n"
                   "  sim: {node: sim, parameters: {seed: 1}}\n  nav: {node: nav}\n"
                   "  live: {node: bridge, parameters: {port: 0, publish: [/ground/outage, "
                   "/fault/thruster]}}\n"),
      options());
  ASSERT_EQ(d.nodes.size(), 3u);
  EXPECT_EQ(params_of(d.nodes.at(0)).back(), "peers=nav");
  const NodeSpec& bridge = d.nodes.at(2);
  EXPECT_EQ(bridge.kind, "bridge");
  EXPECT_EQ(bridge.argv,
            (std::vector<std::string>{"/opt/corvus/bin/corvus", "bridge", "--port", "0",
                                      "--address", "127.0.0.1", "--publish", "/ground/outage",
                                      "--publish", "/fault/thruster"}));
  EXPECT_FALSE(bridge.checkable);
  EXPECT_NE(std::find(bridge.environment.begin(), bridge.environment.end(), "CORVUS_DOMAIN_ID=42"),
            bridge.environment.end());
  // The default port, and no --publish: a view that accepts nothing.
  const LaunchDescription plain = load_launch_description(
      write_launch("launch: view\nnodes:\n  b: {node: bridge}\n", "view.yaml"), options());
  EXPECT_EQ(plain.nodes.at(0).argv,
            (std::vector<std::string>{"/opt/corvus/bin/corvus", "bridge", "--port", "8765",
                                      "--address", "127.0.0.1"}));
}

// The scenario's topology (sim/scenarios/topology.hpp): a launch whose nodes leave an input
// unwritten is refused before anything starts, naming the node and the topic, unless the file
// declares the topic written from outside the launch. The shipped launch files are whole graphs.
TEST_F(LaunchFileTest, AnInputNoNodeWritesIsRefusedUnlessDeclaredExternal) {
  const std::string f = dir_.str("launch/g.yaml");
  const std::string whole =
      "  ground: {node: ground}\n  executive: {node: executive}\n  shield: {node: shield}\n"
      "  policy: {node: policy, parameters: {policy: ../policies/p.yaml}}\n"
      "  nav: {node: nav}\n  sim: {node: sim, parameters: {seed: 1}}\n";
  const auto error_of = [&](const std::string& text) {
    try {
      (void)load_launch_description(write_launch(text, "g.yaml"), options());
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  for (const char* scenario : {"earth_imaging", "small_body"}) {
    const std::string head =
        "launch: g\nparameters: {scenario: " + std::string(scenario) + "}\nnodes:\n";
    EXPECT_EQ(error_of(head + whole), "accepted") << scenario;
    // Without the shield nobody writes the executive's /shield/command.
    std::string no_shield = whole;
    no_shield.erase(no_shield.find("  shield:"), std::string("  shield: {node: shield}\n").size());
    EXPECT_EQ(error_of(head + no_shield),
              f + ": nodes.executive: reads /shield/command, which no node of this launch writes "
                  "(add its writer, the shield node, or list the topic in external_topics)")
        << scenario;
    EXPECT_EQ(error_of("launch: g\nparameters: {scenario: " + std::string(scenario) +
                       "}\nexternal_topics: [/shield/command]\nnodes:\n" + no_shield),
              "accepted")
        << scenario;
  }
  // small_body's policy needs the ground's schedule; earth_imaging's does not read it.
  std::string no_ground = whole;
  no_ground.erase(0, std::string("  ground: {node: ground}\n").size());
  EXPECT_EQ(
      error_of("launch: g\nparameters: {scenario: small_body}\nnodes:\n" + no_ground),
      f + ": nodes.policy: reads /ground/schedule, which no node of this launch writes (add its "
          "writer, the ground node, or list the topic in external_topics)");
  EXPECT_EQ(error_of("launch: g\nparameters: {scenario: earth_imaging}\nnodes:\n" + no_ground),
            "accepted");
  EXPECT_EQ(error_of("launch: g\nparameters: {scenario: earth_imaging}\n"
                     "external_topics: [/sim/clok]\nnodes:\n" +
                     whole),
            f + ": external_topics: unknown topic '/sim/clok'");
}

TEST_F(LaunchFileTest, EveryRefusalNamesTheFileAndTheKey) {
  const std::string f = dir_.str("launch/bad.yaml") + ": ";
  const std::string head = "launch: bad\nparameters: {scenario: earth_imaging}\nnodes:\n";
  struct Case {
    std::string nodes;
    std::string error;
  };
  const std::vector<Case> cases = {
      {"  x: {node: warp}\n",
       "nodes.x.node: unknown node kind 'warp' (expected one of: sim, nav, policy, shield, "
       "executive, ground, bridge, process)"},
      {"  b: {node: bridge, parameters: {publish: [/ground/outage, /ground/outages]}}\n",
       "nodes.b.parameters.publish: element 1: '/ground/outages' is not a corvus topic"},
      {"  b: {node: bridge, parameters: {port: 65536}}\n",
       "nodes.b.parameters.port: expected an integer in [0, 65535], got '65536'"},
      {"  b: {node: bridge, on_hang: warn}\n",
       "nodes.b.on_hang: a bridge node publishes no heartbeat to watch"},
      {"  b: {node: bridge, parameters: {scenario: small_body}}\n",
       "nodes.b.parameters.scenario: unknown parameter of a bridge node (it takes: port, address, "
       "publish)"},
      {"  sim: {node: sim}\n", "nodes.sim.parameters.seed: missing required parameter"},
      {"  sim: {node: sim, parameters: {seed: 1}}\n  sim: {node: nav}\n",
       "nodes.sim: duplicate key 'sim' (line 5; first on line 4)"},
      {"  sim: {node: sim, parameters: {seed: -5}}\n",
       "nodes.sim.parameters.seed: expected an integer in [0, 18446744073709551615], got '-5'"},
      // The whole 64-bit range of `corvus eval --seed`, and not one past it.
      {"  sim: {node: sim, parameters: {seed: 18446744073709551616}}\n",
       "nodes.sim.parameters.seed: expected an integer in [0, 18446744073709551615], got "
       "'18446744073709551616'"},
      {"  sim: {node: sim, parameters: {seed: 1e3}}\n",
       "nodes.sim.parameters.seed: expected an integer in [0, 18446744073709551615], got '1e3'"},
      // Periods that would overflow or round to nothing, and waits that never end.
      {"  sim: {node: sim, parameters: {seed: 1, mode: paced, rate: 1e-300}}\n",
       "nodes.sim.parameters.rate: expected at least 1e-09, got 1e-300"},
      {"  sim: {node: sim, parameters: {seed: 1, mode: paced, rate: 1, clock_hz: 1e-300}}\n",
       "nodes.sim.parameters.clock_hz: expected at least 0.001, got 1e-300"},
      {"  sim: {node: sim, parameters: {seed: 1, config_deadline_s: 1e-300}}\n",
       "nodes.sim.parameters.config_deadline_s: expected at least 0.001, got 1e-300"},
      {"  sim: {node: sim, parameters: {seed: 1, observers: 99999999999}}\n",
       "nodes.sim.parameters.observers: expected an integer in [0, 1000], got '99999999999'"},
      {"  e: {node: executive, parameters: {command_deadline_s: 1e-300}}\n",
       "nodes.e.parameters.command_deadline_s: expected at least 0.001, got 1e-300"},
      {"  g: {node: ground, parameters: {missed_thrust_steps: 0}}\n",
       "nodes.g.parameters.missed_thrust_steps: expected an integer in [1, 10000], got '0'"},
      {"  g: {node: ground, parameters: {missed_thrust_start_step: 9223372036854775807}}\n",
       "nodes.g.parameters.missed_thrust_start_step: expected an integer in [0, 999999999], got "
       "'9223372036854775807'"},
      {"  g: {node: ground, parameters: {outages: [{station: madrid, start_s: 1e12, duration_s: "
       "1}]}}\n",
       "nodes.g.parameters.outages[0].start_s: value 1e+12 is outside [0, 1e+09]"},
      {"  g: {node: ground, parameters: {outages: [{station: madrid, start_s: 0, duration_s: "
       "1e300}]}}\n",
       "nodes.g.parameters.outages[0].duration_s: value 1e+300 is outside [1e-09, 1e+09]"},
      {"  sim: {node: sim, parameters: {seed: many}}\n",
       "nodes.sim.parameters.seed: expected an integer in [0, 18446744073709551615], got 'many'"},
      {"  sim: {node: sim, parameters: {seed: 1, mode: warp}}\n",
       "nodes.sim.parameters.mode: 'warp' is not one of: lockstep, paced"},
      {"  sim: {node: sim, parameters: {seed: 1, rate: 2}}\n",
       "nodes.sim.parameters.rate: allowed only with mode: paced"},
      {"  sim: {node: sim, parameters: {seed: 1, mode: paced}}\n",
       "nodes.sim.parameters.rate: missing required parameter (with mode: paced)"},
      {"  sim: {node: sim, parameters: {seed: 1, config_deadline_s: 0}}\n",
       "nodes.sim.parameters.config_deadline_s: value 0 must be positive"},
      {"  sim: {node: sim, parameters: {seed: 1, set: [nonsense]}}\n",
       "nodes.sim.parameters.set: element 0: expected key.path=value, got 'nonsense'"},
      {"  sim: {node: sim, parameters: {sed: 1}}\n",
       "nodes.sim.parameters.sed: unknown parameter of a sim node (it takes: scenario, seed, mode, "
       "rate, config_deadline_s, watchdog_missed_configs, summary, set, observers, writers, "
       "peers, clock_hz)"},
      {"  sim: {node: sim, parameters: {seed: 1, set: [spacecraft.mass=1]}}\n",
       "nodes.sim.parameters.set: --set spacecraft.mass=1: unknown key 'spacecraft.mass' in "
       "earth_imaging.yaml"},
      {"  sim: {node: sim, parameters: {seed: 1, peers: 'nav,,shield'}}\n",
       "nodes.sim.parameters.peers: expected node names separated by commas, got 'nav,,shield'"},
      {"  sim: {node: sim, parameters: {seed: 1, peers: navv}}\n  nav: {node: nav}\n"
       "  rogue: {node: process, parameters: {command: [sh, -c, 'exit 0']}}\n",
       "nodes.sim.parameters.peers: 'navv' is not a corvus node of this launch (nav)"},
      {"  sim: {node: sim, parameters: {seed: 1}, respawnn: true}\n",
       "nodes.sim.respawnn: unknown key"},
      {"  sim: {node: sim, parameters: {seed: 1}, respawn: true}\n",
       "nodes.sim.respawn: a sim cannot rejoin its episode (a respawned sim restarts at step 0)"},
      {"  p: {node: policy, parameters: {policy: ../policies/p.yaml}, on_hang: hang}\n",
       "nodes.p.on_hang: 'hang' is not one of: warn, restart"},
      {"  sim: {node: sim, parameters: {seed: 1}, on_exit: stop}\n",
       "nodes.sim.on_exit: 'stop' is not one of: continue, shutdown"},
      {"  p: {node: policy, parameters: {policy: ../policies/p.yaml}, respawn_delay: 1}\n",
       "nodes.p.respawn_delay: allowed only with respawn: true"},
      {"  p: {node: policy, parameters: {policy: ../policies/p.yaml}, respawn: yes-please}\n",
       "nodes.p.respawn: expected true or false, got 'yes-please'"},
      {"  p: {node: policy, parameters: {policy: ../policies/p.yaml}, respawn: true, "
       "respawn_delay: -1}\n",
       "nodes.p.respawn_delay: value -1 is outside [0, 86400]"},
      {"  p: {node: policy}\n", "nodes.p.parameters.policy: missing required parameter"},
      {"  p: {node: policy, parameters: {policy: ../policies}}\n",
       "nodes.p.parameters.policy: is a directory, not a file: " + dir_.str("policies")},
      {"  p: {node: policy, parameters: {policy: ../policies/p.yaml, deterministic: 3}}\n",
       "nodes.p.parameters.deterministic: expected true or false, got '3'"},
      {"  g: {node: ground, parameters: {outages: [{station: madrid, start_s: 0, duration_s: "
       "0}]}}\n",
       "nodes.g.parameters.outages[0].duration_s: value 0 is outside [1e-09, 1e+09]"},
      {"  g: {node: ground, parameters: {outages: [{station: madrid, start: 0}]}}\n",
       "nodes.g.parameters.outages[0].start_s: missing required key"},
      {"  g: {node: ground, parameters: {outages: [{station: Boulder, start_s: 0, duration_s: "
       "10}]}}\n",
       "nodes.g.parameters.outages[0].station: 'Boulder' is not one of: canberra, goldstone, "
       "madrid, all"},
      {"  e: {node: executive, parameters: {command_deadline_s: soon}}\n",
       "nodes.e.parameters.command_deadline_s: expected a finite number, got 'soon'"},
      {"  r: {node: process}\n", "nodes.r.parameters.command: missing required parameter"},
      {"  r: {node: process, parameters: {command: []}}\n",
       "nodes.r.parameters.command: expected a program and its arguments"},
      {"  r: {node: process, parameters: {command: [no-such-program-corvus]}}\n  n: {node: nav}\n",
       "nodes.r.parameters.command: cannot find the program 'no-such-program-corvus' in PATH"},
      {"  r: {node: process, parameters: {command: [./nothing-here]}}\n  n: {node: nav}\n",
       "nodes.r.parameters.command: not an executable file: " + dir_.str("launch/nothing-here")},
      {"  9lives: {node: nav}\n",
       "nodes.9lives: bad node name (expected a letter, then letters, digits, '_' or '-')"},
      {"  r: {node: process, parameters: {command: [sh]}}\n  n: {node: nav, parameters: {mode: "
       "dead-reckoning}}\n",
       "nodes.n.parameters.mode: 'dead-reckoning' is not one of: auto, truth, measurement, "
       "ekf"},
      {"  r: {node: process, parameters: {command: [sh]}}\n",
       "parameters.scenario: unknown key: no node of this launch takes it"},
      {"  - {name: sim, node: sim}\n",
       "nodes: expected a mapping from node name to node (e.g. sim: {node: sim}), got a list"},
      {"  {}\n", "nodes: expected at least one node"},
  };
  for (const Case& c : cases) EXPECT_EQ(refusal(head + c.nodes), f + c.error) << c.nodes;

  const std::string nav = "nodes:\n  n: {node: nav, parameters: {scenario: earth_imaging}}\n";
  EXPECT_EQ(refusal("nodes:\n  n: {node: nav}\n"), f + "launch: missing required key");
  EXPECT_EQ(refusal("launch: 'a b'\n" + nav),
            f + "launch: expected a letter, then letters, digits, '_' or '-'");
  EXPECT_EQ(refusal("launch: x\ncolour: blue\n" + nav), f + "colour: unknown key");
  EXPECT_EQ(refusal("launch: x\ndomain_id: 300\n" + nav),
            f + "domain_id: value 300 is outside [0, 232]");
  EXPECT_EQ(refusal("launch: x\nprofile: none.xml\n" + nav),
            f + "profile: no such file: " + dir_.str("launch/none.xml"));
  EXPECT_EQ(refusal("launch: x\nshutdown: {sigint_grace_s: 1, sigkill: 2}\n" + nav),
            f + "shutdown.sigkill: unknown key");
  EXPECT_EQ(refusal("launch: x\nnodes: [\n"), f.substr(0, f.size() - 2) +
                                                  ": line 3: malformed YAML: end of sequence "
                                                  "flow not found");
  EXPECT_EQ(refusal("launch: x\n"), f + "nodes: missing required key");
  // A missing node executable is reported after every key of the file was checked.
  LaunchOptions nowhere = options();
  nowhere.node_path = {dir_.str("empty")};
  EXPECT_EQ(refusal("launch: x\n" + nav, nowhere),
            f + "nodes.n.node: cannot find the executable corvus-nav in " + dir_.str("empty") +
                " (set CORVUS_NODE_PATH)");
  EXPECT_EQ(refusal("launch: x\ncolour: blue\n" + nav, nowhere), f + "colour: unknown key");
}

TEST_F(LaunchFileTest, CommandLineOptionsAreCheckedAgainstTheGraph) {
  const std::string no_sim = write_launch(
      "launch: x\nnodes:\n  n: {node: nav, parameters: {scenario: earth_imaging}}\n", "nosim.yaml");
  const auto error_of = [&](const std::string& file, LaunchOptions o) {
    try {
      (void)load_launch_description(file, o);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  LaunchOptions o = options();
  o.summary_path = dir_.str("out.json");
  EXPECT_EQ(error_of(no_sim, o), "--summary " + dir_.str("out.json") + ": " +
                                     dir_.str("launch/nosim.yaml") +
                                     " has 0 sim nodes; expected one");
  o = options();
  o.pace = 2.0;
  EXPECT_EQ(error_of(no_sim, o), "--pace: " + dir_.str("launch/nosim.yaml") + " has no sim node");
  const std::string demo = write_launch(kDemo);
  o = options();
  o.summary_path = dir_.str("nowhere/out.json");
  EXPECT_EQ(error_of(demo, o), "--summary " + dir_.str("nowhere/out.json") +
                                   ": no such directory: " + dir_.str("nowhere"));
  o = options();
  o.environment_domain_id = "lots";
  EXPECT_EQ(error_of(no_sim, o), "CORVUS_DOMAIN_ID=lots: expected an integer in [0, 232]");
  const std::string has_record = write_launch(
      "launch: x\nnodes:\n  record: {node: process, parameters: {command: [sh]}}\n", "rec.yaml");
  o = options();
  o.record_dir = "bag";
  EXPECT_EQ(error_of(has_record, o),
            "--record: " + dir_.str("launch/rec.yaml") + " already has a node named 'record'");
}

TEST_F(LaunchFileTest, SummaryPaceAndRecordShapeTheGraph) {
  LaunchOptions o = options();
  o.summary_path = dir_.str("out/summary.json");
  fs::create_directories(dir_.path() / "out");
  o.pace = 2.5;
  o.record_dir = dir_.str("bags/run1");
  o.sigint_grace_s = 1.0;
  const LaunchDescription d = load_launch_description(write_launch(kDemo), o);
  EXPECT_EQ(d.summary_path, dir_.str("out/summary.json"));
  EXPECT_EQ(d.sigint_grace_s, 1.0);
  ASSERT_EQ(d.nodes.size(), 6u);
  EXPECT_EQ(d.nodes[0].name, "record");
  EXPECT_EQ(d.nodes[0].argv, (std::vector<std::string>{"/opt/corvus/bin/corvus", "bag", "record",
                                                       "-a", "--subscribe-now", "-s", "mcap", "-o",
                                                       dir_.str("bags/run1")}));
  // Every node that writes the graph's topics waits for the recorder's readers too.
  for (std::size_t i = 1; i < d.nodes.size(); ++i) {
    if (d.nodes[i].kind == "ground" || d.nodes[i].kind == "process") continue;
    const std::vector<std::string> params = params_of(d.nodes[i]);
    EXPECT_NE(std::find(params.begin(), params.end(), "observers=1"), params.end())
        << d.nodes[i].name;
  }
  const std::vector<std::string> sim = params_of(d.nodes[1]);
  for (const std::string& p : std::vector<std::string>{"mode=paced", "rate=2.5",
                                                       "summary=" + dir_.str("out/summary.json")}) {
    EXPECT_NE(std::find(sim.begin(), sim.end(), p), sim.end()) << p;
  }
}

TEST_F(LaunchFileTest, DomainIdComesFromTheFileElseTheEnvironment) {
  LaunchOptions o = options();
  o.environment_domain_id = "9";
  EXPECT_EQ(load_launch_description(write_launch(kDemo), o).domain_id, 17);
  const std::string no_domain =
      write_launch("launch: x\n" + std::string(kNavInputs) +
                       "nodes:\n  n: {node: nav, parameters: {scenario: earth_imaging}}\n",
                   "nd.yaml");
  EXPECT_EQ(load_launch_description(no_domain, o).domain_id, 9);
  EXPECT_EQ(load_launch_description(no_domain, options()).domain_id, 0);
}

// ---- the node side of the schema ----------------------------------------------------------------

TEST_F(LaunchFileTest, NodesParseWhatTheLauncherPasses) {
  const LaunchDescription d = load_launch_description(write_launch(kDemo), options());
  const auto args_of = [](const NodeSpec& n) {
    return std::vector<std::string>(n.argv.begin() + 1, n.argv.end());
  };
  const NodeArguments sim = parse_node_arguments("sim", args_of(d.nodes[0]));
  EXPECT_EQ(sim.name, "sim");
  EXPECT_EQ(sim.domain_id, 17);
  EXPECT_EQ(sim.parameters.text("scenario"), "earth_imaging");
  EXPECT_EQ(sim.parameters.unsigned_integer("seed"), 7u);
  EXPECT_EQ(sim.parameters.text("mode"), "lockstep");
  EXPECT_FALSE(sim.parameters.has("rate"));
  EXPECT_EQ(sim.parameters.number("config_deadline_s"), 5.0);
  EXPECT_EQ(sim.parameters.strings("set"),
            (std::vector<std::string>{"spacecraft.mass_kg=300", "site=indian_ocean"}));
  const NodeArguments policy = parse_node_arguments("policy", args_of(d.nodes[1]));
  EXPECT_EQ(policy.parameters.text("policy"), dir_.str("policies/p.yaml"));
  EXPECT_TRUE(policy.parameters.boolean("deterministic"));
  const NodeArguments ground = parse_node_arguments("ground", args_of(d.nodes[2]));
  EXPECT_EQ(ground.parameters.outages("outages"), (std::vector<Outage>{{"madrid", 100.0, 600.5}}));

  const auto error_of = [](std::string_view kind, const std::vector<std::string>& args) {
    try {
      (void)parse_node_arguments(kind, args);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::vector<std::string> base = {"--name", "sim",     "--domain-id",
                                         "4",      "--param", "scenario=earth_imaging"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  EXPECT_EQ(error_of("sim", base), "corvus-sim --param: seed: missing required parameter");
  EXPECT_EQ(error_of("sim", with({"--param", "seed=x"})),
            "corvus-sim --param: seed: expected an integer in [0, 18446744073709551615], got 'x'");
  EXPECT_EQ(error_of("sim", with({"--param", "seed=1", "--param", "rate=3"})),
            "corvus-sim --param: rate: allowed only with mode: paced");
  EXPECT_EQ(error_of("sim", with({"--param", "sed=1"})),
            "corvus-sim --param sed: unknown parameter of a sim node (it takes: scenario, seed, "
            "mode, rate, config_deadline_s, watchdog_missed_configs, summary, set, observers, "
            "writers, peers, clock_hz)");
  EXPECT_EQ(error_of("sim", with({"--param", "seed=1", "--param", "seed=2"})),
            "corvus-sim --param seed: given twice");
  EXPECT_EQ(error_of("sim", with({"--domain-id", "999"})),
            "corvus-sim: --domain-id 999: expected an integer in [0, 232]");
  EXPECT_EQ(error_of("sim", with({"--verbose"})),
            "corvus-sim: --verbose: unknown argument (expected --name, --domain-id, --profile, "
            "--param, --check)");
  EXPECT_EQ(error_of("sim", with({"--param"})), "corvus-sim: --param: missing its value");
  const NodeArguments paced = parse_node_arguments(
      "sim", with({"--param", "seed=3", "--param=mode=paced", "--param", "rate=10"}));
  EXPECT_EQ(paced.parameters.number("rate"), 10.0);
  EXPECT_EQ(paced.domain_id, 4);
  const NodeArguments bare = parse_node_arguments("nav", {"--param", "scenario=low_thrust"});
  EXPECT_EQ(bare.name, "nav");
  EXPECT_FALSE(bare.domain_id.has_value());
  EXPECT_EQ(bare.parameters.text("mode"), "auto");
}

TEST(NodeSchema, EveryKindIsInTheTable) {
  EXPECT_EQ(node_kind_names(), "sim, nav, policy, shield, executive, ground, bridge, process");
  for (const NodeKind& k : node_kinds()) {
    EXPECT_EQ(k.executable.empty(), k.name == "process" || k.name == "bridge") << k.name;
    EXPECT_EQ(k.corvus_verb.empty(), k.name != "bridge") << k.name;
    if (k.name != "process" && k.name != "bridge") {
      EXPECT_NE(k.find("scenario"), nullptr) << k.name;
    }
    for (const ParamSpec& p : k.parameters) {
      EXPECT_FALSE(p.required && !p.default_value.empty()) << k.name << "." << p.name;
      if (!p.when_key.empty()) {
        EXPECT_NE(k.find(p.when_key), nullptr) << p.name;
      }
    }
  }
  EXPECT_EQ(find_node_kind("warp"), nullptr);
}

// ---- end to end: fake node executables, summary and report
// ---------------------------------------

TEST_F(LaunchFileTest, ALaunchOfFakeNodesWritesTheSummaryAndTheReport) {
  // The fake sim writes its summary to the path of --param summary=PATH, then exits 0; the fake
  // policy crashes once, then runs until it is stopped.
  write_script(dir_.path() / "bin" / "corvus-sim",
               "for a in \"$@\"; do case \"$a\" in summary=*) out=${a#summary=};; esac; done\n"
               "sleep 0.8; printf '{\"trajectory_hash\": \"abc\"}\\n' > \"$out\"; echo finished");
  write_script(
      dir_.path() / "bin" / "corvus-policy",
      "if [ ! -f " + dir_.str("crashed") + " ]; then touch " + dir_.str("crashed") +
          "; kill -KILL $$; fi\ntrap 'echo bye; exit 0' INT\nwhile :; do sleep 0.05; done");
  const std::string file = write_launch(R"(launch: e2e
domain_id: 21
parameters: {scenario: earth_imaging}
external_topics: [/fsw/config, /nav/estimate]
shutdown: {sigint_grace_s: 1, sigterm_grace_s: 1}
nodes:
  sim: {node: sim, parameters: {seed: 1}, on_exit: shutdown}
  policy: {node: policy, parameters: {policy: ../policies/p.yaml}, respawn: true, respawn_delay: 0.2}
)");
  LaunchOptions o = options();
  o.summary_path = dir_.str("summary.json");
  const LaunchDescription d = load_launch_description(file, o);
  const FileStamp before = file_stamp(d.summary_path);
  EXPECT_FALSE(before.exists);
  SupervisorOptions so;
  so.sigint_grace_s = d.sigint_grace_s;
  so.sigterm_grace_s = d.sigterm_grace_s;
  so.domain_id = d.domain_id;
  const RunResult r = supervise(dir_, d.nodes, so);
  EXPECT_EQ(r.outcome.exit_code, 0) << r.outcome.reason << "\n" << r.err;
  EXPECT_NE(r.out.find("[sim] finished\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[policy] bye\n"), std::string::npos) << r.out;
  const auto summary = read_file_if_changed(d.summary_path, before);
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(*summary, "{\"trajectory_hash\": \"abc\"}\n");
  EXPECT_FALSE(read_file_if_changed(d.summary_path, file_stamp(d.summary_path)).has_value());

  const nlohmann::json report =
      nlohmann::json::parse(launch_report_json(d, r.outcome, "2030-01-01T00:00:00Z"));
  EXPECT_EQ(report["launch"], "e2e");
  EXPECT_EQ(report["domain_id"], 21);
  EXPECT_EQ(report["result"], "ok");
  EXPECT_EQ(report["exit_code"], 0);
  EXPECT_TRUE(report["mission_completed"]);
  EXPECT_EQ(report["nodes"]["sim"]["restarts"], 0);
  EXPECT_EQ(report["nodes"]["sim"]["on_exit"], "shutdown");
  EXPECT_EQ(report["nodes"]["policy"]["restarts"], 1);
  ASSERT_EQ(report["nodes"]["policy"]["runs"].size(), 2u);
  EXPECT_EQ(report["nodes"]["policy"]["runs"][0]["signal"], "SIGKILL");
  EXPECT_EQ(report["nodes"]["policy"]["runs"][1]["exit_code"], 0);
  EXPECT_TRUE(report["nodes"]["policy"]["runs"][1]["stopped_by_launcher"]);
  ASSERT_EQ(report["nodes"]["policy"]["downtime_s"].size(), 1u);
  const double down = report["nodes"]["policy"]["total_downtime_s"];
  EXPECT_GE(down, 0.19);
  EXPECT_LT(down, 1.5);
  EXPECT_EQ(launch_report_path(d.summary_path), dir_.str("summary.launch_report.json"));
  EXPECT_EQ(launch_report_path("/x/run"), "/x/run.launch_report.json");

  const std::vector<std::string> lines = node_summary_lines(r.outcome);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "sim: 1 run, 0 respawns, last: exit 0");
  EXPECT_EQ(
      lines[1].rfind("policy: 2 runs, 1 respawn, last: exit 0 (stopped by the launcher), down ", 0),
      0u)
      << lines[1];
}

// ---- the child process wrapper ------------------------------------------------------------------

TEST(ChildProcess, ReportsAProgramThatCannotBeExecuted) {
  TempDir dir;
  Capture out(dir, "o");
  SpawnRequest req;
  req.argv = {"/nonexistent/program"};
  req.stdout_fd = out.fd();
  req.stderr_fd = out.fd();
  try {
    (void)ChildProcess::spawn(req);
    ADD_FAILURE() << "spawned";
  } catch (const SpawnError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/program: execve: No such file or directory");
  }
  EXPECT_TRUE(no_children_left());
}

TEST(ChildProcess, DestructorKillsAndReapsARunningChild) {
  TempDir dir;
  Capture out(dir, "o");
  pid_t pid = -1;
  {
    SpawnRequest req;
    req.argv = {"/bin/sleep", "30"};
    req.stdout_fd = out.fd();
    req.stderr_fd = out.fd();
    ChildProcess child = ChildProcess::spawn(req);
    pid = child.pid();
    EXPECT_EQ(::getpgid(pid), pid);
    EXPECT_FALSE(child.try_reap().has_value());
  }
  EXPECT_TRUE(process_gone(pid));
  EXPECT_TRUE(no_children_left());
}

}  // namespace
}  // namespace corvus::launch
