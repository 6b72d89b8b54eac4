#include "sim/scenarios/low_thrust_sim.hpp"

#include <stdexcept>

namespace corvus::sim {

using low_thrust::SpacecraftState;

LowThrustSim::LowThrustSim(const LowThrustScenario& scenario) : scenario_(scenario) {
  reset(0);
}

void LowThrustSim::reset(std::uint64_t seed) {
  telemetry_ = LowThrustTelemetry{};
  telemetry_.state = {scenario_.earth_position, scenario_.earth_velocity, 1.0};
  telemetry_.max_impulse =
      low_thrust::max_impulse(scenario_.max_thrust, 1.0, scenario_.segment_time());
  record_ = LowThrustStepRecord{};
  state_noise_.reseed(derive_stream_seed(seed, low_thrust::state_noise_stream));
  control_errors_.reseed(derive_stream_seed(seed, low_thrust::control_error_stream));
  missed_ = low_thrust::MissedThrust{};
  const LowThrustEnvironment e = scenario_.environment;
  if (e == LowThrustEnvironment::missed_thrust || e == LowThrustEnvironment::missed_thrusts) {
    Random rng(derive_stream_seed(seed, low_thrust::missed_thrust_stream));
    missed_ = low_thrust::draw_missed_thrust(
        scenario_.segments, e == LowThrustEnvironment::missed_thrusts, scenario_.mte_probability,
        scenario_.mte_max_steps, rng);
  }
  hash_.reset();
  add_boundary_to_hash();
}

void LowThrustSim::add_boundary_to_hash() {
  hash_.add(telemetry_.step);
  hash_.add(telemetry_.state.position);
  hash_.add(telemetry_.state.velocity);
  hash_.add(telemetry_.state.mass);
}

void LowThrustSim::advance(const Eigen::Vector3d& commanded) {
  if (done()) throw std::logic_error("low_thrust sim: advance() after step N; call reset()");
  if (!commanded.allFinite())
    throw std::invalid_argument("low_thrust sim: the commanded impulse is not finite");
  const auto k = static_cast<int>(telemetry_.step);
  const SpacecraftState& s = telemetry_.state;
  LowThrustStepRecord& r = record_;
  r = LowThrustStepRecord{};
  r.step = k;
  r.commanded = commanded;
  r.max_impulse = telemetry_.max_impulse;
  r.mass_before = s.mass;
  // The control actually applied: eqs 21-22, or nothing in a missed-thrust event.
  r.missed_thrust = missed_.misses(k);
  if (r.missed_thrust) {
    r.applied.setZero();
  } else if (scenario_.environment == LowThrustEnvironment::control) {
    r.applied = low_thrust::draw_perturbed_impulse(commanded, scenario_.euler_sigma_rad,
                                                   scenario_.magnitude_sigma, control_errors_);
  } else {
    r.applied = commanded;
  }
  SpacecraftState next = low_thrust::impulse_and_coast(s, r.applied, scenario_.exhaust_velocity,
                                                       scenario_.segment_time());
  // Eq. 17: unmodelled dynamics at t_{k+1}, k + 1 ∈ (0, N].
  if (scenario_.environment == LowThrustEnvironment::state)
    low_thrust::add_gaussian_noise(next.position, next.velocity, scenario_.position_sigma,
                                   scenario_.velocity_sigma, state_noise_);
  telemetry_.step = k + 1;
  telemetry_.time = (k + 1) * scenario_.segment_time();
  telemetry_.state = next;
  telemetry_.max_impulse =
      low_thrust::max_impulse(scenario_.max_thrust, next.mass, scenario_.segment_time());
  r.mass_after = next.mass;
  r.position_after = next.position;
  hash_.add(r.applied);
  add_boundary_to_hash();
  if (k + 1 == scenario_.segments) {
    // Eqs 11-14 at t_f.
    r.final = true;
    r.rendezvous = low_thrust::final_impulse(next, scenario_.mars_velocity, telemetry_.max_impulse,
                                             scenario_.exhaust_velocity);
    r.mass_after = r.rendezvous.final_state.mass;
    hash_.add(r.rendezvous.delta_v);
  }
}

}  // namespace corvus::sim
