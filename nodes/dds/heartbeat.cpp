#include "nodes/dds/heartbeat.hpp"

#include <time.h>
#include <unistd.h>

#include <utility>

namespace corvus::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

std::chrono::nanoseconds check_period(std::chrono::nanoseconds period, const QosOverrides& qos) {
  const QosSpec spec = resolve_qos(QosKind::heartbeat, qos);
  if (period.count() <= 0) throw DdsError("heartbeat period must be positive");
  if (spec.deadline.count() > 0 && period * 2 > spec.deadline) {
    throw DdsError("heartbeat period " + std::to_string(period.count()) +
                   " ns exceeds half the heartbeat deadline (" + describe(spec) + ")");
  }
  return period;
}

WriterOptions writer_options(const QosOverrides& qos) {
  WriterOptions o;
  o.qos = qos;
  return o;
}

std::int64_t wall_time_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

// ---- publisher ---------------------------------------------------------------------------------

HeartbeatPublisher::HeartbeatPublisher(Participant& participant, HeartbeatOptions options)
    : period_(check_period(options.period, options.qos)),
      writer_(participant, topics::health_heartbeat, writer_options(options.qos)) {
  message_.node(participant.name());
  message_.header().source(participant.name());
  message_.header().step(-1);
  message_.period_ns(period_.count());
  message_.pid(static_cast<std::int32_t>(::getpid()));
  message_.state(msg::NODE_STARTING);
  thread_ = std::thread([this] { run(); });
}

HeartbeatPublisher::~HeartbeatPublisher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    message_.state(msg::NODE_STOPPING);
    publish_locked();
  }
  cv_.notify_all();
  thread_.join();
}

void HeartbeatPublisher::set_state(std::uint8_t state, std::string_view detail) {
  {
    std::lock_guard lock(mutex_);
    message_.state(state);
    message_.detail(std::string(detail.substr(0, 128)));
    publish_now_ = true;
  }
  cv_.notify_all();
}

void HeartbeatPublisher::set_step(std::int64_t step, std::int64_t sim_time_ns) {
  {
    std::lock_guard lock(mutex_);
    // The first step the process acts on goes out at once: a monitor learns when it joined.
    const bool first = message_.header().step() < 0 && step >= 0;
    message_.header().step(step);
    message_.header().sim_time_ns(sim_time_ns);
    if (!first) return;
    publish_now_ = true;
  }
  cv_.notify_all();
}

std::uint64_t HeartbeatPublisher::published() const {
  std::lock_guard lock(mutex_);
  return published_;
}

void HeartbeatPublisher::publish_locked() {
  message_.sequence_number(published_);
  message_.wall_time_ns(wall_time_ns());
  if (writer_.publish(message_)) ++published_;
}

void HeartbeatPublisher::run() {
  std::unique_lock lock(mutex_);
  auto next = std::chrono::steady_clock::now();
  while (!stop_) {
    publish_locked();
    publish_now_ = false;
    next += period_;
    // A late wake-up (loaded machine) does not try to catch up with a burst.
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;
    cv_.wait_until(lock, next, [this] { return stop_ || publish_now_; });
  }
}

// ---- monitor -----------------------------------------------------------------------------------

std::string_view reason_name(NodeHealth::Reason reason) {
  switch (reason) {
    case NodeHealth::Reason::heartbeat:
      return "heartbeat";
    case NodeHealth::Reason::liveliness_lost:
      return "liveliness lost";
    case NodeHealth::Reason::deadline_missed:
      return "deadline missed";
    case NodeHealth::Reason::stopped:
      return "stopped";
  }
  return "unknown";
}

HeartbeatMonitor::HandleKey HeartbeatMonitor::key_of(const fdds::InstanceHandle_t& h) {
  HandleKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = h.value[static_cast<unsigned>(i)];
  return k;
}

HeartbeatMonitor::HeartbeatMonitor(Participant& participant, HeartbeatMonitorOptions options)
    : options_(std::move(options)),
      deadline_(resolve_qos(QosKind::heartbeat, options_.qos).deadline),
      reader_(participant, topics::health_heartbeat, reader_options()) {}

bool HeartbeatMonitor::heard_recently(const std::string& node) const {
  // Within half a deadline of the last heartbeat handled (a heartbeat period at most).
  const auto n = nodes_.find(node);
  return n != nodes_.end() && deadline_.count() > 0 &&
         std::chrono::steady_clock::now() - n->second.last_heartbeat < deadline_ / 2;
}

Reader<msg::HeartbeatPubSubType>::Options HeartbeatMonitor::reader_options() {
  Reader<msg::HeartbeatPubSubType>::Options o;
  o.qos = options_.qos;
  o.on_sample = [this](const msg::Heartbeat& hb, const fdds::SampleInfo& info) {
    on_heartbeat(hb, info);
  };
  o.on_instance_state = [this](const fdds::SampleInfo& info) { on_instance_state(info); };
  o.on_deadline_missed = [this](const fdds::RequestedDeadlineMissedStatus& s) {
    on_deadline_missed(s);
  };
  o.on_liveliness_changed = [this](const fdds::LivelinessChangedStatus& s) {
    on_liveliness_changed(s);
  };
  return o;
}

void HeartbeatMonitor::notify(const NodeHealth& h) {
  if (!options_.on_change) return;
  std::lock_guard lock(callback_mutex_);
  options_.on_change(h);
}

