// The process supervisor of `corvus launch`: runs the nodes of a launch as child processes, each
// in its own process group, and
//   - prefixes every line they write with "[name] " (stdout to stdout, stderr to stderr; each
//     line is written whole, so lines never interleave);
//   - restarts a node that fails (exit != 0 or killed) when it has `respawn`, after
//     `respawn_delay`, at most `respawn_max_retries` times; a node that exits 0 is done;
//   - stops the graph when a node with `on_exit: shutdown` exits for good, or when `stop_fd`
//     becomes readable (its bytes are signal numbers, see SignalPipe): SIGINT to every group,
//     SIGTERM after `sigint_grace_s`, SIGKILL after another `sigterm_grace_s`; a further stop
//     request skips to the next step. Every child is reaped;
//   - when a node died by a signal, removes the Fast DDS shared-memory files it left at the end of
//     the launch (only stale ones, and only files of the launch's domain or created since the
//     launch started); not at once, since a respawn reuses the dead node's port.
// Its own messages go to stderr prefixed "[corvus launch] ".
//
// Outcome: 0 only if the node whose `on_exit: shutdown` ended the run exited 0 (with no such
// node: every node finished with 0), no node failed beyond its respawn budget, and every node
// stopped on SIGINT (exit 0, or killed by that SIGINT). 128+N when stopped by signal N; 1
// otherwise. `reason` says why, in one line.
#pragma once

#include <sys/types.h>

#include <cstdint>

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/launch/child_process.hpp"
#include "nodes/launch/launch_file.hpp"
#include "nodes/launch/line_prefixer.hpp"
#include "nodes/launch/unique_fd.hpp"

namespace corvus::launch {

struct SupervisorOptions {
  double sigint_grace_s = 5.0;
  double sigterm_grace_s = 3.0;
  int stdout_fd = 1;
  int stderr_fd = 2;
  int stop_fd = -1;  ///< readable: stop (e.g. SignalPipe::fd()); -1: none
  /// Become a child subreaper, so what a node leaves behind in its process group is reaped here.
  bool adopt_orphans = true;
  bool clean_shm = true;
  std::string shm_directory = "/dev/shm";
  int domain_id = -1;  ///< its SHM port files are cleaned too; -1: none
  /// The environment the nodes' own entries are added to; nullopt: this process's.
  std::optional<std::vector<std::string>> environment;
  double output_drain_s = 1.0;  ///< after the last node exits, wait this long for its output
  /// Watch the corvus nodes' heartbeats on `domain_id` with a participant of the launcher's own
  /// (dds::HeartbeatMonitor: DEADLINE and LIVELINESS of /health/heartbeat), so that a node that
  /// is alive but hung is reported live, recorded, and restarted if its on_hang says so.
  bool monitor_heartbeats = false;
  std::string profile;  ///< the DDS profile of that participant (empty: the default)
  std::string security_dir;  ///< its DDS Security keystore (empty: none)
};

/// One run of a node (one process).
struct RunRecord {
  pid_t pid = -1;
  double start_s = 0.0;  ///< wall seconds since the launch started
  double end_s = 0.0;
  ExitStatus status;
  bool stopped_by_launcher = false;  ///< it was running when the launcher began to stop
  int strongest_signal_sent = 0;     ///< SIGINT, SIGTERM, SIGKILL, or 0
  std::string start_error;           ///< non-empty: the program could not be started
};

/// A corvus node alive (its process running) whose heartbeat stopped: hung, or stopped (SIGSTOP).
struct HeartbeatLoss {
  double at_s = 0.0;         ///< wall seconds since the launch started
  std::int64_t step = -1;    ///< the step of its last heartbeat
  std::string reason;        ///< deadline_missed or liveliness_lost
  double back_after_s = -1;  ///< until its next heartbeat; -1: never came back
  std::string action;        ///< warn, or restart (the node was killed; its respawn follows)
};

struct NodeOutcome {
  std::string name;
  std::string kind;
  bool shutdown_on_exit = false;
  std::vector<RunRecord> runs;
  int restarts = 0;
  bool failed = false;
  std::string failure;  ///< one line, when failed
  /// Wall-second intervals [from, to) in which the node was down after failing.
  std::vector<std::pair<double, double>> downtime;
  std::vector<HeartbeatLoss> heartbeat_losses;
};

struct LaunchOutcome {
  int exit_code = 0;
  std::string reason;
  bool mission_completed = false;  ///< a node with on_exit: shutdown exited 0
  int interrupted_by = 0;          ///< the stop signal received, 0 if none
  double wall_time_s = 0.0;
  std::vector<NodeOutcome> nodes;
  std::vector<std::string> shm_removed;
};

class Supervisor {
 public:
  Supervisor(std::vector<NodeSpec> nodes, SupervisorOptions options);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Before anything starts: runs every corvus node's command with --check (its parameters,
  /// scenario, policy file and DDS profile, no DDS), all at once, each for at most `timeout_s`.
  /// Returns the first failure as one line ("node 'policy': <its last line of output>"), or
  /// nullopt when every node passed.
  std::optional<std::string> check_nodes(double timeout_s = 60.0);

