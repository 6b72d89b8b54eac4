#include "nodes/executive/small_body_executive.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace corvus::executive {

using sim::small_body::SmallBodyAction;

SmallBodyExecutive::SmallBodyExecutive(const sim::SmallBodyScenario& scenario,
                                       SmallBodyFlightState flight_state, bool navigation_action)
    : scenario_(scenario),
      flight_state_(flight_state),
      action_count_(navigation_action
                        ? sim::small_body::small_body_action_count
                        : sim::small_body::small_body_action_count_without_navigation),
      selector_({}, 0.0, scenario.waypoint_change_interval_s) {}

void SmallBodyExecutive::reset(const sim::small_body::WaypointIndex& waypoint, double t0_s) {
  selector_ =
      sim::small_body::WaypointSelector(waypoint, t0_s, scenario_.waypoint_change_interval_s);
}

sim::SmallBodyConfiguration SmallBodyExecutive::finish(
    sim::SmallBodyConfiguration config, double now_s,
    const sim::small_body::HillState& flight_state) const {
  config.control_on_estimate = flight_state_ != SmallBodyFlightState::truth;
  config.control_dead_band = flight_state_ == SmallBodyFlightState::measurement;
  if (config.control_on_estimate) config.navigation_estimate = flight_state;
  // The last step ends at the horizon (every mode lasts a whole number of control steps, and the
  // horizon 604,800 s is one too, so the cut step is one as well).
  const double left_s = scenario_.horizon_s - now_s;
  if (left_s > 0.0) config.duration_s = std::min(config.duration_s, left_s);
  return config;
}

SmallBodyExecutiveStep SmallBodyExecutive::step(int action, double now_s,
                                                const sim::small_body::HillState& flight_state) {
  if (action < 0 || action >= action_count_)
    throw std::out_of_range("small_body executive: action " + std::to_string(action) +
                            " is not in 0.." + std::to_string(action_count_ - 1));
  SmallBodyExecutiveStep s;
  s.action = action;
  const auto mode = static_cast<SmallBodyAction>(action);
  s.waypoint_move = action >= static_cast<int>(SmallBodyAction::waypoint_a) &&
                    action <= static_cast<int>(SmallBodyAction::waypoint_h);
  const sim::small_body::WaypointIndex before = selector_.current();
  // Table 4 as flown and the Sec. II.H durations; a move goes through the 8000-s rule.
  s.config =
      finish(sim::small_body_configuration(scenario_, mode, selector_, now_s), now_s, flight_state);
  s.waypoint_changed = s.waypoint_move && !(selector_.current() == before);
  return s;
}

sim::SmallBodyConfiguration SmallBodyExecutive::safe_configuration(
    double now_s, const sim::small_body::HillState& flight_state) const {
  sim::small_body::WaypointSelector held = selector_;  // charge never moves the waypoint
  return finish(sim::small_body_configuration(scenario_, SmallBodyAction::charge, held, now_s),
                now_s, flight_state);
}

}  // namespace corvus::executive
