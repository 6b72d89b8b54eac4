// The ground runner: one node body for the ground component of every scenario
// (nodes/ground/ground_components.hpp). What the component declares is checked against its row of
// the topology first; then, once for all of them, the runner makes
//   - the participant of the node's command line and the heartbeat (starting, running, the step of
//     the latest /sim/clock);
//   - the writers of /ground/schedule and /ground/outage (TRANSIENT_LOCAL: a late joiner gets the
//     latest revision and every outage), the reader of /sim/clock and the readers of the latched
//     inputs (the outages of `corvus outage inject`), each waking the node on data;
// and flies the ground segment of seed paper 001, Sec. IV.D: the outages announced before the node
// started are taken for a moment (they arrive as their writers match), so the episode starts on
// the plan they make; the scripted outages are announced, then the first revision; every outage
// that changes the plan later gives a new revision. It runs until /sim/clock reports the end of
// the episode or SIGINT/SIGTERM.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

#include "corvus/msg/fault.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/health.h"
#include "corvus/msg/sim.h"
#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/component_ports.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_component.hpp"

namespace corvus::graph {

/// How long the ground takes outages announced before it started, before its first schedule
/// (discovery of a writer that already runs takes tens of ms over the loopback profile).
inline constexpr std::chrono::milliseconds kEarlyOutageSettle{300};

/// Runs ground component `g` as the node of the graph. Returns the node's exit code.
template <class G>
int run_ground_node(const launch::NodeArguments& args, NodeLog& log, G& g) {
  const auto latched_decl = latched_of(g);
  const auto out_decl = g.outputs();
  constexpr bool writes_faults = requires {
    g.scripted_faults();
  };
  using Outs = std::remove_cvref_t<decltype(out_decl)>;
  static_assert(
      writes_faults ? std::is_same_v<Outs, std::tuple<Output<msg::Schedule>, Output<msg::Outage>,
                                                      Output<msg::ThrusterFault>>>
                    : std::is_same_v<Outs, std::tuple<Output<msg::Schedule>, Output<msg::Outage>>>,
      "a ground component writes /ground/schedule, then /ground/outage (and, with scripted "
      "faults, /fault/thruster)");
  {
    std::vector<DeclaredRead> reads{{"/sim/clock", sim::ReadKind::clock}};
    add_reads(latched_decl, sim::ReadKind::latched, reads);
    check_against_topology(G::scenario, G::participant, reads, written_topics(out_decl));
  }
  constexpr bool takes_outages =
      std::tuple_size_v<std::remove_cvref_t<decltype(latched_decl)>> != 0;

  dds::install_shutdown_handlers();
  // The clock only from the launch's sim, outages only from the launch's writers and
  // `corvus outage inject` (source_gate.hpp).
  SourceGate sources(G::scenario, args.parameters, args.name);
  dds::Participant participant = sources.participant(participant_options(args));
  dds::HeartbeatMonitor monitor(participant, sources.monitor_options());
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, std::string(g.starting_detail()));
  dds::Writer schedule_w(participant, topic_of<msg::Schedule>());
  dds::Writer outage_w(participant, topic_of<msg::Outage>());
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  auto latched = make_readers(participant, wake, latched_decl);
  const auto take_latched = [&] {
    std::apply([&](auto&... l) { (drain_latched(l, g, sources, log), ...); }, latched);
  };

  msg::Schedule schedule;  // the component's current revision, with this node as its source
  const auto publish_schedule = [&] {
    schedule = g.schedule();
    schedule.header().source() = args.name.c_str();
    if (!schedule_w.publish(schedule)) {
      log.error("publishing /ground/schedule failed");
      return false;
    }
    log.info(g.revision_line());
    return true;
  };

  if constexpr (takes_outages) {
    for (const auto until = std::chrono::steady_clock::now() + kEarlyOutageSettle;
         std::chrono::steady_clock::now() < until && !dds::shutdown_requested();) {
      wake.wait(std::chrono::milliseconds(20));
      take_latched();
    }
  }
  msg::Outage announced;
  const auto scripted = g.scripted_outages();
  for (std::size_t i = 0; i < scripted.size(); ++i) {
    announced = scripted[i];
    announced.header().source() = args.name.c_str();
    if (!outage_w.publish(announced)) {
      log.error("publishing /ground/outage " + std::to_string(i + 1) + " failed");
      return 1;
    }
  }
  // The scripted thruster faults, then the marker that they are all out (the sim waits for it).
  // The writer lives as long as the node: its TRANSIENT_LOCAL history reaches a late sim.
  std::unique_ptr<dds::Writer<PubSubOf<msg::ThrusterFault>>> fault_w;
  if constexpr (writes_faults) {
    fault_w = std::make_unique<dds::Writer<PubSubOf<msg::ThrusterFault>>>(
        participant, topic_of<msg::ThrusterFault>());
    msg::ThrusterFault fault;
    for (const msg::ThrusterFault& f : g.scripted_faults()) {
      fault = f;
      fault.header().source() = args.name.c_str();
      if (!fault_w->publish(fault)) {
        log.error("publishing /fault/thruster " + std::to_string(f.fault_id()) + " failed");
        return 1;
      }
    }
  }
  if (!publish_schedule()) return 1;
  std::uint32_t published = schedule.revision();
  heartbeat.set_state(msg::NODE_RUNNING, g.running_detail());

  StepGate gate;  // take_clocks' bookkeeping: the ground acts on no decision step
  msg::Clock clock;
  bool done = false;
  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(100));
    done = take_clocks(clock_r, clock, gate, sources, log, [&](const msg::Clock& m) {
      heartbeat.set_step(m.header().step(), m.header().sim_time_ns());
      if constexpr (requires { g.on_clock(m); }) g.on_clock(m);
    });
    take_latched();
    if (g.schedule().revision() != published) {
      if (!publish_schedule()) return 1;
      published = schedule.revision();
    }
  }
  sources.log_totals(log);
  return 0;
}

/// The ground's main: parses `argv` against the schema of `kind`, then runs the ground component
/// of the scenario the node's parameters name, one of Gs. A scenario none of them flies is refused
/// with one line.
template <class... Gs>
int run_ground_components(std::string_view kind, int argc, char** argv) {
  return run_scenario_component<Gs...>(
      kind, argc, argv, [](const launch::NodeArguments& args, NodeLog& log, auto& g) {
        return run_ground_node(args, log, g);
      });
}

}  // namespace corvus::graph
