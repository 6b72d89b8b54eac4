#include "nodes/nav/ekf.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

#include "sim/integrator.hpp"

namespace corvus::nav {
namespace {

// [x̂ | Φ]: the state in column 0 and the state-transition matrix in columns 1..6, integrated as
// one fixed-size matrix so that RK4 (sim/integrator.hpp) advances both with the same stages.
using StateAndStm = Eigen::Matrix<double, 6, 7>;

}  // namespace

StateMatrix EkfParameters::default_measurement_noise() {
  // Table 2: σ = 5 m (position), 0.001 m/s (velocity).
  HillState sigma;
  sigma << 5.0, 5.0, 5.0, 0.001, 0.001, 0.001;
  return sigma.cwiseProduct(sigma).asDiagonal();
}

StateMatrix snc_process_noise(double dt_s, double process_noise_psd_m2_s3) {
  // Eq. 10.
  const double dt2 = dt_s * dt_s;
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  StateMatrix q;
  q.block<3, 3>(0, 0) = (dt2 * dt_s / 3.0) * identity;
  q.block<3, 3>(0, 3) = (dt2 / 2.0) * identity;
  q.block<3, 3>(3, 0) = (dt2 / 2.0) * identity;
  q.block<3, 3>(3, 3) = dt_s * identity;
  return process_noise_psd_m2_s3 * q;
}

StateAndTransition propagate_state_and_transition(const sim::small_body::HillDynamics& dynamics,
                                                  double t0_s, const HillState& x0,
                                                  const Eigen::Vector3d& control_m_s2,
                                                  double dt_s) {
  // Algorithm 1 lines 4–7: ẋ = f(x, u, t), Φ̇ = A(t) Φ, A = ∂f/∂x at the propagated x.
  const auto joint_derivative = [&dynamics, &control_m_s2](double t,
                                                           const StateAndStm& z) -> StateAndStm {
    const sim::small_body::AsteroidOrbitState frame = dynamics.frame(t);
    const HillState x = z.col(0);
    StateAndStm z_dot;
    z_dot.col(0) = dynamics.derivative(frame, x, control_m_s2);
    z_dot.rightCols<6>() = dynamics.jacobian(frame, x) * z.rightCols<6>();
    return z_dot;
  };
  StateAndStm z0;
  z0.col(0) = x0;
  z0.rightCols<6>().setIdentity();
  const StateAndStm z1 = sim::rk4_step(joint_derivative, t0_s, z0, dt_s);
  return StateAndTransition{z1.col(0), z1.rightCols<6>()};
}

HillState perturbed_initial_estimate(const HillState& truth, sim::Random& rng,
                                     const InitialErrorBounds& bounds) {
  HillState x = truth;
  for (int i = 0; i < 3; ++i) x[i] += rng.uniform(-bounds.position_m, bounds.position_m);
  for (int i = 3; i < 6; ++i) x[i] += rng.uniform(-bounds.velocity_m_s, bounds.velocity_m_s);
  return x;
}

StateMatrix initial_covariance(const InitialErrorBounds& bounds) {
  // Var U[−b, b] = b² / 3.
  HillState variance;
  const double vp = bounds.position_m * bounds.position_m / 3.0;
  const double vv = bounds.velocity_m_s * bounds.velocity_m_s / 3.0;
  variance << vp, vp, vp, vv, vv, vv;
  return variance.asDiagonal();
}

SmallBodyEkf::SmallBodyEkf(const sim::small_body::HillDynamics& dynamics,
                           const EkfParameters& parameters)
    : dynamics_(dynamics), parameters_(parameters) {
  if (!(parameters.max_step_s > 0.0) || !(parameters.process_noise_psd_m2_s3 >= 0.0)) {
    throw std::invalid_argument("SmallBodyEkf: need max_step_s > 0 and process noise >= 0");
  }
  const StateMatrix& r = parameters.measurement_noise;
  if (!r.isApprox(r.transpose()) || Eigen::LLT<StateMatrix>(r).info() != Eigen::Success) {
    throw std::invalid_argument(
        "SmallBodyEkf: the measurement noise covariance must be symmetric positive definite");
  }
}

void SmallBodyEkf::initialize(double t0_s, const HillState& x0, const StateMatrix& p0) {
  time_s_ = t0_s;
  state_ = x0;
  covariance_ = 0.5 * (p0 + p0.transpose());
  last_transition_.setIdentity();
  last_residual_.setZero();
  update_count_ = 0;
}

void SmallBodyEkf::propagate(double t_s, const Eigen::Vector3d& control_m_s2) {
  const double interval_s = t_s - time_s_;
  if (!(interval_s >= 0.0)) {
    throw std::invalid_argument("SmallBodyEkf::propagate: target time is before the filter time");
  }
  if (interval_s == 0.0) return;
  const int steps = static_cast<int>(std::ceil(interval_s / parameters_.max_step_s - 1e-9));
  const double dt_s = interval_s / steps;
  StateMatrix transition = StateMatrix::Identity();
  for (int k = 0; k < steps; ++k) {
    const StateAndTransition step =
        propagate_state_and_transition(dynamics_, time_s_ + k * dt_s, state_, control_m_s2, dt_s);
    state_ = step.state;
    transition = step.transition * transition;  // Φ(t_i, t_{i−1}) as a product of RK4 steps
  }
  propagate_covariance(t_s, transition);
}

void SmallBodyEkf::adopt_propagation(double t_s, const HillState& propagated_state,
                                     const StateMatrix& transition) {
  if (!(t_s - time_s_ >= 0.0))
    throw std::invalid_argument(
        "SmallBodyEkf::adopt_propagation: target time is before the filter time");
  if (!propagated_state.allFinite() || !transition.allFinite())
    throw std::invalid_argument(
        "SmallBodyEkf::adopt_propagation: state and transition must be finite");
  state_ = propagated_state;
  propagate_covariance(t_s, transition);
}

void SmallBodyEkf::propagate_covariance(double t_s, const StateMatrix& transition) {
  // Eq. 9 with the SNC Q(t_i, t_{i−1}) of eq. 10.
  const StateMatrix p = transition * covariance_ * transition.transpose() +
                        snc_process_noise(t_s - time_s_, parameters_.process_noise_psd_m2_s3);
  covariance_ = 0.5 * (p + p.transpose());
  last_transition_ = transition;
  time_s_ = t_s;
}

void SmallBodyEkf::update(const HillState& measurement) {
  const StateMatrix& r = parameters_.measurement_noise;
  // h(x) = x, H = I.
  const HillState residual = measurement - state_;  // eq. 11
  const StateMatrix innovation_covariance = covariance_ + r;
  // Eq. 12: K = P Hᵀ S⁻¹ = (S⁻¹ P)ᵀ for symmetric S and P.
  const Eigen::LLT<StateMatrix> s_factor(innovation_covariance);
  const StateMatrix gain = s_factor.solve(covariance_).transpose();
  state_ += gain * residual;  // eq. 13
  // Eq. 14 (Joseph form).
  const StateMatrix i_minus_kh = StateMatrix::Identity() - gain;
  const StateMatrix p =
      i_minus_kh * covariance_ * i_minus_kh.transpose() + gain * r * gain.transpose();
  covariance_ = 0.5 * (p + p.transpose());
  last_residual_ = residual;
  ++update_count_;
}

}  // namespace corvus::nav
