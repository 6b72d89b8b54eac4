// corvus-ground: the ground segment as a node. Publishes /ground/schedule once (TRANSIENT_LOCAL,
// so late joiners get it; earth_imaging has no contact windows: revision 0, empty) and each
// configured outage on /ground/outage, then stays alive (heartbeat) until /sim/clock reports the
// end of the episode or SIGINT/SIGTERM.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/step/earth_imaging_messages.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_io.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus {
namespace {

int run_ground(const launch::NodeArguments& args, graph::NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  if (p.text("scenario") == "small_body") return graph::run_small_body_ground(args, log);
  const std::vector<launch::Outage> outages =
      p.has("outages") ? p.outages("outages") : std::vector<launch::Outage>{};

  dds::install_shutdown_handlers();
  dds::Participant participant(graph::participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  dds::Writer schedule_w(participant, dds::topics::ground_schedule);
  dds::Writer outage_w(participant, dds::topics::ground_outage);
  graph::Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, graph::waking<msg::Clock>(wake));

  msg::Schedule schedule;
  schedule.header().source() = args.name.c_str();
  schedule.header().step(0);
  schedule.revision(0);
  if (!schedule_w.publish(schedule)) {
    log.error("publishing /ground/schedule failed");
    return 1;
  }
  for (std::size_t i = 0; i < outages.size(); ++i) {
    msg::Outage o;
    graph::fill_scripted_outage(outages[i], static_cast<std::uint32_t>(i + 1), args.name,
                                "configured outage", o);
    if (!outage_w.publish(o)) {
      log.error("publishing /ground/outage " + std::to_string(i + 1) + " failed");
      return 1;
    }
  }
  heartbeat.set_state(msg::NODE_RUNNING, p.text("scenario"));
  log.info("schedule revision 0 (" + p.text("scenario") + ": no contact windows), " +
           std::to_string(outages.size()) + " outage(s)");

  msg::Clock clock;
  bool done = false;
  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(100));
    while (clock_r.take(clock)) {
      if (auto why = graph::check_clock(clock)) {
        log.reject(clock_r.topic().name, clock.header().step(), *why);
        continue;
      }
      heartbeat.set_step(clock.header().step(), clock.header().sim_time_ns());
      if (clock.episode_done()) done = true;
    }
  }
  return 0;
}

}  // namespace
}  // namespace corvus

int main(int argc, char** argv) {
  return corvus::graph::run_node("ground", argc, argv, corvus::run_ground);
}
