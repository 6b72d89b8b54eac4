// Reaction-wheel torque limiting and power (Basilisk reactionWheelStateEffector and
// ReactionWheelPower module documentation).
#include "sim/attitude/reaction_wheels.hpp"

#include <algorithm>
#include <cmath>

namespace corvus::sim {

Eigen::Vector3d limit_wheel_torque(const Eigen::Vector3d& commanded_n_m,
                                   const Eigen::Vector3d& wheel_speed_rad_s,
                                   const ReactionWheelParams& params) {
  const double u_max = params.max_torque_n_m;
  const double w_max = params.max_speed_rad_s;
  Eigen::Vector3d u;
  for (int i = 0; i < 3; ++i) {
    const double w = wheel_speed_rad_s[i];
    const double ui = std::clamp(commanded_n_m[i], -u_max, u_max);
    u[i] = (std::abs(w) >= w_max && w * ui > 0.0) ? 0.0 : ui;
  }
  return u;
}

Eigen::Vector3d scale_to_torque_limit(const Eigen::Vector3d& commanded_n_m, double max_torque_n_m) {
  const double largest = commanded_n_m.cwiseAbs().maxCoeff();
  return largest > max_torque_n_m ? Eigen::Vector3d(commanded_n_m * (max_torque_n_m / largest))
                                  : commanded_n_m;
}

double wheel_power_w(const Eigen::Vector3d& wheel_speed_rad_s,
                     const Eigen::Vector3d& wheel_torque_n_m, const ReactionWheelParams& params) {
  const double inv_eta = 1.0 / params.elec_to_mech_efficiency;
  double p = 3.0 * params.base_power_w;
  for (int i = 0; i < 3; ++i) {
    p += std::max(0.0, wheel_speed_rad_s[i] * wheel_torque_n_m[i]) * inv_eta;
  }
  return p;
}

}  // namespace corvus::sim
