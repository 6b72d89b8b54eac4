#include "nodes/launch/supervisor.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <functional>
#include <set>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/dds/tool_names.hpp"

extern char** environ;

namespace corvus::launch {
namespace {

std::string format_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The names of the SHM port files of a domain (see dds::shm_ports_of_domain).
constexpr std::chrono::milliseconds kLingerPoll{20};
constexpr std::chrono::seconds kLingerGiveUp{2};

}  // namespace

Supervisor::Supervisor(std::vector<NodeSpec> nodes, SupervisorOptions options)
    : options_(std::move(options)) {
  for (NodeSpec& spec : nodes) {
    Node n;
    n.outcome.name = spec.name;
    n.outcome.kind = spec.kind;
    n.outcome.shutdown_on_exit = spec.shutdown_on_exit;
    n.spec = std::move(spec);
    nodes_.push_back(std::move(n));
  }
}

// Children still running (after an exception) are killed and reaped by ~ChildProcess.
Supervisor::~Supervisor() = default;

std::optional<std::string> Supervisor::check_nodes(double timeout_s) {
  struct Check {
    std::size_t node;
    UniqueFd output;  // stdout and stderr: an anonymous file, so no pipe can fill up
    ChildProcess child;
    std::optional<ExitStatus> status;
  };
  std::vector<Check> checks;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const NodeSpec& spec = nodes_[i].spec;
    if (!spec.checkable) continue;
    UniqueFd output(::memfd_create("corvus-node-check", MFD_CLOEXEC));
    if (!output) throw SystemError("memfd_create", errno);
    SpawnRequest request;
    request.argv = spec.argv;
    request.argv.emplace_back("--check");
    request.environment = environment_of(spec);
    request.stdout_fd = output.get();
    request.stderr_fd = output.get();
    try {
      checks.push_back({i, std::move(output), ChildProcess::spawn(request), std::nullopt});
    } catch (const SpawnError& e) {
      return "node '" + spec.name + "': " + e.what();
    }
  }
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(timeout_s));
  for (Check& c : checks) {
    while (!(c.status = c.child.try_reap())) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0)
        return "node '" + nodes_[c.node].spec.name + "': its --check did not finish within " +
               format_seconds(timeout_s);
      pollfd p{c.child.pidfd(), POLLIN, 0};
      (void)::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    }
  }
  for (Check& c : checks) {
    if (c.status->success()) continue;
    // The node's verdict: its last line that names the executable (a library such as Fast DDS
    // may log after it from a thread of its own), else its last line.
    std::string text;
    char buffer[4096];
    ssize_t n = 0;
    off_t at = 0;
    while ((n = ::pread(c.output.get(), buffer, sizeof buffer, at)) > 0) {
      text.append(buffer, static_cast<std::size_t>(n));
      at += n;
    }
    const std::string& program = nodes_[c.node].spec.argv.front();
    const std::string executable = program.substr(program.rfind('/') + 1);
    std::string line;
    std::string last_line;
    std::size_t begin = 0;
    while (begin < text.size()) {
      std::size_t end = text.find('\n', begin);
      if (end == std::string::npos) end = text.size();
      std::string l = text.substr(begin, end - begin);
      if (!l.empty() && l.back() == '\r') l.pop_back();
      if (!l.empty()) last_line = l;
      if (l.rfind(executable, 0) == 0) line = l;
      begin = end + 1;
    }
    if (line.empty()) line = last_line;
    if (line.empty()) line = "its --check failed (" + c.status->describe() + ")";
    return "node '" + nodes_[c.node].spec.name + "': " + line;
  }
  return std::nullopt;
}

double Supervisor::seconds(Clock::time_point t) const {
  return std::chrono::duration<double>(t - t0_).count();
}

void Supervisor::write_out(int fd, std::string_view text) {
  const int which = fd == options_.stdout_fd ? 0 : 1;
  if (output_broken_[which]) return;
  if (!write_all(fd, text)) output_broken_[which] = true;  // e.g. the reader of a pipe left
}

void Supervisor::say(const std::string& line) {
  write_out(options_.stderr_fd, "[corvus launch] " + line + "\n");
}

