#include "nodes/graph/node_dds.hpp"

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "corvus/msg/health.h"

namespace corvus::graph {

PeerStart::PeerStart(dds::Participant& participant, std::vector<std::string> peers)
    : peers_(std::move(peers)) {
  if (!peers_.empty()) monitor_.emplace(participant);
}

PeerStart::PeerStart(dds::Participant& participant, const launch::ParameterSet& sim_parameters)
    : PeerStart(participant, sim_parameters.has("peers")
                                 ? launch::split_node_names(sim_parameters.text("peers"))
                                 : std::vector<std::string>{}) {}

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
