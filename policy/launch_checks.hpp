// The policy layer's checks of a launch file's node (launch::ScenarioNodeCheck): `corvus launch`
// and its tests set LaunchOptions::check_scenario_node to check_scenario_node, so the launcher
// (nodes/launch) refuses a bad small_body node before anything starts without depending on
// policy/.
#pragma once

#include <string>
#include <vector>

#include "nodes/launch/node_schema.hpp"

namespace corvus::policy {

/// For a small_body node with `set` overrides, or a nav node: loads the small_body setup with the
/// overrides (config::ConfigError naming a bad key), then requires a nav node's `mode` to serve
/// mdp.observation (launch::ScenarioParameterError). A low_thrust node with `set` overrides: loads
/// the scenario with them (config::ConfigError naming a bad key). Other scenarios: nothing.
void check_scenario_node(const std::string& kind, const launch::ParameterSet& values,
                         const std::vector<std::string>& sets, const std::string& scenario);

}  // namespace corvus::policy
