// /health/heartbeat: every node publishes a heartbeat periodically; a monitor decides which nodes
// are alive from the heartbeat topic's DEADLINE and LIVELINESS QoS (DESIGN.md, "QoS"), never from
// matched status (a killed participant stays matched until its discovery lease ends).
//
// A node is reported dead, with the first reason that applies, when
//   - liveliness_lost: its writer's AUTOMATIC liveliness lease expired (the process died or its
//     participant stopped; ~1 s with the table's lease);
//   - deadline_missed: no heartbeat of that node within the deadline (the process is alive but
//     its heartbeat thread, or the process, is stuck);
//   - stopped: its writer went away cleanly (the instance has no writers left).
// It is reported alive again on its next heartbeat.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"

namespace corvus::dds {

inline constexpr std::chrono::nanoseconds kDefaultHeartbeatPeriod = std::chrono::milliseconds(250);

struct HeartbeatOptions {
  /// Publication period; at most half the deadline (qos.deadline, or the table's 1 s).
  std::chrono::nanoseconds period = kDefaultHeartbeatPeriod;
  QosOverrides qos;
};

/// Publishes the participant's heartbeat (node = participant name) from its own thread.
class HeartbeatPublisher {
 public:
  /// Throws DdsError for a period that is not positive or exceeds half the deadline.
  explicit HeartbeatPublisher(Participant& participant, HeartbeatOptions options = {});
  /// Publishes a last heartbeat in state NODE_STOPPING, stops the thread, deletes the writer.
  ~HeartbeatPublisher();
  HeartbeatPublisher(const HeartbeatPublisher&) = delete;
  HeartbeatPublisher& operator=(const HeartbeatPublisher&) = delete;

  /// msg::NODE_* state and a detail text (truncated to the message bound); published at once.
  void set_state(std::uint8_t state, std::string_view detail = {});
  /// The last step the node acted on, carried in the header of the next heartbeats.
  void set_step(std::int64_t step, std::int64_t sim_time_ns);

  std::uint64_t published() const;
  std::chrono::nanoseconds period() const { return period_; }

 private:
  void run();
  void publish_locked();  // mutex_ held

  std::chrono::nanoseconds period_;
  Writer<msg::HeartbeatPubSubType> writer_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool publish_now_ = false;
  msg::Heartbeat message_;
  std::uint64_t published_ = 0;
  std::thread thread_;
};

struct NodeHealth {
  enum class Reason : std::uint8_t { heartbeat, liveliness_lost, deadline_missed, stopped };
  std::string node;
  bool alive = false;
  Reason reason = Reason::heartbeat;  ///< why `alive` has its current value
  std::uint8_t state = 0;             ///< msg::NODE_* of the last heartbeat
  std::int64_t step = -1;             ///< header.step of the last heartbeat
  std::uint64_t sequence_number = 0;
  std::int32_t pid = 0;
  std::chrono::steady_clock::time_point last_heartbeat{};  ///< local receive time
  std::chrono::steady_clock::time_point changed{};         ///< when `alive` last changed
};

std::string_view reason_name(NodeHealth::Reason reason);

struct HeartbeatMonitorOptions {
  QosOverrides qos;  ///< must match the publishers' (deadline, lease)
  /// Called on every alive <-> dead transition, on a node's first heartbeat, on the first
  /// heartbeat of another process under a known name (a respawn) and on a process's first
  /// heartbeat that names a step (the publisher sends that one at once), on a Fast DDS thread.
  /// It may call the monitor's const methods.
  std::function<void(const NodeHealth&)> on_change;
};

class HeartbeatMonitor {
 public:
  explicit HeartbeatMonitor(Participant& participant, HeartbeatMonitorOptions options = {});
  HeartbeatMonitor(const HeartbeatMonitor&) = delete;
  HeartbeatMonitor& operator=(const HeartbeatMonitor&) = delete;

  std::optional<NodeHealth> node(std::string_view name) const;
  std::vector<NodeHealth> nodes() const;
  /// True once `name` is known and its alive flag equals `alive`, false after `timeout`.
  bool wait_for(std::string_view name, bool alive, std::chrono::nanoseconds timeout) const;

 private:
  using HandleKey = std::array<std::uint8_t, 16>;
  static HandleKey key_of(const eprosima::fastdds::dds::InstanceHandle_t& h);
  Reader<msg::HeartbeatPubSubType>::Options reader_options();

  void on_heartbeat(const msg::Heartbeat& hb, const eprosima::fastdds::dds::SampleInfo& info);
  void on_instance_state(const eprosima::fastdds::dds::SampleInfo& info);
  void on_deadline_missed(const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s);
  void on_liveliness_changed(const eprosima::fastdds::dds::LivelinessChangedStatus& s);
  // Marks a node dead (if known and alive) and notifies; state_mutex_ not held.
  void mark_dead(const std::string* name, NodeHealth::Reason reason);
  void notify(const NodeHealth& h);
  // A heartbeat of `node` handled within half a deadline; state_mutex_ held.
  bool heard_recently(const std::string& node) const;

  HeartbeatMonitorOptions options_;
  std::chrono::nanoseconds deadline_;  // of the heartbeat QoS in use
  mutable std::mutex state_mutex_;
  mutable std::condition_variable cv_;
  std::map<std::string, NodeHealth, std::less<>> nodes_;
  std::map<HandleKey, std::string> instance_to_node_;
  std::map<HandleKey, std::string> writer_to_node_;
  std::map<std::string, HandleKey, std::less<>> current_writer_;  // the writer last heard from
  std::mutex callback_mutex_;  // serialises on_change calls
  // Last member: created after the state above, destroyed first (no callback into freed state).
  Reader<msg::HeartbeatPubSubType> reader_;
};

}  // namespace corvus::dds
