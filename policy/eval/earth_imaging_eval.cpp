#include "policy/eval/earth_imaging_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "policy/eval/episode_records.hpp"
#include "policy/parallel/byte_archive.hpp"
#include "sim/base/code_version.hpp"
#include "sim/random.hpp"

namespace corvus::policy {
namespace {

using executive::ImagingMode;

class BaselinePolicy final : public EarthImagingPolicy {
 public:
  std::string name() const override { return "baseline"; }
  int act(const EarthImagingEnv& env, std::span<double> preference) override {
    const sim::EarthImagingTelemetry& tm = env.sim().telemetry();
    const executive::PreferredModes preferred = env.fsm().preferred();
    ImagingMode mode = ImagingMode::charge;
    if (tm.max_wheel_speed_fraction > 0.5) {
      mode = ImagingMode::momentum_dump;
    } else if (tm.charge_fraction < 0.3) {
      mode = ImagingMode::charge;
    } else if (tm.target_view.in_access && preferred.contains(ImagingMode::image_a)) {
      mode = ImagingMode::image_a;
    } else if (tm.target_view.in_access && preferred.contains(ImagingMode::image_b)) {
      mode = ImagingMode::image_b;
    }
    // Rank: the choice first, then charge, dump, image A, image B.
    constexpr double fallback[] = {0.2, 0.1, 0.4, 0.3};
    for (std::size_t i = 0; i < preference.size(); ++i) preference[i] = fallback[i];
    preference[static_cast<int>(mode)] = 1.0;
    return static_cast<int>(mode);
  }
};

class RandomPolicy final : public EarthImagingPolicy {
 public:
  std::string name() const override { return "random"; }
  void begin_episode(std::uint64_t seed) override { rng_.reseed(seed ^ 0x7261'6e64'6f6dULL); }
  int act(const EarthImagingEnv&, std::span<double> preference) override {
    for (double& p : preference) p = rng_.uniform();
    return static_cast<int>(std::max_element(preference.begin(), preference.end()) -
                            preference.begin());
  }

 private:
  sim::Random rng_;
};

// Two-sided 95 % Student-t critical values for 1..30 degrees of freedom.
constexpr double t975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                           2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                           2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};

const char* failure_name(FailureCause c) {
  switch (c) {
    case FailureCause::none:
      return "none";
    case FailureCause::wheel_overspeed:
      return "wheel_overspeed";
    case FailureCause::battery_empty:
      return "battery_empty";
  }
  return "unknown";
}

struct MetricColumn {
  const char* name;
  std::function<double(const EarthImagingEpisodeMetrics&)> value;
};

std::vector<MetricColumn> metric_columns() {
  using M = EarthImagingEpisodeMetrics;
  return {
      {"return", [](const M& m) { return m.episode_return; }},
      {"failed", [](const M& m) { return m.failed ? 1.0 : 0.0; }},
      {"steps", [](const M& m) { return m.steps; }},
      {"imaging_opportunities", [](const M& m) { return m.imaging_opportunities; }},
      {"images_a", [](const M& m) { return m.images_a; }},
      {"images_b", [](const M& m) { return m.images_b; }},
      {"fsm_match_fraction", [](const M& m) { return m.fsm_match_fraction; }},
      {"mean_attitude_error_imaging", [](const M& m) { return m.mean_attitude_error_imaging; }},
      {"min_charge_fraction", [](const M& m) { return m.min_charge_fraction; }},
      {"max_wheel_speed_fraction", [](const M& m) { return m.max_wheel_speed_fraction; }},
      {"max_body_rate_rad_s", [](const M& m) { return m.max_body_rate_rad_s; }},
      {"mode_switches", [](const M& m) { return m.mode_switches; }},
      {"mode_switch_failures", [](const M& m) { return m.mode_switch_failures; }},
      {"passes", [](const M& m) { return m.passes; }},
      {"access_minutes_per_pass", [](const M& m) { return m.access_minutes_per_pass; }},
      {"images_a_per_pass", [](const M& m) { return m.images_a_per_pass; }},
      {"images_b_per_pass", [](const M& m) { return m.images_b_per_pass; }},
  };
}

std::vector<double> column(const EarthImagingEvalResult& r, const MetricColumn& c) {
  std::vector<double> v;
  v.reserve(r.episodes.size());
  for (const auto& e : r.episodes) v.push_back(c.value(e));
  return v;
}

}  // namespace

