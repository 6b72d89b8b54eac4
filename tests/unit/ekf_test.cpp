// Tests for nodes/nav/ekf: the small-body EKF of Herrmann & Schaub 2024, Algorithm 1
// (eqs. 9–14). References are independent of the code under test: a quadrature of the SNC
// integral for eq. 10, finite differences of the state propagator for the STM, Liouville's
// theorem for the covariance growth, the information form for the Joseph update, and a seeded
// Monte Carlo checked against chi-square bounds (NEES) and the Gaussian 3σ fraction.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"
#include "nodes/nav/ekf.hpp"
#include "sim/random.hpp"
#include "sim/small_body/gauss_markov.hpp"
#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/waypoints.hpp"

namespace corvus::nav {
namespace {

using sim::small_body::HillDynamics;
constexpr double kMuAst = 4.892;  // Table 6

HillState make_state(const Eigen::Vector3d& r, const Eigen::Vector3d& v) {
  HillState x;
  x << r, v;
  return x;
}

// A circular orbit of radius |r| about the asteroid through r, in the plane of r and `in_plane`.
HillState circular_orbit_state(const Eigen::Vector3d& r, const Eigen::Vector3d& in_plane) {
  const Eigen::Vector3d v_hat = r.cross(in_plane).cross(r).normalized();
  return make_state(r, std::sqrt(kMuAst / r.norm()) * v_hat);
}

// Chi-square quantile by the Wilson–Hilferty approximation (relative error < 1e-3 for k ≥ 100).
double chi_square_quantile(double k, double z) {
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - c + z * std::sqrt(c), 3);
}
constexpr double kZ975 = 1.959963984540054;  // standard normal 97.5 % quantile

TEST(Ekf, SncProcessNoiseIsTheIntegralOfWhiteAccelerationNoise) {
  // Eq. 10 is Q = σ_u² ∫₀^Δt Φ(τ) B Bᵀ Φ(τ)ᵀ dτ for ṙ = v, v̇ = w (Φ(τ) = [I τI; 0 I], B = [0; I]).
  // Integrate that numerically (Simpson) and compare.
  const double dt = 37.0, psd = 1e-11;
  const int n = 2000;
  StateMatrix integral = StateMatrix::Zero();
  for (int k = 0; k <= n; ++k) {
    const double tau = dt * k / n;
    StateMatrix phi = StateMatrix::Identity();
    phi.block<3, 3>(0, 3) = tau * Eigen::Matrix3d::Identity();
    Eigen::Matrix<double, 6, 3> b = Eigen::Matrix<double, 6, 3>::Zero();
    b.bottomRows<3>().setIdentity();
    const double weight = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    integral += weight * (phi * b) * (phi * b).transpose();
  }
  integral *= psd * dt / (3.0 * n);
  const StateMatrix q = snc_process_noise(dt, psd);
  EXPECT_LT((q - integral).norm(), 1e-12 * q.norm());
  EXPECT_EQ(q, q.transpose());
}

TEST(Ekf, TransitionMatrixMatchesFiniteDifferencesOfThePropagatedState) {
  const HillDynamics dynamics;  // full Table 6 dynamics
  SmallBodyEkf ekf(dynamics);
  const HillState x0 =
      make_state(Eigen::Vector3d(-420.0, 510.0, 300.0), Eigen::Vector3d(0.04, 0.03, -0.05));
  const Eigen::Vector3d u(2e-6, -1e-6, 3e-6);
  const double t0 = 5.0e5, duration = 2000.0;
  ekf.initialize(t0, x0, initial_covariance());
  ekf.propagate(t0 + duration, u);
  const StateMatrix phi = ekf.last_transition();
  // The estimate is the separate state propagator's result (same RK4 steps).
  const HillState x1 = dynamics.propagate(t0, x0, u, duration, 10.0);
  EXPECT_LT((ekf.state() - x1).norm(), 1e-12 * x1.norm());
  StateMatrix fd;
  for (int j = 0; j < 6; ++j) {
    const double h = j < 3 ? 1e-2 : 1e-5;
    HillState xp = x0, xm = x0;
    xp[j] += h;
    xm[j] -= h;
    fd.col(j) = (dynamics.propagate(t0, xp, u, duration, 10.0) -
                 dynamics.propagate(t0, xm, u, duration, 10.0)) /
                (2 * h);
  }
  double worst = 0.0;
  for (int bi = 0; bi < 2; ++bi) {
    for (int bj = 0; bj < 2; ++bj) {
      const auto a = phi.block<3, 3>(3 * bi, 3 * bj);
      const auto b = fd.block<3, 3>(3 * bi, 3 * bj);
      worst = std::max(worst, (a - b).norm() / b.norm());
    }
  }
  // Liouville: tr A = tr(−2Ḟ õ3) = 0, so det Φ = 1.
  std::printf(
      "[ metric ] STM (2000 s, 200 RK4 steps) vs FD: max block-relative err %.2e, "
      "det Φ − 1 = %.2e\n",
      worst, phi.determinant() - 1.0);
  EXPECT_LT(worst, 1e-7);
  EXPECT_NEAR(phi.determinant(), 1.0, 1e-9);
  // One joint RK4 step directly.
  const StateAndTransition one = propagate_state_and_transition(dynamics, t0, x0, u, 10.0);
  EXPECT_LT((one.state - dynamics.rk4_step(t0, x0, u, 10.0)).norm(), 1e-13);
}

TEST(Ekf, CovarianceGrowsWithoutMeasurementsAndShrinksWithThem) {
  const HillDynamics dynamics;
  SmallBodyEkf ekf(dynamics);
  const HillState truth = circular_orbit_state(sim::small_body::waypoint_hill_position_m({2, 1}),
                                               Eigen::Vector3d::UnitZ());
  sim::Random rng(3);
  ekf.initialize(0.0, perturbed_initial_estimate(truth, rng), initial_covariance());
  // Measurement updates: each one shrinks P in the Loewner order (P⁻ − P⁺ ⪰ 0), and the Joseph
  // form equals the information form (P⁺)⁻¹ = (P⁻)⁻¹ + R⁻¹ (H = I).
  const StateMatrix r = ekf.parameters().measurement_noise;
  for (int k = 1; k <= 100; ++k) {
    ekf.propagate(10.0 * k);
    const StateMatrix prior = ekf.covariance();
    ekf.update(dynamics.propagate(0.0, truth, Eigen::Vector3d::Zero(), 10.0 * k, 10.0));
    const StateMatrix posterior = ekf.covariance();
    const Eigen::SelfAdjointEigenSolver<StateMatrix> shrink(prior - posterior);
    EXPECT_GT(shrink.eigenvalues().minCoeff(), -1e-12 * prior.norm()) << k;
    const StateMatrix information = (prior.inverse() + r.inverse()).inverse();
    EXPECT_LT((posterior - information).norm(), 1e-9 * posterior.norm()) << k;
  }
  EXPECT_EQ(ekf.update_count(), 100);
  const double trace_after_updates = ekf.covariance().topLeftCorner<3, 3>().trace();
  const double trace_initial = initial_covariance().topLeftCorner<3, 3>().trace();
  EXPECT_LT(trace_after_updates, trace_initial);
  // Propagation only (Algorithm 1 lines 18–20): det Φ = 1 so det P can only grow, by Q > 0; the
  // position uncertainty grows secularly.
  double log_det = std::log(ekf.covariance().determinant());
  for (int k = 1; k <= 20; ++k) {
    ekf.propagate(1000.0 + 1000.0 * k);
    const double next = std::log(ekf.covariance().determinant());
    EXPECT_GT(next, log_det) << k;
    log_det = next;
  }
  const double trace_after_drift = ekf.covariance().topLeftCorner<3, 3>().trace();
  std::printf(
      "[ metric ] position trace(P): %.3g m² after 100 updates, %.3g m² after 20,000 s "
      "without measurements\n",
      trace_after_updates, trace_after_drift);
  EXPECT_GT(trace_after_drift, 2.0 * trace_after_updates);
}

TEST(Ekf, InitialEstimateFollowsThePapersUniformErrors) {
  // Sec. II.E: U[−5, 5] m and U[−0.01, 0.01] m/s; P0 = diag(b²/3) is their covariance.
  sim::Random rng(11);
  const HillState truth = make_state(Eigen::Vector3d(750, 0, 0), Eigen::Vector3d(0, 0.08, 0));
  const int n = 40000;
  HillState sum_sq = HillState::Zero();
  for (int k = 0; k < n; ++k) {
    const HillState e = perturbed_initial_estimate(truth, rng) - truth;
    for (int i = 0; i < 6; ++i) ASSERT_LE(std::abs(e[i]), i < 3 ? 5.0 : 0.01);
    sum_sq += e.cwiseProduct(e);
  }
  const StateMatrix p0 = initial_covariance();
  for (int i = 0; i < 6; ++i) {
    const double b = i < 3 ? 5.0 : 0.01;
    EXPECT_NEAR(p0(i, i), b * b / 3.0, 1e-15);
    EXPECT_NEAR(sum_sq[i] / n / p0(i, i), 1.0, 0.02) << i;
  }
}

TEST(Ekf, MonteCarloNeesIsWithinChiSquareBounds) {
  // 50 seeded runs on the full Table 6 dynamics. The truth gets the process noise the filter
  // assumes (a draw from the eq. 10 Q every step), and the measurements the white part of the
  // Table 2 model (walk bounds 0, so R is the measurement covariance exactly). Schedule: a
  // 1000-s navigation update (a measurement every 10 s), 5000 s of propagation only, repeated.
  const HillDynamics dynamics;
  const int runs = 50, steps = 1800;  // 18,000 s per run
  const double dt = 10.0;
  sim::small_body::NavErrorParameters white_only;
  white_only.position_walk_bound_m = 0.0;
  white_only.velocity_walk_bound_m_s = 0.0;
  EkfParameters parameters;
  const StateMatrix q_chol =
      snc_process_noise(dt, parameters.process_noise_psd_m2_s3).llt().matrixL();
  std::vector<double> nees_sum(steps, 0.0);
  long inside_3sigma = 0, components = 0;
  double nees_total = 0.0;
  for (int run = 0; run < runs; ++run) {
    sim::Random truth_rng(sim::derive_stream_seed(1000 + run, 1));
    sim::small_body::NavMeasurementErrorModel errors(
        white_only, sim::derive_stream_seed(1000 + run, sim::small_body::nav_measurement_stream));
    parameters.measurement_noise = errors.white_noise_covariance();
    SmallBodyEkf ekf(dynamics, parameters);
    // A circular orbit at 750 m through a random waypoint.
    const int flat = static_cast<int>(truth_rng.uniform() * 36.0);
    HillState truth = circular_orbit_state(
        sim::small_body::waypoint_hill_position_m(sim::small_body::waypoint_from_flat_index(flat)),
        truth_rng.unit_vector());
    const double t0 = 1.0e5 * run;
    ekf.initialize(t0, perturbed_initial_estimate(truth, truth_rng), initial_covariance());
    for (int k = 0; k < steps; ++k) {
      const double t = t0 + k * dt;
      HillState noise;
      for (int i = 0; i < 6; ++i) noise[i] = truth_rng.normal();
      truth = dynamics.rk4_step(t, truth, Eigen::Vector3d::Zero(), dt) + q_chol * noise;
      ekf.propagate(t + dt);
      const bool measuring = std::fmod(k * dt, 6000.0) < 1000.0;
      if (measuring) ekf.update(errors.measure(truth, dt));
      const HillState error = truth - ekf.state();
      const double nees = error.dot(ekf.covariance().llt().solve(error));
      nees_sum[k] += nees;
      nees_total += nees;
      for (int i = 0; i < 6; ++i) {
        inside_3sigma += std::abs(error[i]) <= 3.0 * std::sqrt(ekf.covariance()(i, i));
        ++components;
      }
    }
  }
  // For a consistent filter N·NEES̄_k ~ χ²(6N) at every step k (Bar-Shalom, Li & Kirubarajan,
  // Estimation with Applications to Tracking and Navigation, Sec. 5.4.2).
  const double lower = chi_square_quantile(6.0 * runs, -kZ975) / runs;
  const double upper = chi_square_quantile(6.0 * runs, kZ975) / runs;
  long steps_inside = 0;
  for (const double s : nees_sum) steps_inside += (s / runs >= lower && s / runs <= upper);
  const double mean_nees = nees_total / (static_cast<double>(runs) * steps);
  const double fraction_steps = static_cast<double>(steps_inside) / steps;
  const double fraction_3sigma = static_cast<double>(inside_3sigma) / components;
  std::printf(
      "[ metric ] NEES over %d runs × %d steps: mean %.3f (95%% bounds for N=%d: "
      "[%.3f, %.3f]); steps with run-mean inside: %.1f %%; components within 3σ: %.2f %%\n",
      runs, steps, mean_nees, runs, lower, upper, 100 * fraction_steps, 100 * fraction_3sigma);
  EXPECT_GT(mean_nees, lower);
  EXPECT_LT(mean_nees, upper);
  EXPECT_GT(fraction_steps, 0.85);
  EXPECT_GT(fraction_3sigma, 0.985);
  EXPECT_LT(fraction_3sigma, 0.9995);
}

TEST(Ekf, StepIsAllocationFreeAndRejectsBadInput) {
  const HillDynamics dynamics;
  SmallBodyEkf ekf(dynamics);
  const HillState x0 = circular_orbit_state(Eigen::Vector3d(0, 0, 750), Eigen::Vector3d::UnitX());
  ekf.initialize(0.0, x0, initial_covariance());
  const std::uint64_t before = heap_allocation_count();
  for (int k = 1; k <= 50; ++k) {
    ekf.propagate(10.0 * k, Eigen::Vector3d(1e-6, 0, 0));
    ekf.update(x0);
  }
  EXPECT_EQ(heap_allocation_count() - before, 0u);
  EXPECT_THROW(ekf.propagate(0.0), std::invalid_argument);
  EkfParameters bad;
  bad.measurement_noise(0, 0) = -1.0;
  EXPECT_THROW(SmallBodyEkf(dynamics, bad), std::invalid_argument);
}

}  // namespace
}  // namespace corvus::nav
