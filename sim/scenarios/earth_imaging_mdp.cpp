#include "sim/scenarios/earth_imaging_mdp.hpp"

namespace corvus::sim {

EarthImagingStepOutcome earth_imaging_step_outcome(const EarthImagingSim& sim, int steps_taken,
                                                   bool in_access, bool imaging,
                                                   bool preferred_type) {
  const EarthImagingScenario& s = sim.scenario();
  const EarthImagingTelemetry& tm = sim.telemetry();
  EarthImagingStepOutcome out;
  out.attitude_error_norm = tm.attitude_error_norm;
  out.mean_attitude_error_norm = tm.mean_attitude_error_norm;
  // Eqs 5-6: f/N * 1/(1 + eps_att^2) for an image in view; the penalty on failure.
  out.reward = earth_imaging_imaging_reward(in_access, imaging, preferred_type,
                                            out.attitude_error_norm, sim.access_steps_per_episode(),
                                            s.reward_preferred_factor, s.reward_other_factor);
  if (tm.wheel_overspeed || tm.battery_empty) {
    out.failure = tm.wheel_overspeed ? EarthImagingFailureCause::wheel_overspeed
                                     : EarthImagingFailureCause::battery_empty;
    out.reward = s.reward_failure_penalty;
    out.terminated = true;
  }
  out.truncated = !out.terminated && steps_taken >= s.episode_steps;
  return out;
}

}  // namespace corvus::sim
