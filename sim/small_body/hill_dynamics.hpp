// Relative dynamics of a spacecraft about a small body in the rotating sun–asteroid Hill frame O
// (Herrmann & Schaub 2024, Sec. II.C, eqs. 1–6; after Takahashi & Scheeres 2023 and Scheeres
// 2012): point-mass asteroid gravity (eq. 4), the sun as a third-body (tidal) perturbation
// (eq. 5), cannonball solar radiation pressure (eq. 6) and the terms of the frame's rotation at the
// asteroid's true-anomaly rate (eq. 1). Also the analytic Jacobian of the state derivative (the A
// matrix of the EKF, Algorithm 1), a fixed-step RK4 propagator, and the asteroid's spin about the
// orbit normal (body-fixed frame E → O). Eigen fixed-size types; no allocation.
#pragma once

#include <Eigen/Core>

#include "sim/small_body/asteroid_orbit.hpp"

namespace corvus::sim::small_body {

/// x = [ᴼr; ᴼṙ]: spacecraft position (m) and velocity (m/s) relative to the asteroid, Hill frame.
using HillState = Eigen::Matrix<double, 6, 1>;
/// ∂ẋ/∂x of the Hill-frame dynamics.
using HillJacobian = Eigen::Matrix<double, 6, 6>;

/// Paper Table 6: gravitational constant of the asteroid, m³/s².
inline constexpr double asteroid_mu_m3_s2 = 4.892;
/// Paper Table 6: mean radius of the (spherical) asteroid, m.
inline constexpr double asteroid_radius_m = 250.0;
/// Paper Table 6: rotation period, s (4.297461 h about the orbit normal).
inline constexpr double asteroid_rotation_period_s = 4.297461 * 3600.0;

/// Parameters of eqs. 1–6. The switches turn single terms off (tests, simpler scenarios).
struct HillDynamicsParameters {
  double asteroid_mu_m3_s2 = small_body::asteroid_mu_m3_s2;  // Table 6: μ_ast = 4.892 m³/s²
  /// ρ, surface reflectivity: 0.4 (paper Sec. II.C, taken from Takahashi & Scheeres).
  double reflectivity = 0.4;
  /// P0, solar radiation pressure at 1 AU: 4.56e-6 N/m² (paper Sec. II.C; the paper calls it the
  /// "solar flux at 1 AU").
  double solar_pressure_1au_n_m2 = 4.56e-6;
  /// A_sc, the cannonball area, m². The paper does not give it (Table 5 lists only the 1.38 m ×
  /// 1.04 m × 1.58 m bus and a 1.0 m² solar panel). 2.0 m² is the `srp_area` of the authors'
  /// public environment (bsk_rl SmallBodyScience), about one large face of the bus (2.18 m²).
  double spacecraft_area_m2 = 2.0;
  double spacecraft_mass_kg = 330.0;     // Table 5: M_sc = 330 kg
  bool sun_gravity = true;               // eq. 5 on/off
  bool solar_radiation_pressure = true;  // eq. 6 on/off
  /// The −F̈ õ3 r − 2Ḟ õ3 ṙ − Ḟ² õ3 õ3 r terms of eq. 1; off makes O a non-rotating frame.
  bool frame_rotation = true;
};

/// Spacecraft relative dynamics about the asteroid in O, eq. 1:
///   r̈ = −F̈ õ3 r − 2Ḟ õ3 ṙ − Ḟ² õ3 õ3 r + ∂U_g/∂r + ∂U_s/∂r + a_srp + u,
/// with õ3 the cross-product matrix of ô3 = [0 0 1]ᵀ and u the control acceleration.
class HillDynamics {
 public:
  explicit HillDynamics(const AsteroidOrbit& orbit = AsteroidOrbit{},
                        const HillDynamicsParameters& parameters = {});

  const AsteroidOrbit& orbit() const { return orbit_; }
  const HillDynamicsParameters& parameters() const { return parameters_; }

  /// The orbit quantities at t that eqs. 1–6 use (Ḟ = F̈ = 0 when frame_rotation is off).
  AsteroidOrbitState frame(double t_s) const;

  /// ∂U_g/∂r = −μ_ast r / |r|³ (eq. 4).
  Eigen::Vector3d asteroid_gravity(const Eigen::Vector3d& hill_position_m) const;
  /// ∂U_s/∂r = μ_sun (3 d̂ d̂ᵀ − I) r / d³ (eq. 5); zero when sun_gravity is off.
  Eigen::Vector3d sun_tidal_acceleration(const AsteroidOrbitState& frame,
                                         const Eigen::Vector3d& hill_position_m) const;
  /// a_srp = −P0 (1 + ρ) A_sc (1 AU)² d̂ / (M_sc d²) (eq. 6); zero when the switch is off.
  Eigen::Vector3d srp_acceleration(const AsteroidOrbitState& frame) const;