std::vector<std::string> Supervisor::environment_of(const NodeSpec& spec) const {
  std::vector<std::string> env;
  if (options_.environment) {
    env = *options_.environment;
  } else {
    for (char** e = environ; e != nullptr && *e != nullptr; ++e) env.emplace_back(*e);
  }
  for (const std::string& entry : spec.environment) {
    const std::string key = entry.substr(0, entry.find('=') + 1);
    std::erase_if(env, [&](const std::string& e) { return e.rfind(key, 0) == 0; });
    env.push_back(entry);
  }
  return env;
}

// A respawned node's participant id is one no node of this launch has had. On the killed node's
// id it would take over that participant's shared-memory port, which Fast DDS 2.9 recreates
// while the peers may go on writing into the old segment, so the respawn may never hear them
// (the likely cause of a respawned nav that got no measurement for 255 steps). Automatic ids are
// the lowest free ones; respawns count up from kFirstRespawnParticipantId, which is also the end of
// the profile's maxInitialPeersRange: the respawn announces itself to the nodes' ids.
void Supervisor::give_fresh_participant_id(const NodeSpec& spec, std::vector<std::string>& env) {
  constexpr std::string_view key = "CORVUS_DDS_PARTICIPANT_ID=";
  for (const std::string& entry : spec.environment)
    if (entry.rfind(key, 0) == 0) return;  // the launch file chose one
  constexpr int kFirstRespawnParticipantId = 32;
  const int last =
      dds::max_participant_id(options_.domain_id >= 0 ? options_.domain_id : dds::kMaxDomainId);
  const int count = last - kFirstRespawnParticipantId + 1;
  const int id = kFirstRespawnParticipantId + fresh_participant_ids_given_++ % count;
  std::erase_if(env, [&](const std::string& e) { return e.rfind(key, 0) == 0; });
  env.push_back(std::string(key) + std::to_string(id));
}

bool Supervisor::any_active() const {
  return std::any_of(nodes_.begin(), nodes_.end(),
                     [](const Node& n) { return n.state != State::kDone; });
}

// True once a launch with services (NodeSpec::serves_others) and other nodes has only services
// left running; a launch of services alone runs until it is stopped.
bool Supervisor::served_nodes_have_ended() const {
  bool services = false;
  bool served = false;
  for (const Node& n : nodes_) {
    (n.spec.serves_others ? services : served) = true;
    if (!n.spec.serves_others && n.state != State::kDone) return false;
  }
  return services && served;
}

void Supervisor::start_due(Clock::time_point now) {
  for (std::size_t i = 0; i < nodes_.size() && !stopping_; ++i) {
    if (nodes_[i].state == State::kWaiting && nodes_[i].start_at <= now) start(i, now);
  }
}

void Supervisor::start(std::size_t index, Clock::time_point now) {
  Node& node = nodes_[index];
  RunRecord run;
  run.start_s = seconds(now);
  try {
    Pipe out = make_pipe();
    Pipe err = make_pipe();
    set_nonblocking(out.read.get());
    set_nonblocking(err.read.get());
    SpawnRequest request;
    request.argv = node.spec.argv;
    request.environment = environment_of(node.spec);
    if (!node.outcome.runs.empty()) {
      const RunRecord& last = node.outcome.runs.back();
      if (!last.status.success())
        clean_shared_memory(node.spec.name + (last.status.signal != 0 ? " was " : " ") +
                            last.status.describe());
      give_fresh_participant_id(node.spec, request.environment);
    }
    request.stdout_fd = out.write.get();
    request.stderr_fd = err.write.get();
    ChildProcess child = ChildProcess::spawn(request);
    run.pid = child.pid();
    node.child.emplace(std::move(child));
    const std::string prefix = "[" + node.spec.name + "] ";
    const int stdout_fd = options_.stdout_fd;
    const int stderr_fd = options_.stderr_fd;
    streams_.push_back(std::make_unique<Stream>(Stream{
        index, std::move(out.read),
        LinePrefixer(prefix, [this, stdout_fd](std::string_view l) { write_out(stdout_fd, l); })}));
    streams_.push_back(std::make_unique<Stream>(Stream{
        index, std::move(err.read),
        LinePrefixer(prefix, [this, stderr_fd](std::string_view l) { write_out(stderr_fd, l); })}));
  } catch (const std::exception& e) {
    run.start_error = e.what();
    run.end_s = run.start_s;
    run.status.code = 127;
    node.outcome.runs.push_back(run);
    say("cannot start " + node.spec.name + ": " + e.what());
    if (node.outcome.runs.size() == 1) {
      // A node that never ran is a broken launch, not a node failure to respawn.
      node.state = State::kDone;
      node.outcome.failed = true;
      node.outcome.failure = node.spec.name + ": cannot start: " + e.what();
      if (start_failure_.empty()) start_failure_ = node.outcome.failure;
      begin_stop("a node could not be started", now);
      return;
    }
    after_failure(index, "could not be restarted", now);
    return;
  }
  if (!node.outcome.runs.empty()) ++node.outcome.restarts;
  node.outcome.runs.push_back(run);
  node.state = State::kRunning;
  node.signal_sent = 0;
  say("started " + node.spec.name + " (pid " + std::to_string(run.pid) +
      "): " + command_line_text(node.spec.argv));
}

