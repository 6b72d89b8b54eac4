// The node graph of each scenario, declared once (DESIGN.md, "One decision step, as data"): its
// participants in step order and, for each, the topics it reads (and how) and writes. Everything
// else that knows the graph's shape is derived from this table: the readers every step writer
// waits for before step 0 (nodes/graph/step_readers.hpp), the launch file's check that every input
// of its nodes has a writer (nodes/launch/launch_file.cpp), and the readers the node executables
// create (graph_tools_test holds each participant's reads and writes against the readers and
// writers discovery reports from a running graph of each scenario).
//
// Plain data (topic names as users type them), no middleware: the scenario owns its topology as it
// owns its YAML defaults.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace corvus::sim {

/// How a participant reads a topic.
enum class ReadKind : std::uint8_t {
  clock,     ///< /sim/clock: which step the sim announced, the episode's seed and its end
  step,      ///< an input of decision step k, matched by header.step (exact time)
  latched,   ///< TRANSIENT_LOCAL state (a schedule, an outage): the newest is applied
  observed,  ///< the newest sample is booked when there is one; never waited for (optional)
};

struct TopicRead {
  std::string_view topic;  ///< "/sim/clock"; empty for an unused entry
  ReadKind kind = ReadKind::step;
};

/// One participant (a node kind of the launcher: nodes/launch/node_schema.hpp).
struct Participant {
  std::string_view name;
  std::array<TopicRead, 6> reads{};          ///< unused entries have an empty topic
  std::array<std::string_view, 5> writes{};  ///< unused entries are empty

  bool reads_topic(std::string_view topic) const;
  bool writes_topic(std::string_view topic) const;
};

struct Topology {
  std::string_view scenario;
  /// In step order: the ground (its schedule precedes the first step), then the sim (boundary k),
  /// nav, policy, shield and executive (whose configuration of k the sim then flies).
  std::array<Participant, 6> participants;

  /// nullptr if no participant has that name.
  const Participant* find(std::string_view participant) const;
  /// The participants that read `topic`, in step order.
  std::vector<std::string_view> readers(std::string_view topic) const;
  /// The participants that write `topic`, in step order.
  std::vector<std::string_view> writers(std::string_view topic) const;
  /// Every topic some participant writes, each once, in step order of its first writer.
  std::vector<std::string_view> written_topics() const;
};

/// The topology of `scenario` ("earth_imaging", "small_body"). Throws std::invalid_argument naming
/// the scenario if it has none.
const Topology& scenario_topology(std::string_view scenario);

/// The scenarios that declare a topology.
std::span<const std::string_view> topology_scenarios();

}  // namespace corvus::sim