std::unique_ptr<EarthImagingPolicy> make_baseline_policy() {
  return std::make_unique<BaselinePolicy>();
}
std::unique_ptr<EarthImagingPolicy> make_random_policy() {
  return std::make_unique<RandomPolicy>();
}

Aggregate aggregate(std::span<const double> values) {
  Aggregate a;
  const std::size_t n = values.size();
  if (n == 0) return a;
  double sum = 0.0;
  for (double v : values) sum += v;
  a.mean = sum / static_cast<double>(n);
  if (n < 2) return a;
  double ss = 0.0;
  for (double v : values) ss += (v - a.mean) * (v - a.mean);
  a.std = std::sqrt(ss / static_cast<double>(n - 1));
  const double t = n - 1 <= 30 ? t975[n - 2] : 1.96;
  a.ci95 = t * a.std / std::sqrt(static_cast<double>(n));
  return a;
}

EarthImagingMetricsAccumulator::EarthImagingMetricsAccumulator(
    std::uint64_t seed, int rule_count, double decision_step_s,
    const sim::EarthImagingTelemetry& initial)
    : step_minutes_(decision_step_s / 60.0) {
  m_.seed = seed;
  m_.overrides_by_rule.assign(rule_count, 0);
  m_.min_charge_fraction = initial.charge_fraction;
}

void EarthImagingMetricsAccumulator::add(const EarthImagingStepInfo& info,
                                         const sim::EarthImagingTelemetry& after) {
  m_.episode_return += info.reward;
  ++m_.steps;
  if (info.shield_override && info.shield_state >= 0 &&
      info.shield_state < static_cast<int>(m_.overrides_by_rule.size()))
    ++m_.overrides_by_rule[info.shield_state];
  if (info.in_access) {
    ++m_.imaging_opportunities;
    if (!previous_in_access_) ++m_.passes;
  }
  previous_in_access_ = info.in_access;
  if (info.image_a) ++m_.images_a;
  if (info.image_b) ++m_.images_b;
  if (info.image_a || info.image_b) {
    ++m_.imaging_steps;
    if (info.matched_preference) ++matched_;
    error_sum_ += info.mean_attitude_error_norm;
  }
  m_.min_charge_fraction = std::min(m_.min_charge_fraction, after.min_charge_fraction_step);
  m_.max_wheel_speed_fraction =
      std::max(m_.max_wheel_speed_fraction, after.max_wheel_speed_fraction_step);
  m_.max_body_rate_rad_s = std::max(m_.max_body_rate_rad_s, after.max_body_rate_rad_s_step);
  if (info.mode_switch) ++m_.mode_switches;
  if (info.mode_switch_failed) ++m_.mode_switch_failures;
  if (info.failure != FailureCause::none) {
    m_.failed = true;
    m_.failure = info.failure;
  }
}

EarthImagingEpisodeMetrics EarthImagingMetricsAccumulator::finish(
    std::uint64_t trajectory_hash) const {
  EarthImagingEpisodeMetrics m = m_;
  if (m.imaging_steps > 0) {
    m.fsm_match_fraction = static_cast<double>(matched_) / m.imaging_steps;
    m.mean_attitude_error_imaging = error_sum_ / m.imaging_steps;
  }
  if (m.passes > 0) {
    m.access_minutes_per_pass = m.imaging_opportunities * step_minutes_ / m.passes;
    m.images_a_per_pass = static_cast<double>(m.images_a) / m.passes;
    m.images_b_per_pass = static_cast<double>(m.images_b) / m.passes;
  }
  m.trajectory_hash = trajectory_hash;
  return m;
}

EarthImagingEpisodeMetrics run_earth_imaging_episode(EarthImagingEnv& env,
                                                     EarthImagingPolicy& policy,
                                                     std::uint64_t seed) {
  policy.begin_episode(seed);
  env.reset(seed);
  EarthImagingMetricsAccumulator metrics(seed, env.safety_shield().state_count(),
                                         env.scenario().decision_step_s, env.sim().telemetry());
  std::array<double, EarthImagingEnv::action_count> preference{};
  while (!env.done()) {
    const int action = policy.act(env, preference);
    const EarthImagingStepResult r = env.step(action, preference);
    metrics.add(*r.info, env.sim().telemetry());
  }
  return metrics.finish(env.trajectory_hash());
}

