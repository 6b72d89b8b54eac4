#include "policy/eval/small_body_eval.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "policy/eval/earth_imaging_eval.hpp"  // aggregate(): mean, std, 95 % interval
#include "policy/network/policy_runner.hpp"
#include "sim/base/code_version.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/random.hpp"

namespace corvus::policy {
namespace {

using sim::small_body::SmallBodyAction;
using sim::small_body::WaypointIndex;

constexpr int kMaps = sim::small_body::map_count;
constexpr int kRegions = sim::small_body::map_region_count;
/// Table 7's order of the maps (6 PM, 2 PM, 10 AM: maps 0, 1, 2) as labels.
constexpr std::array<const char*, kMaps> kMapLabels = {"6pm", "2pm", "10am"};

// ----------------------------------------------------------------------------- the baseline

/// The map whose local solar time an azimuth index holds (θ = 150°, 210°, 270° are 10 AM, 2 PM,
/// 6 PM: maps 2, 1, 0), or −1.
int map_at_azimuth(int azimuth_index) {
  switch (azimuth_index) {
    case 2:
      return 2;
    case 3:
      return 1;
    case 4:
      return 0;
    default:
      return -1;
  }
}
int azimuth_of_map(int map) {
  return 4 - map;
}

/// The Fig. 4 region (0 south, 1 middle, 2 north) a polar row sees best: ψ 15°-45° north,
/// 75°-105° the middle, 135°-165° south (measured: ψ 45° collects 96 % of the north region in a
/// rotation, ψ 75° 91 % of the middle, ψ 135° 96 % of the south).
int region_of_row(int polar_index) {
  return polar_index <= 1 ? 2 : polar_index <= 3 ? 1 : 0;
}
/// The row the baseline maps each region from.
int row_of_region(int region) {
  return region == 2 ? 1 : region == 1 ? 2 : 4;
}

class SmallBodyBaselinePolicy final : public SmallBodyPolicy {
 public:
  std::string name() const override { return "baseline"; }
  void begin_episode(std::uint64_t) override {
    done_ = {};
    maps_here_ = 0;
    last_waypoint_ = -1;
  }

  int act(const SmallBodyEnv& env, std::span<double> preference) override {
    const SmallBodyAction a = choose(env);
    // Rank: the choice, then charge, downlink, navigation, image, map, the moves.
    for (std::size_t i = 0; i < preference.size(); ++i) preference[i] = 0.0;
    const auto rank = [&preference](SmallBodyAction action, double p) {
      const auto i = static_cast<std::size_t>(action);
      if (i < preference.size()) preference[i] = p;
    };
    rank(SmallBodyAction::map, 0.1);
    rank(SmallBodyAction::image, 0.2);
    rank(SmallBodyAction::navigation_update, 0.3);
    rank(SmallBodyAction::downlink, 0.4);
    rank(SmallBodyAction::charge, 0.5);
    rank(a, 1.0);
    return static_cast<int>(a);
  }

 private:
  SmallBodyAction choose(const SmallBodyEnv& env) {
    const sim::SmallBodyTelemetry& tm = env.sim().telemetry();
    const double now_s = env.sim().time_s();
    const WaypointIndex here = env.executive().waypoints().current();
    const int flat = sim::small_body::waypoint_flat_index(here);
    if (flat != last_waypoint_) maps_here_ = 0;
    last_waypoint_ = flat;

    // The map state is not observed in the POMDP (Sec. II.H): there the baseline goes by its own
    // count of map steps only.
    const bool sees_maps = env.mdp().observation != SmallBodyObservationVariant::ekf;
    const auto fraction = [&tm, sees_maps](int map, int region) {
      return sees_maps ? tm.map_region_fraction[map][region] : 0.0;
    };

    // Resources first: a map step takes 35 % of the battery, a window empties the buffer.
    if (tm.charge_fraction < 0.5) return SmallBodyAction::charge;
    if (tm.ground_station_indicator >= 1.0 && tm.stored_bits > 0) return SmallBodyAction::downlink;
    if (tm.buffer_fraction > 0.85) return SmallBodyAction::charge;
    // With the navigation action, update the estimate once its position sigma exceeds Table 2's
    // 5 m (the map band is +-13 m wide at 750 m; without updates the radial error e-folds in
    // 1 / sqrt(2 mu / r^3) = 6600 s).
    if (env.mdp().navigation_action &&
        env.ekf().covariance().diagonal().head<3>().maxCoeff() > 25.0)
      return SmallBodyAction::navigation_update;

    // Map at a station while its region is unfinished (at most five map steps, 20,000 s, more
    // than one 15,471-s rotation of the body).
    const int map = map_at_azimuth(here.azimuth_index);
    const int region = region_of_row(here.polar_index);
    if (map >= 0 && !done_[map][region]) {
      if (maps_here_ < 5 && fraction(map, region) < 0.9) {
        ++maps_here_;
        return SmallBodyAction::map;
      }
      done_[map][region] = true;
    }

    // Move one grid step toward the least-finished station (never across a pole).
    if (env.executive().waypoints().can_change(now_s)) {
      int best_map = -1, best_region = -1;
      double best = 2.0;
      for (int j = 0; j < kMaps; ++j)
        for (int g = 0; g < kRegions; ++g)
          if (!done_[j][g] && fraction(j, g) < best) {
            best = fraction(j, g);
            best_map = j;
            best_region = g;
          }
      if (best_map >= 0) {
        const int d_polar = sign(row_of_region(best_region) - here.polar_index);
        const int d_azimuth_raw = (azimuth_of_map(best_map) - here.azimuth_index + 6) % 6;
        const int d_azimuth = d_azimuth_raw == 0 ? 0 : d_azimuth_raw <= 3 ? 1 : -1;
        for (int m = 0; m < 8; ++m) {
          const std::array<int, 2> steps =
              sim::small_body::waypoint_move_steps(sim::small_body::all_waypoint_moves[m]);
          if (steps[0] == d_polar && steps[1] == d_azimuth && (d_polar != 0 || d_azimuth != 0))
            return static_cast<SmallBodyAction>(static_cast<int>(SmallBodyAction::waypoint_a) + m);
        }
      }
    }

    // Image the nearest target when it is within 45° of the sub-spacecraft point (it then
    // passes 60° elevation within the step as the body turns under the spacecraft).
    if (tm.nearest_target >= 0) {
      const Eigen::Vector3d r = env.flight_state().head<3>();
      const double cos_angle = r.normalized().dot(tm.nearest_target_hill_m.normalized());
      if (cos_angle > std::cos(45.0 * sim::small_body::kDegToRad)) return SmallBodyAction::image;
    }
    return SmallBodyAction::charge;
  }

