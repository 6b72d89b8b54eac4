// Evaluation of a policy on the small_body environment (seed paper 001, Sec. IV.C-IV.F): the rows
// of Tables 7 and 8 per episode (reward, ΔV, images collected and downlinked, map points collected
// and downlinked per local solar time), failures by cause, shield overrides by rule, the downlink
// bookkeeping of each DSN window (the Sec. IV.D outage drill, Fig. 12), the policy's action
// probabilities by decade of ||diag P|| (Sec. IV.F, Fig. 16), and the summary table and JSON
// record that `corvus eval --scenario small_body` prints and writes.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "policy/env/small_body_env.hpp"
#include "policy/parallel/communicator.hpp"

namespace corvus::policy {

/// A policy flown by eval: chooses an action and ranks all actions (for the shield).
class SmallBodyPolicy {
 public:
  virtual ~SmallBodyPolicy() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode(std::uint64_t /*seed*/) {}
  /// Returns the action; writes a preference (higher = ranked higher) for every action.
  virtual int act(const SmallBodyEnv& env, std::span<double> preference) = 0;
  /// True when the preference act() writes is the policy's action distribution (a network
  /// policy's softmax), which the Fig. 12 / Fig. 16 bookkeeping averages.
  virtual bool preference_is_probability() const { return false; }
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

// ----------------------------------------------------------------------------- Sec. IV.D

/// Parses `--outage STATION:START_S:DURATION_S` (STATION canberra, goldstone, madrid or all, any
/// case; sim seconds, START_S >= 0, DURATION_S > 0) into [start, start + duration). Throws
/// config::ConfigError, one line naming the option and the value.
sim::DsnOutage parse_small_body_outage(std::string_view spec);
/// `--remove-window N` (Sec. IV.D: "a DSN outage is simulated by simply removing the third
/// downlink opportunity"): an outage of all stations over exactly window N (1-based) of the
/// prescribed schedule `prescribed`. Throws config::ConfigError unless 1 <= N <= its windows.
sim::DsnOutage small_body_window_outage(const sim::small_body::DsnSchedule& prescribed, int n);
/// "canberra+madrid", "all" or "none".
std::string small_body_station_names(sim::small_body::StationMask stations);

/// One prescribed downlink window of an episode as flown. Decision boundaries fall where the
/// mode durations put them, not on the window's edges, so the buffer is read at the boundaries
/// that bracket the window: the last at or before its start and the first at or after its end.
/// Data are downlinked only inside an available window and a step (≤ 4000 s) is far shorter than
/// the gap between windows (76,400 s nominal), so `downlinked_bits`, summed over the steps that
/// overlap the window, is exactly what went down inside it.
struct SmallBodyWindowMetrics {
  int window = 0;  ///< 1-based index in the schedule
  double start_s = 0.0;
  double end_s = 0.0;
  sim::small_body::StationMask stations = 0;  ///< serving it after the outages (0: removed)
  bool reached = false;                       ///< the episode flew to the window's start
  bool completed = false;  ///< ... and past its end (else `after` is the last boundary flown)
  double before_s = 0.0;   ///< the last boundary at or before start_s
  std::int64_t stored_bits_before = 0;
  double after_s = 0.0;  ///< the first boundary at or after end_s
  std::int64_t stored_bits_after = 0;
  std::int64_t downlinked_bits = 0;  ///< over the steps that overlap the window
  int decisions = 0;                 ///< decision boundaries in [start_s, end_s)
  int downlink_decisions = 0;        ///< of those, steps flown (after the shield) as downlink
  /// Σ of the policy's action probabilities over those decisions (Fig. 12b/d; empty unless the
  /// policy's preference is its probabilities).
  std::vector<double> probability_sum;
};

// ----------------------------------------------------------------------------- Sec. IV.F

/// The decades of ||diag P|| (the Euclidean norm of the EKF covariance diagonal, m² and m²/s²
/// mixed as the paper's norm does) that the Fig. 16 evidence is binned by: below 1e-1,
/// [1e-1, 1e0), ..., [1e3, 1e4), and [1e4, ∞). The text names one panel of Fig. 16,
/// 10^1 <= ||diag P|| < 10^2, "when the covariance and state error are the lowest" (the initial P
/// of Sec. II.E has ||diag P|| = 14.4), and a panel d) of larger covariance where π(nav update | s)
/// ≈ 0.55; decades are its bins, with room below its lowest panel (here a few updates in a row
/// take the filter under 10) and above.
inline constexpr int small_body_covariance_bin_count = 7;
inline constexpr std::array<double, small_body_covariance_bin_count - 1>
    small_body_covariance_bin_edges = {1e-1, 1e0, 1e1, 1e2, 1e3, 1e4};
/// The bin of a norm: 0 below 1e-1, i for [edge[i-1], edge[i]), 6 at or above 1e4; −1 for NaN
/// or a negative value.
int small_body_covariance_bin(double diag_p_norm);
/// "[1e1, 1e2)", "< 1e-1", ">= 1e4".
std::string small_body_covariance_bin_label(int bin);

/// The decisions taken while ||diag P|| was in one bin.
struct SmallBodyCovarianceBin {
  long steps = 0;
  std::vector<long> requested;          ///< actions the policy chose (before the shield)
  std::vector<double> probability_sum;  ///< Σ of its probabilities (empty: not a distribution)
};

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
  /// One per prescribed window that starts before the horizon (track_downlink_windows).
  std::vector<SmallBodyWindowMetrics> downlink_windows;
  /// small_body_covariance_bin_count bins (track_covariance_bins), else empty.
  std::vector<SmallBodyCovarianceBin> covariance_bins;
};

/// Accumulates one episode's metrics step by step (eval, and a sim node's mission summary).
class SmallBodyMetricsAccumulator {
 public:
  SmallBodyMetricsAccumulator(std::uint64_t seed, int rule_count, int action_count,
                              const sim::SmallBodyTelemetry& initial);
  /// Keeps the bookkeeping of every window of `schedule` (as flown, after outages) that starts
  /// before `horizon_s`. Call before the first step.
  void track_downlink_windows(std::span<const sim::small_body::DownlinkWindow> schedule,
                              double horizon_s);
  /// The stations of each tracked window from `schedule` (the same windows, as flown once every
  /// outage is in: the graph's ground revises its schedule mid-episode).
  void update_window_stations(std::span<const sim::small_body::DownlinkWindow> schedule);
  /// Keeps the Sec. IV.F bins.
  void track_covariance_bins();
  /// The decision at the current boundary, before its step: the action the policy chose, its
  /// probabilities (empty when its preference is not a distribution) and ||diag P|| of the state
  /// it acted on.
  void add_decision(int requested_action, std::span<const double> probabilities,
                    double diag_p_norm);
  /// The step that followed, with the telemetry at its end.
  void add(const SmallBodyStepInfo& info, const sim::SmallBodyTelemetry& after);
  SmallBodyEpisodeMetrics finish(std::uint64_t trajectory_hash) const;

