// The metrics of a small_body episode (small_body_eval.hpp): the accumulator fed step by step,
// and the Sec. IV.F bins by ||diag P||, per episode and pooled over episodes.
#include "policy/eval/small_body_eval.hpp"

#include <algorithm>
#include <array>
#include <string>

namespace corvus::policy {

using sim::small_body::SmallBodyAction;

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

void SmallBodyMetricsAccumulator::update_window_stations(
    std::span<const sim::small_body::DownlinkWindow> schedule) {
  for (SmallBodyWindowMetrics& m : m_.downlink_windows)
    for (const sim::small_body::DownlinkWindow& w : schedule)
      if (w.start_s == m.start_s && w.end_s == m.end_s) m.stations = w.stations;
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

}  // namespace corvus::policy
