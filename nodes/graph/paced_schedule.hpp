// Paced time for the sim nodes (DESIGN.md "Time"): sim time s (since the episode start) is due at
// wall t0 + s / rate and the sim never waits for the graph; /sim/clock also ticks clock_hz times a
// wall second, each tick on its own schedule (tick n at wall t0 + n / clock_hz) carrying the sim
// time it stands for. Used by both scenarios' sims; the step boundaries are theirs to publish.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>

#include "nodes/dds/shutdown.hpp"
#include "nodes/step/node_runtime.hpp"

namespace corvus::graph {

class PacedSchedule {
 public:
  using Clock = std::chrono::steady_clock;

  /// `rate` sim seconds per wall second, `clock_hz` ticks per wall second (both > 0, checked by
  /// the node schema). The schedule starts now.
  PacedSchedule(double rate, double clock_hz)
      : rate_(rate), tick_wall_s_(1.0 / clock_hz), start_(Clock::now()) {}

  double rate() const { return rate_; }
  /// The wall time at which sim time `sim_s` is due.
  Clock::time_point due(double sim_s) const { return at_wall(sim_s / rate_); }
  /// How late it is for sim time `sim_s`, wall seconds (negative: early).
  double lateness_s(double sim_s) const {
    return std::chrono::duration<double>(Clock::now() - due(sim_s)).count();
  }

  /// Waits until sim time end_s() is due. end_s is read again after every wake-up, so a step
  /// whose length is decided meanwhile (a configuration flown) ends on its own time. Meanwhile
  /// poll() runs at every wake-up (on `wake` or every 20 ms), and tick(sim_s) for every clock
  /// tick due after `begin_s` (a tick at or before the boundary is the boundary's own) and more
  /// than 1 µs before the end. Returns false when a shutdown was requested.
  template <class End, class Poll, class Tick>
  bool wait_until(double begin_s, End&& end_s, Wakeup& wake, Poll&& poll, Tick&& tick) {
    const double begin_wall_s = begin_s / rate_;
    while (static_cast<double>(next_tick_) * tick_wall_s_ <= begin_wall_s) ++next_tick_;
    while (!dds::shutdown_requested()) {
      const double end_wall_s = end_s() / rate_;
      const double tick_at_s = static_cast<double>(next_tick_) * tick_wall_s_;
      const bool tick_first = tick_at_s < end_wall_s - 1e-6;
      const Clock::time_point wake_at = at_wall(tick_first ? tick_at_s : end_wall_s);
      const Clock::time_point now = Clock::now();
      if (now >= wake_at) {
        if (!tick_first) return true;
        tick(tick_at_s * rate_);
        ++next_tick_;
        continue;
      }
      wake.wait(std::min<Clock::duration>(wake_at - now, std::chrono::milliseconds(20)));
      poll();
    }
    return false;
  }

 private:
  Clock::time_point at_wall(double wall_s) const {
    return start_ +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wall_s));
  }

  double rate_;
  double tick_wall_s_;
  Clock::time_point start_;
  std::int64_t next_tick_ = 1;
};

}  // namespace corvus::graph
