// Which nodes of a launch read each topic that a node writes within a decision step, from the
// scenario's topology (sim/scenarios/topology.hpp). The state streams are VOLATILE
// (nodes/dds/qos.hpp): a sample written before its writer has matched a reader never reaches that
// reader. So before step 0 every step writer waits for all the readers of its topic (plus the
// launch's observers, such as the recorder). A count one short lets step 0 start while one reader
// is still unknown to its writer, which then loses step 0: /policy/request waited for one reader,
// the sim's, so the shield now and then never saw step 0's request and the executive flew it in
// safe mode (6 of 150 lockstep launches on a saturated machine, when the counts were written by
// hand). graph_tools_test checks the topology against the readers that discovery reports from a
// running graph of each scenario.
#pragma once

#include <string>
#include <string_view>

#include "nodes/graph/node_dds.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::graph {

/// How many participants of `scenario` read `topic` (sim::scenario_topology; throws
/// std::invalid_argument for a scenario without one).
inline int step_reader_count(std::string_view scenario, std::string_view topic) {
  return static_cast<int>(sim::scenario_topology(scenario).readers(topic).size());
}

/// Waits until `writer` has matched every reader of its topic in `scenario` and the `observers`.
template <class W>
bool wait_for_step_readers(W& writer, std::string_view scenario, int observers, NodeLog& log) {
  return wait_for_readers(writer, step_reader_count(scenario, writer.topic().name) + observers,
                          log);
}

}  // namespace corvus::graph
