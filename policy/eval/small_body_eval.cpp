// Evaluation on the small_body environment (small_body_eval.hpp): the Sec. IV.D outage options and
// the episode loop. The policies, the metrics and the report are in small_body_policies.cpp,
// small_body_metrics.cpp and small_body_report.cpp.
#include "policy/eval/small_body_eval.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <span>

#include "policy/eval/episode_records.hpp"
#include "policy/parallel/byte_archive.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::policy {
namespace {

/// A whole string as a finite number.
bool parse_number(const std::string& text, double& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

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
                                        std::uint64_t seed, std::span<const sim::DsnOutage> outages,
                                        parallel::Communicator& comm,
                                        const std::function<void(int, int)>& on_episode) {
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
  r.episodes = parallel::run_shared<SmallBodyEpisodeMetrics>(
      comm, episodes, "eval",
      [&](int i) {
        return run_small_body_episode(env, policy, seed + static_cast<std::uint64_t>(i));
      },
      on_episode);
  return r;
}

}  // namespace corvus::policy
