// The asteroid's heliocentric Keplerian orbit (Herrmann & Schaub, "Autonomous Small Body Science
// Operations Using Reinforcement Learning", JAIS 2024 — "the paper" below — Table 6) and the
// quantities of the rotating sun–asteroid Hill frame O that the relative dynamics need: true
// anomaly F from Kepler's equation, its rate Ḟ (eq. 2) and acceleration F̈ (eq. 3), the orbit
// radius (the sun distance d) and the sun direction d̂ in O.
//
// Hill frame O (paper Sec. II.B, Fig. 2): centred on the asteroid, ô1 radial from the sun to the
// asteroid, ô3 along the orbit normal, ô2 = ô3 × ô1. The sun is therefore always at −d ô1.
// Time t is in seconds since the scenario epoch, the instant at which the true anomaly equals
// Table 6's f. No allocation anywhere.
#pragma once

#include <Eigen/Core>
#include <numbers>

#include "sim/orbit/two_body.hpp"
#include "sim/sun.hpp"

namespace corvus::sim::small_body {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Gravitational parameter of the Sun, m³/s² (IAU 2009 system of astronomical constants; the
/// value of JPL DE405/DE421 used by Basilisk's `MU_SUN`). The paper does not list it.
inline constexpr double sun_mu_m3_s2 = 1.32712440018e20;

/// Heliocentric elements of the asteroid orbit (paper Table 6, "based on Bennu"). Angles in rad.
/// The inertial frame of Ω, i, ω is the one the table is given in (heliocentric ecliptic); only
/// heliocentric_state() and hill_to_inertial() depend on those three angles.
struct AsteroidOrbitElements {
  double semi_major_axis_m = 1.1259 * astronomical_unit_m;  // Table 6: a = 1.1259 AU
  double eccentricity = 0.016975;                           // Table 6: e = 0.016975
  double inclination_rad = 0.0027666 * kDegToRad;           // Table 6: i = 0.0027666°
  double raan_rad = 177.42 * kDegToRad;                     // Table 6: Ω = 177.42°
  double arg_periapsis_rad = 284.26 * kDegToRad;            // Table 6: ω = 284.26°
  double true_anomaly_at_epoch_rad = 357.30 * kDegToRad;    // Table 6: f = 357.30° at t = 0
};

/// Eccentric anomaly E solving Kepler's equation M = E − e sin E (elliptic, 0 ≤ e < 1) by Newton's
/// method (Vallado, Fundamentals of Astrodynamics 4th ed., Alg. 2 KepEqtnE). E is returned in the
/// same revolution as M (E − M is continuous and |E − M| ≤ e), so a mean anomaly that keeps
/// counting past 2π gives an eccentric anomaly that does too. Throws std::invalid_argument
/// unless 0 ≤ e < 1 and M is finite.
double solve_kepler_equation(double mean_anomaly_rad, double eccentricity);

/// True anomaly from eccentric anomaly, f = E + 2 atan(β sin E / (1 − β cos E)) with
/// β = e / (1 + √(1 − e²)) (Broucke & Cefola 1973): equal to the half-angle formula
/// tan(f/2) = √((1+e)/(1−e)) tan(E/2) but continuous, in the same revolution as E.
double true_anomaly_from_eccentric_anomaly(double eccentric_anomaly_rad, double eccentricity);

/// Inverse of true_anomaly_from_eccentric_anomaly: E = f − 2 atan(β sin f / (1 + β cos f)).
double eccentric_anomaly_from_true_anomaly(double true_anomaly_rad, double eccentricity);

/// Orbit radius r = p / (1 + e cos f), p = a (1 − e²) (conic equation).
double orbit_radius_m(double true_anomaly_rad, double semi_major_axis_m, double eccentricity);

/// Ḟ = √(μ / p³) (1 + e cos F)², p = a (1 − e²): paper eq. 2. (The printed eq. 2 reads
/// [A(1 − E)²]³ under the root; the semi-latus rectum A(1 − E²) is meant — only then is Ḟ = h/r².)
double true_anomaly_rate_rad_s(double true_anomaly_rad, double semi_major_axis_m,
                               double eccentricity, double sun_mu);

/// F̈ = −2 e √(μ / p³) sin F (1 + e cos F) Ḟ: paper eq. 3 (the time derivative of eq. 2).
double true_anomaly_acceleration_rad_s2(double true_anomaly_rad, double semi_major_axis_m,
                                        double eccentricity, double sun_mu);

/// What the Hill-frame dynamics need of the asteroid's orbit at one instant.
struct AsteroidOrbitState {
  double true_anomaly_rad = 0.0;           ///< F, continuous in time (counts past 2π)
  double true_anomaly_rate_rad_s = 0.0;    ///< Ḟ, eq. 2
  double true_anomaly_accel_rad_s2 = 0.0;  ///< F̈, eq. 3
  double sun_distance_m = 0.0;             ///< d = orbit radius of the asteroid
  /// d̂, the unit vector from the asteroid to the sun in Hill components: always −ô1.
  Eigen::Vector3d sun_direction_hill = -Eigen::Vector3d::UnitX();
};

/// The asteroid's Keplerian orbit about the sun (two-body, no perturbations).
class AsteroidOrbit {
 public:
  /// Throws std::invalid_argument unless a > 0, 0 ≤ e < 1 and μ > 0.
  explicit AsteroidOrbit(const AsteroidOrbitElements& elements = {}, double sun_mu = sun_mu_m3_s2);

  const AsteroidOrbitElements& elements() const { return elements_; }
  double sun_mu() const { return sun_mu_; }
  /// Mean motion n = √(μ / a³), rad/s, and period 2π / n, s.
  double mean_motion_rad_s() const { return mean_motion_rad_s_; }
  double period_s() const;
  double mean_anomaly_at_epoch_rad() const { return mean_anomaly_at_epoch_rad_; }

  /// True anomaly at t: M = M0 + n t, Kepler's equation, then f(E). Continuous in t and equal to
  /// Table 6's f at t = 0 (to rounding).
  double true_anomaly_rad(double t_s) const;

  /// F, Ḟ, F̈, d and d̂ at t.
  AsteroidOrbitState state(double t_s) const;

  /// Heliocentric position and velocity of the asteroid in the elements' inertial frame.
  CartesianState heliocentric_state(double t_s) const;

  /// Direction cosine matrix [N O] from Hill to inertial components (its columns are ô1, ô2, ô3
  /// in the inertial frame): v_N = hill_to_inertial(t) · v_O.
  Eigen::Matrix3d hill_to_inertial(double t_s) const;

 private:
  AsteroidOrbitElements elements_;
  double sun_mu_;
  double mean_motion_rad_s_;
  double mean_anomaly_at_epoch_rad_;
};

}  // namespace corvus::sim::small_body
