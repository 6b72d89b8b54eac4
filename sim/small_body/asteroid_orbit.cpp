#include "sim/small_body/asteroid_orbit.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace corvus::sim::small_body {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// β = e / (1 + √(1 − e²)) of the continuous true/eccentric anomaly relations.
double beta(double e) {
  return e / (1.0 + std::sqrt(1.0 - e * e));
}

void require_elliptic(double e, const char* what) {
  if (!(e >= 0.0) || !(e < 1.0)) {
    throw std::invalid_argument(std::string(what) + ": eccentricity must be in [0, 1)");
  }
}

}  // namespace

double solve_kepler_equation(double mean_anomaly_rad, double eccentricity) {
  require_elliptic(eccentricity, "solve_kepler_equation");
  if (!std::isfinite(mean_anomaly_rad)) {
    throw std::invalid_argument("solve_kepler_equation: mean anomaly must be finite");
  }
  const double e = eccentricity;
  // Solve in the revolution M ∈ [−π, π] and add the whole revolutions back afterwards.
  const double m = std::remainder(mean_anomaly_rad, kTwoPi);
  // Starting guess of Vallado Alg. 2 (E = M ± e toward the apse), Newton–Raphson on
  // g(E) = E − e sin E − M; g is monotone with g'' of one sign per half-revolution, so the
  // iteration converges from this guess for every 0 ≤ e < 1.
  double ecc_anomaly = (m < 0.0) ? m - e : m + e;
  if (e == 0.0) ecc_anomaly = m;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double step =
        (ecc_anomaly - e * std::sin(ecc_anomaly) - m) / (1.0 - e * std::cos(ecc_anomaly));
    ecc_anomaly -= step;
    if (std::abs(step) < 1e-15) break;
  }
  return ecc_anomaly + (mean_anomaly_rad - m);
}

double true_anomaly_from_eccentric_anomaly(double eccentric_anomaly_rad, double eccentricity) {
  const double b = beta(eccentricity);
  return eccentric_anomaly_rad + 2.0 * std::atan2(b * std::sin(eccentric_anomaly_rad),
                                                  1.0 - b * std::cos(eccentric_anomaly_rad));
}

double eccentric_anomaly_from_true_anomaly(double true_anomaly_rad, double eccentricity) {
  const double b = beta(eccentricity);
  return true_anomaly_rad -
         2.0 * std::atan2(b * std::sin(true_anomaly_rad), 1.0 + b * std::cos(true_anomaly_rad));
}

double orbit_radius_m(double true_anomaly_rad, double semi_major_axis_m, double eccentricity) {
  const double p_m = semi_major_axis_m * (1.0 - eccentricity * eccentricity);
  return p_m / (1.0 + eccentricity * std::cos(true_anomaly_rad));
}

double true_anomaly_rate_rad_s(double true_anomaly_rad, double semi_major_axis_m,
                               double eccentricity, double sun_mu) {
  // Eq. 2 with p = A(1 − E²).
  const double p_m = semi_major_axis_m * (1.0 - eccentricity * eccentricity);
  const double one_plus = 1.0 + eccentricity * std::cos(true_anomaly_rad);
  return std::sqrt(sun_mu / (p_m * p_m * p_m)) * one_plus * one_plus;
}

double true_anomaly_acceleration_rad_s2(double true_anomaly_rad, double semi_major_axis_m,
                                        double eccentricity, double sun_mu) {
  // Eq. 3.
  const double p_m = semi_major_axis_m * (1.0 - eccentricity * eccentricity);
  const double rate =
      true_anomaly_rate_rad_s(true_anomaly_rad, semi_major_axis_m, eccentricity, sun_mu);
  return -2.0 * eccentricity * std::sqrt(sun_mu / (p_m * p_m * p_m)) * std::sin(true_anomaly_rad) *
         (1.0 + eccentricity * std::cos(true_anomaly_rad)) * rate;
}

AsteroidOrbit::AsteroidOrbit(const AsteroidOrbitElements& elements, double sun_mu)
    : elements_(elements), sun_mu_(sun_mu) {
  if (!(elements.semi_major_axis_m > 0.0) || !(sun_mu > 0.0)) {
    throw std::invalid_argument("AsteroidOrbit: need a > 0 and mu > 0");
  }
  require_elliptic(elements.eccentricity, "AsteroidOrbit");
  const double a = elements.semi_major_axis_m;
  mean_motion_rad_s_ = std::sqrt(sun_mu / (a * a * a));
  const double e0 = eccentric_anomaly_from_true_anomaly(elements.true_anomaly_at_epoch_rad,
                                                        elements.eccentricity);
  mean_anomaly_at_epoch_rad_ = e0 - elements.eccentricity * std::sin(e0);  // Kepler's equation
}

double AsteroidOrbit::period_s() const {
  return kTwoPi / mean_motion_rad_s_;
}

double AsteroidOrbit::true_anomaly_rad(double t_s) const {
  const double mean_anomaly = mean_anomaly_at_epoch_rad_ + mean_motion_rad_s_ * t_s;
  return true_anomaly_from_eccentric_anomaly(
      solve_kepler_equation(mean_anomaly, elements_.eccentricity), elements_.eccentricity);
}

AsteroidOrbitState AsteroidOrbit::state(double t_s) const {
  const double a = elements_.semi_major_axis_m;
  const double e = elements_.eccentricity;
  AsteroidOrbitState s;
  s.true_anomaly_rad = true_anomaly_rad(t_s);
  s.true_anomaly_rate_rad_s = true_anomaly_rate_rad_s(s.true_anomaly_rad, a, e, sun_mu_);
  s.true_anomaly_accel_rad_s2 = true_anomaly_acceleration_rad_s2(s.true_anomaly_rad, a, e, sun_mu_);
  s.sun_distance_m = orbit_radius_m(s.true_anomaly_rad, a, e);
  s.sun_direction_hill = -Eigen::Vector3d::UnitX();
  return s;
}

CartesianState AsteroidOrbit::heliocentric_state(double t_s) const {
  const ClassicalElements el{elements_.semi_major_axis_m, elements_.eccentricity,
                             elements_.inclination_rad,   elements_.raan_rad,
                             elements_.arg_periapsis_rad, true_anomaly_rad(t_s)};
  return elements_to_cartesian(el, sun_mu_);
}

Eigen::Matrix3d AsteroidOrbit::hill_to_inertial(double t_s) const {
  const CartesianState s = heliocentric_state(t_s);
  const Eigen::Vector3d o1 = s.position_m.normalized();
  const Eigen::Vector3d o3 = s.position_m.cross(s.velocity_m_s).normalized();
  Eigen::Matrix3d dcm;
  dcm.col(0) = o1;
  dcm.col(1) = o3.cross(o1);
  dcm.col(2) = o3;
  return dcm;
}

}  // namespace corvus::sim::small_body
