// The report of `corvus eval --scenario small_body` (small_body_eval.hpp): the printed summary
// table and the JSON record.
#include "policy/eval/small_body_eval.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "policy/eval/earth_imaging_eval.hpp"  // aggregate(): mean, std, 95 % interval
#include "sim/base/code_version.hpp"

namespace corvus::policy {
namespace {

using sim::small_body::SmallBodyAction;

constexpr int kMaps = sim::small_body::map_count;
/// Table 7's order of the maps (6 PM, 2 PM, 10 AM: maps 0, 1, 2) as labels.
constexpr std::array<const char*, kMaps> kMapLabels = {"6pm", "2pm", "10am"};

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
