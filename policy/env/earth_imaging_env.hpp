// The earth_imaging in-process environment (seed paper 000): sim, shield and mode executive
// composed in the order the node graph runs them (DESIGN.md, "One decision step, as data").
// reset(seed) -> observation; step(action) -> observation, reward, terminated, truncated, info.
// Deterministic for a seed; no heap allocation per step after construction.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "nodes/executive/earth_imaging_executive.hpp"
#include "nodes/shield/earth_imaging_shield_inputs.hpp"
#include "policy/observation/earth_imaging_observation.hpp"
#include "sim/random.hpp"
#include "sim/scenarios/earth_imaging_mdp.hpp"
#include "sim/scenarios/earth_imaging_sim.hpp"

namespace corvus::policy {

/// Action names in index order (000 Sec. III: a0..a3), as policy files record them.
inline constexpr std::array<std::string_view, executive::imaging_mode_count>
    earth_imaging_action_names = {"image_a", "image_b", "charge", "momentum_dump"};

using FailureCause = sim::EarthImagingFailureCause;  // sim/scenarios/earth_imaging_mdp.hpp

/// What happened in one decision step (the eval metrics and the trainer's success stats).
struct EarthImagingStepInfo {
  std::int64_t step = 0;     ///< decision step k that this info describes
  int requested_action = 0;  ///< what the agent asked for
  int commanded_action = 0;  ///< after the shield
  int executed_action = 0;   ///< after the mode-switch failure model
  bool shield_override = false;
  int shield_state = -1;            ///< abstract state the shield classified (the rule)
  bool mode_switch = false;         ///< the executed mode differs from the previous one
  bool mode_switch_failed = false;  ///< a switch was attempted and failed (previous mode kept)
  bool in_access = false;           ///< the step started inside the viewing cone
  bool image_a = false;             ///< image A taken (eqs 2-3)
  bool image_b = false;
  executive::PreferredModes preferred;  ///< eq. 4 at the start of the step
  bool matched_preference = false;      ///< an image taken of the preferred type
  double attitude_error_norm = 0.0;     ///< epsilon_att of eq. 5 (end of the step)
  double mean_attitude_error_norm = 0.0;
  double reward = 0.0;
  FailureCause failure = FailureCause::none;
};

struct EarthImagingStepResult {
  std::span<const double, earth_imaging_observation_size> observation;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  const EarthImagingStepInfo* info = nullptr;
};

struct EarthImagingStepEnd {
  bool terminated = false;
  bool truncated = false;
};

/// The end of decision step k, after the sim integrated it under the executive's decision (the
/// request, shield, executive and access fields of `info` already filled): attitude errors,
/// reward (eqs 5-6), failure and the end of the episode. `steps_taken` counts this step. The
/// environment and the sim node both call it.
EarthImagingStepEnd finish_earth_imaging_step(const sim::EarthImagingSim& sim, int steps_taken,
                                              EarthImagingStepInfo& info);

struct EarthImagingEnvOptions {
  bool shield_enabled = true;
};

class EarthImagingEnv {
 public:
  static constexpr int action_count = executive::imaging_mode_count;

  /// `shield` is solved at construction from its spec (see nodes/shield).
  EarthImagingEnv(const sim::EarthImagingScenario& scenario, shield::Shield shield,
                  EarthImagingEnvOptions options);
  // The shield inputs refer to the shield member: the environment stays where it was built.
  EarthImagingEnv(const EarthImagingEnv&) = delete;
  EarthImagingEnv& operator=(const EarthImagingEnv&) = delete;

  std::span<const double, earth_imaging_observation_size> reset(std::uint64_t seed);

  /// `preference` ranks the actions for the post-posed shield (e.g. the policy's probabilities);
  /// empty means the request alone counts (any allowed action, lowest index first).
  EarthImagingStepResult step(int action, std::span<const double> preference = {});

  std::span<const double, earth_imaging_observation_size> observation() const {
    return observation_;
  }
  const EarthImagingStepInfo& info() const { return info_; }
  const sim::EarthImagingSim& sim() const { return sim_; }
  const shield::Shield& safety_shield() const { return shield_; }
  const executive::ImagingFsm& fsm() const { return executive_.fsm(); }
  /// Shield telemetry of the current state, in the spec's variable order.
  shield::Telemetry shield_telemetry() const;
  /// FNV-1a hash over every decision boundary's state and mode flown since reset.
  std::uint64_t trajectory_hash() const { return sim_.trajectory_hash(); }
  bool done() const { return done_; }
  int steps_taken() const { return steps_; }
  const sim::EarthImagingScenario& scenario() const { return sim_.scenario(); }

 private:
  void build_observation();

  sim::EarthImagingSim sim_;
  shield::Shield shield_;
  shield::EarthImagingShieldInputs shield_inputs_;
  EarthImagingEnvOptions options_;
  executive::EarthImagingExecutive executive_;
  EarthImagingObservationScales scales_;
  std::array<double, earth_imaging_observation_size> observation_{};
  EarthImagingStepInfo info_;
  int steps_ = 0;
  bool done_ = false;
};

using sim::earth_imaging_imaging_reward;  // eqs 5-6 (sim/scenarios/earth_imaging_mdp.hpp)

}  // namespace corvus::policy