  static int sign(int v) { return (v > 0) - (v < 0); }

  std::array<std::array<bool, kRegions>, kMaps> done_{};
  int maps_here_ = 0;
  int last_waypoint_ = -1;
};

class SmallBodyRandomPolicy final : public SmallBodyPolicy {
 public:
  std::string name() const override { return "random"; }
  void begin_episode(std::uint64_t seed) override { rng_.reseed(seed ^ 0x7261'6e64'6f6dULL); }
  int act(const SmallBodyEnv&, std::span<double> preference) override {
    for (double& p : preference) p = rng_.uniform();
    return static_cast<int>(std::max_element(preference.begin(), preference.end()) -
                            preference.begin());
  }

 private:
  sim::Random rng_;
};

class SmallBodyNetworkPolicy final : public SmallBodyPolicy {
 public:
  SmallBodyNetworkPolicy(const std::string& path, const SmallBodyEnv& env, bool deterministic)
      : name_(std::filesystem::path(path).filename().string()),
        deterministic_(deterministic),
        runner_(path, "small_body", observation_names(env),
                small_body_action_names(env.mdp().navigation_action), ActionHead::categorical) {}

  std::string name() const override { return name_; }
  void begin_episode(std::uint64_t seed) override { rng_.reseed(seed ^ 0x706f6c696379ULL); }

  int act(const SmallBodyEnv& env, std::span<double> preference) override {
    const PolicyInference::Output out =
        runner_.act(env.observation(), deterministic_, deterministic_ ? nullptr : &rng_);
    for (std::size_t i = 0; i < preference.size(); ++i) preference[i] = out.probabilities[i];
    return out.discrete;
  }
  bool preference_is_probability() const override { return true; }

 private:
  static std::vector<std::string> observation_names(const SmallBodyEnv& env) {
    return {env.observation_names().begin(), env.observation_names().end()};
  }

