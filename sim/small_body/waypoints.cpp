#include "sim/small_body/waypoints.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace corvus::sim::small_body {
namespace {

int wrap_index(int index, int count) {
  const int r = index % count;
  return r < 0 ? r + count : r;
}

}  // namespace

std::string_view waypoint_move_name(WaypointMove move) {
  switch (move) {
    case WaypointMove::polar_plus:
      return "polar_plus";
    case WaypointMove::polar_plus_azimuth_plus:
      return "polar_plus_azimuth_plus";
    case WaypointMove::azimuth_plus:
      return "azimuth_plus";
    case WaypointMove::polar_minus_azimuth_plus:
      return "polar_minus_azimuth_plus";
    case WaypointMove::polar_minus:
      return "polar_minus";
    case WaypointMove::polar_minus_azimuth_minus:
      return "polar_minus_azimuth_minus";
    case WaypointMove::azimuth_minus:
      return "azimuth_minus";
    case WaypointMove::polar_plus_azimuth_minus:
      return "polar_plus_azimuth_minus";
  }
  return "unknown";
}

std::array<int, 2> waypoint_move_steps(WaypointMove move) {
  // Sec. II.H a)–h): (Δψ / 30°, Δθ / 60°).
  switch (move) {
    case WaypointMove::polar_plus:
      return {+1, 0};
    case WaypointMove::polar_plus_azimuth_plus:
      return {+1, +1};
    case WaypointMove::azimuth_plus:
      return {0, +1};
    case WaypointMove::polar_minus_azimuth_plus:
      return {-1, +1};
    case WaypointMove::polar_minus:
      return {-1, 0};
    case WaypointMove::polar_minus_azimuth_minus:
      return {-1, -1};
    case WaypointMove::azimuth_minus:
      return {0, -1};
    case WaypointMove::polar_plus_azimuth_minus:
      return {+1, -1};
  }
  return {0, 0};
}

int waypoint_flat_index(const WaypointIndex& index) {
  return wrap_index(index.polar_index, waypoint_polar_count) * waypoint_azimuth_count +
         wrap_index(index.azimuth_index, waypoint_azimuth_count);
}

WaypointIndex waypoint_from_flat_index(int flat_index) {
  if (flat_index < 0 || flat_index >= waypoint_count) {
    throw std::out_of_range("waypoint_from_flat_index: " + std::to_string(flat_index) +
                            " is not in 0..35");
  }
  return WaypointIndex{flat_index / waypoint_azimuth_count, flat_index % waypoint_azimuth_count};
}

double waypoint_polar_angle_rad(const WaypointIndex& index) {
  return waypoint_first_polar_rad +
         waypoint_polar_step_rad * wrap_index(index.polar_index, waypoint_polar_count);
}

double waypoint_azimuth_rad(const WaypointIndex& index) {
  return waypoint_first_azimuth_rad +
         waypoint_azimuth_step_rad * wrap_index(index.azimuth_index, waypoint_azimuth_count);
}

Eigen::Vector3d waypoint_hill_position_m(const WaypointIndex& index, double radius_m) {
  const double psi = waypoint_polar_angle_rad(index);
  const double theta = waypoint_azimuth_rad(index);
  return radius_m * Eigen::Vector3d(std::sin(psi) * std::cos(theta),
                                    std::sin(psi) * std::sin(theta), std::cos(psi));
}

WaypointIndex apply_waypoint_move(const WaypointIndex& from, WaypointMove move) {
  const std::array<int, 2> steps = waypoint_move_steps(move);
  return WaypointIndex{wrap_index(from.polar_index + steps[0], waypoint_polar_count),
                       wrap_index(from.azimuth_index + steps[1], waypoint_azimuth_count)};
}

WaypointSelector::WaypointSelector(const WaypointIndex& initial, double start_time_s,
                                   double change_interval_s)
    : current_(waypoint_from_flat_index(waypoint_flat_index(initial))),
      previous_(current_),
      last_change_time_s_(start_time_s),
      change_interval_s_(change_interval_s) {
  if (!(change_interval_s >= 0.0)) {
    throw std::invalid_argument("WaypointSelector: the change interval must be >= 0");
  }
}

bool WaypointSelector::can_change(double now_s) const {
  return now_s - last_change_time_s_ >= change_interval_s_;
}

std::optional<WaypointIndex> WaypointSelector::request(WaypointMove move, double now_s) {
  if (!can_change(now_s)) return std::nullopt;
  previous_ = current_;
  current_ = apply_waypoint_move(current_, move);
  last_change_time_s_ = now_s;
  return current_;
}

}  // namespace corvus::sim::small_body
