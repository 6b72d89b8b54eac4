#include "nodes/ground/ground_schedule.hpp"

#include <algorithm>
#include <stdexcept>

#include "sim/scenarios/small_body_sim.hpp"

namespace corvus::ground {

using sim::small_body::DownlinkWindow;
using sim::small_body::StationMask;

GroundSchedule::GroundSchedule(const sim::small_body::DsnSchedule& prescribed,
                               double publish_until_s)
    : schedule_(prescribed), publish_until_s_(publish_until_s) {
  outages_.reserve(sim::max_dsn_outages);
  published_.reserve(static_cast<std::size_t>(prescribed.parameters().window_count));
  rebuild();
}

bool GroundSchedule::apply(const OutageNotice& notice) {
  const std::vector<OutageNotice> outages_before = outages_;
  const auto same = [&](const OutageNotice& o) { return o.id == notice.id; };
  const auto found = std::find_if(outages_.begin(), outages_.end(), same);
  if (notice.cancelled) {
    if (found == outages_.end()) return false;
    outages_.erase(found);
  } else {
    if (!(notice.start_s < notice.end_s))
      throw std::invalid_argument("outage " + std::to_string(notice.id) + ": end before start");
    if (found != outages_.end()) {
      *found = notice;
    } else {
      if (outages_.size() >= static_cast<std::size_t>(sim::max_dsn_outages))
        throw std::invalid_argument("more than " + std::to_string(sim::max_dsn_outages) +
                                    " outages in force");
      outages_.push_back(notice);
    }
  }
  const std::vector<DownlinkWindow> before = published_;
  rebuild();
  const bool outages_changed =
      !std::equal(outages_before.begin(), outages_before.end(), outages_.begin(), outages_.end(),
                  [](const OutageNotice& a, const OutageNotice& b) {
                    return a.id == b.id && a.stations == b.stations && a.start_s == b.start_s &&
                           a.end_s == b.end_s;
                  });
  const bool changed =
      outages_changed ||
      !std::equal(before.begin(), before.end(), published_.begin(), published_.end(),
                  [](const DownlinkWindow& a, const DownlinkWindow& b) {
                    return a.start_s == b.start_s && a.end_s == b.end_s && a.stations == b.stations;
                  });
  if (changed) ++revision_;
  return changed;
}

void GroundSchedule::rebuild() {
  schedule_.restore();
  for (const OutageNotice& o : outages_) schedule_.apply_outage(o.stations, o.start_s, o.end_s);
  published_.clear();
  for (const DownlinkWindow& w : schedule_.windows())
    if (w.start_s < publish_until_s_) published_.push_back(w);
}

}  // namespace corvus::ground
