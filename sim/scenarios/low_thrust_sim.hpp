// The low_thrust simulator (seed paper 002, eqs 7-22): the spacecraft from Earth's state with
// m = m̄ through N segments of eq. 10, under the uncertainty models of the scenario's environment
// that act on the dynamics (state noise after each segment, control errors, missed thrust), and
// the final rendezvous impulse of eqs 11-14 at step N. Observation noise is navigation's. Each
// model draws from its own stream of the episode seed. No allocation per step.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "sim/low_thrust/sims_flanagan.hpp"
#include "sim/low_thrust/uncertainty.hpp"
#include "sim/random.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::sim {

/// The boundary of step k (t_k = k t_f / N).
struct LowThrustTelemetry {
  std::int64_t step = 0;
  double time = 0.0;                  ///< t_k (non-dimensional)
  low_thrust::SpacecraftState state;  ///< s_k; at step N, the state before the final impulse
  double max_impulse = 0.0;           ///< ΔV_max,k of eq. 8 at m_k
};

/// What the step k → k+1 did.
struct LowThrustStepRecord {
  std::int64_t step = 0;                                ///< k
  Eigen::Vector3d commanded = Eigen::Vector3d::Zero();  ///< a_k (the executive's impulse)
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();    ///< u_k (eqs 21-22, zero in an MTE)
  bool missed_thrust = false;
  double max_impulse = 0.0;           ///< ΔV_max,k
  double mass_before = 0.0;           ///< m_k
  double mass_after = 0.0;            ///< m_{k+1}, or m_f after the final impulse at k+1 = N
  Eigen::Vector3d position_after = Eigen::Vector3d::Zero();  ///< r_{k+1}
  bool final = false;                 ///< k + 1 = N: the final impulse was applied
  low_thrust::Rendezvous rendezvous;  ///< the final impulse and state (when final)
};

class LowThrustSim {
 public:
  explicit LowThrustSim(const LowThrustScenario& scenario);

  /// The episode of `seed`: Earth's state with m = 1 at t = 0; the environment's missed-thrust
  /// event drawn from its stream (none outside the MTE environments).
  void reset(std::uint64_t seed);
  /// Replaces the episode's missed-thrust event (a fault injected on /fault/thruster).
  void set_missed_thrust(const low_thrust::MissedThrust& m) { missed_ = m; }
  /// Step k → k+1 on the commanded impulse a_k (eq. 10 under the environment's models). Throws
  /// std::logic_error after step N, std::invalid_argument for a non-finite impulse.
  void advance(const Eigen::Vector3d& commanded);

  const LowThrustTelemetry& telemetry() const { return telemetry_; }
  const LowThrustStepRecord& last_step() const { return record_; }
  const low_thrust::MissedThrust& missed_thrust() const { return missed_; }
  bool done() const { return telemetry_.step >= scenario_.segments; }
  const LowThrustScenario& scenario() const { return scenario_; }
  /// ε of eq. 26 (eq. 37 lowers it during training).
  void set_terminal_tolerance(double epsilon) { scenario_.terminal_tolerance = epsilon; }
  /// FNV-1a hash over every boundary's state and every impulse applied since reset.
  std::uint64_t trajectory_hash() const { return hash_.value(); }

 private:
  void add_boundary_to_hash();

  LowThrustScenario scenario_;
  LowThrustTelemetry telemetry_;
  LowThrustStepRecord record_;
  low_thrust::MissedThrust missed_;
  Random state_noise_;
  Random control_errors_;
  TrajectoryHash hash_;
};

}  // namespace corvus::sim
