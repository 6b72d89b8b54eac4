// What a graph run adds to the mission summary beyond `corvus eval`'s metrics: how the lockstep or
// paced schedule went (DESIGN.md, "Time": late and missing commands are counted, not hidden), the
// steps flown on the executive's safe mode, and the decision-step latency through the graph.
// No DDS here: the sim node feeds it.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace corvus::graph {

/// p50, p99 and max of a sample, in the sample's unit (nearest-rank percentiles).
struct Percentiles {
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};
Percentiles percentiles(std::vector<double> samples);

class MissionGraphStats {
 public:
  /// `paced_rate` 0 for lockstep. `steps` sizes the buffers so that recording does not allocate.
  MissionGraphStats(double paced_rate, int steps, std::size_t clock_events = 0);

  /// Step k was flown on its /fsw/config, which arrived `latency_s` after the sim published k.
  void config_received(std::int64_t k, double latency_s, bool safe_mode);
  /// Step k was flown without its /fsw/config (the sim held the last configuration).
  void config_missing(std::int64_t k);
  /// Step k was flown on the scenario's safe configuration by the sim's watchdog (after
  /// `watchdog_missed_configs` configurations missed in a row).
  void watchdog_step(std::int64_t k) {
    add_step(watchdog_, k);
    ++watchdog_steps_;
  }
  /// Peer `node` came back as another process (a respawn) at step `rejoined_at_step`; its
  /// heartbeat was lost at `lost_at_step` (-1: not seen before it was back). The summary lists it
  /// with its effect: the run of steps flown on the executive's safe mode, and the run flown
  /// without a configuration, that the rejoin ends (or falls in).
  void peer_rejoined(std::string node, std::int64_t lost_at_step, std::int64_t rejoined_at_step) {
    rejoins_.push_back({std::move(node), lost_at_step, rejoined_at_step});
  }
  /// A source of samples that is not the launch's writer of their topic (source_gate.hpp): its
  /// name and GUID prefix, the topics of the graph it offered writers on, and the samples of it
  /// the sim rejected by topic.
  struct Stranger {
    std::string participant;
    std::string guid_prefix;
    std::vector<std::string> topics_written;
    std::vector<std::pair<std::string, std::uint64_t>> rejected;
  };
  void strangers(std::vector<Stranger> strangers, std::uint64_t unauthenticated_participants) {
    strangers_ = std::move(strangers);
    unauthenticated_ = unauthenticated_participants;
  }
  /// A /fsw/config arrived for a step already flown.
  void config_late() { ++configs_late_; }
  /// A /sim/clock sample went out `lateness_s` after its wall-clock schedule (paced mode).
  void clock_published(double lateness_s);
  void finish(int steps, double wall_s) {
    steps_ = steps;
    wall_s_ = wall_s;
  }

  int configs_missing() const { return configs_missing_; }
  int configs_late() const { return configs_late_; }
  int safe_mode_steps() const { return safe_mode_steps_; }
  using Intervals = std::vector<std::pair<std::int64_t, std::int64_t>>;
  /// Runs of consecutive steps flown on the executive's safe mode, [first, last].
  const Intervals& safe_mode_intervals() const { return safe_mode_; }
  /// Runs of consecutive steps flown without their configuration (the last one held).
  const Intervals& missing_config_intervals() const { return missing_; }
  /// Runs of consecutive steps the watchdog flew on the safe configuration.
  const Intervals& watchdog_intervals() const { return watchdog_; }

  /// The summary's "graph" object, as JSON text.
  std::string json() const;

 private:
  static void add_step(Intervals& runs, std::int64_t k);

  double rate_ = 0.0;
  int steps_ = 0;
  double wall_s_ = 0.0;
  int configs_missing_ = 0;
  int configs_late_ = 0;
  int safe_mode_steps_ = 0;
  int watchdog_steps_ = 0;
  std::vector<double> latency_s_;
  std::vector<double> clock_lateness_s_;
  Intervals safe_mode_;
  Intervals missing_;
  Intervals watchdog_;
  struct Rejoin {
    std::string node;
    std::int64_t lost_at_step;
    std::int64_t rejoined_at_step;
  };
  std::vector<Rejoin> rejoins_;
  std::vector<Stranger> strangers_;
  std::uint64_t unauthenticated_ = 0;
};

/// `summary_json` (the JSON of `corvus eval`) with `stats` added as its top-level "graph" object.
std::string summary_with_graph(const std::string& summary_json, const MissionGraphStats& stats);

}  // namespace corvus::graph
