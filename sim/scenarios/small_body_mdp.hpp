// The end of a small_body decision step as the scenario defines it (seed paper 001, Sec. II.J):
// the reward of eq. 18, the failures of eq. 19 and the 7-day horizon. Computed once, here; the
// in-process environment and the sim node both book their steps with it.
#pragma once

#include <cstdint>
#include <string_view>

#include "sim/scenarios/small_body_sim.hpp"
#include "sim/small_body/science_maps.hpp"

namespace corvus::sim {

/// The constants of eq. 18; Sec. IV.C evaluates A = B = C = D = 0.25, F = 1.
struct SmallBodyRewardWeights {
  double image = 0.25;           ///< A: imaging
  double map = 0.25;             ///< B: mapping
  double image_downlink = 0.25;  ///< C: image downlink
  double map_downlink = 0.25;    ///< D: map downlink
  double failure = 1.0;          ///< F: the failure penalty (the reward is −F)
};

/// The eq. 19 condition that ended an episode (the first that holds, in eq. 19's order).
enum class SmallBodyFailureCause : std::uint8_t {
  none = 0,
  battery_empty = 1,      ///< z == 0
  buffer_full = 2,        ///< b >= 1
  collision = 3,          ///< |ᴼr| <= r_ast
  delta_v_exhausted = 4,  ///< ΔV >= ΔV_budget
};
inline constexpr int small_body_failure_cause_count = 5;
std::string_view small_body_failure_name(SmallBodyFailureCause cause);
SmallBodyFailureCause small_body_failure_cause(const SmallBodyTelemetry& telemetry);

/// The H-term sums of eq. 18 over one step (eq. 20: false at i, true at i + 1).
struct SmallBodyRewardCounts {
  int new_images = 0;                 ///< Σ_j H(c_j)
  int new_map_points = 0;             ///< Σ_j Σ_k H(m_jk)
  int new_downlinked_images = 0;      ///< Σ_j H(d_j)
  int new_downlinked_map_points = 0;  ///< Σ_j Σ_k H(f_jk)
  bool failed = false;                ///< eq. 19
};
SmallBodyRewardCounts small_body_reward_counts(const SmallBodyTelemetry& telemetry);

/// Eq. 18 for the action flown: −F on failure; else A/|T| Σ H(c_j) for image, B/(3|M|) Σ H(m_jk)
/// for map, C/|T| Σ H(d_j) + D/(3|M|) Σ H(f_jk) for downlink, 0 otherwise. |T| = 10 targets,
/// |M| = 500 points per map (Sec. II.B).
double small_body_reward(int action, const SmallBodyRewardCounts& counts,
                         const SmallBodyRewardWeights& weights,
                         int target_count = small_body::imaging_target_count,
                         int points_per_map = small_body::map_point_count);

/// What the step that `sim` just flew (action `action`) earned and whether it ended the episode.
struct SmallBodyStepOutcome {
  double reward = 0.0;
  SmallBodyFailureCause failure = SmallBodyFailureCause::none;
  bool terminated = false;  ///< eq. 19
  bool truncated = false;   ///< the horizon
};
SmallBodyStepOutcome small_body_step_outcome(const SmallBodySim& sim, int action,
                                             const SmallBodyRewardWeights& weights);

}  // namespace corvus::sim