  std::string name_;
  bool deterministic_;
  PolicyRunner runner_;
  sim::Random rng_;
};

// ----------------------------------------------------------------------------- the table

struct MetricColumn {
  std::string name;
  std::function<double(const SmallBodyEpisodeMetrics&)> value;
};

/// Table 7's rows (and Table 8's, which are the same), in the paper's order.
std::vector<MetricColumn> table7_columns() {
  using M = SmallBodyEpisodeMetrics;
  std::vector<MetricColumn> c = {
      {"reward", [](const M& m) { return m.episode_return; }},
      {"delta_v_m_s", [](const M& m) { return m.delta_v_m_s; }},
      {"images_collected", [](const M& m) { return m.images_collected; }},
      {"images_downlinked", [](const M& m) { return m.images_downlinked; }},
  };
  for (int j = 0; j < kMaps; ++j)
    c.push_back({std::string("map_collected_") + kMapLabels[j],
                 [j](const M& m) { return m.map_collected[j]; }});
  for (int j = 0; j < kMaps; ++j)
    c.push_back({std::string("map_downlinked_") + kMapLabels[j],
                 [j](const M& m) { return m.map_downlinked[j]; }});
  return c;
}

/// The bookkeeping beyond the paper's tables.
std::vector<MetricColumn> other_columns() {
  using M = SmallBodyEpisodeMetrics;
  return {
      {"failed", [](const M& m) { return m.failed ? 1.0 : 0.0; }},
      {"steps", [](const M& m) { return m.steps; }},
      {"days", [](const M& m) { return m.days; }},
      {"waypoint_changes", [](const M& m) { return m.waypoint_changes; }},
      {"moves_refused", [](const M& m) { return m.moves_refused; }},
      {"navigation_updates", [](const M& m) { return m.navigation_updates; }},
      {"mean_position_error_m", [](const M& m) { return m.mean_position_error_m; }},
      {"max_position_error_m", [](const M& m) { return m.max_position_error_m; }},
      {"min_charge_fraction", [](const M& m) { return m.min_charge_fraction; }},
      {"max_buffer_fraction", [](const M& m) { return m.max_buffer_fraction; }},
  };
}

std::vector<double> column(const SmallBodyEvalResult& r, const MetricColumn& c) {
  std::vector<double> v;
  v.reserve(r.episodes.size());
  for (const auto& e : r.episodes) v.push_back(c.value(e));
  return v;
}

std::array<int, small_body_failure_cause_count> failure_counts(const SmallBodyEvalResult& r) {
  std::array<int, small_body_failure_cause_count> n{};
  for (const auto& e : r.episodes) ++n[static_cast<int>(e.failure)];
  return n;
}

std::vector<long> override_totals(const SmallBodyEvalResult& r) {
  std::vector<long> o(r.rule_names.size(), 0);
  for (const auto& e : r.episodes)
    for (std::size_t i = 0; i < o.size() && i < e.overrides_by_rule.size(); ++i)
      o[i] += e.overrides_by_rule[i];
  return o;
}

std::uint64_t combined_hash(const SmallBodyEvalResult& r) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a over the episodes' hashes
  for (const auto& e : r.episodes) h = (h ^ e.trajectory_hash) * 0x100000001b3ULL;
  return h;
}

/// "canberra", "goldstone", "madrid".
std::string station_key(int i) {
  std::string name(
      sim::small_body::dsn_station(static_cast<sim::small_body::DsnStationId>(i)).name);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

nlohmann::ordered_json station_list(sim::small_body::StationMask stations) {
  nlohmann::ordered_json list = nlohmann::json::array();
  for (int i = 0; i < sim::small_body::dsn_station_count; ++i)
    if (stations & sim::small_body::station_bit(static_cast<sim::small_body::DsnStationId>(i)))
      list.push_back(station_key(i));
  return list;
}

/// A whole string as a finite number.
bool parse_number(const std::string& text, double& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

/// The windows of the episodes, pooled: means of the bookkeeping over the episodes that reached
/// each window, and the probability sums over all their decisions.
struct PooledWindow {
  SmallBodyWindowMetrics first;  // index, times, stations
  int episodes = 0;              // that reached it
  double stored_before = 0.0, stored_after = 0.0, downlinked = 0.0, downlink_decisions = 0.0;
  long decisions = 0;
  std::vector<double> probability_sum;
};

std::vector<PooledWindow> pooled_windows(const SmallBodyEvalResult& r) {
  std::vector<PooledWindow> pooled;
  for (const auto& e : r.episodes)
    for (std::size_t k = 0; k < e.downlink_windows.size(); ++k) {
      const SmallBodyWindowMetrics& w = e.downlink_windows[k];
      if (pooled.size() <= k) {
        pooled.emplace_back();
        pooled.back().first = w;
      }
      PooledWindow& p = pooled[k];
      if (!w.reached) continue;
      ++p.episodes;
      p.stored_before += static_cast<double>(w.stored_bits_before);
      p.stored_after += static_cast<double>(w.stored_bits_after);
      p.downlinked += static_cast<double>(w.downlinked_bits);
      p.downlink_decisions += w.downlink_decisions;
      p.decisions += w.decisions;
      if (p.probability_sum.size() < w.probability_sum.size())
        p.probability_sum.resize(w.probability_sum.size(), 0.0);
      for (std::size_t a = 0; a < w.probability_sum.size(); ++a)
        p.probability_sum[a] += w.probability_sum[a];
    }
  for (PooledWindow& p : pooled)
    if (p.episodes > 0) {
      p.stored_before /= p.episodes;
      p.stored_after /= p.episodes;
      p.downlinked /= p.episodes;
      p.downlink_decisions /= p.episodes;
    }
  return pooled;
}

nlohmann::ordered_json named_values(const std::vector<std::string>& names,
                                    const std::vector<double>& values) {
  nlohmann::ordered_json j;
  for (std::size_t a = 0; a < names.size() && a < values.size(); ++a) j[names[a]] = values[a];
  return j;
}

constexpr const char* kWindowsDefinition =
    "one entry per prescribed DSN window that starts before the horizon (window: 1-based index in "
    "the schedule; stations: those serving it after the outages, empty = removed). Decision "
    "boundaries do not fall on the window edges, so the buffer is read at the boundaries that "
    "bracket the window: stored_bits_before at before_s, the last boundary at or before start_s; "
    "stored_bits_after at after_s, the first boundary at or after end_s (the last boundary flown "
    "when completed is false). downlinked_bits: bits downlinked over the steps that overlap the "
    "window, i.e. inside it (data go down only in an available window). decisions: boundaries in "
    "[start_s, end_s); downlink_decisions: of those, steps flown as downlink (after the shield); "
    "mean_probabilities: the policy's mean action distribution over those decisions (network "
    "policies only)";

constexpr const char* kCovarianceDefinition =
    "Sec. IV.F / Fig. 16: every decision binned by the decade of ||diag P||, the Euclidean norm "
    "of the EKF covariance diagonal of the state the policy acted on (before the step); bins "
    "[lower, upper), upper null = infinity. steps: decisions in the bin (pooled over episodes); "
    "requested: the actions the policy chose (before the shield); mean_probabilities: its mean "
    "action distribution (network policies only)";

}  // namespace

sim::DsnOutage parse_small_body_outage(std::string_view spec) {
  const std::string prefix = "--outage " + std::string(spec) + ": ";
  std::vector<std::string> fields(1);
  for (const char c : spec) {
    if (c == ':')
      fields.emplace_back();
    else
      fields.back() += c;
  }
  if (fields.size() != 3)
    throw config::ConfigError(prefix +
                              "expected STATION:START_S:DURATION_S (sim seconds), e.g. "
                              "all:249200:10000");
  sim::DsnOutage outage;
  const auto stations = sim::small_body::dsn_stations_by_name(fields[0]);
  if (!stations)
    throw config::ConfigError(prefix + "station '" + fields[0] +
                              "' is not one of: canberra, goldstone, madrid, all");
  outage.stations = *stations;
  double start = 0.0, duration = 0.0;
  if (!parse_number(fields[1], start) || start < 0.0)
    throw config::ConfigError(prefix + "START_S '" + fields[1] + "': expected sim seconds >= 0");
  if (!parse_number(fields[2], duration) || !(duration > 0.0))
    throw config::ConfigError(prefix + "DURATION_S '" + fields[2] + "': expected sim seconds > 0");
  outage.start_s = start;
  outage.end_s = start + duration;
  return outage;
}

sim::DsnOutage small_body_window_outage(const sim::small_body::DsnSchedule& prescribed, int n) {
  const auto windows = prescribed.windows();
  if (n < 1 || static_cast<std::size_t>(n) > windows.size())
    throw config::ConfigError("--remove-window " + std::to_string(n) + ": expected 1.." +
                              std::to_string(windows.size()) +
                              " (the windows of the scenario's DSN schedule)");
  const sim::small_body::DownlinkWindow& w = windows[static_cast<std::size_t>(n - 1)];
  return sim::DsnOutage{sim::small_body::all_dsn_stations, w.start_s, w.end_s};
}

std::string small_body_station_names(sim::small_body::StationMask stations) {
  stations &= sim::small_body::all_dsn_stations;
  if (stations == sim::small_body::all_dsn_stations) return "all";
  if (stations == 0) return "none";
  std::string names;
  for (int i = 0; i < sim::small_body::dsn_station_count; ++i)
    if (stations & sim::small_body::station_bit(static_cast<sim::small_body::DsnStationId>(i))) {
      if (!names.empty()) names += '+';
      names += station_key(i);
    }
  return names;
}

int small_body_covariance_bin(double diag_p_norm) {
  if (!(diag_p_norm >= 0.0)) return -1;  // NaN or negative
  int bin = 0;
  for (const double edge : small_body_covariance_bin_edges)
    if (diag_p_norm >= edge) ++bin;
  return bin;
}

std::string small_body_covariance_bin_label(int bin) {
  static constexpr std::array<const char*, small_body_covariance_bin_count - 1> kEdges = {
      "1e-1", "1e0", "1e1", "1e2", "1e3", "1e4"};
  if (bin <= 0) return std::string("< ") + kEdges.front();
  if (bin >= small_body_covariance_bin_count - 1) return std::string(">= ") + kEdges.back();
  return std::string("[") + kEdges[bin - 1] + ", " + kEdges[bin] + ")";
}

bool small_body_tracks_covariance_bins(const SmallBodyEnv& env) {
  return env.mdp().navigation_action && small_body_observation_uses_ekf(env.mdp().observation);
}

std::vector<SmallBodyCovarianceBin> pooled_covariance_bins(const SmallBodyEvalResult& r) {
  std::vector<SmallBodyCovarianceBin> pooled;
  if (!r.covariance_bins) return pooled;
  pooled.resize(small_body_covariance_bin_count);
  for (auto& b : pooled) b.requested.assign(r.action_names.size(), 0);
  for (const auto& e : r.episodes)
    for (std::size_t i = 0; i < pooled.size() && i < e.covariance_bins.size(); ++i) {
      const SmallBodyCovarianceBin& from = e.covariance_bins[i];
      SmallBodyCovarianceBin& to = pooled[i];
      to.steps += from.steps;
      for (std::size_t a = 0; a < to.requested.size() && a < from.requested.size(); ++a)
        to.requested[a] += from.requested[a];
      if (to.probability_sum.size() < from.probability_sum.size())
        to.probability_sum.resize(from.probability_sum.size(), 0.0);
      for (std::size_t a = 0; a < from.probability_sum.size(); ++a)
        to.probability_sum[a] += from.probability_sum[a];
    }
  return pooled;
}

std::vector<double> mean_probabilities(const SmallBodyCovarianceBin& bin) {
  std::vector<double> mean;
  if (bin.steps <= 0) return mean;
  mean.reserve(bin.probability_sum.size());
  for (const double sum : bin.probability_sum) mean.push_back(sum / static_cast<double>(bin.steps));
  return mean;
}

std::unique_ptr<SmallBodyPolicy> make_small_body_baseline_policy() {
  return std::make_unique<SmallBodyBaselinePolicy>();
}
std::unique_ptr<SmallBodyPolicy> make_small_body_random_policy() {
  return std::make_unique<SmallBodyRandomPolicy>();
}
std::unique_ptr<SmallBodyPolicy> make_small_body_network_policy(const std::string& path,
                                                                const SmallBodyEnv& env,
                                                                bool deterministic) {
  return std::make_unique<SmallBodyNetworkPolicy>(path, env, deterministic);
}

SmallBodyMetricsAccumulator::SmallBodyMetricsAccumulator(std::uint64_t seed, int rule_count,
                                                         int action_count,
                                                         const sim::SmallBodyTelemetry& initial) {
  m_.seed = seed;
  m_.overrides_by_rule.assign(static_cast<std::size_t>(rule_count), 0);
  m_.action_counts.assign(static_cast<std::size_t>(action_count), 0);
  m_.min_charge_fraction = initial.charge_fraction;
  m_.max_buffer_fraction = initial.buffer_fraction;
  boundary_s_ = sim::ns_to_seconds(initial.time_ns);
  boundary_stored_ = initial.stored_bits;
}

void SmallBodyMetricsAccumulator::track_downlink_windows(
    std::span<const sim::small_body::DownlinkWindow> schedule, double horizon_s) {
  m_.downlink_windows.clear();
  for (std::size_t k = 0; k < schedule.size(); ++k) {
    const sim::small_body::DownlinkWindow& w = schedule[k];
    if (!(w.start_s < horizon_s) || w.end_s <= boundary_s_) continue;
    SmallBodyWindowMetrics m;
    m.window = static_cast<int>(k) + 1;
    m.start_s = w.start_s;
    m.end_s = w.end_s;
    m.stations = w.stations;
    if (w.start_s <= boundary_s_) {  // open already (not in the nominal scenario)
      m.reached = true;
      m.before_s = boundary_s_;
      m.stored_bits_before = boundary_stored_;
    }
    m_.downlink_windows.push_back(m);
  }
}

void SmallBodyMetricsAccumulator::track_covariance_bins() {
  m_.covariance_bins.assign(small_body_covariance_bin_count, SmallBodyCovarianceBin{});
  for (auto& b : m_.covariance_bins) b.requested.assign(m_.action_counts.size(), 0);
}

void SmallBodyMetricsAccumulator::add_decision(int requested_action,
                                               std::span<const double> probabilities,
                                               double diag_p_norm) {
  const auto add_probabilities = [&probabilities](std::vector<double>& sum) {
    if (probabilities.empty()) return;
    if (sum.size() < probabilities.size()) sum.resize(probabilities.size(), 0.0);
    for (std::size_t a = 0; a < probabilities.size(); ++a) sum[a] += probabilities[a];
  };
  if (!m_.covariance_bins.empty()) {
    const int bin = small_body_covariance_bin(diag_p_norm);
    if (bin >= 0) {
      SmallBodyCovarianceBin& b = m_.covariance_bins[static_cast<std::size_t>(bin)];
      ++b.steps;
      if (requested_action >= 0 && requested_action < static_cast<int>(b.requested.size()))
        ++b.requested[static_cast<std::size_t>(requested_action)];
      add_probabilities(b.probability_sum);
    }
  }
  for (SmallBodyWindowMetrics& w : m_.downlink_windows)
    if (w.start_s <= boundary_s_ && boundary_s_ < w.end_s) {
      ++w.decisions;
      add_probabilities(w.probability_sum);
    }
}

void SmallBodyMetricsAccumulator::add(const SmallBodyStepInfo& info,
                                      const sim::SmallBodyTelemetry& after) {
  m_.episode_return += info.reward;
  ++m_.steps;
  m_.days = sim::ns_to_seconds(after.time_ns) / 86400.0;
  if (info.shield_override && info.shield_state >= 0 &&
      info.shield_state < static_cast<int>(m_.overrides_by_rule.size()))
    ++m_.overrides_by_rule[info.shield_state];
  if (info.commanded_action >= 0 &&
      info.commanded_action < static_cast<int>(m_.action_counts.size()))
    ++m_.action_counts[info.commanded_action];
  m_.waypoint_changes += info.waypoint_changed;
  m_.moves_refused += info.waypoint_move && !info.waypoint_changed;
  m_.navigation_updates += info.navigation_update;
  error_sum_ += info.position_error_m;
  m_.max_position_error_m = std::max(m_.max_position_error_m, info.position_error_m);
  m_.min_charge_fraction = std::min(m_.min_charge_fraction, after.charge_fraction);
  m_.max_buffer_fraction = std::max(m_.max_buffer_fraction, after.buffer_fraction);
  // Table 7's totals are the state at the end of the episode.
  m_.delta_v_m_s = after.delta_v_used_m_s;
  m_.images_collected = after.targets_imaged;
  m_.images_downlinked = after.targets_downlinked;
  m_.map_collected = after.map_points_collected;
  m_.map_downlinked = after.map_points_downlinked;
  if (info.failure != SmallBodyFailureCause::none) {
    m_.failed = true;
    m_.failure = info.failure;
  }
  // The windows: the step flew [t0, t1).
  const double t0 = boundary_s_;
  const double t1 = sim::ns_to_seconds(after.time_ns);
  bool attributed = false;  // a step overlaps at most one window (see the header)
  for (SmallBodyWindowMetrics& w : m_.downlink_windows) {
    if (!w.reached && t0 <= w.start_s && w.start_s < t1) {
      w.reached = true;
      w.before_s = t0;
      w.stored_bits_before = boundary_stored_;
    }
    if (!attributed && t0 < w.end_s && w.start_s < t1) {
      w.downlinked_bits += after.downlinked_bits;
      attributed = true;
    }
    if (w.start_s <= t0 && t0 < w.end_s &&
        info.commanded_action == static_cast<int>(SmallBodyAction::downlink))
      ++w.downlink_decisions;
    if (w.reached && !w.completed && t0 < w.end_s && w.end_s <= t1) {
      w.completed = true;
      w.after_s = t1;
      w.stored_bits_after = after.stored_bits;
    }
  }
  boundary_s_ = t1;
  boundary_stored_ = after.stored_bits;
}

SmallBodyEpisodeMetrics SmallBodyMetricsAccumulator::finish(std::uint64_t trajectory_hash) const {
  SmallBodyEpisodeMetrics m = m_;
  if (m.steps > 0) m.mean_position_error_m = error_sum_ / m.steps;
  m.trajectory_hash = trajectory_hash;
  for (SmallBodyWindowMetrics& w : m.downlink_windows)
    if (w.reached && !w.completed) {  // the episode ended inside the window
      w.after_s = boundary_s_;
      w.stored_bits_after = boundary_stored_;
    }
  return m;
}

SmallBodyEpisodeMetrics run_small_body_episode(SmallBodyEnv& env, SmallBodyPolicy& policy,
                                               std::uint64_t seed) {
  policy.begin_episode(seed);
  env.reset(seed);
  SmallBodyMetricsAccumulator metrics(seed, env.safety_shield().state_count(), env.action_count(),
                                      env.sim().telemetry());
  metrics.track_downlink_windows(env.sim().schedule().windows(), env.scenario().horizon_s);
  const bool bins = small_body_tracks_covariance_bins(env);
  if (bins) metrics.track_covariance_bins();
  const bool probabilities = policy.preference_is_probability();
  std::array<double, sim::small_body::small_body_action_count> storage{};
  const std::span<double> preference(storage.data(), static_cast<std::size_t>(env.action_count()));
  while (!env.done()) {
    // ||diag P|| of the state the policy acts on (Sec. IV.F), before the step.
    const double diag_p_norm =
        bins ? env.ekf().covariance().diagonal().norm() : std::numeric_limits<double>::quiet_NaN();
    const int action = policy.act(env, preference);
    metrics.add_decision(
        action, probabilities ? std::span<const double>(preference) : std::span<const double>(),
        diag_p_norm);
    const SmallBodyStepResult r = env.step(action, preference);
    metrics.add(*r.info, env.sim().telemetry());
  }
  return metrics.finish(env.trajectory_hash());
}

SmallBodyEvalResult evaluate_small_body(SmallBodyEnv& env, SmallBodyPolicy& policy, int episodes,
                                        std::uint64_t seed,
                                        std::span<const sim::DsnOutage> outages) {
  env.set_outages(outages);
  SmallBodyEvalResult r;
  r.policy = policy.name();
  r.observation = std::string(small_body_observation_variant_name(env.mdp().observation));
  r.navigation_action = env.mdp().navigation_action;
  r.outages.assign(outages.begin(), outages.end());
  r.probabilities = policy.preference_is_probability();
  r.covariance_bins = small_body_tracks_covariance_bins(env);
  for (int i = 0; i < env.safety_shield().state_count(); ++i)
    r.rule_names.push_back(env.safety_shield().state_name(i));
  r.action_names = small_body_action_names(env.mdp().navigation_action);
  r.episodes.reserve(static_cast<std::size_t>(episodes));
  for (int i = 0; i < episodes; ++i)
    r.episodes.push_back(run_small_body_episode(env, policy, seed + static_cast<std::uint64_t>(i)));
  return r;
}

std::string format_small_body_summary(const SmallBodyEvalResult& r) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line,
                "small_body  observation=%s  navigation_action=%s  policy=%s  shield=%s  "
                "episodes=%zu\n",
                r.observation.c_str(), r.navigation_action ? "on" : "off", r.policy.c_str(),
                r.shield_enabled ? "on" : "off", r.episodes.size());
  out << line;
  const auto table = [&](const char* title, const std::vector<MetricColumn>& columns) {
    std::snprintf(line, sizeof line, "%-26s %12s %12s %12s\n", title, "mean", "std", "95% ci");
    out << line << std::string(65, '-') << "\n";
    for (const auto& c : columns) {
      const std::vector<double> v = column(r, c);
      const Aggregate a = aggregate(v);
      std::snprintf(line, sizeof line, "%-26s %12.5g %12.5g %12.5g\n", c.name.c_str(), a.mean,
                    a.std, a.ci95);
      out << line;
    }
    out << std::string(65, '-') << "\n";
  };
  table("Table 7 / 8 row", table7_columns());
  table("other", other_columns());
  const auto failures = failure_counts(r);
  out << "failures: " << r.episodes.size() - static_cast<std::size_t>(failures[0]) << " (";
  for (int c = 1; c < small_body_failure_cause_count; ++c)
    out << (c > 1 ? ", " : "") << small_body_failure_name(static_cast<SmallBodyFailureCause>(c))
        << " " << failures[c];
  out << ")\nshield overrides by rule:";
  const std::vector<long> overrides = override_totals(r);
  bool any = false;
  for (std::size_t i = 0; i < overrides.size(); ++i)
    if (overrides[i] > 0) {
      out << " " << r.rule_names[i] << "=" << overrides[i];
      any = true;
    }
  out << (any ? "" : " none") << "\n";

