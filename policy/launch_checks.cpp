#include "policy/launch_checks.hpp"

#include <string_view>

#include "nodes/launch/launch_file.hpp"
#include "policy/env/small_body_setup.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::policy {
namespace {

// A small_body node's parameters that must agree with the setup every node flies: the
// navigation mode serves the observation (policy/env/small_body_setup.hpp).
void check_small_body_node(const std::string& kind, const launch::ParameterSet& values,
                           const SmallBodySetup& setup) {
  if (kind != "nav" || !values.has("mode") || values.text("mode") == "auto") return;
  const std::string_view needed = small_body_navigation_mode(setup.mdp.observation);
  if (values.text("mode") != needed)
    throw launch::ScenarioParameterError(
        "mode: '" + values.text("mode") + "' does not serve mdp.observation '" +
        std::string(small_body_observation_variant_name(setup.mdp.observation)) + "' (it needs '" +
        std::string(needed) + "', or 'auto')");
}

}  // namespace

void check_scenario_node(const std::string& kind, const launch::ParameterSet& values,
                         const std::vector<std::string>& sets, const std::string& scenario) {
  if (scenario == "low_thrust") {
    // A bad override (N = 0, a negative transfer time, a non-finite thrust) is refused here, with
    // the key, instead of by every node ~1 s after the graph started.
    if (!sets.empty()) (void)sim::load_low_thrust_scenario("", sets);
    return;
  }
  if (scenario != "small_body" || (sets.empty() && kind != "nav")) return;
  const SmallBodySetup setup = load_small_body_setup("", sets);
  check_small_body_node(kind, values, setup);
}

}  // namespace corvus::policy