void HeartbeatMonitor::on_heartbeat(const msg::Heartbeat& hb, const fdds::SampleInfo& info) {
  std::optional<NodeHealth> changed;
  {
    std::lock_guard lock(state_mutex_);
    const std::string name = hb.node().to_string();
    instance_to_node_[key_of(info.instance_handle)] = name;
    const HandleKey writer = key_of(info.publication_handle);
    writer_to_node_[writer] = name;
    current_writer_[name] = writer;
    auto [it, inserted] = nodes_.try_emplace(name);
    NodeHealth& h = it->second;
    const auto now = std::chrono::steady_clock::now();
    // Another process under the same name (a respawn faster than the lease), and the first step
    // a process acts on: changes too.
    const bool new_process = !inserted && h.pid != hb.pid();
    const bool first_step = (inserted || new_process || h.step < 0) && hb.header().step() >= 0;
    h.node = name;
    h.state = hb.state();
    h.step = hb.header().step();
    h.sequence_number = hb.sequence_number();
    h.pid = hb.pid();
    h.last_heartbeat = now;
    if (inserted || !h.alive || new_process || first_step) {
      h.alive = true;
      h.reason = NodeHealth::Reason::heartbeat;
      h.changed = now;
      changed = h;
    }
  }
  cv_.notify_all();
  if (changed) notify(*changed);
}

void HeartbeatMonitor::mark_dead(const std::string* name, NodeHealth::Reason reason) {
  std::optional<NodeHealth> changed;
  {
    std::lock_guard lock(state_mutex_);
    if (name == nullptr) return;
    auto it = nodes_.find(*name);
    if (it == nodes_.end() || !it->second.alive) return;
    it->second.alive = false;
    // A writer that announced it was stopping and then went away stopped cleanly.
    it->second.reason =
        it->second.state == msg::NODE_STOPPING ? NodeHealth::Reason::stopped : reason;
    it->second.changed = std::chrono::steady_clock::now();
    changed = it->second;
  }
  cv_.notify_all();
  if (changed) notify(*changed);
}

void HeartbeatMonitor::on_instance_state(const fdds::SampleInfo& info) {
  if (info.instance_state == fdds::ALIVE_INSTANCE_STATE) return;
  std::optional<std::string> name;
  {
    std::lock_guard lock(state_mutex_);
    if (auto it = instance_to_node_.find(key_of(info.instance_handle));
        it != instance_to_node_.end()) {
      name = it->second;
    }
  }
  if (name) mark_dead(&*name, NodeHealth::Reason::stopped);
}

void HeartbeatMonitor::on_deadline_missed(const fdds::RequestedDeadlineMissedStatus& s) {
  // Fast DDS's deadline timer can fire while the sample that met it is being delivered (a respawn's
  // first heartbeat). A real miss comes a deadline after the last heartbeat we handled (less our
  // callback's latency); one within half of it (a period at most) was met.
  std::optional<std::string> name;
  {
    std::lock_guard lock(state_mutex_);
    if (auto it = instance_to_node_.find(key_of(s.last_instance_handle));
        it != instance_to_node_.end()) {
      if (!heard_recently(it->second)) name = it->second;
    }
  }
  if (name) mark_dead(&*name, NodeHealth::Reason::deadline_missed);
}

void HeartbeatMonitor::on_liveliness_changed(const fdds::LivelinessChangedStatus& s) {
  // A writer that stopped asserting liveliness (not_alive grows) or vanished (alive shrinks).
  if (s.not_alive_count_change <= 0 && s.alive_count_change >= 0) return;
  // Only the writer a node speaks through now counts: the lease of a previous process under the
  // same name (a respawn already heard from) can end after its successor's first heartbeat.
  // And, as for a deadline, a loss reported while the writer's heartbeats still arrive (within
  // half a deadline of the last one) is not a hang: an expired lease then is spurious (seen once
  // under load, 8 s after a SIGSTOPped node resumed), and a writer deleted then is a clean exit
  // whose NODE_STOPPING sample is still on its way (the end of a mission: the node leaves as soon
  // as the episode is done). A killed process's writer expires a whole lease after its last
  // heartbeat.
  const bool lease_expired = s.not_alive_count_change > 0;
  std::optional<std::string> name;
  NodeHealth::Reason reason = NodeHealth::Reason::liveliness_lost;
  {
    std::lock_guard lock(state_mutex_);
    const HandleKey writer = key_of(s.last_publication_handle);
    if (auto it = writer_to_node_.find(writer); it != writer_to_node_.end()) {
      const bool heard_in_time = heard_recently(it->second);
      if (current_writer_[it->second] != writer) {
        writer_to_node_.erase(it);
      } else if (!heard_in_time) {
        name = it->second;
      } else if (!lease_expired) {
        name = it->second;
        reason = NodeHealth::Reason::stopped;
      }
    }
  }
  if (name) mark_dead(&*name, reason);
}

std::optional<NodeHealth> HeartbeatMonitor::node(std::string_view name) const {
  std::lock_guard lock(state_mutex_);
  if (auto it = nodes_.find(name); it != nodes_.end()) return it->second;
  return std::nullopt;
}

std::vector<NodeHealth> HeartbeatMonitor::nodes() const {
  std::lock_guard lock(state_mutex_);
  std::vector<NodeHealth> out;
  out.reserve(nodes_.size());
  for (const auto& [name, h] : nodes_) out.push_back(h);
  return out;
}

bool HeartbeatMonitor::wait_for(std::string_view name, bool alive,
                                std::chrono::nanoseconds timeout) const {
  std::unique_lock lock(state_mutex_);
  return cv_.wait_for(lock, timeout, [&] {
    auto it = nodes_.find(name);
    return it != nodes_.end() && it->second.alive == alive;
  });
}

}  // namespace corvus::dds
