// Reaction-wheel torque limiting and electrical power for three balanced wheels whose spin axes
// are the body axes b1, b2, b3 ([Gs] = [I3]).
// References: Basilisk reactionWheelStateEffector (torque saturation and speed limiting) and
// ReactionWheelPower (power model) module documentation.
#pragma once

#include <Eigen/Core>

namespace corvus::sim {

/// Identical parameters for each of the three wheels.
struct ReactionWheelParams {
  double spin_inertia_kg_m2;       ///< Js, wheel inertia about its spin axis.
  double max_torque_n_m;           ///< |u_s| limit of the motor torque.
  double max_speed_rad_s;          ///< |Omega| limit (wheel speed relative to the body).
  double base_power_w;             ///< Electronics power per wheel, always drawn.
  double elec_to_mech_efficiency;  ///< eta: mechanical power = eta * electrical power.
};

/// Motor torque actually applied for a commanded motor torque: each component is clipped to
/// +/-max_torque, and a component is zeroed when its wheel is already at or beyond max speed and
/// the torque would spin it up further (Omega_i * u_i > 0). Torque that slows a wheel is allowed.
Eigen::Vector3d limit_wheel_torque(const Eigen::Vector3d& commanded_n_m,
                                   const Eigen::Vector3d& wheel_speed_rad_s,
                                   const ReactionWheelParams& params);

/// The commanded motor torques scaled by min(1, max_torque / max_i |u_i|): the largest component
/// is brought to the limit and the vector keeps its direction. Per-wheel clipping alone
/// (limit_wheel_torque) turns a saturated command towards a corner of the torque cube, up to
/// 54.7° from the feedback's direction; near a 180° slew with stored wheel momentum that corner
/// can hold the body in a limit cycle (small_body, tests/unit/attitude_control_test.cpp).
Eigen::Vector3d scale_to_torque_limit(const Eigen::Vector3d& commanded_n_m, double max_torque_n_m);

/// Electrical power of the three wheels: sum_i (base + max(0, Omega_i u_i) / eta). Regenerative
/// braking (Omega_i u_i < 0) is neglected: a braking wheel draws only its base power, it never
/// returns energy to the bus.
double wheel_power_w(const Eigen::Vector3d& wheel_speed_rad_s,
                     const Eigen::Vector3d& wheel_torque_n_m, const ReactionWheelParams& params);

}  // namespace corvus::sim
