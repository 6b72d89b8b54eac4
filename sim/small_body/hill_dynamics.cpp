#include "sim/small_body/hill_dynamics.hpp"

#include <cmath>
#include <stdexcept>

#include "sim/integrator.hpp"

namespace corvus::sim::small_body {
namespace {

// õ3 (cross-product matrix of ô3 = [0 0 1]ᵀ) and õ3 õ3.
Eigen::Matrix3d o3_cross() {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 1) = -1.0;
  m(1, 0) = 1.0;
  return m;
}

Eigen::Matrix3d o3_cross_squared() {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 0) = -1.0;
  m(1, 1) = -1.0;
  return m;
}

}  // namespace

HillDynamics::HillDynamics(const AsteroidOrbit& orbit, const HillDynamicsParameters& parameters)
    : orbit_(orbit), parameters_(parameters) {
  if (!(parameters.asteroid_mu_m3_s2 > 0.0) || !(parameters.spacecraft_mass_kg > 0.0) ||
      !(parameters.spacecraft_area_m2 >= 0.0)) {
    throw std::invalid_argument("HillDynamics: need mu_ast > 0, mass > 0 and area >= 0");
  }
  srp_coefficient_m3_s2_ = parameters.solar_pressure_1au_n_m2 * (1.0 + parameters.reflectivity) *
                           parameters.spacecraft_area_m2 * astronomical_unit_m *
                           astronomical_unit_m / parameters.spacecraft_mass_kg;
}

AsteroidOrbitState HillDynamics::frame(double t_s) const {
  AsteroidOrbitState s = orbit_.state(t_s);
  if (!parameters_.frame_rotation) {
    s.true_anomaly_rate_rad_s = 0.0;
    s.true_anomaly_accel_rad_s2 = 0.0;
  }
  return s;
}

Eigen::Vector3d HillDynamics::asteroid_gravity(const Eigen::Vector3d& hill_position_m) const {
  // Eq. 4.
  const double r = hill_position_m.norm();
  return -parameters_.asteroid_mu_m3_s2 / (r * r * r) * hill_position_m;
}

Eigen::Vector3d HillDynamics::sun_tidal_acceleration(const AsteroidOrbitState& frame,
                                                     const Eigen::Vector3d& hill_position_m) const {
  if (!parameters_.sun_gravity) return Eigen::Vector3d::Zero();
  // Eq. 5: μ_sun (3 d̂ d̂ᵀ − I) r / d³.
  const double d = frame.sun_distance_m;
  const Eigen::Vector3d& d_hat = frame.sun_direction_hill;
  return orbit_.sun_mu() / (d * d * d) *
         (3.0 * d_hat * d_hat.dot(hill_position_m) - hill_position_m);
}

Eigen::Vector3d HillDynamics::srp_acceleration(const AsteroidOrbitState& frame) const {
  if (!parameters_.solar_radiation_pressure) return Eigen::Vector3d::Zero();
  // Eq. 6.
  const double d = frame.sun_distance_m;
  return -srp_coefficient_m3_s2_ / (d * d) * frame.sun_direction_hill;
}

Eigen::Vector3d HillDynamics::natural_acceleration(const AsteroidOrbitState& frame,
                                                   const HillState& x) const {
  const Eigen::Vector3d r = x.head<3>();
  const Eigen::Vector3d v = x.tail<3>();
  const double f_dot = frame.true_anomaly_rate_rad_s;
  const double f_ddot = frame.true_anomaly_accel_rad_s2;
  // Eq. 1; õ3 r = (−y, x, 0) and õ3 õ3 r = (−x, −y, 0).
  const Eigen::Vector3d o3_r(-r.y(), r.x(), 0.0);
  const Eigen::Vector3d o3_v(-v.y(), v.x(), 0.0);
  const Eigen::Vector3d o3_o3_r(-r.x(), -r.y(), 0.0);
  const Eigen::Vector3d frame_terms = -f_ddot * o3_r - 2.0 * f_dot * o3_v - f_dot * f_dot * o3_o3_r;
  return frame_terms + asteroid_gravity(r) + sun_tidal_acceleration(frame, r) +
         srp_acceleration(frame);
}

HillState HillDynamics::derivative(const AsteroidOrbitState& frame, const HillState& x,
                                   const Eigen::Vector3d& control_m_s2) const {
  HillState x_dot;
  x_dot.head<3>() = x.tail<3>();
  x_dot.tail<3>() = natural_acceleration(frame, x) + control_m_s2;
  return x_dot;
}