  // Sec. IV.D: the outages flown and the windows as flown (means over the episodes).
  out << "DSN outages (every episode):";
  for (std::size_t i = 0; i < r.outages.size(); ++i) {
    const sim::DsnOutage& o = r.outages[i];
    std::snprintf(line, sizeof line, "%s %s [%.10g s, %.10g s)", i > 0 ? ";" : "",
                  small_body_station_names(o.stations).c_str(), o.start_s, o.end_s);
    out << line;
  }
  out << (r.outages.empty() ? " none" : "") << "\n";
  const std::vector<PooledWindow> windows = pooled_windows(r);
  if (!windows.empty()) {
    out << "downlink windows (bits, means over episodes; stored at the boundaries bracketing the "
           "window):\n";
    std::snprintf(line, sizeof line, "%-6s %9s %9s  %-18s %13s %13s %13s %9s%s\n", "window",
                  "start_s", "end_s", "stations", "stored_before", "downlinked", "stored_after",
                  "dl_steps", r.probabilities ? "  P(downlink)" : "");
    out << line;
    for (const PooledWindow& w : windows) {
      if (w.episodes == 0) {
        std::snprintf(line, sizeof line, "%-6d %9.0f %9.0f  %-18s %13s\n", w.first.window,
                      w.first.start_s, w.first.end_s,
                      small_body_station_names(w.first.stations).c_str(), "not reached");
        out << line;
        continue;
      }
      std::snprintf(line, sizeof line, "%-6d %9.0f %9.0f  %-18s %13.5g %13.5g %13.5g %9.3g",
                    w.first.window, w.first.start_s, w.first.end_s,
                    small_body_station_names(w.first.stations).c_str(), w.stored_before,
                    w.downlinked, w.stored_after, w.downlink_decisions);
      out << line;
      const auto downlink = static_cast<std::size_t>(SmallBodyAction::downlink);
      if (r.probabilities && w.decisions > 0 && downlink < w.probability_sum.size()) {
        std::snprintf(line, sizeof line, "  %11.3f",
                      w.probability_sum[downlink] / static_cast<double>(w.decisions));
        out << line;
      }
      out << "\n";
    }
  }

