// The end of an earth_imaging decision step as the scenario defines it (seed paper 000, Sec. IV):
// the reward of eqs. 5-6, the failures that end an episode, and the horizon. Computed once, here;
// the in-process environment and the sim node both book their steps with it.
#pragma once

#include <cstdint>

#include "sim/scenarios/earth_imaging_sim.hpp"

namespace corvus::sim {

enum class EarthImagingFailureCause : std::uint8_t {
  none = 0,
  wheel_overspeed = 1,
  battery_empty = 2,
};

/// Eqs 5-6 of 000 for a step without failure: f/N * 1/(1 + eps_att^2) when an image is taken in
/// view (f = preferred_factor if it is the preferred type, else other_factor), otherwise 0.
/// N is the number of decision steps of the episode in view (at least 1).
inline double earth_imaging_imaging_reward(bool in_access, bool imaging, bool preferred_type,
                                           double attitude_error_norm, int access_steps,
                                           double preferred_factor, double other_factor) {
  if (!in_access || !imaging) return 0.0;
  const double f = preferred_type ? preferred_factor : other_factor;
  const int n = access_steps > 0 ? access_steps : 1;
  return f / n / (1.0 + attitude_error_norm * attitude_error_norm);
}

/// What the step that `sim` just integrated earned and whether it ended the episode.
struct EarthImagingStepOutcome {
  double attitude_error_norm = 0.0;  ///< epsilon_att of eq. 5 (end of the step)
  double mean_attitude_error_norm = 0.0;
  double reward = 0.0;
  EarthImagingFailureCause failure = EarthImagingFailureCause::none;
  bool terminated = false;
  bool truncated = false;
};

/// The step began inside the viewing cone (`in_access`), flew an imaging mode (`imaging`) and
/// took the preferred type (`preferred_type`); `steps_taken` counts this step. A failure (a wheel
/// over its speed limit, an empty battery) costs the scenario's penalty and terminates; the
/// episode is truncated after episode_steps.
EarthImagingStepOutcome earth_imaging_step_outcome(const EarthImagingSim& sim, int steps_taken,
                                                   bool in_access, bool imaging,
                                                   bool preferred_type);

}  // namespace corvus::sim
