// The small_body bodies of the sim and ground executables (seed paper 001 through the graph); the
// other participants are step components (nodes/<participant>/*_components.hpp).
#pragma once

#include "nodes/graph/node_runtime.hpp"
#include "nodes/launch/node_schema.hpp"

namespace corvus::graph {

int run_small_body_sim(const launch::NodeArguments& args, NodeLog& log);
int run_small_body_ground(const launch::NodeArguments& args, NodeLog& log);

/// The number of actions of the setup (12, or 13 with the navigation update).
int small_body_action_count(const policy::SmallBodySetup& setup);

}  // namespace corvus::graph
