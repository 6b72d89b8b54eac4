// Measurement error model of the navigation measurements (Herrmann & Schaub 2024, Sec. II.E and
// Table 2; in the paper Basilisk's simpleNav module, "a second-order Gauss–Markov error model").
//
// The paper gives, per axis, "the standard deviations for the white noise component of the
// measurement error model and the walk bounds of the Gauss–Markov process" (Table 2: position
// σ = 5 m, walk bound 1 m; velocity σ = 0.001 m/s, walk bound 0.001 m/s). Here each of the six
// components of the error δx = [δr; δv] is
//     δx_i = w_i + b_i,    w_i ~ N(0, σ_i²) white, drawn anew at every measurement,
// and b_i is a stationary second-order Gauss–Markov process (Brown & Hwang, Introduction to Random
// Signals and Applied Kalman Filtering, 4th ed., Sec. 2.9):
//     b̈ + √2 ω0 ḃ + ω0² b = √(2√2 ω0³) s η(t),    η unit white noise,
// with power spectral density 2√2 ω0³ s² / (ω⁴ + ω0⁴), variance s², var ḃ = ω0² s², and
// autocorrelation R(τ) = s² e^{−a|τ|} (cos aτ + sin a|τ|), a = ω0 / √2.
// It is discretised exactly: z = [b; ḃ], z_{k+1} = Φ(Δt) z_k + q_k with Φ = exp(F Δt) and
// cov q_k = P∞ − Φ P∞ Φᵀ (P∞ = diag(s², ω0² s²) the stationary covariance), so the process is
// stationary for any (also varying) measurement interval, and it starts from P∞.
//
// Not in the paper, chosen here: the walk bound is taken as the walk's 3σ (s = bound / 3, so the
// walk stays within its bound 99.7 % of the time — the Basilisk walk is kept near its bound by a
// soft reflection instead), and ω0 = 1e-3 rad/s (1/a ≈ 1400 s: the walk barely changes within one
// 1000-s navigation update and decorrelates over a few decision steps).
//
// The model owns its seeded generator (sim/random.hpp); a run is reproducible for a seed.
// No allocation per sample.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "sim/random.hpp"
#include "sim/small_body/hill_dynamics.hpp"

namespace corvus::sim::small_body {

/// Stream number of the navigation measurement errors for derive_stream_seed (sim/random.hpp).
inline constexpr std::uint64_t nav_measurement_stream = 0x101;

struct NavErrorParameters {
  double position_sigma_m = 5.0;               // Table 2: σ, position 5 m
  double velocity_sigma_m_s = 0.001;           // Table 2: σ, velocity 0.001 m/s
  double position_walk_bound_m = 1.0;          // Table 2: walk bound, position 1 m
  double velocity_walk_bound_m_s = 0.001;      // Table 2: walk bound, velocity 0.001 m/s
  double walk_bound_sigmas = 3.0;              // chosen: bound = 3 s (see above)
  double walk_natural_frequency_rad_s = 1e-3;  // chosen: ω0 (see above)
};

/// One scalar second-order Gauss–Markov process (see the file comment).
class SecondOrderGaussMarkov {
 public:
  SecondOrderGaussMarkov() = default;
  /// Throws std::invalid_argument unless sigma ≥ 0 and ω0 > 0.
  SecondOrderGaussMarkov(double sigma, double natural_frequency_rad_s);

  double sigma() const { return sigma_; }
  double natural_frequency_rad_s() const { return natural_frequency_rad_s_; }
  double value() const { return value_; }
  double rate() const { return rate_; }

  /// Draws the state from the stationary distribution N(0, P∞).
  void reset_stationary(Random& rng);
  /// Advances by dt ≥ 0 (exact discretisation) and returns the new value.
  double advance(double dt_s, Random& rng);

 private:
  double sigma_ = 0.0;
  double natural_frequency_rad_s_ = 1.0;
  double value_ = 0.0;
  double rate_ = 0.0;
};

/// simpleNav-style error of a position/velocity measurement in the Hill frame.
class NavMeasurementErrorModel {
 public:
  /// Throws std::invalid_argument for negative sigmas or bounds, or a non-positive ω0 or
  /// walk_bound_sigmas.
  explicit NavMeasurementErrorModel(const NavErrorParameters& parameters = {},
                                    std::uint64_t seed = 0);

  const NavErrorParameters& parameters() const { return parameters_; }

  /// Restarts the generator from `seed` and draws a stationary walk state.
  void reseed(std::uint64_t seed);

  /// Advances the walks by dt_s (the time since the previous measurement, ≥ 0), draws new white
  /// noise and returns the total error δx = w + b.
  HillState sample(double dt_s);
  /// A measurement y = x_true + δx (h(x) = x, H = I, Sec. II.E).
  HillState measure(const HillState& truth, double dt_s) { return truth + sample(dt_s); }

  /// Components of the last sample: the walk b and the white noise w.
  HillState walk() const;
  const HillState& white() const { return white_; }

  /// diag(σ_i²): the covariance of the white part (the R of the EKF, eqs. 12 and 14).
  Eigen::Matrix<double, 6, 6> white_noise_covariance() const;
  /// diag(σ_i² + s_i²): the stationary covariance of the total error.
  Eigen::Matrix<double, 6, 6> total_error_covariance() const;
  /// The walk standard deviations s_i = bound_i / walk_bound_sigmas.
  HillState walk_sigma() const;

 private:
  NavErrorParameters parameters_;
  HillState white_sigma_;
  Random rng_;
  SecondOrderGaussMarkov walks_[6];
  HillState white_ = HillState::Zero();
};

}  // namespace corvus::sim::small_body