void Supervisor::after_failure(std::size_t index, const std::string& what, Clock::time_point now) {
  Node& node = nodes_[index];
  const int max = node.spec.respawn_max_retries;
  if (!stopping_ && node.spec.respawn && (max < 0 || node.respawns_used < max)) {
    ++node.respawns_used;
    node.state = State::kWaiting;
    node.start_at = now + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(node.spec.respawn_delay_s));
    say(node.spec.name + " " + what + "; respawning in " +
        format_seconds(node.spec.respawn_delay_s) + " (respawn " +
        std::to_string(node.respawns_used) + (max < 0 ? "" : " of " + std::to_string(max)) + ")");
    return;
  }
  node.state = State::kDone;
  node.outcome.failed = true;
  node.outcome.failure = node.spec.name + " " + what;
  if (node.spec.respawn) {
    node.outcome.failure += " (respawn budget of " + std::to_string(max) + " exhausted)";
  }
  say(node.outcome.failure);
  if (node.spec.shutdown_on_exit && !stopping_) {
    trigger_ = index;
    begin_stop(node.spec.name + " ended (on_exit: shutdown)", now);
  }
}

void Supervisor::on_exit(std::size_t index, ExitStatus status, Clock::time_point now) {
  Node& node = nodes_[index];
  drain_node_streams(index);
  RunRecord& run = node.outcome.runs.back();
  run.end_s = seconds(now);
  run.status = status;
  run.stopped_by_launcher = stopping_ && node.signal_sent != 0;
  run.strongest_signal_sent = node.signal_sent;
  node.child.reset();
  if (options_.adopt_orphans) lingering_.emplace_back(run.pid, now + kLingerGiveUp);

  if (stopping_) {
    node.state = State::kDone;
    if (status.signal != 0) killed_while_stopping_ = true;
    const bool escalated = node.signal_sent == SIGTERM || node.signal_sent == SIGKILL;
    const bool clean = !escalated && (status.success() || status.signal == SIGINT);
    if (clean) {
      say(node.spec.name + " stopped (" + status.describe() + ")");
    } else if (escalated) {
      node.outcome.failed = true;
      node.outcome.failure = node.spec.name + " did not stop on SIGINT within " +
                             format_seconds(options_.sigint_grace_s) + "; " +
                             (status.signal == node.signal_sent
                                  ? status.describe()
                                  : status.describe() + " after " + signal_name(node.signal_sent));
      say(node.outcome.failure);
    } else {
      node.outcome.failed = true;
      node.outcome.failure = node.spec.name + " " + status.describe() + " when stopped";
      say(node.outcome.failure);
    }
    return;
  }

  // A killed node's files are removed at the end of the launch, and before each respawn, so a
  // crash loop does not pile them up (start()): by the clean-up's rule a live process's file is
  // never removed, and a respawn takes another participant id and port
  // (give_fresh_participant_id), so no one reopens the dead one's.
  if (status.signal != 0 && killed_while_running_.empty())
    killed_while_running_ = node.spec.name + " was " + status.describe();
  if (status.success()) {
    node.state = State::kDone;
    say(node.spec.name + " finished (exit 0)");
    if (node.spec.shutdown_on_exit) {
      trigger_ = index;
      begin_stop(node.spec.name + " finished (on_exit: shutdown)", now);
    }
    return;
  }
  after_failure(
      index, status.signal != 0 ? "was " + status.describe() : "failed: " + status.describe(), now);
}

