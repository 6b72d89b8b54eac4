#include "nodes/graph/node_dds.hpp"

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "corvus/msg/health.h"
#include "nodes/dds/heartbeat.hpp"

namespace corvus::graph {

bool wait_for_peers(dds::Participant& participant, const std::vector<std::string>& peers,
                    NodeLog& log, std::chrono::nanoseconds timeout) {
  if (peers.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return !dds::shutdown_requested();
  }
  const dds::HeartbeatMonitor monitor(participant);
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::vector<std::string> waiting = peers;
  while (true) {
    std::erase_if(waiting, [&](const std::string& name) {
      const std::optional<dds::NodeHealth> h = monitor.node(name);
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
