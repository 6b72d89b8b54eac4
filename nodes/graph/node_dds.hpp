// DDS set-up shared by the node executables: the participant of a node's command line and the
// reader/writer options the lockstep nodes use.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/step/node_runtime.hpp"

namespace corvus::graph {

inline constexpr std::chrono::seconds kMatchTimeout{20};

/// --name, --domain-id and --profile of the node command line (the embedded loopback profile
/// unless --profile or CORVUS_DDS_PROFILE names another).
inline dds::ParticipantOptions participant_options(const launch::NodeArguments& args) {
  dds::ParticipantOptions o;
  o.name = args.name;
  o.domain_id = args.domain_id;
  o.profile_path = args.profile;
  return o;
}

/// Reader options that wake the node loop on data.
template <class Message>
dds::ReaderOptions<Message> waking(Wakeup& wake, dds::QosOverrides qos = {}) {
  dds::ReaderOptions<Message> o;
  o.qos = qos;
  o.on_data_available = [&wake] { wake.notify(); };
  return o;
}

/// RELIABLE, KEEP_LAST 16: /sim/truth as the sim offers it and the truth pass-through reads it.
inline dds::QosOverrides reliable_truth_qos() {
  dds::QosOverrides q;
  q.reliable = true;
  q.depth = 16;
  return q;
}

/// KEEP_LAST 400 (the most Fast DDS keeps per instance) on a reader (history depth is not matched
/// against the writer's): lockstep inputs survive a burst of other samples on the topic (a rogue
/// publisher's flood while the node is descheduled on a loaded machine) until the node takes them.
inline dds::QosOverrides deep_history_qos() {
  dds::QosOverrides q;
  q.depth = dds::kMaxDepth;
  return q;
}

/// With a recorder (or another declared observer) on the graph, a node waits for every reader to
/// acknowledge its step output before it moves on: /shield/command and /fsw/config keep one sample
/// (a late joiner gets the latest), so a recorder lagging one step would otherwise lose one.
template <class W>
void settle_for_observers(W& writer, int observers, NodeLog& log) {
  if (observers <= 0) return;
  if (!writer.wait_for_acknowledgments(std::chrono::seconds(1)))
    log.error("a reader of " + std::string(writer.topic().name) +
              " did not acknowledge within 1 s");
}

/// Waits (bounded by kMatchTimeout) until `count` readers of `writer` are matched. False on
/// shutdown, or after logging one line on timeout.
template <class W>
bool wait_for_readers(W& writer, int count, NodeLog& log) {
  const auto until = std::chrono::steady_clock::now() + kMatchTimeout;
  while (!writer.wait_for_readers(count, std::chrono::milliseconds(100))) {
    if (dds::shutdown_requested()) return false;
    if (std::chrono::steady_clock::now() > until) {
      log.error("timed out waiting for " + std::to_string(count) + " reader(s) of " +
                std::string(writer.topic().name) + " (matched " +
                std::to_string(writer.matched_readers()) + ")");
      return false;
    }
  }
  return true;
}

/// The same for the writers of `reader`.
template <class R>
bool wait_for_writers(R& reader, int count, NodeLog& log) {
  const auto until = std::chrono::steady_clock::now() + kMatchTimeout;
  while (!reader.wait_for_writers(count, std::chrono::milliseconds(100))) {
    if (dds::shutdown_requested()) return false;
    if (std::chrono::steady_clock::now() > until) {
      log.error("timed out waiting for " + std::to_string(count) + " writer(s) of " +
                std::string(reader.topic().name) + " (matched " +
                std::to_string(reader.matched_writers()) + ")");
      return false;
    }
  }
  return true;
}

/// Waits until every reader of `readers` has matched a writer on its own side. Discovery is
/// asymmetric: a writer that has matched a reader sends to it, but the reader drops the samples of
/// a writer it has not matched yet, and the reliability protocol resends them only after the
/// writer's next heartbeat (50 ms, nodes/dds/qos.cpp). A node announces NODE_RUNNING only after
/// this, so that the sim, which waits for every peer to run (PeerStart), never publishes
/// step 0 into a reader still blind to its writer.
template <class... R>
bool wait_for_upstream(NodeLog& log, R&... readers) {
  return (wait_for_writers(readers, 1, log) && ...);
}

/// The sim's wait for its peers (the `peers` parameter, set by `corvus launch` to the launch's
/// other corvus nodes): their heartbeats are followed from construction, so a peer that reported
/// NODE_RUNNING before the wait is known at once, not on its next periodic heartbeat.
class PeerStart {
 public:
  /// `also` (if set) sees every change of a peer's health too (the sim's source gate).
  PeerStart(dds::Participant& participant, std::vector<std::string> peers,
            std::function<void(const dds::NodeHealth&)> also = {});
  /// The peers of the sim's `peers` parameter (none if it is absent).
  PeerStart(dds::Participant& participant, const launch::ParameterSet& sim_parameters,
            std::function<void(const dds::NodeHealth&)> also = {});
  /// Waits (bounded by `timeout`) until the heartbeat of every peer reports NODE_RUNNING. False
  /// on shutdown, or after logging one line that names the peers not running. Without peers (a
  /// sim started by hand) it can only let discovery settle for 100 ms.
  bool wait(NodeLog& log, std::chrono::nanoseconds timeout = kMatchTimeout) const;

  /// A peer that came back as another process (a respawn): the sim's step in progress when its
  /// heartbeat was lost (-1: not seen lost before the new one came) and the first step the new
  /// process acted on (its own heartbeat's).
  struct Rejoin {
    std::string node;
    std::int64_t lost_at_step = -1;
    std::int64_t rejoined_at_step = -1;
    std::int32_t pid = 0;
  };
  /// The sim's step in progress, for the rejoins it records (the monitor's thread reads it).
  void set_step(std::int64_t k) { step_.store(k, std::memory_order_relaxed); }
  std::vector<Rejoin> rejoins() const;

 private:
  void on_change(const dds::NodeHealth& h);

  std::vector<std::string> peers_;
  std::function<void(const dds::NodeHealth&)> also_;
  std::atomic<std::int64_t> step_{-1};
  mutable std::mutex mutex_;
  std::map<std::string, std::int32_t, std::less<>> pid_;
  std::map<std::string, std::int64_t, std::less<>> lost_at_;
  std::map<std::string, std::int32_t, std::less<>> rejoining_;  // a new pid, no step yet
  std::vector<Rejoin> rejoins_;
  std::optional<dds::HeartbeatMonitor>
      monitor_;  // none without peers; last: its callback goes first
};

}  // namespace corvus::graph
