#include "sim/small_body/waypoint_control.hpp"

#include <stdexcept>

namespace corvus::sim::small_body {

Eigen::Vector3d dead_zone(const Eigen::Vector3d& error, double band) {
  const double norm = error.norm();
  return norm <= band ? Eigen::Vector3d::Zero() : Eigen::Vector3d(error * (1.0 - band / norm));
}

WaypointController::WaypointController(const HillDynamics& dynamics,
                                       const WaypointControlParameters& parameters)
    : dynamics_(dynamics), parameters_(parameters) {
  if (!(parameters.position_dead_band_m >= 0.0) || !(parameters.velocity_dead_band_m_s >= 0.0) ||
      !(parameters.delta_v_budget_m_s >= 0.0)) {
    throw std::invalid_argument(
        "WaypointController: dead bands and the delta-V budget must be >= 0");
  }
}

void WaypointController::set_reference(const Eigen::Vector3d& hill_position_m,
                                       const Eigen::Vector3d& hill_velocity_m_s) {
  reference_.head<3>() = hill_position_m;
  reference_.tail<3>() = hill_velocity_m_s;
}

Eigen::Vector3d WaypointController::command(const AsteroidOrbitState& frame,
                                            const HillState& x) const {
  Eigen::Vector3d dx1 = x.head<3>() - reference_.head<3>();  // Δx1
  Eigen::Vector3d dx2 = x.tail<3>() - reference_.tail<3>();  // Δx2
  // Dead band around the state errors (Sec. II.D): no correction of errors within the noise.
  dx1 = dead_zone(dx1, parameters_.position_dead_band_m);
  dx2 = dead_zone(dx2, parameters_.velocity_dead_band_m_s);
  // Eq. 7.
  return -(dynamics_.natural_acceleration(frame, x) -
           dynamics_.natural_acceleration(frame, reference_)) -
         parameters_.position_gain_s2 * dx1 - parameters_.velocity_gain_s * dx2;
}

Eigen::Vector3d WaypointController::command_from(const HillState& x,
                                                 const Eigen::Vector3d& natural_x,
                                                 const Eigen::Vector3d& natural_reference) const {
  Eigen::Vector3d dx1 = x.head<3>() - reference_.head<3>();
  Eigen::Vector3d dx2 = x.tail<3>() - reference_.tail<3>();
  dx1 = dead_zone(dx1, parameters_.position_dead_band_m);
  dx2 = dead_zone(dx2, parameters_.velocity_dead_band_m_s);
  return -(natural_x - natural_reference) - parameters_.position_gain_s2 * dx1 -
         parameters_.velocity_gain_s * dx2;
}

void WaypointController::record(const Eigen::Vector3d& control_m_s2, double dt_s) {
  delta_v_used_m_s_ += control_m_s2.norm() * dt_s;
}

}  // namespace corvus::sim::small_body