 private:
  SmallBodyEpisodeMetrics m_;
  double error_sum_ = 0.0;
  double boundary_s_ = 0.0;           // the current decision boundary
  std::int64_t boundary_stored_ = 0;  // stored bits there
};

struct SmallBodyEvalResult {
  std::string policy;
  std::string observation;  ///< the mdp.observation variant
  bool navigation_action = false;
  bool shield_enabled = true;
  std::vector<std::string> rule_names;
  std::vector<std::string> action_names;
  std::vector<sim::DsnOutage> outages;  ///< flown in every episode
  /// The policy's preference is its distribution (the Fig. 12 / 16 means are reported).
  bool probabilities = false;
  /// The Sec. IV.F bins were kept: the navigation action with an EKF observation variant.
  bool covariance_bins = false;
  std::vector<SmallBodyEpisodeMetrics> episodes;
};

/// Whether an environment gets the Sec. IV.F bins: the navigation action (13 actions) and an
/// observation variant that runs the EKF (otherwise P never moves from its initial value).
bool small_body_tracks_covariance_bins(const SmallBodyEnv& env);

/// One episode (also used by tests and benchmarks) under the outages already set on `env`.
SmallBodyEpisodeMetrics run_small_body_episode(SmallBodyEnv& env, SmallBodyPolicy& policy,
                                               std::uint64_t seed);
/// Sets `outages` on `env` (replacing any set before; none by default) and runs `episodes`
/// episodes with seeds seed, seed+1, ..., split over the ranks of `comm` (every rank returns all
/// episodes in order). `on_episode` (if set) is called after each episode this rank flies, with
/// (done, total) of its own share (parallel::run_shared).
SmallBodyEvalResult evaluate_small_body(
    SmallBodyEnv& env, SmallBodyPolicy& policy, int episodes, std::uint64_t seed,
    std::span<const sim::DsnOutage> outages = {},
    parallel::Communicator& comm = parallel::single_process(),
    const std::function<void(int done, int total)>& on_episode = {});

/// The Sec. IV.F bins summed over the episodes (empty when they were not kept).
std::vector<SmallBodyCovarianceBin> pooled_covariance_bins(const SmallBodyEvalResult& result);
/// Σ probabilities / steps of a bin (empty when it has no steps or no probabilities).
std::vector<double> mean_probabilities(const SmallBodyCovarianceBin& bin);

/// The summary table: Table 7's rows first (mean ± std, and the 95 % interval of the mean), then
/// the bookkeeping, failures by cause, overrides by rule, the outages flown and the downlink
/// windows (means over episodes), the navigation update probability by ||diag P|| (when kept)
/// and the trajectory hash.
std::string format_small_body_summary(const SmallBodyEvalResult& result);
/// The JSON record (per-episode and aggregate metrics, the outages, each episode's windows and the
/// pooled Sec. IV.F bins with their full mean probability vectors).
std::string small_body_eval_json(const SmallBodyEvalResult& result);

}  // namespace corvus::policy