EarthImagingEvalResult evaluate_earth_imaging(EarthImagingEnv& env, EarthImagingPolicy& policy,
                                              int episodes, std::uint64_t seed,
                                              parallel::Communicator& comm,
                                              const std::function<void(int, int)>& on_episode) {
  EarthImagingEvalResult r;
  r.policy = policy.name();
  r.site = env.scenario().site.name;
  for (int i = 0; i < env.safety_shield().state_count(); ++i)
    r.rule_names.push_back(env.safety_shield().state_name(i));
  r.episodes = parallel::run_shared<EarthImagingEpisodeMetrics>(
      comm, episodes, "eval",
      [&](int i) {
        return run_earth_imaging_episode(env, policy, seed + static_cast<std::uint64_t>(i));
      },
      on_episode);
  return r;
}

std::string format_earth_imaging_summary(const EarthImagingEvalResult& r) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "earth_imaging  site=%s  policy=%s  shield=%s  episodes=%zu\n",
                r.site.c_str(), r.policy.c_str(), r.shield_enabled ? "on" : "off",
                r.episodes.size());
  out << line;
  std::snprintf(line, sizeof line, "%-30s %12s %12s %12s\n", "metric", "mean", "std", "95% ci");
  out << line << std::string(69, '-') << "\n";
  for (const auto& c : metric_columns()) {
    const std::vector<double> v = column(r, c);
    const Aggregate a = aggregate(v);
    std::snprintf(line, sizeof line, "%-30s %12.5g %12.5g %12.5g\n", c.name, a.mean, a.std, a.ci95);
    out << line;
  }
  out << std::string(69, '-') << "\n";
  int failures[3] = {0, 0, 0};
  std::vector<long> overrides(r.rule_names.size(), 0);
  for (const auto& e : r.episodes) {
    ++failures[static_cast<int>(e.failure)];
    for (std::size_t i = 0; i < overrides.size() && i < e.overrides_by_rule.size(); ++i)
      overrides[i] += e.overrides_by_rule[i];
  }
  std::snprintf(line, sizeof line, "failures: %d (wheel_overspeed %d, battery_empty %d)\n",
                failures[1] + failures[2], failures[1], failures[2]);
  out << line << "shield overrides by rule:";
  for (std::size_t i = 0; i < overrides.size(); ++i)
    if (overrides[i] > 0) out << " " << r.rule_names[i] << "=" << overrides[i];
  out << (std::all_of(overrides.begin(), overrides.end(), [](long o) { return o == 0; }) ? " none"
                                                                                         : "")
      << "\n";
  if (r.episodes.size() == 1) {
    // The episode's own hash: what a graph run of the same seed reports.
    std::snprintf(line, sizeof line, "trajectory hash: %016llx\n",
                  static_cast<unsigned long long>(r.episodes.front().trajectory_hash));
  } else {
    std::uint64_t combined = 0xcbf29ce484222325ULL;  // FNV-1a over the episodes' hashes
    for (const auto& e : r.episodes) combined = (combined ^ e.trajectory_hash) * 0x100000001b3ULL;
    std::snprintf(line, sizeof line, "trajectory hash (combined over episodes): %016llx\n",
                  static_cast<unsigned long long>(combined));
  }
  out << line;
  return out.str();
}

std::string earth_imaging_eval_json(const EarthImagingEvalResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = "earth_imaging";
  j["site"] = r.site;
  j["policy"] = r.policy;
  j["shield"] = r.shield_enabled;
  j["code_version"] = build_code_version();
  nlohmann::ordered_json agg;
  for (const auto& c : metric_columns()) {
    const std::vector<double> v = column(r, c);
    const Aggregate a = aggregate(v);
    agg[c.name] = {{"mean", a.mean}, {"std", a.std}, {"ci95", a.ci95}};
  }
  nlohmann::ordered_json failures = {{"wheel_overspeed", 0}, {"battery_empty", 0}};
  nlohmann::ordered_json overrides;
  for (const auto& name : r.rule_names) overrides[name] = 0;
  nlohmann::ordered_json eps = nlohmann::json::array();
  for (const auto& e : r.episodes) {
    nlohmann::ordered_json je;
    je["seed"] = e.seed;
    for (const auto& c : metric_columns()) je[c.name] = c.value(e);
    je["failure"] = failure_name(e.failure);
    if (e.failed)
      failures[failure_name(e.failure)] = failures[failure_name(e.failure)].get<int>() + 1;
    nlohmann::ordered_json o;
    for (std::size_t i = 0; i < r.rule_names.size() && i < e.overrides_by_rule.size(); ++i) {
      o[r.rule_names[i]] = e.overrides_by_rule[i];
      overrides[r.rule_names[i]] = overrides[r.rule_names[i]].get<int>() + e.overrides_by_rule[i];
    }
    je["shield_overrides"] = o;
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
