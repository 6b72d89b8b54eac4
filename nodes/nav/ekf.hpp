// Extended Kalman filter for small-body relative navigation (Herrmann & Schaub 2024, Sec. II.E,
// Algorithm 1, eqs. 9–14). State x = [ᴼr; ᴼṙ] in the sun–asteroid Hill frame; dynamics and
// Jacobian from sim/small_body/hill_dynamics (eqs. 1–6); measurements of the full state
// (y = x + noise, so h(x) = x and H = I, Sec. II.E).
//
//  - Propagation (Algorithm 1, lines 3–9): x̂ and the state-transition matrix Φ are integrated
//    together with fixed-step RK4 (ẋ = f(x, u, t), Φ̇ = A(t) Φ with A = ∂f/∂x at the propagated
//    estimate; the control u is held over the interval), then P⁻ = Φ P⁺ Φᵀ + Q (eq. 9) with the
//    state-noise-compensation Q of eq. 10 for the whole interval.
//  - Update (lines 10–17): r = y − h(x̂⁻) (eq. 11), K = P⁻Hᵀ(HP⁻Hᵀ + R)⁻¹ (eq. 12),
//    x̂⁺ = x̂⁻ + K r (eq. 13), Joseph form P⁺ = (I − KH)P⁻(I − KH)ᵀ + K R Kᵀ (eq. 14).
//  - Initialisation (Sec. II.E): x̂0 = truth + U[−5, 5] m, U[−0.01, 0.01] m/s per axis.
// Logic only (no DDS); fixed-size Eigen, no allocation per step.
#pragma once

#include <Eigen/Core>

#include "sim/random.hpp"
#include "sim/small_body/hill_dynamics.hpp"

namespace corvus::nav {

using sim::small_body::HillState;
using StateMatrix = Eigen::Matrix<double, 6, 6>;

struct EkfParameters {
  /// σ_u², the SNC diffusion coefficient of eq. 10: 1e-11 (paper Sec. II.E; printed as "m/s²",
  /// the units of an acceleration PSD are m²/s³).
  double process_noise_psd_m2_s3 = 1e-11;
  /// Longest RK4 step of one propagation, s. Not in the paper: 10 s keeps the RK4 error of the
  /// state and Φ far below the measurement noise about a 4.9 m³/s² body at 750 m (orbital period
  /// ≈ 16 h) and is the dynamics rate of the authors' environment.
  double max_step_s = 10.0;
  /// R: measurement noise covariance; by default diag(σ²) of Table 2's white noise (5 m,
  /// 0.001 m/s). small_body_ekf_parameters adds the walk's variance.
  StateMatrix measurement_noise = default_measurement_noise();

  static StateMatrix default_measurement_noise();
};

/// Eq. 10: Q(Δt) = σ_u² [Δt³/3 I, Δt²/2 I; Δt²/2 I, Δt I].
StateMatrix snc_process_noise(double dt_s, double process_noise_psd_m2_s3);

/// x̂ and Φ(t0 + dt, t0) after one RK4 step of the joint system ẋ = f(x, u, t), Φ̇ = A Φ
/// (Algorithm 1, lines 4–7), starting from Φ(t0, t0) = I.
struct StateAndTransition {
  HillState state;
  StateMatrix transition;
};
StateAndTransition propagate_state_and_transition(const sim::small_body::HillDynamics& dynamics,
                                                  double t0_s, const HillState& x0,
                                                  const Eigen::Vector3d& control_m_s2, double dt_s);

/// The initial estimate error bounds of Sec. II.E: U[−5, 5] m and U[−0.01, 0.01] m/s per axis.
struct InitialErrorBounds {
  double position_m = 5.0;
  double velocity_m_s = 0.01;
};

/// x̂0 = truth + δ, δ_i ~ U[−b_i, b_i] (Sec. II.E).
HillState perturbed_initial_estimate(const HillState& truth, sim::Random& rng,
                                     const InitialErrorBounds& bounds = {});

/// P0 = diag(b_i² / 3), the covariance of those uniform errors. The paper does not state P0;
/// this is the one that describes how x̂0 is actually drawn.
StateMatrix initial_covariance(const InitialErrorBounds& bounds = {});

class SmallBodyEkf {
 public:
  /// Throws std::invalid_argument for a non-positive step, a negative σ_u² or an R that is not
  /// symmetric positive definite.
  explicit SmallBodyEkf(const sim::small_body::HillDynamics& dynamics,
                        const EkfParameters& parameters = {});

  const EkfParameters& parameters() const { return parameters_; }
  const sim::small_body::HillDynamics& dynamics() const { return dynamics_; }

  /// Algorithm 1 line 1: t_0, x̂_0, P_0.
  void initialize(double t0_s, const HillState& x0, const StateMatrix& p0);

  /// Lines 3–9: propagates x̂ and P from the current time to t_s (≥ current time) with the
  /// control held at `control_m_s2`, in ⌈Δt / max_step⌉ equal RK4 steps. Without a following
  /// update this is also lines 18–20 (x̂⁺ = x̂⁻, P⁺ = P⁻). Throws std::invalid_argument if t_s is
  /// before the filter time.
  void propagate(double t_s, const Eigen::Vector3d& control_m_s2 = Eigen::Vector3d::Zero());

  /// Lines 3–9 when the flight software has propagated x̂ itself under its own commanded control:
  /// x̂⁻ = `propagated_state` at t_s and Φ(t_s, t) along that arc (SmallBodyTelemetry::
  /// flight_transition), then P⁻ = Φ P Φᵀ + Q (eq. 9, Q of eq. 10 for t_s − t). Throws
  /// std::invalid_argument if t_s is before the filter time or either input is not finite.
  void adopt_propagation(double t_s, const HillState& propagated_state,
                         const StateMatrix& transition);

  /// Lines 10–17 for a full-state measurement y at the current time (eqs. 11–14).
  void update(const HillState& measurement);

  double time_s() const { return time_s_; }
  const HillState& state() const { return state_; }
  const StateMatrix& covariance() const { return covariance_; }
  /// Φ(t_i, t_{i−1}) of the last propagation and r_i of the last update.
  const StateMatrix& last_transition() const { return last_transition_; }
  const HillState& last_residual() const { return last_residual_; }
  long update_count() const { return update_count_; }

 private:
  /// Eq. 9 from the filter time to t_s with Φ(t_s, t); sets the filter time.
  void propagate_covariance(double t_s, const StateMatrix& transition);

  sim::small_body::HillDynamics dynamics_;
  EkfParameters parameters_;
  double time_s_ = 0.0;
  HillState state_ = HillState::Zero();
  StateMatrix covariance_ = StateMatrix::Identity();
  StateMatrix last_transition_ = StateMatrix::Identity();
  HillState last_residual_ = HillState::Zero();
  long update_count_ = 0;
};

}  // namespace corvus::nav