void Supervisor::signal_running(int signal) {
  std::vector<std::string> names;
  for (Node& n : nodes_) {
    if (n.state != State::kRunning || !n.child) continue;
    n.signal_sent = signal;
    try {
      if (n.child->signal_group(signal)) names.push_back(n.spec.name);
    } catch (const SystemError& e) {
      say(std::string("cannot signal ") + n.spec.name + ": " + e.what());
    }
  }
  if (!names.empty()) say("sending " + signal_name(signal) + " to " + join_names(names));
}

void Supervisor::begin_stop(const std::string& why, Clock::time_point now) {
  if (stopping_) return;
  stopping_ = true;
  stop_reason_ = why;
  say("stopping: " + why);
  for (Node& n : nodes_) {
    if (n.state == State::kWaiting) n.state = State::kDone;  // pending start or respawn
  }
  stage_signal_ = SIGINT;
  signal_running(SIGINT);
  stage_deadline_ = now + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(options_.sigint_grace_s));
}

void Supervisor::escalate(Clock::time_point now) {
  if (stage_signal_ == SIGINT) {
    stage_signal_ = SIGTERM;
    signal_running(SIGTERM);
    stage_deadline_ = now + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(options_.sigterm_grace_s));
  } else if (stage_signal_ == SIGTERM) {
    stage_signal_ = SIGKILL;
    signal_running(SIGKILL);
    stage_deadline_ = Clock::time_point::max();
  }
}

void Supervisor::handle_stop_fd(Clock::time_point now) {
  unsigned char buf[64];
  const ssize_t n = ::read(options_.stop_fd, buf, sizeof buf);
  if (n == 0) {
    stop_fd_open_ = false;  // the writer went away: no more stop requests can come
    return;
  }
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return;
    throw SystemError("reading the stop descriptor", errno);
  }
  for (ssize_t i = 0; i < n; ++i) {
    const int sig = buf[i];
    if (!stopping_) {
      interrupted_by_ = sig;
      begin_stop("received " + signal_name(sig), now);
    } else if (stage_signal_ != SIGKILL) {
      say("received " + signal_name(sig) + " again: escalating");
      escalate(now);
    }
  }
}

void Supervisor::read_stream(std::size_t stream_index, bool until_drained) {
  Stream& s = *streams_[stream_index];
  char buf[65536];
  while (s.fd) {
    const ssize_t n = ::read(s.fd.get(), buf, sizeof buf);
    if (n > 0) {
      s.prefixer.feed(std::string_view(buf, static_cast<std::size_t>(n)));
      if (!until_drained) return;
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    // EOF (every writer closed) or an error: the stream is over.
    s.prefixer.finish();
    s.fd.reset();
  }
}

void Supervisor::drain_node_streams(std::size_t node) {
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    if (streams_[i]->node == node) read_stream(i, true);
  }
  std::erase_if(streams_, [](const std::unique_ptr<Stream>& s) { return !s->fd; });
}

void Supervisor::close_stream(std::size_t stream_index) {
  streams_[stream_index]->prefixer.finish();
  streams_[stream_index]->fd.reset();
}

void Supervisor::reap_lingering(Clock::time_point now) {
  std::erase_if(lingering_, [&](const std::pair<pid_t, Clock::time_point>& g) {
    return !reap_group_members(g.first) || now >= g.second;
  });
}

// Removes the stale Fast DDS files `select` accepts, by the clean-up's rules. The domain's ports
// are this launch's: one that no process on this host maps or holds open is stale at once,
// without the grace an unattributed orphan gets (a process this sandbox hides could only be
// another graph on the same domain, which cannot run beside this one anyway).
std::vector<std::string> Supervisor::remove_stale(
    const std::function<bool(std::string_view)>& select, bool domain_ports) {
  dds::ShmCleanupOptions opts;
  opts.directory = options_.shm_directory;
  opts.no_other_participants = domain_ports;
  opts.select = select;
  const dds::ShmCleanupReport report = dds::clean_stale_shm_files(opts);
  for (const std::string& e : report.errors) say("shared-memory clean-up: " + e);
  shm_removed_.insert(shm_removed_.end(), report.removed.begin(), report.removed.end());
  return report.removed;
}