  // Sec. IV.F / Fig. 16.
  if (r.covariance_bins) {
    const std::vector<SmallBodyCovarianceBin> bins = pooled_covariance_bins(r);
    const auto nav = static_cast<std::size_t>(SmallBodyAction::navigation_update);
    out << "navigation update probability by ||diag P|| (Sec. IV.F, Fig. 16; decisions pooled over "
           "episodes):\n";
    std::snprintf(line, sizeof line, "%-12s %8s %11s %9s%s\n", "||diag P||", "steps", "chose nav",
                  "P(nav)", r.probabilities ? "  most likely action" : "");
    out << line;
    for (int i = 0; i < small_body_covariance_bin_count; ++i) {
      const SmallBodyCovarianceBin& b = bins[static_cast<std::size_t>(i)];
      if (b.steps == 0) continue;
      const double chose =
          nav < b.requested.size() ? static_cast<double>(b.requested[nav]) / b.steps : 0.0;
      const std::vector<double> mean = mean_probabilities(b);
      if (r.probabilities && nav < mean.size()) {
        const auto top =
            static_cast<std::size_t>(std::max_element(mean.begin(), mean.end()) - mean.begin());
        std::snprintf(line, sizeof line, "%-12s %8ld %11.3f %9.3f  %s %.3f\n",
                      small_body_covariance_bin_label(i).c_str(), b.steps, chose, mean[nav],
                      top < r.action_names.size() ? r.action_names[top].c_str() : "?", mean[top]);
      } else {
        std::snprintf(line, sizeof line, "%-12s %8ld %11.3f %9s\n",
                      small_body_covariance_bin_label(i).c_str(), b.steps, chose, "-");
      }
      out << line;
    }
  }

