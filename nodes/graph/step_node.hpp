// The graph runner of step components (nodes/step/step_component.hpp): one node body for every
// participant that acts on decision step k once its inputs of k are in (nav, policy, shield and
// executive of every scenario). It does, once for all of them:
//   - the participant of the node's command line, the heartbeat (starting, running, safe mode);
//   - the writers of the component's outputs, the first of which (the step output) waits for
//     every reader the scenario's topology lists for its topic (plus the launch's observers)
//     before any reader is made, so the chain connects downstream first and the sim never
//     publishes step 0 into it half-connected;
//   - the readers of /sim/clock, of the step inputs and of the latched inputs, each waking the
//     node (a condition notified by the readers' data-available callbacks), then the wait for every
//     reader to match its writers (wait_for_upstream);
//   - the synchroniser: every sample is checked (a malformed one is logged with the reason and
//     dropped), stale and unannounced steps are refused by the step gate, and the inputs of step k
//     are matched by header.step (an exact-time policy, as ROS 2 message_filters has one);
//   - publishing, the heartbeat's step, the safe-mode transitions the component reports, the wait
//     for observers to acknowledge a command or configuration, and the end of the episode.
// What the component declares is checked against its row of the topology first.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "corvus/msg/health.h"
#include "corvus/msg/sim.h"
#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/component_ports.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/source_gate.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_component.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::graph {

namespace detail {

/// Takes every sample waiting on an input: a well-formed one of an acceptable step is copied into
/// its slot (sequences keep their capacity, so the steady state does not allocate); others are
/// logged with the reason and dropped.
template <class Port, class Inputs>
void drain(Port& port, Inputs& in, StepGate& gate, SourceGate& sources, NodeLog& log) {
  using M = typename Port::Message;
  while (take_from_writer(*port.reader, port.scratch, sources, log)) {
    const std::int64_t step = port.scratch.header().step();
    if (auto why = port.check(port.scratch)) {
      log.reject(port.reader->topic().name, step, *why);
      continue;
    }
    if (auto why = gate.check(step)) {
      log.reject(port.reader->topic().name, step, *why);
      continue;
    }
    if (gate.move_to(step)) log.info("moved ahead to step " + std::to_string(step));
    StepSlot<M>& slot = in.template slot<M>();
    slot.msg = port.scratch;
    slot.ready = true;
    slot.arrival = std::chrono::steady_clock::now();
  }
}

}  // namespace detail

/// Runs component `c` as a node of the graph until /sim/clock says the episode is done or a
/// shutdown is requested. Returns the node's exit code.
template <class C>
int run_step_node(const launch::NodeArguments& args, NodeLog& log, C& c) {
  const int observers = static_cast<int>(args.parameters.unsigned_integer("observers"));
  const auto in_decl = c.inputs();
  const auto latched_decl = latched_of(c);
  const auto out_decl = c.outputs();
  {
    std::vector<DeclaredRead> reads{{"/sim/clock", sim::ReadKind::clock}};
    add_reads(in_decl, sim::ReadKind::step, reads);
    add_reads(latched_decl, sim::ReadKind::latched, reads);
    check_against_topology(C::scenario, C::participant, reads, written_topics(out_decl));
  }
  using InputsT = typename MessagesOf<std::remove_cvref_t<decltype(in_decl)>>::Inputs;
  using BoxesT = typename MessagesOf<std::remove_cvref_t<decltype(out_decl)>>::Boxes;
  const auto failed = [] { return dds::shutdown_requested() ? 0 : 1; };

  dds::install_shutdown_handlers();
  // Each step input only from the launch's writer of its topic (source_gate.hpp).
  SourceGate sources(C::scenario, args.parameters, args.name);
  dds::Participant participant = sources.participant(participant_options(args));
  dds::HeartbeatMonitor monitor(participant, sources.monitor_options());
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, std::string(c.starting_detail()));

  // Downstream first: the step output's readers, then this node's own readers.
  auto outs = make_writers(participant, out_decl);
  if (!wait_for_step_readers(*std::get<0>(outs).writer, C::scenario, observers, log))
    return failed();
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  auto ins = make_readers(participant, wake, in_decl);
  auto latched = make_readers(participant, wake, latched_decl);
  const bool upstream = std::apply(
      [&](auto&... i) {
        return std::apply(
            [&](auto&... l) { return wait_for_upstream(log, clock_r, *i.reader..., *l.reader...); },
            latched);
      },
      ins);
  if (!upstream) return failed();
  heartbeat.set_state(msg::NODE_RUNNING, c.running_detail());

  StepGate gate;
  msg::Clock clock;
  InputsT in;
  BoxesT boxes;
  std::apply([&](auto&... b) { ((b.msg.header().source() = args.name.c_str()), ...); }, boxes);
  bool in_safe_mode = false;

  while (!dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    const bool done = take_clocks(clock_r, clock, gate, sources, log, [&](const msg::Clock& m) {
      if constexpr (requires { c.on_clock(m); }) c.on_clock(m);
    });
    if (done) break;
    std::apply([&](auto&... l) { (drain_latched(l, c, sources, log), ...); }, latched);
    std::apply([&](auto&... i) { (detail::drain(i, in, gate, sources, log), ...); }, ins);
    // An input of a step the node moved past (e.g. the final /sim/truth, which has no other
    // inputs) is dropped here.
    in.drop_older(gate.expected());
    const std::int64_t k = gate.expected();
    bool ready = false;
    if constexpr (requires { c.ready(in, k); }) {
      ready = c.ready(in, k);
    } else {
      ready = in.all_ready();
    }
    if (!ready) continue;

    std::apply([](auto&... b) { ((b.send = false), ...); }, boxes);
    const StepOutcome outcome = c.step(k, in, boxes, log);
    publish_outboxes(outs, boxes, k, log);
    heartbeat.set_step(k, outcome.sim_time_ns);
    if (outcome.safe_mode && !in_safe_mode) {
      log.info(outcome.safe_mode_reason);
      heartbeat.set_state(msg::NODE_SAFE_MODE, "no command");
      in_safe_mode = true;
    } else if (!outcome.safe_mode && in_safe_mode) {
      log.info("commands are back at step " + std::to_string(k) + ": leaving safe mode");
      heartbeat.set_state(msg::NODE_RUNNING);
      in_safe_mode = false;
    }
    // A command or configuration keeps one sample (a late joiner gets the latest): with an observer
    // such as the recorder, every reader acknowledges it before the node moves on.
    auto& step_writer = *std::get<0>(outs).writer;
    const dds::QosKind step_qos = step_writer.topic().qos;
    if (step_qos == dds::QosKind::command || step_qos == dds::QosKind::configuration)
      settle_for_observers(step_writer, observers, log);
    gate.finished(k);
    in.clear();
  }
  sources.log_totals(log);
  return 0;
}

/// A node's main: runs the component of the node's scenario, one of Cs, as a step node.
template <class... Cs>
int run_components(std::string_view kind, int argc, char** argv) {
  return run_scenario_component<Cs...>(
      kind, argc, argv, [](const launch::NodeArguments& args, NodeLog& log, auto& c) {
        return run_step_node(args, log, c);
      });
}

}  // namespace corvus::graph
