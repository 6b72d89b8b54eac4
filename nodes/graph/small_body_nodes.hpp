// The small_body bodies of the node executables (seed paper 001 through the graph, DESIGN.md "One
// decision step, as data"). Each main.cpp dispatches on its `scenario` parameter; each body lives
// beside its main.cpp as small_body_node.cpp and runs the logic the in-process SmallBodyEnv runs
// (policy/env/small_body_env.hpp), in its order, on the values the messages carry.
#pragma once

#include "nodes/graph/node_runtime.hpp"
#include "nodes/launch/node_schema.hpp"

namespace corvus::graph {

int run_small_body_sim(const launch::NodeArguments& args, NodeLog& log);
int run_small_body_nav(const launch::NodeArguments& args, NodeLog& log);
int run_small_body_policy(const launch::NodeArguments& args, NodeLog& log);
int run_small_body_shield(const launch::NodeArguments& args, NodeLog& log);
int run_small_body_executive(const launch::NodeArguments& args, NodeLog& log);
int run_small_body_ground(const launch::NodeArguments& args, NodeLog& log);

/// The number of actions of the setup (12, or 13 with the navigation update).
int small_body_action_count(const policy::SmallBodySetup& setup);

}  // namespace corvus::graph
