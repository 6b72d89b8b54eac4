// Who may write a node's inputs (issue 17, item 6). Without DDS Security any participant of the
// domain can publish a well-formed /shield/command, /fsw/config or /sim/clock, and before this gate
// the nodes took it as the launch's own. The gate accepts a sample only from the participant that
// is the launch's writer of its topic:
//   - the topology (sim/scenarios/topology.hpp) names the node kind that writes each topic, and the
//     launch's `writers` parameter ("kind:name,...", set by corvus launch) the node of each kind
//     (without it, each kind's node is named after the kind);
//   - a sample's writer GUID (SampleInfo) gives its participant's GUID prefix, and participant
//     discovery the name that participant announced;
//   - the first participant of the expected name the gate sees is bound to it; another one of that
//     name is rejected while the bound one lives. A respawn takes over once the bound one is gone:
//     its process (announced in USER_DATA) no longer exists on this host, discovery removed it
//     (its lease ended), its node's heartbeat was reported not alive (liveliness lost, ~1 s;
//     nodes/dds/heartbeat.hpp) while the process it named is not back, or another process of the
//     name beats;
//   - the launch's tools that publish legitimately are accepted on their own topics only
//     (corvus outage inject and the bridge on /ground/outage, corvus fault inject on
//     /fault/thruster).
// Every rejection is one line (NodeLog::reject, naming the participant and its GUID prefix) and is
// counted by topic and source. The sim also books, from discovery, every writer a stranger offers
// on a topic of the graph and, with security on, every participant its plugins refused.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/step/node_runtime.hpp"

namespace corvus::graph {

class SourceGate {
 public:
  /// The gate of node `self` of `scenario`, with the node's `writers` parameter if it has one.
  /// Throws config::ConfigError for a malformed `writers` value.
  SourceGate(std::string_view scenario, const launch::ParameterSet& parameters, std::string self);
  SourceGate(const SourceGate&) = delete;
  SourceGate& operator=(const SourceGate&) = delete;

  /// Sets the discovery and authentication callbacks of `options` (before the participant is
  /// made; the gate must outlive the participant).
  void attach(dds::ParticipantOptions& options);
  /// The node's participant, made from `options` with this gate attached.
  dds::Participant participant(dds::ParticipantOptions options) {
    attach(options);
    return dds::Participant(std::move(options));
  }
  /// A heartbeat monitor's options that report to this gate (on_health).
  dds::HeartbeatMonitorOptions monitor_options() {
    dds::HeartbeatMonitorOptions o;
    o.on_change = [this](const dds::NodeHealth& h) { on_health(h); };
    return o;
  }
  /// A heartbeat monitor's change (nodes/dds/heartbeat.hpp): a bound node reported not alive may
  /// be taken over by a new participant of its name.
  void on_health(const dds::NodeHealth& health);

  /// nullopt if the sample's writer is the launch's writer of `topic` (user name, "/sim/clock"),
  /// else the reason, and the sample is counted against its source.
  std::optional<std::string> check(std::string_view topic,
                                   const eprosima::fastdds::dds::SampleInfo& info);

  /// The names that may write `topic` ("/shield/command" -> {"shield"}).
  std::vector<std::string> writers_of(std::string_view topic) const;

  struct Rejected {
    std::string topic;
    std::string participant;  ///< the name it announced ("" if none was discovered)
    std::string guid_prefix;
    std::uint64_t samples = 0;
  };
  /// The samples rejected so far, by topic and source, in first-rejection order.
  std::vector<Rejected> rejected() const;
  std::uint64_t rejected_samples() const;
  /// True if the participant of `guid_prefix` is or was the launch's writer of its name (a
  /// respawn's samples rejected before it took over are no stranger's).
  bool was_bound(std::string_view guid_prefix) const;

  struct StrangerWriter {
    std::string topic;  ///< user name
    std::string participant;
    std::string guid_prefix;
  };
  /// Writers discovery announced on a topic of the scenario's graph from a participant that is
  /// not the launch's writer of it, each (topic, participant) once.
  std::vector<StrangerWriter> stranger_writers() const;
  /// Remote participants the security plugins refused (distinct GUID prefixes).
  std::uint64_t unauthenticated_participants() const;

  /// One line per source with rejected samples (the node's account at its end); nothing if none.
  void log_totals(NodeLog& log) const;

 private:
  void on_participant(const dds::DiscoveredParticipant& p);
  void on_writer(const dds::DiscoveredWriter& w);
  void on_authentication(const dds::ParticipantAuthentication& a);
  bool allowed(std::string_view topic, std::string_view name) const;
  /// The process of the participant of `guid_prefix` ran on this host and no longer exists.
  bool process_gone(const std::string& guid_prefix) const;
  std::string count(std::string_view topic, const std::string& prefix, const std::string& name,
                    std::string why);

  std::string self_;
  std::string host_;  // this machine's host name
  std::map<std::string, std::vector<std::string>, std::less<>> allowed_;  // topic -> names
  mutable std::mutex mutex_;
  std::map<std::string, std::string, std::less<>> known_;  // GUID prefix -> name (ever discovered)
  std::map<std::string, std::string, std::less<>> bound_;       // name -> GUID prefix
  std::map<std::string, std::int32_t, std::less<>> bound_pid_;  // name -> pid of its heartbeat
  struct Process {
    std::int32_t pid = 0;
    std::string host;
  };
  std::map<std::string, Process, std::less<>> processes_;  // GUID prefix -> announced process
  std::set<std::string, std::less<>> lost_;                     // bound names reported not alive
  std::set<std::string, std::less<>> retired_;                  // GUID prefixes taken over
  std::vector<Rejected> rejected_;
  std::vector<StrangerWriter> stranger_writers_;
  std::set<std::string, std::less<>> unauthenticated_;
};

/// Takes every /sim/clock sample waiting on `reader`: rejects a stranger's (`sources`) and
/// malformed ones, tells the gate the step, and calls `on_clock` for each accepted sample.
/// Returns true once a clock says the episode is done. Every node that follows the sim's clock
/// calls this once per wake-up.
template <class R, class OnClock>
bool take_clocks(R& reader, typename R::Message& clock, StepGate& gate, SourceGate& sources,
                 NodeLog& log, OnClock&& on_clock) {
  bool done = false;
  eprosima::fastdds::dds::SampleInfo info;
  while (reader.take(clock, &info)) {
    if (auto why = sources.check(reader.topic().name, info)) {
      log.reject(reader.topic().name, clock.header().step(), *why);
      continue;
    }
    if (auto why = check_clock(clock)) {
      log.reject(reader.topic().name, clock.header().step(), *why);
      continue;
    }
    gate.observe_clock(clock.header().step());
    on_clock(clock);
    if (clock.episode_done()) done = true;
  }
  return done;
}

/// Takes the next sample of `reader` that its launch's writer wrote into `out`; the others are
/// rejected (one line each) and counted. False when nothing is left.
template <class R>
bool take_from_writer(R& reader, typename R::Message& out, SourceGate& sources, NodeLog& log) {
  eprosima::fastdds::dds::SampleInfo info;
  while (reader.take(out, &info)) {
    auto why = sources.check(reader.topic().name, info);
    if (!why) return true;
    log.reject(reader.topic().name, out.header().step(), *why);
  }
  return false;
}

}  // namespace corvus::graph
