// Which nodes of a launch read each topic that a node writes within a decision step. The state
// streams are VOLATILE (nodes/dds/qos.hpp): a sample written before its writer has matched a
// reader never reaches that reader. So before step 0 every step writer waits for all the readers
// listed here (plus the launch's observers, such as the recorder). A count one short lets step 0
// start while one reader is still unknown to its writer, which then loses step 0: /policy/request
// waited for one reader, the sim's, so the shield now and then never saw step 0's request and the
// executive flew it in safe mode (6 of 150 lockstep launches on a saturated machine).
// graph_tools_test checks each row against the readers that discovery reports from a running graph
// of each scenario.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

#include "nodes/graph/node_dds.hpp"

namespace corvus::graph {

/// A step topic (its user name) and the node kinds that read it.
struct StepReaders {
  std::string_view topic;
  std::array<std::string_view, 5> nodes;  // unused entries are empty
  int count() const {
    int n = 0;
    for (const std::string_view node : nodes) n += node.empty() ? 0 : 1;
    return n;
  }
};

// The readers each node creates (nodes/<kind>/main.cpp for earth_imaging, small_body_node.cpp).
inline constexpr std::array<StepReaders, 9> kEarthImagingStepReaders{{
    {"/sim/clock", {"executive", "ground", "nav", "policy", "shield"}},
    {"/sim/measurement", {"nav"}},
    {"/sim/resources", {"nav", "shield"}},
    {"/sim/science", {"executive", "nav"}},
    {"/sim/truth", {"nav"}},
    {"/nav/estimate", {"policy", "shield"}},
    {"/policy/request", {"shield", "sim"}},
    {"/shield/command", {"executive"}},
    {"/fsw/config", {"sim"}},
}};
inline constexpr std::array<StepReaders, 9> kSmallBodyStepReaders{{
    {"/sim/clock", {"executive", "ground", "nav", "policy", "shield"}},
    {"/sim/measurement", {"executive", "nav"}},
    {"/sim/resources", {"policy", "shield"}},
    {"/sim/science", {"executive", "policy", "shield"}},
    {"/sim/truth", {"nav"}},
    {"/nav/estimate", {"executive", "policy", "shield", "sim"}},
    {"/policy/request", {"shield", "sim"}},
    {"/shield/command", {"executive"}},
    {"/fsw/config", {"sim"}},
}};

/// The row of `topic` in the table of `scenario` ("earth_imaging" or "small_body").
inline const StepReaders& step_readers(std::string_view scenario, std::string_view topic) {
  if (scenario != "earth_imaging" && scenario != "small_body")
    throw std::logic_error("no step readers listed for scenario " + std::string(scenario));
  const auto& table = scenario == "small_body" ? kSmallBodyStepReaders : kEarthImagingStepReaders;
  for (const StepReaders& row : table) {
    if (row.topic == topic) return row;
  }
  throw std::logic_error("no step readers listed for " + std::string(topic) + " in " +
                         std::string(scenario));
}

/// Waits until `writer` has matched every reader of its topic in `scenario` and the `observers`.
template <class W>
bool wait_for_step_readers(W& writer, std::string_view scenario, int observers, NodeLog& log) {
  return wait_for_readers(writer, step_readers(scenario, writer.topic().name).count() + observers,
                          log);
}

}  // namespace corvus::graph
