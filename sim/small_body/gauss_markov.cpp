#include "sim/small_body/gauss_markov.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace corvus::sim::small_body {

SecondOrderGaussMarkov::SecondOrderGaussMarkov(double sigma, double natural_frequency_rad_s)
    : sigma_(sigma), natural_frequency_rad_s_(natural_frequency_rad_s) {
  if (!(sigma >= 0.0) || !(natural_frequency_rad_s > 0.0)) {
    throw std::invalid_argument("SecondOrderGaussMarkov: need sigma >= 0 and omega0 > 0");
  }
}

void SecondOrderGaussMarkov::reset_stationary(Random& rng) {
  // P∞ = diag(s², ω0² s²).
  value_ = sigma_ * rng.normal();
  rate_ = natural_frequency_rad_s_ * sigma_ * rng.normal();
}

double SecondOrderGaussMarkov::advance(double dt_s, Random& rng) {
  if (!(dt_s >= 0.0)) throw std::invalid_argument("SecondOrderGaussMarkov: dt must be >= 0");
  // ζ = 1/√2: a = ζ ω0 = ω_d = ω0 / √2, ω0² = 2a².
  const double a = natural_frequency_rad_s_ / std::numbers::sqrt2;
  const double decay = std::exp(-a * dt_s);
  const double c = std::cos(a * dt_s), s = std::sin(a * dt_s);
  // Φ = e^{−aΔt} [c + s, s/a; −2a s, c − s].
  const double phi11 = decay * (c + s), phi12 = decay * s / a;
  const double phi21 = -decay * 2.0 * a * s, phi22 = decay * (c - s);
  // Q = P∞ − Φ P∞ Φᵀ with P∞ = s² diag(1, 2a²).
  const double var_b = sigma_ * sigma_;
  const double var_rate = 2.0 * a * a * var_b;
  const double q11 = var_b - (phi11 * phi11 * var_b + phi12 * phi12 * var_rate);
  const double q12 = -(phi11 * phi21 * var_b + phi12 * phi22 * var_rate);
  const double q22 = var_rate - (phi21 * phi21 * var_b + phi22 * phi22 * var_rate);
  // Cholesky factor of the 2×2 Q (guarded against rounding for tiny Δt).
  const double l11 = std::sqrt(std::max(q11, 0.0));
  const double l21 = l11 > 0.0 ? q12 / l11 : 0.0;
  const double l22 = std::sqrt(std::max(q22 - l21 * l21, 0.0));
  const double n1 = rng.normal(), n2 = rng.normal();
  const double value = phi11 * value_ + phi12 * rate_ + l11 * n1;
  const double rate = phi21 * value_ + phi22 * rate_ + l21 * n1 + l22 * n2;
  value_ = value;
  rate_ = rate;
  return value_;
}

NavMeasurementErrorModel::NavMeasurementErrorModel(const NavErrorParameters& parameters,
                                                   std::uint64_t seed)
    : parameters_(parameters) {
  const NavErrorParameters& p = parameters;
  if (!(p.position_sigma_m >= 0.0) || !(p.velocity_sigma_m_s >= 0.0) ||
      !(p.position_walk_bound_m >= 0.0) || !(p.velocity_walk_bound_m_s >= 0.0) ||
      !(p.walk_bound_sigmas > 0.0) || !(p.walk_natural_frequency_rad_s > 0.0)) {
    throw std::invalid_argument(
        "NavMeasurementErrorModel: sigmas and walk bounds must be >= 0, walk_bound_sigmas and "
        "the walk natural frequency > 0");
  }
  white_sigma_ << p.position_sigma_m, p.position_sigma_m, p.position_sigma_m, p.velocity_sigma_m_s,
      p.velocity_sigma_m_s, p.velocity_sigma_m_s;
  const HillState s = walk_sigma();
  for (int i = 0; i < 6; ++i) {
    walks_[i] = SecondOrderGaussMarkov(s[i], p.walk_natural_frequency_rad_s);
  }
  reseed(seed);
}

void NavMeasurementErrorModel::reseed(std::uint64_t seed) {
  rng_.reseed(seed);
  for (auto& walk : walks_) walk.reset_stationary(rng_);
  white_.setZero();
}

HillState NavMeasurementErrorModel::sample(double dt_s) {
  HillState error;
  for (int i = 0; i < 6; ++i) {
    white_[i] = white_sigma_[i] * rng_.normal();
    error[i] = white_[i] + walks_[i].advance(dt_s, rng_);
  }
  return error;
}

HillState NavMeasurementErrorModel::walk() const {
  HillState b;
  for (int i = 0; i < 6; ++i) b[i] = walks_[i].value();
  return b;
}

Eigen::Matrix<double, 6, 6> NavMeasurementErrorModel::white_noise_covariance() const {
  return white_sigma_.cwiseProduct(white_sigma_).asDiagonal();
}

Eigen::Matrix<double, 6, 6> NavMeasurementErrorModel::total_error_covariance() const {
  const HillState s = walk_sigma();
  return (white_sigma_.cwiseProduct(white_sigma_) + s.cwiseProduct(s)).asDiagonal();
}

HillState NavMeasurementErrorModel::walk_sigma() const {
  HillState s;
  const double k = parameters_.walk_bound_sigmas;
  s << parameters_.position_walk_bound_m / k, parameters_.position_walk_bound_m / k,
      parameters_.position_walk_bound_m / k, parameters_.velocity_walk_bound_m_s / k,
      parameters_.velocity_walk_bound_m_s / k, parameters_.velocity_walk_bound_m_s / k;
  return s;
}

}  // namespace corvus::sim::small_body