// Before the start: what a killed launch (or anything else) left on this domain — its ports (the
// RTPS port mapping names the domain) — and transport segments, which carry no domain, whose
// lock files nobody holds (Fast DDS's own test of a dead segment, as `fastdds shm clean` applies
// it). Later (`after`): the domain's ports and what appeared since the start.
void Supervisor::clean_shared_memory(const std::string& after) {
  if (!options_.clean_shm) return;
  const bool start = after.empty();
  const std::set<std::string> ports = dds::shm_port_file_names(options_.domain_id);
  const std::set<std::string> baseline(shm_baseline_.begin(), shm_baseline_.end());
  std::vector<std::string> removed =
      remove_stale([&](std::string_view n) { return ports.count(std::string(n)) > 0; }, true);
  const std::vector<std::string> others = remove_stale(
      [&](std::string_view n) {
        return start ? dds::is_fastdds_segment_file(n) : baseline.count(std::string(n)) == 0;
      },
      false);
  removed.insert(removed.end(), others.begin(), others.end());
  if (removed.empty()) return;
  say("removed " + std::to_string(removed.size()) + " stale Fast DDS shared-memory files " +
      (start ? std::string("before the start (left by a killed run)") : "after " + after) + ": " +
      join_names(removed));
}

void Supervisor::start_heartbeat_monitor() {
  if (!options_.monitor_heartbeats || options_.domain_id < 0) return;
  if (std::none_of(nodes_.begin(), nodes_.end(), [](const Node& n) { return n.spec.checkable; }))
    return;
  health_pipe_.emplace(make_pipe());
  set_nonblocking(health_pipe_->read.get());
  set_nonblocking(health_pipe_->write.get());
  dds::ParticipantOptions po;
  po.name = std::string(dds::tool_names::launch_monitor);
  po.domain_id = options_.domain_id;
  po.profile_path = options_.profile;
  po.security_dir = options_.security_dir;
  monitor_participant_ = std::make_unique<dds::Participant>(po);
  dds::HeartbeatMonitorOptions mo;
  const int wake_fd = health_pipe_->write.get();
  mo.on_change = [this, wake_fd](const dds::NodeHealth& h) {
    {
      const std::lock_guard lock(health_mutex_);
      health_events_.push_back(h);
    }
    const char byte = 1;
    (void)!::write(wake_fd, &byte, 1);  // full: the loop is awake already
  };
  monitor_ = std::make_unique<dds::HeartbeatMonitor>(*monitor_participant_, mo);
}

// A corvus node whose process runs but whose heartbeat stopped is hung (or stopped): reported
// live, recorded, and killed if its on_hang is restart (its exit then goes as any other's).
void Supervisor::handle_health(Clock::time_point now) {
  char drain[64];
  while (::read(health_pipe_->read.get(), drain, sizeof drain) > 0) {
  }
  std::vector<dds::NodeHealth> events;
  {
    const std::lock_guard lock(health_mutex_);
    events.swap(health_events_);
  }
  for (const dds::NodeHealth& h : events) {
    const auto it = std::find_if(nodes_.begin(), nodes_.end(),
                                 [&](const Node& n) { return n.spec.name == h.node; });
    if (it == nodes_.end() || !it->spec.checkable) continue;
    Node& node = *it;
    std::vector<HeartbeatLoss>& losses = node.outcome.heartbeat_losses;
    const bool open = !losses.empty() && losses.back().back_after_s < 0.0;
    if (h.alive) {
      if (!open) continue;
      HeartbeatLoss& loss = losses.back();
      loss.back_after_s = seconds(now) - loss.at_s;
      say(node.spec.name + ": heartbeat back after " + format_seconds(loss.back_after_s) +
          " (at step " + std::to_string(h.step) + ")");
      continue;
    }
    // Dead by its process's exit: the supervision of the process says so already.
    const bool running = node.state == State::kRunning && node.child && !stopping_;
    if (!running || open || h.reason == dds::NodeHealth::Reason::stopped) continue;
    if (node.child->try_reap()) continue;  // exited just now: the pidfd will tell
    // A loss of a previous run's writer (its lease ends after a respawn started) is not this one's.
    if (h.pid != node.child->pid()) continue;
    HeartbeatLoss loss;
    loss.at_s = seconds(now);
    loss.step = h.step;
    loss.reason = std::string(dds::reason_name(h.reason));
    loss.action = node.spec.restart_on_hang ? "restart" : "warn";
    say(node.spec.name + " (pid " + std::to_string(node.child->pid()) +
        ") is alive but its heartbeat stopped (" + loss.reason + ", last at step " +
        std::to_string(h.step) + "): hung?" +
        (node.spec.restart_on_hang ? " on_hang: restart: killing it" : " on_hang: warn"));
    losses.push_back(loss);
    if (node.spec.restart_on_hang) {
      try {
        (void)node.child->signal_group(SIGKILL);
      } catch (const SystemError& e) {
        say("cannot kill " + node.spec.name + ": " + e.what());
      }
    }
  }
}

