// Evaluation of a policy on the earth_imaging environment: per-episode metrics, aggregates with
// 95 % intervals, the summary table and the JSON record that `corvus eval` prints and writes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "policy/env/earth_imaging_env.hpp"
#include "policy/parallel/communicator.hpp"

namespace corvus::policy {

/// A policy flown by eval: chooses an action and ranks all actions (for the shield).
class EarthImagingPolicy {
 public:
  virtual ~EarthImagingPolicy() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode(std::uint64_t /*seed*/) {}
  /// Returns the action; writes a preference (higher = ranked higher) for every action.
  virtual int act(const EarthImagingEnv& env, std::span<double> preference) = 0;
};

/// The hand-written yardstick: image the preferred type in access, dump when the wheels run high,
/// charge when the battery runs low, otherwise charge.
std::unique_ptr<EarthImagingPolicy> make_baseline_policy();
/// Uniformly random actions from a generator seeded per episode.
std::unique_ptr<EarthImagingPolicy> make_random_policy();

struct EarthImagingEpisodeMetrics {
  std::uint64_t seed = 0;
  double episode_return = 0.0;
  int steps = 0;
  bool failed = false;
  FailureCause failure = FailureCause::none;
  std::vector<int> overrides_by_rule;  ///< indexed by shield state
  int imaging_opportunities = 0;       ///< decision steps that started in view
  int images_a = 0;
  int images_b = 0;
  int imaging_steps = 0;            ///< imaging-mode steps in view (images taken)
  double fsm_match_fraction = 0.0;  ///< images of the preferred type / images taken
  double mean_attitude_error_imaging = 0.0;
  double min_charge_fraction = 1.0;
  double max_wheel_speed_fraction = 0.0;
  double max_body_rate_rad_s = 0.0;
  int mode_switches = 0;
  int mode_switch_failures = 0;
  int passes = 0;
  double access_minutes_per_pass = 0.0;
  double images_a_per_pass = 0.0;
  double images_b_per_pass = 0.0;
  std::uint64_t trajectory_hash = 0;
};

/// Accumulates one episode's metrics step by step (eval and the sim node's mission summary).
class EarthImagingMetricsAccumulator {
 public:
  EarthImagingMetricsAccumulator(std::uint64_t seed, int rule_count, double decision_step_s,
                                 const sim::EarthImagingTelemetry& initial);
  void add(const EarthImagingStepInfo& info, const sim::EarthImagingTelemetry& after);
  EarthImagingEpisodeMetrics finish(std::uint64_t trajectory_hash) const;

 private:
  EarthImagingEpisodeMetrics m_;
  double step_minutes_ = 0.0;
  int matched_ = 0;
  double error_sum_ = 0.0;
  bool previous_in_access_ = false;
};

struct EarthImagingEvalResult {
  std::string policy;
  std::string site;
  bool shield_enabled = true;
  std::vector<std::string> rule_names;
  std::vector<EarthImagingEpisodeMetrics> episodes;
};

/// Runs `episodes` episodes with seeds seed, seed+1, ..., split over the ranks of `comm` (each
/// rank flies its share with its own env and policy; every rank returns all episodes in order).
/// `on_episode` (if set) is called after each episode this rank flies, with (done, total) of its
/// own share (parallel::run_shared).
EarthImagingEvalResult evaluate_earth_imaging(
    EarthImagingEnv& env, EarthImagingPolicy& policy, int episodes, std::uint64_t seed,
    parallel::Communicator& comm = parallel::single_process(),
    const std::function<void(int done, int total)>& on_episode = {});

/// One episode (also used by tests and benchmarks).
EarthImagingEpisodeMetrics run_earth_imaging_episode(EarthImagingEnv& env,
                                                     EarthImagingPolicy& policy,
                                                     std::uint64_t seed);

/// Mean, sample standard deviation and the half-width of the 95 % interval of the mean.
struct Aggregate {
  double mean = 0.0;
  double std = 0.0;
  double ci95 = 0.0;
};
Aggregate aggregate(std::span<const double> values);

/// The summary table (human-readable, fixed layout).
std::string format_earth_imaging_summary(const EarthImagingEvalResult& result);
/// The JSON record (per-episode and aggregate metrics).
std::string earth_imaging_eval_json(const EarthImagingEvalResult& result);

}  // namespace corvus::policy