  if (r.episodes.size() == 1) {
    std::snprintf(line, sizeof line, "trajectory hash: %016llx\n",
                  static_cast<unsigned long long>(r.episodes.front().trajectory_hash));
  } else {
    std::snprintf(line, sizeof line, "trajectory hash (combined over episodes): %016llx\n",
                  static_cast<unsigned long long>(combined_hash(r)));
  }
  out << line;
  return out.str();
}

std::string small_body_eval_json(const SmallBodyEvalResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = "small_body";
  j["observation"] = r.observation;
  j["navigation_action"] = r.navigation_action;
  j["policy"] = r.policy;
  j["shield"] = r.shield_enabled;
  j["code_version"] = build_code_version();
  nlohmann::ordered_json outages = nlohmann::json::array();
  for (const sim::DsnOutage& o : r.outages)
    outages.push_back(
        {{"stations", station_list(o.stations)}, {"start_s", o.start_s}, {"end_s", o.end_s}});
  j["outages"] = outages;
  nlohmann::ordered_json agg;
  for (const auto& columns : {table7_columns(), other_columns()})
    for (const auto& c : columns) {
      const std::vector<double> v = column(r, c);
      const Aggregate a = aggregate(v);
      agg[c.name] = {{"mean", a.mean}, {"std", a.std}, {"ci95", a.ci95}};
    }
  nlohmann::ordered_json failures;
  const auto counts = failure_counts(r);
  for (int c = 1; c < small_body_failure_cause_count; ++c)
    failures[std::string(small_body_failure_name(static_cast<SmallBodyFailureCause>(c)))] =
        counts[c];
  nlohmann::ordered_json overrides;
  const std::vector<long> totals = override_totals(r);
  for (std::size_t i = 0; i < r.rule_names.size(); ++i) overrides[r.rule_names[i]] = totals[i];
  nlohmann::ordered_json eps = nlohmann::json::array();
  for (const auto& e : r.episodes) {
    nlohmann::ordered_json je;
    je["seed"] = e.seed;
    for (const auto& columns : {table7_columns(), other_columns()})
      for (const auto& c : columns) je[c.name] = c.value(e);
    je["failure"] = std::string(small_body_failure_name(e.failure));
    nlohmann::ordered_json o;
    for (std::size_t i = 0; i < r.rule_names.size() && i < e.overrides_by_rule.size(); ++i)
      o[r.rule_names[i]] = e.overrides_by_rule[i];
    je["shield_overrides"] = o;
    nlohmann::ordered_json actions;
    for (std::size_t i = 0; i < r.action_names.size() && i < e.action_counts.size(); ++i)
      actions[r.action_names[i]] = e.action_counts[i];
    je["action_counts"] = actions;
    nlohmann::ordered_json windows = nlohmann::json::array();
    for (const SmallBodyWindowMetrics& w : e.downlink_windows) {
      nlohmann::ordered_json jw;
      jw["window"] = w.window;
      jw["start_s"] = w.start_s;
      jw["end_s"] = w.end_s;
      jw["stations"] = station_list(w.stations);
      jw["reached"] = w.reached;
      jw["completed"] = w.completed;
      if (w.reached) {
        jw["before_s"] = w.before_s;
        jw["stored_bits_before"] = w.stored_bits_before;
        jw["after_s"] = w.after_s;
        jw["stored_bits_after"] = w.stored_bits_after;
      }
      jw["downlinked_bits"] = w.downlinked_bits;
      jw["decisions"] = w.decisions;
      jw["downlink_decisions"] = w.downlink_decisions;
      if (r.probabilities && w.decisions > 0) {
        std::vector<double> mean;
        for (const double p : w.probability_sum) mean.push_back(p / w.decisions);
        jw["mean_probabilities"] = named_values(r.action_names, mean);
      }
      windows.push_back(jw);
    }
    je["downlink_windows"] = windows;
    if (r.covariance_bins) {
      nlohmann::ordered_json steps = nlohmann::json::array();
      for (const auto& b : e.covariance_bins) steps.push_back(b.steps);
      je["covariance_bin_steps"] = steps;
    }
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(e.trajectory_hash));
    je["trajectory_hash"] = hash;
    eps.push_back(je);
  }
  j["aggregate"] = agg;
  j["failures"] = failures;
  j["shield_overrides"] = overrides;
  j["downlink_windows_definition"] = kWindowsDefinition;
  if (r.covariance_bins) {
    nlohmann::ordered_json nav;
    nav["definition"] = kCovarianceDefinition;
    nlohmann::ordered_json bins = nlohmann::json::array();
    const std::vector<SmallBodyCovarianceBin> pooled = pooled_covariance_bins(r);
    for (int i = 0; i < small_body_covariance_bin_count; ++i) {
      const SmallBodyCovarianceBin& b = pooled[static_cast<std::size_t>(i)];
      nlohmann::ordered_json jb;
      jb["bin"] = small_body_covariance_bin_label(i);
      jb["lower"] = i == 0 ? 0.0 : small_body_covariance_bin_edges[i - 1];
      if (i + 1 < small_body_covariance_bin_count)
        jb["upper"] = small_body_covariance_bin_edges[i];
      else
        jb["upper"] = nullptr;
      jb["steps"] = b.steps;
      nlohmann::ordered_json requested;
      for (std::size_t a = 0; a < r.action_names.size() && a < b.requested.size(); ++a)
        requested[r.action_names[a]] = b.requested[a];
      jb["requested"] = requested;
      if (r.probabilities && b.steps > 0)
        jb["mean_probabilities"] = named_values(r.action_names, mean_probabilities(b));
      bins.push_back(jb);
    }
    nav["bins"] = bins;
    j["navigation_by_covariance"] = nav;
  }
  j["episodes"] = eps;
  return j.dump(2) + "\n";
}

}  // namespace corvus::policy
