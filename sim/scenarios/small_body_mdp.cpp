#include "sim/scenarios/small_body_mdp.hpp"

#include "sim/small_body/mode_table.hpp"

namespace corvus::sim {

using small_body::SmallBodyAction;

std::string_view small_body_failure_name(SmallBodyFailureCause cause) {
  switch (cause) {
    case SmallBodyFailureCause::none:
      return "none";
    case SmallBodyFailureCause::battery_empty:
      return "battery_empty";
    case SmallBodyFailureCause::buffer_full:
      return "buffer_full";
    case SmallBodyFailureCause::collision:
      return "collision";
    case SmallBodyFailureCause::delta_v_exhausted:
      return "delta_v_exhausted";
  }
  return "unknown";
}

SmallBodyFailureCause small_body_failure_cause(const SmallBodyTelemetry& tm) {
  // Eq. 19's order: z == 0, b >= 1, |r| <= r_ast, ΔV >= ΔV_budget.
  if (tm.battery_empty) return SmallBodyFailureCause::battery_empty;
  if (tm.buffer_full) return SmallBodyFailureCause::buffer_full;
  if (tm.collision) return SmallBodyFailureCause::collision;
  if (tm.delta_v_exhausted) return SmallBodyFailureCause::delta_v_exhausted;
  return SmallBodyFailureCause::none;
}

SmallBodyRewardCounts small_body_reward_counts(const SmallBodyTelemetry& tm) {
  SmallBodyRewardCounts c;
  c.new_images = tm.new_images;
  c.new_downlinked_images = tm.new_downlinked_images;
  for (int j = 0; j < small_body::map_count; ++j) {
    c.new_map_points += tm.new_map_points[j];
    c.new_downlinked_map_points += tm.new_downlinked_map_points[j];
  }
  c.failed = tm.failed();
  return c;
}

double small_body_reward(int action, const SmallBodyRewardCounts& counts,
                         const SmallBodyRewardWeights& w, int target_count, int points_per_map) {
  // Eq. 18, case by case.
  if (counts.failed) return -w.failure;
  const double per_target = 1.0 / target_count;
  const double per_point = 1.0 / (3.0 * points_per_map);  // 1 / (3|M|)
  switch (static_cast<SmallBodyAction>(action)) {
    case SmallBodyAction::image:
      return w.image * per_target * counts.new_images;
    case SmallBodyAction::map:
      return w.map * per_point * counts.new_map_points;
    case SmallBodyAction::downlink:
      return w.image_downlink * per_target * counts.new_downlinked_images +
             w.map_downlink * per_point * counts.new_downlinked_map_points;
    default:
      return 0.0;
  }
}

SmallBodyStepOutcome small_body_step_outcome(const SmallBodySim& sim, int action,
                                             const SmallBodyRewardWeights& weights) {
  const SmallBodyTelemetry& tm = sim.telemetry();
  SmallBodyStepOutcome out;
  out.failure = small_body_failure_cause(tm);
  out.reward = small_body_reward(action, small_body_reward_counts(tm), weights);
  out.terminated = out.failure != SmallBodyFailureCause::none;
  out.truncated = !out.terminated && sim.time_s() >= sim.scenario().horizon_s - 1e-9;
  return out;
}

}  // namespace corvus::sim
