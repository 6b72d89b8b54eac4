// Waypoint feedback control about the asteroid (Herrmann & Schaub 2024, Sec. II.D, eqs. 7–8,
// after Schaub & Junkins, Analytical Mechanics of Space Systems, Ch. 14):
//   u = −(f(x) − f(x_ref)) − [K1] Δx1 − [K2] Δx2,   Δx1 = ᴼr − ᴼr_ref,  Δx2 = ᴼṙ − ᴼṙ_ref,
// with f the natural acceleration of eq. 1 (HillDynamics::natural_acceleration), [K1] =
// 5e-4 I s⁻², [K2] = I s⁻¹ (eq. 8). (The paper prints Δx1 = ᴼr_ref; the error r − r_ref is meant.)
//
// Because a waypoint is held, not flown as a natural trajectory, f(x_ref) is not cancelled: the
// closed loop Δr̈ = f(x_ref) − K1 Δr − K2 Δṙ settles at Δr = K1⁻¹ f(x_ref) (≈ 1.7 cm toward the
// asteroid at 750 m). That is eq. 7 as written.
//
// The optional dead band (Sec. II.D, used with noisy state measurements; the paper sets it to the
// 1σ of Table 2) is the dead-zone nonlinearity on each error: zero within it, the part beyond it
// outside (dead_zone below).
//
// ΔV is accounted as ∫|u| dt (the authors' environment sums |F| dt / m over the control steps);
// the budget is Table 5's 40 m/s. The control is held constant over each step (zero-order hold):
// with K2 = 1 s⁻¹ that needs control steps well below 2 s (≤ 1 s) to stay stable.
#pragma once

#include <Eigen/Core>

#include "sim/small_body/hill_dynamics.hpp"

namespace corvus::sim::small_body {

/// The dead-zone nonlinearity on a vector error: zero while |e| ≤ band, else e (1 − band / |e|),
/// the error beyond the band in its own direction. Continuous at the edge, so the control does not
/// jump there (a threshold that switches the whole error on at |e| = band would).
Eigen::Vector3d dead_zone(const Eigen::Vector3d& error, double band);

struct WaypointControlParameters {
  Eigen::Matrix3d position_gain_s2 = 5e-4 * Eigen::Matrix3d::Identity();  // eq. 8: [K1]
  Eigen::Matrix3d velocity_gain_s = Eigen::Matrix3d::Identity();          // eq. 8: [K2]
  double position_dead_band_m = 0.0;    // 0: none (truth or filtered state)
  double velocity_dead_band_m_s = 0.0;  // 0: none
  double delta_v_budget_m_s = 40.0;     // Table 5: max ΔV = 40 m/s
};

class WaypointController {
 public:
  /// Throws std::invalid_argument for negative dead bands or budget.
  explicit WaypointController(const HillDynamics& dynamics = HillDynamics{},
                              const WaypointControlParameters& parameters = {});

  const WaypointControlParameters& parameters() const { return parameters_; }
  const HillDynamics& dynamics() const { return dynamics_; }

  /// The waypoint reference (ᴼr_ref, ᴼṙ_ref); the velocity is zero for a held waypoint.
  void set_reference(const Eigen::Vector3d& hill_position_m,
                     const Eigen::Vector3d& hill_velocity_m_s = Eigen::Vector3d::Zero());
  const HillState& reference() const { return reference_; }

  /// Eq. 7 at the frame state of time t for the (estimated) state x, m/s².
  Eigen::Vector3d command(const AsteroidOrbitState& frame, const HillState& x) const;
  Eigen::Vector3d command(double t_s, const HillState& x) const {
    return command(dynamics_.frame(t_s), x);
  }

  /// Eq. 7 from f(x) and f(x_ref) already evaluated at the same frame (the fast integration needs
  /// f(x) for the acceleration it holds, f + u, too).
  Eigen::Vector3d command_from(const HillState& x, const Eigen::Vector3d& natural_x,
                               const Eigen::Vector3d& natural_reference) const;

  /// Accounts a control acceleration held for dt_s: ΔV += |u| dt.
  void record(const Eigen::Vector3d& control_m_s2, double dt_s);
  double delta_v_used_m_s() const { return delta_v_used_m_s_; }
  double delta_v_remaining_m_s() const {
    return parameters_.delta_v_budget_m_s - delta_v_used_m_s_;
  }
  bool budget_exhausted() const { return delta_v_used_m_s_ >= parameters_.delta_v_budget_m_s; }
  void reset_delta_v(double used_m_s = 0.0) { delta_v_used_m_s_ = used_m_s; }

 private:
  HillDynamics dynamics_;
  WaypointControlParameters parameters_;
  HillState reference_ = HillState::Zero();
  double delta_v_used_m_s_ = 0.0;
};

}  // namespace corvus::sim::small_body
