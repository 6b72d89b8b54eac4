#include "nodes/graph/node_dds.hpp"

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "corvus/msg/health.h"

namespace corvus::graph {

PeerStart::PeerStart(dds::Participant& participant, std::vector<std::string> peers,
                     std::function<void(const dds::NodeHealth&)> also)
    : peers_(std::move(peers)), also_(std::move(also)) {
  if (peers_.empty()) return;
  dds::HeartbeatMonitorOptions o;
  o.on_change = [this](const dds::NodeHealth& h) { on_change(h); };
  monitor_.emplace(participant, o);
}

void PeerStart::on_change(const dds::NodeHealth& h) {
  if (also_) also_(h);
  const std::lock_guard lock(mutex_);
  const std::int64_t k = step_.load(std::memory_order_relaxed);
  if (!h.alive) {
    if (k >= 0) lost_at_.try_emplace(h.node, k);
    return;
  }
  const auto [known, first] = pid_.try_emplace(h.node, h.pid);
  if (first) return;  // its start, not a respawn
  if (known->second != h.pid) {
    known->second = h.pid;
    rejoining_[h.node] = h.pid;
  }
  // The respawn rejoins at the first step it acts on, as its own heartbeat says.
  const auto r = rejoining_.find(h.node);
  if (r == rejoining_.end() || r->second != h.pid || h.step < 0) return;
  const auto lost = lost_at_.find(h.node);
  rejoins_.push_back({h.node, lost != lost_at_.end() ? lost->second : -1, h.step, h.pid});
  rejoining_.erase(r);
  if (lost != lost_at_.end()) lost_at_.erase(lost);
}

std::vector<PeerStart::Rejoin> PeerStart::rejoins() const {
  const std::lock_guard lock(mutex_);
  return rejoins_;
}

PeerStart::PeerStart(dds::Participant& participant, const launch::ParameterSet& sim_parameters,
                     std::function<void(const dds::NodeHealth&)> also)
    : PeerStart(participant,
                sim_parameters.has("peers") ? launch::split_node_names(sim_parameters.text("peers"))
                                            : std::vector<std::string>{},
                std::move(also)) {}

bool PeerStart::wait(NodeLog& log, std::chrono::nanoseconds timeout) const {
  if (!monitor_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return !dds::shutdown_requested();
  }
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::vector<std::string> waiting = peers_;
  while (true) {
    std::erase_if(waiting, [&](const std::string& name) {
      const std::optional<dds::NodeHealth> h = monitor_->node(name);
      return h && h->alive && h->state == msg::NODE_RUNNING;
    });
    if (waiting.empty()) return true;
    if (dds::shutdown_requested()) return false;
    if (std::chrono::steady_clock::now() > until) {
      std::string names;
      for (const std::string& name : waiting) names += (names.empty() ? "" : ", ") + name;
      log.error("timed out waiting for the heartbeat of " + names + " to report running");
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace corvus::graph
