#include "nodes/shield/small_body_shield_inputs.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace corvus::shield {

SmallBodyShieldState small_body_shield_state(
    double charge_fraction, double buffer_fraction, double delta_v_used_m_s,
    double delta_v_budget_m_s, const Eigen::Vector3d& flight_position_hill_m, double radius_m,
    const sim::small_body::WaypointIndex& waypoint, double last_waypoint_change_s,
    double waypoint_change_interval_s, double now_s, double position_sigma_m) {
  SmallBodyShieldState s;
  s.charge_fraction = charge_fraction;
  s.buffer_fraction = buffer_fraction;
  s.delta_v_fraction = delta_v_used_m_s / delta_v_budget_m_s;
  s.range_radii = flight_position_hill_m.norm() / radius_m;
  s.waypoint_polar_deg =
      sim::small_body::waypoint_polar_angle_rad(waypoint) / sim::small_body::kDegToRad;
  s.waypoint_change_allowed = sim::small_body::WaypointSelector(waypoint, last_waypoint_change_s,
                                                                waypoint_change_interval_s)
                                  .can_change(now_s);
  s.position_sigma_m = position_sigma_m;
  return s;
}

double small_body_position_sigma_m(const Eigen::Matrix<double, 6, 1>& covariance_diagonal) {
  return std::sqrt(covariance_diagonal.head<3>().sum());
}

void check_small_body_spec(const Shield& shield, std::span<const std::string> names) {
  if (shield.action_count() < static_cast<int>(names.size()))
    throw std::invalid_argument("small_body: the safety spec declares " +
                                std::to_string(shield.action_count()) + " actions, expected " +
                                std::to_string(names.size()));
  for (std::size_t a = 0; a < names.size(); ++a)
    if (shield.action_name(static_cast<int>(a)) != names[a])
      throw std::invalid_argument("small_body: the safety spec's action " + std::to_string(a) +
                                  " is '" + shield.action_name(static_cast<int>(a)) +
                                  "', expected '" + names[a] + "'");
  if (shield.action_count() > 13)
    throw std::invalid_argument("small_body: the safety spec declares more than 13 actions");
}

SmallBodyShieldDecision filter_small_body_request(const Shield& shield, int action,
                                                  int action_count,
                                                  std::span<const double> preference,
                                                  const Telemetry& telemetry,
                                                  std::span<double> ranking) {
  const int spec_actions = shield.action_count();
  if (action_count > spec_actions || static_cast<int>(ranking.size()) < spec_actions)
    throw std::invalid_argument("small_body shield: the action space exceeds the spec's");
  std::span<const double> order;
  if (!preference.empty()) {
    for (int a = 0; a < spec_actions; ++a)
      ranking[static_cast<std::size_t>(a)] = a < action_count
                                                 ? preference[static_cast<std::size_t>(a)]
                                                 : std::numeric_limits<double>::quiet_NaN();
    order = ranking.first(static_cast<std::size_t>(spec_actions));
  }
  const Shield::Decision d = shield.filter(action, order, telemetry);
  SmallBodyShieldDecision out;
  out.action = d.action < action_count ? d.action : 0;
  out.overridden = out.action != action;
  out.state = d.state;
  return out;
}

}  // namespace corvus::shield