HillJacobian HillDynamics::jacobian(const AsteroidOrbitState& frame, const HillState& x) const {
  const Eigen::Vector3d r = x.head<3>();
  const double r_norm = r.norm();
  const Eigen::Vector3d r_hat = r / r_norm;
  const double f_dot = frame.true_anomaly_rate_rad_s;
  const double f_ddot = frame.true_anomaly_accel_rad_s2;
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();

  // ∂(eq. 4)/∂r = μ (3 r̂ r̂ᵀ − I) / r³.
  Eigen::Matrix3d d_accel_d_r = parameters_.asteroid_mu_m3_s2 / (r_norm * r_norm * r_norm) *
                                (3.0 * r_hat * r_hat.transpose() - identity);
  // Frame terms of eq. 1.
  d_accel_d_r += -f_ddot * o3_cross() - f_dot * f_dot * o3_cross_squared();
  // ∂(eq. 5)/∂r = μ_sun (3 d̂ d̂ᵀ − I) / d³ (eq. 5 is already linear in r).
  if (parameters_.sun_gravity) {
    const double d = frame.sun_distance_m;
    const Eigen::Vector3d& d_hat = frame.sun_direction_hill;
    d_accel_d_r += orbit_.sun_mu() / (d * d * d) * (3.0 * d_hat * d_hat.transpose() - identity);
  }
  // Eq. 6 does not depend on the spacecraft state.

  HillJacobian a = HillJacobian::Zero();
  a.block<3, 3>(0, 3) = identity;
  a.block<3, 3>(3, 0) = d_accel_d_r;
  a.block<3, 3>(3, 3) = -2.0 * f_dot * o3_cross();
  return a;
}

HillJacobian HillDynamics::transition_over(const HillJacobian& a0, const HillJacobian& a1,
                                           double dt_s) {
  const HillJacobian omega = (0.5 * dt_s) * (a0 + a1);
  const HillJacobian omega2 = omega * omega;
  return HillJacobian::Identity() + omega + 0.5 * omega2 + (1.0 / 6.0) * omega2 * omega;
}

HillState HillDynamics::rk4_step(double t_s, const HillState& x,
                                 const Eigen::Vector3d& control_m_s2, double dt_s) const {
  const auto f = [this, &control_m_s2](double t, const HillState& state) -> HillState {
    return derivative(t, state, control_m_s2);
  };
  return sim::rk4_step(f, t_s, x, dt_s);
}

HillState HillDynamics::propagate(double t0_s, const HillState& x0,
                                  const Eigen::Vector3d& control_m_s2, double duration_s,
                                  double max_step_s) const {
  if (!(duration_s >= 0.0) || !(max_step_s > 0.0)) {
    throw std::invalid_argument("HillDynamics::propagate: need duration >= 0 and max_step > 0");
  }
  if (duration_s == 0.0) return x0;
  const int steps = static_cast<int>(std::ceil(duration_s / max_step_s - 1e-9));
  const double dt_s = duration_s / steps;
  HillState x = x0;
  for (int k = 0; k < steps; ++k) x = rk4_step(t0_s + k * dt_s, x, control_m_s2, dt_s);
  return x;
}

AsteroidRotation::AsteroidRotation(const AsteroidOrbit& orbit, const AsteroidBodyParameters& body)
    : orbit_(orbit), body_(body), true_anomaly_at_epoch_rad_(orbit.true_anomaly_rad(0.0)) {
  if (!(body.rotation_period_s > 0.0) || !(body.radius_m > 0.0)) {
    throw std::invalid_argument("AsteroidRotation: need rotation period > 0 and radius > 0");
  }
}

double AsteroidRotation::spin_rate_rad_s() const {
  return 2.0 * std::numbers::pi / body_.rotation_period_s;
}

double AsteroidRotation::rotation_angle_rad(double t_s) const {
  // Inertial spin minus the Hill frame's own turn about ô3 since the epoch.
  return body_.rotation_angle_at_epoch_rad + spin_rate_rad_s() * t_s -
         (orbit_.true_anomaly_rad(t_s) - true_anomaly_at_epoch_rad_);
}

Eigen::Matrix3d AsteroidRotation::body_to_hill(double t_s) const {
  const double phi = rotation_angle_rad(t_s);
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d dcm;
  dcm << c, -s, 0.0,  //
      s, c, 0.0,      //
      0.0, 0.0, 1.0;
  return dcm;
}

Eigen::Vector3d AsteroidRotation::angular_velocity_hill_rad_s(double t_s) const {
  const AsteroidOrbitState s = orbit_.state(t_s);
  return Eigen::Vector3d(0.0, 0.0, spin_rate_rad_s() - s.true_anomaly_rate_rad_s);
}

}  // namespace corvus::sim::small_body