LaunchOutcome Supervisor::run() {
  t0_ = Clock::now();
  if (options_.adopt_orphans && ::prctl(PR_SET_CHILD_SUBREAPER, 1) != 0) {
    say(std::string("cannot become a child subreaper: ") + SystemError("prctl", errno).what());
    options_.adopt_orphans = false;
  }
  // Children must stay waitable: an ignored SIGCHLD would have the kernel reap them.
  struct sigaction chld {};
  if (::sigaction(SIGCHLD, nullptr, &chld) != 0) throw SystemError("sigaction(SIGCHLD)", errno);
  if (chld.sa_handler == SIG_IGN || (chld.sa_flags & SA_NOCLDWAIT) != 0) {
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    if (::sigaction(SIGCHLD, &dfl, nullptr) != 0) throw SystemError("sigaction(SIGCHLD)", errno);
  }
  if (options_.clean_shm) {
    clean_shared_memory("");  // before the start
    shm_baseline_ = dds::list_fastdds_shm_files(options_.shm_directory);
  }
  try {
    start_heartbeat_monitor();
  } catch (const std::exception& e) {
    say(std::string("heartbeats are not watched: ") + e.what());
    monitor_.reset();
    monitor_participant_.reset();
    health_pipe_.reset();
  }
  for (Node& n : nodes_) {
    n.start_at = t0_ + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(n.spec.start_delay_s));
  }

  std::vector<pollfd> fds;
  enum class Kind { kStop, kChild, kStream, kHealth };
  std::vector<std::pair<Kind, std::size_t>> what;
  while (true) {
    const Clock::time_point now = Clock::now();
    if (!stopping_) start_due(now);
    if (!stopping_ && served_nodes_have_ended())
      begin_stop("every node its services serve has ended", now);
    if (stopping_ && now >= stage_deadline_) escalate(now);
    reap_lingering(now);
    if (!any_active()) {
      if (!stopping_) {
        stopping_ = true;  // everything ended on its own
        stop_reason_ = "every node has ended";
      }
      std::erase_if(streams_, [](const std::unique_ptr<Stream>& s) { return !s->fd; });
      if (streams_.empty() && lingering_.empty()) break;
      if (!drain_deadline_) {
        drain_deadline_ = now + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(options_.output_drain_s));
      }
      if (now >= *drain_deadline_) {
        for (std::size_t i = 0; i < streams_.size(); ++i) close_stream(i);
        streams_.clear();
        lingering_.clear();
        break;
      }
    }

    // What to wait for, and until when.
    fds.clear();
    what.clear();
    if (options_.stop_fd >= 0 && stop_fd_open_) {
      fds.push_back({options_.stop_fd, POLLIN, 0});
      what.emplace_back(Kind::kStop, 0);
    }
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (nodes_[i].state == State::kRunning && nodes_[i].child) {
        fds.push_back({nodes_[i].child->pidfd(), POLLIN, 0});
        what.emplace_back(Kind::kChild, i);
      }
    }
    if (health_pipe_) {
      fds.push_back({health_pipe_->read.get(), POLLIN, 0});
      what.emplace_back(Kind::kHealth, 0);
    }
    for (std::size_t i = 0; i < streams_.size(); ++i) {
      if (streams_[i]->fd) {
        fds.push_back({streams_[i]->fd.get(), POLLIN, 0});
        what.emplace_back(Kind::kStream, i);
      }
    }
    Clock::time_point wake = Clock::time_point::max();
    if (!stopping_) {
      for (const Node& n : nodes_) {
        if (n.state == State::kWaiting) wake = std::min(wake, n.start_at);
      }
    } else {
      wake = std::min(wake, stage_deadline_);
    }
    if (drain_deadline_) wake = std::min(wake, *drain_deadline_);
    if (!lingering_.empty()) wake = std::min(wake, now + kLingerPoll);
    int timeout_ms = -1;
    if (wake != Clock::time_point::max()) {
      const auto ms = std::chrono::ceil<std::chrono::milliseconds>(wake - now).count();
      timeout_ms = static_cast<int>(std::clamp<long long>(ms, 0, 60'000));
    }

    const int ready = ::poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw SystemError("poll", errno);
    }
    const Clock::time_point after = Clock::now();
    // Output first, so a node's last lines come before the news of its exit.
    for (std::size_t k = 0; k < fds.size(); ++k) {
      if (what[k].first == Kind::kStream && fds[k].revents != 0) read_stream(what[k].second, false);
    }
    for (std::size_t k = 0; k < fds.size(); ++k) {
      if (fds[k].revents == 0) continue;
      if (what[k].first == Kind::kHealth) {
        handle_health(after);
      } else if (what[k].first == Kind::kStop) {
        if ((fds[k].revents & POLLIN) != 0) {
          handle_stop_fd(after);
        } else {
          stop_fd_open_ = false;  // POLLHUP/POLLERR/POLLNVAL without data
        }
      } else if (what[k].first == Kind::kChild) {
        Node& node = nodes_[what[k].second];
        if (!node.child) continue;
        // The leader has exited but is not reaped yet, so its group id cannot have been reused:
        // kill what it left in its group, then reap it.
        try {
          (void)node.child->signal_group(SIGKILL);
        } catch (const SystemError& e) {
          say(std::string("cannot kill what ") + node.spec.name + " left running: " + e.what());
        }
        if (std::optional<ExitStatus> status = node.child->try_reap()) {
          on_exit(what[k].second, *status, after);
        }
      }
    }
    std::erase_if(streams_, [](const std::unique_ptr<Stream>& s) { return !s->fd; });
  }
  return finish();
}