  /// Runs the launch to its end. Throws SystemError only if the supervisor itself cannot go on
  /// (children are then killed and reaped by the destructor).
  LaunchOutcome run();

 private:
  using Clock = std::chrono::steady_clock;
  enum class State { kWaiting, kRunning, kDone };

  struct Stream {
    std::size_t node;
    UniqueFd fd;
    LinePrefixer prefixer;
  };
  struct Node {
    NodeSpec spec;
    State state = State::kWaiting;
    Clock::time_point start_at;
    std::optional<ChildProcess> child;
    int signal_sent = 0;
    int respawns_used = 0;
    NodeOutcome outcome;
  };

  double seconds(Clock::time_point t) const;
  void say(const std::string& line);
  void write_out(int fd, std::string_view text);
  void start_due(Clock::time_point now);
  void start(std::size_t index, Clock::time_point now);
  void give_fresh_participant_id(const NodeSpec& spec, std::vector<std::string>& env);
  void on_exit(std::size_t index, ExitStatus status, Clock::time_point now);
  void after_failure(std::size_t index, const std::string& what, Clock::time_point now);
  void begin_stop(const std::string& why, Clock::time_point now);
  void escalate(Clock::time_point now);
  void signal_running(int signal);
  void read_stream(std::size_t stream_index, bool until_drained);
  void drain_node_streams(std::size_t node);
  void close_stream(std::size_t stream_index);
  void handle_stop_fd(Clock::time_point now);
  void reap_lingering(Clock::time_point now);
  /// `after` empty: the clean-up before the start.
  void clean_shared_memory(const std::string& after);
  std::vector<std::string> remove_stale(const std::function<bool(std::string_view)>& select,
                                        bool domain_ports);
  void start_heartbeat_monitor();
  void handle_health(Clock::time_point now);
  bool any_active() const;
  bool served_nodes_have_ended() const;
  std::vector<std::string> environment_of(const NodeSpec& spec) const;
  LaunchOutcome finish();

  std::vector<Node> nodes_;
  SupervisorOptions options_;
  std::vector<std::unique_ptr<Stream>> streams_;
  std::vector<std::pair<pid_t, Clock::time_point>> lingering_;  // group, give-up time
  std::vector<std::string> shm_baseline_;
  bool output_broken_[2] = {false, false};

  Clock::time_point t0_;
  bool stopping_ = false;
  int stage_signal_ = 0;  // the last escalation signal sent
  Clock::time_point stage_deadline_;
  std::optional<Clock::time_point> drain_deadline_;
  bool stop_fd_open_ = true;
  bool killed_while_stopping_ = false;
  std::string killed_while_running_;     ///< the first node killed during the run, for the clean-up
  int fresh_participant_ids_given_ = 0;  ///< respawns given a participant id of their own
  int interrupted_by_ = 0;
  std::string start_failure_;
  std::optional<std::size_t> trigger_;  // the on_exit: shutdown node that ended the run
  std::string stop_reason_;
  std::vector<std::string> shm_removed_;
  // The heartbeat monitor (options_.monitor_heartbeats): its callbacks queue the changes and
  // wake the poll loop through the pipe.
  std::mutex health_mutex_;
  std::vector<dds::NodeHealth> health_events_;
  std::optional<Pipe> health_pipe_;
  std::unique_ptr<dds::Participant> monitor_participant_;
  std::unique_ptr<dds::HeartbeatMonitor> monitor_;
};

}  // namespace corvus::launch
