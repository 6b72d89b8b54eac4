// Evaluation of a policy on the small_body environment (seed paper 001, Sec. IV.C-IV.E): the rows
// of Tables 7 and 8 per episode (reward, ΔV, images collected and downlinked, map points collected
// and downlinked per local solar time), failures by cause, shield overrides by rule, and the
// summary table and JSON record that `corvus eval --scenario small_body` prints and writes.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "policy/env/small_body_env.hpp"

namespace corvus::policy {

/// A policy flown by eval: chooses an action and ranks all actions (for the shield).
class SmallBodyPolicy {
 public:
  virtual ~SmallBodyPolicy() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode(std::uint64_t /*seed*/) {}
  /// Returns the action; writes a preference (higher = ranked higher) for every action.
  virtual int act(const SmallBodyEnv& env, std::span<double> preference) = 0;
};

/// The scripted yardstick (not learned): charge below half charge, downlink whenever a window is
/// open and data are stored, stop collecting above 85 % buffer, map at a mapping station while
/// the map's region under the spacecraft is unfinished, otherwise move (when the 8000-s rule
/// allows) one grid step toward the least-finished (map, region) station, and image the nearest
/// target when it is near the sub-spacecraft point; charge when nothing else applies.
std::unique_ptr<SmallBodyPolicy> make_small_body_baseline_policy();
/// Uniformly random actions from a generator seeded per episode.
std::unique_ptr<SmallBodyPolicy> make_small_body_random_policy();
/// Loads a policy file and checks it against `env` (scenario, observation names and order,
/// action names, head); errors name the file and field.
std::unique_ptr<SmallBodyPolicy> make_small_body_network_policy(const std::string& path,
                                                                const SmallBodyEnv& env,
                                                                bool deterministic = true);

struct SmallBodyEpisodeMetrics {
  std::uint64_t seed = 0;
  double episode_return = 0.0;
  int steps = 0;
  double days = 0.0;  ///< sim time flown
  bool failed = false;
  SmallBodyFailureCause failure = SmallBodyFailureCause::none;
  std::vector<int> overrides_by_rule;  ///< indexed by shield state
  std::vector<int> action_counts;      ///< steps flown per action (after the shield)
  double delta_v_m_s = 0.0;
  int images_collected = 0;
  int images_downlinked = 0;
  /// Map points per map, in Table 7's order: 6 PM, 2 PM, 10 AM local solar time.
  std::array<int, sim::small_body::map_count> map_collected{};
  std::array<int, sim::small_body::map_count> map_downlinked{};
  int waypoint_changes = 0;
  int moves_refused = 0;  ///< moves flown as holds (the 8000-s rule)
  int navigation_updates = 0;
  double mean_position_error_m = 0.0;  ///< |r observed − r true| averaged over the boundaries
  double max_position_error_m = 0.0;
  double min_charge_fraction = 1.0;
  double max_buffer_fraction = 0.0;
  std::uint64_t trajectory_hash = 0;
};

/// Accumulates one episode's metrics step by step (eval, and a sim node's mission summary).
class SmallBodyMetricsAccumulator {
 public:
  SmallBodyMetricsAccumulator(std::uint64_t seed, int rule_count, int action_count,
                              const sim::SmallBodyTelemetry& initial);
  void add(const SmallBodyStepInfo& info, const sim::SmallBodyTelemetry& after);
  SmallBodyEpisodeMetrics finish(std::uint64_t trajectory_hash) const;

 private:
  SmallBodyEpisodeMetrics m_;
  double error_sum_ = 0.0;
};

struct SmallBodyEvalResult {
  std::string policy;
  std::string observation;  ///< the mdp.observation variant
  bool navigation_action = false;
  bool shield_enabled = true;
  std::vector<std::string> rule_names;
  std::vector<std::string> action_names;
  std::vector<SmallBodyEpisodeMetrics> episodes;
};

/// One episode (also used by tests and benchmarks).
SmallBodyEpisodeMetrics run_small_body_episode(SmallBodyEnv& env, SmallBodyPolicy& policy,
                                               std::uint64_t seed);
/// Runs `episodes` episodes with seeds seed, seed+1, ...
SmallBodyEvalResult evaluate_small_body(SmallBodyEnv& env, SmallBodyPolicy& policy, int episodes,
                                        std::uint64_t seed);

/// The summary table: Table 7's rows first (mean ± std, and the 95 % interval of the mean), then
/// the bookkeeping, failures by cause, overrides by rule and the trajectory hash.
std::string format_small_body_summary(const SmallBodyEvalResult& result);
/// The JSON record (per-episode and aggregate metrics).
std::string small_body_eval_json(const SmallBodyEvalResult& result);

}  // namespace corvus::policy