  /// f(x) of eq. 1 without control: the natural acceleration r̈ (m/s²). Also used by eq. 7.
  Eigen::Vector3d natural_acceleration(const AsteroidOrbitState& frame, const HillState& x) const;
  Eigen::Vector3d natural_acceleration(double t_s, const HillState& x) const {
    return natural_acceleration(frame(t_s), x);
  }

  /// ẋ = [ṙ; f(x) + u].
  HillState derivative(const AsteroidOrbitState& frame, const HillState& x,
                       const Eigen::Vector3d& control_m_s2) const;
  HillState derivative(double t_s, const HillState& x,
                       const Eigen::Vector3d& control_m_s2 = Eigen::Vector3d::Zero()) const {
    return derivative(frame(t_s), x, control_m_s2);
  }

  /// A = ∂ẋ/∂x = [0 I; ∂r̈/∂r ∂r̈/∂ṙ] (analytic; u does not depend on x):
  ///   ∂r̈/∂r = −F̈ õ3 − Ḟ² õ3 õ3 + μ_ast (3 r̂ r̂ᵀ − I)/r³ + μ_sun (3 d̂ d̂ᵀ − I)/d³,
  ///   ∂r̈/∂ṙ = −2Ḟ õ3.
  HillJacobian jacobian(const AsteroidOrbitState& frame, const HillState& x) const;
  HillJacobian jacobian(double t_s, const HillState& x) const { return jacobian(frame(t_s), x); }

  /// Φ(t0 + dt, t0) of Φ̇ = A(t) Φ over a short interval from A at its two ends: exp(Ω) with
  /// Ω = dt (A0 + A1) / 2 (the first Magnus term, trapezoidal rule; second order in dt), the
  /// series summed to Ω³/6. The kinematic block makes ‖Ω‖ ≈ dt, but Ω² and higher carry the
  /// gravity and frame terms (≈ 1e-8 s⁻² and 4e-7 s⁻¹ at a Bennu-like body), so Ω⁴/24 is below
  /// 1e-12 for dt ≤ 10 s.
  static HillJacobian transition_over(const HillJacobian& a0, const HillJacobian& a1, double dt_s);

  /// One classical RK4 step of length dt_s from (t_s, x) with the control held constant.
  HillState rk4_step(double t_s, const HillState& x, const Eigen::Vector3d& control_m_s2,
                     double dt_s) const;

  /// RK4 over duration_s in ⌈duration / max_step⌉ equal fixed steps (control held constant).
  /// Throws std::invalid_argument unless duration ≥ 0 and max_step > 0.
  HillState propagate(double t0_s, const HillState& x0, const Eigen::Vector3d& control_m_s2,
                      double duration_s, double max_step_s) const;

 private:
  AsteroidOrbit orbit_;
  HillDynamicsParameters parameters_;
  double srp_coefficient_m3_s2_;  // P0 (1 + ρ) A_sc (1 AU)² / M_sc
};

/// The asteroid's spin (Table 6: rotation pole = orbit normal, period 4.297461 h, spherical,
/// radius 250 m). The period is taken as sidereal (relative to inertial space), as in the authors'
/// Basilisk set-up, so relative to the Hill frame the body turns at ω_spin − Ḟ.
struct AsteroidBodyParameters {
  double radius_m = asteroid_radius_m;                    // Table 6: mean radius 250 m
  double rotation_period_s = asteroid_rotation_period_s;  // Table 6: 4.297461 h
  /// Angle from ô1 to the body-fixed ê1 about ô3 at the epoch. Not given by the paper; 0 puts the
  /// prime meridian at local midnight (the anti-sun direction) at t = 0.
  double rotation_angle_at_epoch_rad = 0.0;
};

class AsteroidRotation {
 public:
  explicit AsteroidRotation(const AsteroidOrbit& orbit = AsteroidOrbit{},
                            const AsteroidBodyParameters& body = {});

  const AsteroidBodyParameters& body() const { return body_; }
  /// Inertial spin rate 2π / P, rad/s.
  double spin_rate_rad_s() const;
  /// φ(t) = φ0 + ω_spin t − (F(t) − F(0)): angle of ê1 from ô1 about ô3 = ê3.
  double rotation_angle_rad(double t_s) const;
  /// [O E]: body-fixed → Hill components, v_O = body_to_hill(t) v_E (a rotation about ô3 by φ).
  Eigen::Matrix3d body_to_hill(double t_s) const;
  /// ω_{E/O} in Hill components: (ω_spin − Ḟ) ô3, rad/s.
  Eigen::Vector3d angular_velocity_hill_rad_s(double t_s) const;

 private:
  AsteroidOrbit orbit_;
  AsteroidBodyParameters body_;
  double true_anomaly_at_epoch_rad_;
};

}  // namespace corvus::sim::small_body
