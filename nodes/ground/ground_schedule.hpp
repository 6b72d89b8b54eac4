// The small_body ground segment's contact plan as logic with no DDS (seed paper 001, Sec. II.I,
// IV.D): the prescribed DSN downlink windows (sim/small_body/dsn.hpp), the outages in force, and
// the windows the ground publishes on /ground/schedule. An outage removes its stations from every
// window it overlaps (DsnSchedule::apply_outage); a window left with no station stays in the plan
// as dropped, which is what gives the policy the paper's zero indicator inside it (Sec. IV.D).
// The ground node and the tests run this class; the sim and the policy fly on what it publishes.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sim/small_body/dsn.hpp"

namespace corvus::ground {

/// An outage notice as /ground/outage carries it, in sim seconds.
struct OutageNotice {
  std::uint32_t id = 0;  ///< a repeat of the id replaces the outage; cancelled revokes it
  sim::small_body::StationMask stations = sim::small_body::all_dsn_stations;
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();  ///< infinity: until further notice
  bool cancelled = false;
};

class GroundSchedule {
 public:
  /// Windows that start before `publish_until_s` are published (the episode's horizon plus the
  /// indicator's 24-h look-ahead is enough for the policy, Sec. II.G).
  /// `prescribed`: the scenario's schedule (sim::dsn_schedule_of: its windows and passes).
  GroundSchedule(const sim::small_body::DsnSchedule& prescribed, double publish_until_s);

  /// Applies a notice; returns true if the published windows or the outages in force changed. Throws
  /// std::invalid_argument for end <= start or more than max_dsn_outages outages in force.
  bool apply(const OutageNotice& notice);

  /// The windows to publish, in time order (each with its stations, 0 when dropped).
  std::span<const sim::small_body::DownlinkWindow> windows() const { return published_; }
  int outages_in_force() const { return static_cast<int>(outages_.size()); }
  /// The outages in force, in the order they were first applied.
  std::span<const OutageNotice> outages() const { return outages_; }
  /// Bumped by every change of the published windows or of the outages in force.
  std::uint32_t revision() const { return revision_; }

 private:
  void rebuild();

  sim::small_body::DsnSchedule schedule_;
  double publish_until_s_;
  std::vector<OutageNotice> outages_;
  std::vector<sim::small_body::DownlinkWindow> published_;
  std::uint32_t revision_ = 0;
};

}  // namespace corvus::ground
