#include "policy/eval/small_body_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "policy/eval/earth_imaging_eval.hpp"  // aggregate(): mean, std, 95 % interval
#include "policy/network/policy_runner.hpp"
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

}  // namespace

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
}

SmallBodyEpisodeMetrics SmallBodyMetricsAccumulator::finish(std::uint64_t trajectory_hash) const {
  SmallBodyEpisodeMetrics m = m_;
  if (m.steps > 0) m.mean_position_error_m = error_sum_ / m.steps;
  m.trajectory_hash = trajectory_hash;
  return m;
}

SmallBodyEpisodeMetrics run_small_body_episode(SmallBodyEnv& env, SmallBodyPolicy& policy,
                                               std::uint64_t seed) {
  policy.begin_episode(seed);
  env.reset(seed);
  SmallBodyMetricsAccumulator metrics(seed, env.safety_shield().state_count(), env.action_count(),
                                      env.sim().telemetry());
  std::array<double, sim::small_body::small_body_action_count> storage{};
  const std::span<double> preference(storage.data(), static_cast<std::size_t>(env.action_count()));
  while (!env.done()) {
    const int action = policy.act(env, preference);
    const SmallBodyStepResult r = env.step(action, preference);
    metrics.add(*r.info, env.sim().telemetry());
  }
  return metrics.finish(env.trajectory_hash());
}

SmallBodyEvalResult evaluate_small_body(SmallBodyEnv& env, SmallBodyPolicy& policy, int episodes,
                                        std::uint64_t seed) {
  SmallBodyEvalResult r;
  r.policy = policy.name();
  r.observation = std::string(small_body_observation_variant_name(env.mdp().observation));
  r.navigation_action = env.mdp().navigation_action;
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
  j["code_version"] = CORVUS_GIT_VERSION;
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
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(e.trajectory_hash));
    je["trajectory_hash"] = hash;
    eps.push_back(je);
  }
  j["aggregate"] = agg;
  j["failures"] = failures;
  j["shield_overrides"] = overrides;
  j["episodes"] = eps;
  return j.dump(2) + "\n";
}

}  // namespace corvus::policy
