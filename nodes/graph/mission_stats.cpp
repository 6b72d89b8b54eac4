#include "nodes/graph/mission_stats.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace corvus::graph {

Percentiles percentiles(std::vector<double> samples) {
  Percentiles p;
  p.count = samples.size();
  if (samples.empty()) return p;
  std::sort(samples.begin(), samples.end());
  // Nearest rank: the smallest value with at least q of the sample at or below it.
  const auto rank = [&](double q) {
    const auto r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
    return samples[std::clamp<std::size_t>(r, 1, samples.size()) - 1];
  };
  p.p50 = rank(0.50);
  p.p99 = rank(0.99);
  p.max = samples.back();
  return p;
}

MissionGraphStats::MissionGraphStats(double paced_rate, int steps, std::size_t clock_events)
    : rate_(paced_rate) {
  latency_s_.reserve(static_cast<std::size_t>(std::max(steps, 0)));
  clock_lateness_s_.reserve(clock_events);
  safe_mode_.reserve(16);
  missing_.reserve(16);
  watchdog_.reserve(16);
}

void MissionGraphStats::add_step(Intervals& runs, std::int64_t k) {
  if (!runs.empty() && runs.back().second + 1 == k) {
    runs.back().second = k;
  } else {
    runs.emplace_back(k, k);
  }
}

void MissionGraphStats::config_received(std::int64_t k, double latency_s, bool safe_mode) {
  latency_s_.push_back(latency_s);
  if (safe_mode) {
    ++safe_mode_steps_;
    add_step(safe_mode_, k);
  }
}

void MissionGraphStats::config_missing(std::int64_t k) {
  ++configs_missing_;
  add_step(missing_, k);
}

void MissionGraphStats::clock_published(double lateness_s) {
  clock_lateness_s_.push_back(lateness_s);
}

namespace {
nlohmann::ordered_json ms(const Percentiles& p) {
  return {{"p50", p.p50 * 1e3}, {"p99", p.p99 * 1e3}, {"max", p.max * 1e3}, {"count", p.count}};
}
}  // namespace

std::string MissionGraphStats::json() const {
  nlohmann::ordered_json j;
  j["time_mode"] = rate_ > 0.0 ? "paced" : "lockstep";
  if (rate_ > 0.0) j["rate"] = rate_;
  j["steps"] = steps_;
  j["wall_s"] = wall_s_;
  j["configs_missing"] = configs_missing_;
  j["configs_late"] = configs_late_;
  j["safe_mode_steps"] = safe_mode_steps_;
  const auto runs = [](const Intervals& v) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& [first, last] : v) a.push_back({first, last});
    return a;
  };
  j["safe_mode_intervals"] = runs(safe_mode_);
  j["missing_config_intervals"] = runs(missing_);
  j["watchdog_steps"] = watchdog_steps_;
  j["watchdog_intervals"] = runs(watchdog_);
  // The run of `runs` the rejoin falls in or ends: the gap the respawn bridged (its effect).
  const auto bridged = [](const Intervals& runs, std::int64_t lost, std::int64_t rejoined) {
    for (auto it = runs.rbegin(); it != runs.rend(); ++it) {
      const auto& [first, last] = *it;
      if (first <= rejoined + 1 && last >= std::max<std::int64_t>(lost, 0) - 1 &&
          last + 1 >= rejoined - 1)
        return nlohmann::ordered_json::array({first, last});
    }
    return nlohmann::ordered_json();
  };
  nlohmann::ordered_json rejoins = nlohmann::ordered_json::array();
  for (const Rejoin& r : rejoins_) {
    nlohmann::ordered_json e;
    e["node"] = r.node;
    e["lost_at_step"] =
        r.lost_at_step >= 0 ? nlohmann::ordered_json(r.lost_at_step) : nlohmann::ordered_json();
    e["rejoined_at_step"] = r.rejoined_at_step;
    e["safe_mode_interval"] = bridged(safe_mode_, r.lost_at_step, r.rejoined_at_step);
    e["missing_config_interval"] = bridged(missing_, r.lost_at_step, r.rejoined_at_step);
    rejoins.push_back(std::move(e));
  }
  j["respawns"] = std::move(rejoins);
  // Samples the sim rejected by topic, and every stranger: who it is, what it wrote on.
  nlohmann::ordered_json by_topic = nlohmann::ordered_json::object();
  nlohmann::ordered_json strangers = nlohmann::ordered_json::array();
  for (const Stranger& s : strangers_) {
    nlohmann::ordered_json e;
    e["participant"] = s.participant;
    e["guid_prefix"] = s.guid_prefix;
    e["topics_written"] = s.topics_written;
    nlohmann::ordered_json rejected = nlohmann::ordered_json::object();
    for (const auto& [topic, n] : s.rejected) {
      rejected[topic] = n;
      by_topic[topic] = by_topic.value(topic, std::uint64_t{0}) + n;
    }
    e["rejected_samples"] = std::move(rejected);
    strangers.push_back(std::move(e));
  }
  j["rejected_strangers"] = std::move(by_topic);
  j["strangers"] = std::move(strangers);
  j["unauthenticated_participants"] = unauthenticated_;
  j["step_latency_ms"] = ms(percentiles(latency_s_));
  if (rate_ > 0.0) j["clock_lateness_ms"] = ms(percentiles(clock_lateness_s_));
  return j.dump();
}

std::string summary_with_graph(const std::string& summary_json, const MissionGraphStats& stats) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(summary_json);
  j["graph"] = nlohmann::ordered_json::parse(stats.json());
  return j.dump(2) + "\n";
}

}  // namespace corvus::graph