LaunchOutcome Supervisor::finish() {
  const double end = seconds(Clock::now());
  // The monitor's participant goes before the clean-up, so its own files are not kept.
  monitor_.reset();
  monitor_participant_.reset();
  if (!killed_while_running_.empty()) {
    clean_shared_memory(killed_while_running_);
  } else if (killed_while_stopping_) {
    clean_shared_memory("the stop");
  }
  LaunchOutcome out;
  out.wall_time_s = end;
  out.interrupted_by = interrupted_by_;
  out.shm_removed = shm_removed_;
  std::string first_failure;
  for (Node& n : nodes_) {
    NodeOutcome o = n.outcome;
    // Downtime: from each failed run's end to the next start, or to the end of the launch.
    for (std::size_t i = 0; i < o.runs.size(); ++i) {
      const RunRecord& r = o.runs[i];
      const bool failed_run = !r.stopped_by_launcher && !r.status.success();
      if (!failed_run) continue;
      const double until = i + 1 < o.runs.size() ? o.runs[i + 1].start_s : end;
      o.downtime.emplace_back(r.end_s, until);
    }
    if (o.failed && first_failure.empty()) first_failure = o.failure;
    out.nodes.push_back(std::move(o));
  }
  const bool has_mission = std::any_of(nodes_.begin(), nodes_.end(),
                                       [](const Node& n) { return n.spec.shutdown_on_exit; });
  if (trigger_) {
    const NodeOutcome& t = out.nodes[*trigger_];
    out.mission_completed = !t.failed && !t.runs.empty() && t.runs.back().status.success();
  }
  if (!start_failure_.empty()) {
    out.exit_code = 1;
    out.reason = start_failure_;
  } else if (interrupted_by_ != 0) {
    out.exit_code = 128 + interrupted_by_;
    out.reason = "interrupted by " + signal_name(interrupted_by_);
  } else if (trigger_ && !out.mission_completed) {
    out.exit_code = 1;
    out.reason = "mission failed: " + out.nodes[*trigger_].failure;
  } else if (!first_failure.empty()) {
    out.exit_code = 1;
    out.reason = "node failed: " + first_failure;
  } else if (has_mission && !out.mission_completed) {
    out.exit_code = 1;
    out.reason = "the mission did not complete";
  } else {
    out.exit_code = 0;
    out.reason = trigger_ ? "mission complete: " + nodes_[*trigger_].spec.name + " exited 0"
                          : "every node finished with exit 0";
  }
  return out;
}

}  // namespace corvus::launch
