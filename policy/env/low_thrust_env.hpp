// The low_thrust in-process environment (seed paper 002): the sim, navigation, shield and
// executive components (nodes/scenario_components.hpp, LowThrustComponents) stepped by the
// in-process runner; the agent stands where the policy node does. reset(seed) -> the observation
// of eq. 15; step(action) -> observation, reward (eq. 23), terminated (step N), info. The action
// is the network's, in [−1, 1]³, scaled to [−ΔV_max,k, ΔV_max,k]³ at the observed mass (eq. 9).
// The shield (eq. 8's thrust limiter) is off by default, as in the paper's protocol.
// Deterministic for a seed; no heap allocation per step after construction.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "nodes/scenario_components.hpp"
#include "policy/env/in_process_runner.hpp"
#include "policy/observation/low_thrust_observation.hpp"
#include "sim/scenarios/low_thrust_mdp.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::policy {

struct LowThrustStepResult {
  std::span<const double, low_thrust_observation_size> observation;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  const sim::LowThrustStepInfo* info = nullptr;
};

struct LowThrustEnvOptions {
  LowThrustEnvOptions() = default;
  LowThrustEnvOptions(bool shield,  // NOLINT(google-explicit-constructor): {shield, fault}
                      std::optional<sim::low_thrust::MissedThrust> fault = std::nullopt)
      : shield_enabled(shield), missed_thrust_fault(fault) {}

  bool shield_enabled = false;  // the paper flies no shield
  /// A missed-thrust event injected as a fault in every episode: the ground component's scripted
  /// fault, handed to the sim component as the graph's /fault/thruster carries it.
  std::optional<sim::low_thrust::MissedThrust> missed_thrust_fault;
};

class LowThrustEnv {
 public:
  LowThrustEnv(const sim::LowThrustScenario& scenario, LowThrustEnvOptions options);
  LowThrustEnv(const LowThrustEnv&) = delete;
  LowThrustEnv& operator=(const LowThrustEnv&) = delete;

  std::span<const double, low_thrust_observation_size> reset(std::uint64_t seed);
  /// Throws std::logic_error after the episode ended, std::invalid_argument for a non-finite
  /// action.
  LowThrustStepResult step(std::span<const double, low_thrust_action_size> action);

  std::span<const double, low_thrust_observation_size> observation() const { return observation_; }
  const sim::LowThrustStepInfo& info() const { return runner_.sim().info(); }
  const sim::LowThrustSim& sim() const { return runner_.sim().world(); }
  const sim::LowThrustScenario& scenario() const { return runner_.sim().scenario_config(); }
  std::uint64_t trajectory_hash() const { return sim().trajectory_hash(); }
  bool done() const { return runner_.sim().done(); }
  /// ε of eq. 26 from the next step on (eq. 37's schedule during training).
  void set_terminal_tolerance(double epsilon) {
    runner_.sim().world().set_terminal_tolerance(epsilon);
  }
  int steps_taken() const { return runner_.sim().steps_taken(); }
  /// The thruster faults the sim took (the summary's record).
  const std::vector<sim::low_thrust::InjectedMissedThrust>& faults() const {
    return runner_.sim().faults();
  }

 private:
  void build_observation();

  InProcessRunner<LowThrustComponents> runner_;
  std::array<double, low_thrust_observation_size> observation_{};
};

}  // namespace corvus::policy
