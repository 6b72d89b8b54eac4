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
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_component.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::graph {

namespace detail {

/// The topic a message type is published on (each type has exactly one).
template <class M>
constexpr const auto& topic_of() {
  namespace t = dds::topics;
  if constexpr (std::is_same_v<M, msg::Clock>)
    return t::sim_clock;
  else if constexpr (std::is_same_v<M, msg::Measurement>)
    return t::sim_measurement;
  else if constexpr (std::is_same_v<M, msg::Resources>)
    return t::sim_resources;
  else if constexpr (std::is_same_v<M, msg::Science>)
    return t::sim_science;
  else if constexpr (std::is_same_v<M, msg::Truth>)
    return t::sim_truth;
  else if constexpr (std::is_same_v<M, msg::Estimate>)
    return t::nav_estimate;
  else if constexpr (std::is_same_v<M, msg::Request>)
    return t::policy_request;
  else if constexpr (std::is_same_v<M, msg::Command>)
    return t::shield_command;
  else if constexpr (std::is_same_v<M, msg::ShieldEvent>)
    return t::shield_event;
  else if constexpr (std::is_same_v<M, msg::FswConfig>)
    return t::fsw_config;
  else if constexpr (std::is_same_v<M, msg::Schedule>)
    return t::ground_schedule;
  else if constexpr (std::is_same_v<M, msg::Outage>)
    return t::ground_outage;
  else
    static_assert(sizeof(M) == 0, "no topic carries this message type");
}
template <class M>
using PubSubOf = typename std::remove_cvref_t<decltype(topic_of<M>())>::PubSubType;

inline dds::QosOverrides reader_qos(ReaderHistory history) {
  switch (history) {
    case ReaderHistory::standard:
      return {};
    case ReaderHistory::deep:
      return deep_history_qos();
    case ReaderHistory::reliable_truth:
      return reliable_truth_qos();
  }
  return {};
}

template <class In>
struct InputPort {
  using Message = typename In::Message;
  std::unique_ptr<dds::Reader<PubSubOf<Message>>> reader;
  Check<Message> check;
  Message scratch;
};

template <class Out>
struct OutputPort {
  using Message = typename Out::Message;
  std::unique_ptr<dds::Writer<PubSubOf<Message>>> writer;
};

template <class T>
struct MessagesOf;
template <class... Ports>
struct MessagesOf<std::tuple<Ports...>> {
  using Inputs = StepInputs<typename Ports::Message...>;
  using Boxes = Outboxes<typename Ports::Message...>;
};

inline std::tuple<> no_ports() {
  return {};
}

template <class C>
auto latched_of(const C& c) {
  if constexpr (requires { c.latched(); }) {
    return c.latched();
  } else {
    return no_ports();
  }
}

/// The component's declared reads (of `kind`) and writes against its row of the topology: a
/// component that reads or writes what the topology does not say (or misses a topic it says) is
/// a programming error, refused before any entity is made.
template <class C, class Ins, class Latched, class Outs>
void check_against_topology(const Ins& ins, const Latched& latched, const Outs& outs) {
  const sim::Topology& t = sim::scenario_topology(C::scenario);
  const sim::Participant* p = t.find(C::participant);
  const std::string who = std::string(C::participant) + " of " + std::string(C::scenario);
  if (p == nullptr) throw std::logic_error(who + ": no such participant in the topology");
  int declared_reads = 1;  // /sim/clock
  if (!p->reads_topic("/sim/clock"))
    throw std::logic_error(who + ": the topology has it not read /sim/clock");
  const auto check_read = [&](std::string_view topic, sim::ReadKind kind) {
    ++declared_reads;
    for (const sim::TopicRead& r : p->reads) {
      if (r.topic == topic && r.kind == kind) return;
    }
    throw std::logic_error(who + ": reads " + std::string(topic) +
                           " other than the topology declares");
  };
  std::apply(
      [&](const auto&... in) {
        (check_read(topic_of<typename std::remove_cvref_t<decltype(in)>::Message>().info.name,
                    sim::ReadKind::step),
         ...);
      },
      ins);
  std::apply(
      [&](const auto&... in) {
        (check_read(topic_of<typename std::remove_cvref_t<decltype(in)>::Message>().info.name,
                    sim::ReadKind::latched),
         ...);
      },
      latched);
  int topology_reads = 0;
  for (const sim::TopicRead& r : p->reads) topology_reads += r.topic.empty() ? 0 : 1;
  if (declared_reads != topology_reads)
    throw std::logic_error(who + ": declares " + std::to_string(declared_reads) +
                           " reads, the topology " + std::to_string(topology_reads));
  int declared_writes = 0;
  const auto check_write = [&](std::string_view topic) {
    ++declared_writes;
    if (!p->writes_topic(topic))
      throw std::logic_error(who + ": writes " + std::string(topic) +
                             ", which the topology does not declare");
  };
  std::apply(
      [&](const auto&... out) {
        (check_write(topic_of<typename std::remove_cvref_t<decltype(out)>::Message>().info.name),
         ...);
      },
      outs);
  int topology_writes = 0;
  for (const std::string_view w : p->writes) topology_writes += w.empty() ? 0 : 1;
  if (declared_writes != topology_writes)
    throw std::logic_error(who + ": declares " + std::to_string(declared_writes) +
                           " writes, the topology " + std::to_string(topology_writes));
}

/// Takes every sample waiting on an input: a well-formed one of an acceptable step is copied into
/// its slot (sequences keep their capacity, so the steady state does not allocate); others are
/// logged with the reason and dropped.
template <class Port, class Inputs>
void drain(Port& port, Inputs& in, StepGate& gate, NodeLog& log) {
  using M = typename Port::Message;
  while (port.reader->take(port.scratch)) {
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

/// Takes every waiting sample of a latched input; each well-formed one goes to the component.
template <class Port, class C>
void drain_latched(Port& port, C& c, NodeLog& log) {
  while (port.reader->take(port.scratch)) {
    if (auto why = port.check(port.scratch)) {
      log.reject(port.reader->topic().name, port.scratch.header().step(), *why);
      continue;
    }
    c.on_latched(port.scratch, log);
  }
}

}  // namespace detail

/// Runs component `c` as a node of the graph until /sim/clock says the episode is done or a
/// shutdown is requested. Returns the node's exit code.
template <class C>
int run_step_node(const launch::NodeArguments& args, NodeLog& log, C& c) {
  const int observers = static_cast<int>(args.parameters.unsigned_integer("observers"));
  const auto in_decl = c.inputs();
  const auto latched_decl = detail::latched_of(c);
  const auto out_decl = c.outputs();
  detail::check_against_topology<C>(in_decl, latched_decl, out_decl);
  using InputsT = typename detail::MessagesOf<std::remove_cvref_t<decltype(in_decl)>>::Inputs;
  using BoxesT = typename detail::MessagesOf<std::remove_cvref_t<decltype(out_decl)>>::Boxes;
  const auto failed = [] { return dds::shutdown_requested() ? 0 : 1; };

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, std::string(c.starting_detail()));

  // Downstream first: the step output's readers, then this node's own readers.
  auto outs = std::apply(
      [&](const auto&... o) {
        return std::make_tuple(
            detail::OutputPort<std::remove_cvref_t<decltype(o)>>{std::make_unique<
                dds::Writer<detail::PubSubOf<typename std::remove_cvref_t<decltype(o)>::Message>>>(
                participant,
                detail::topic_of<typename std::remove_cvref_t<decltype(o)>::Message>())}...);
      },
      out_decl);
  if (!wait_for_step_readers(*std::get<0>(outs).writer, C::scenario, observers, log))
    return failed();
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  const auto make_inputs = [&](const auto& decl) {
    return std::apply(
        [&](const auto&... i) {
          return std::make_tuple(detail::InputPort<std::remove_cvref_t<decltype(i)>>{
              std::make_unique<dds::Reader<
                  detail::PubSubOf<typename std::remove_cvref_t<decltype(i)>::Message>>>(
                  participant,
                  detail::topic_of<typename std::remove_cvref_t<decltype(i)>::Message>(),
                  waking<typename std::remove_cvref_t<decltype(i)>::Message>(
                      wake, detail::reader_qos(i.history))),
              i.check,
              {}}...);
        },
        decl);
  };
  auto ins = make_inputs(in_decl);
  auto latched = make_inputs(latched_decl);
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
    const bool done = take_clocks(clock_r, clock, gate, log, [&](const msg::Clock& m) {
      if constexpr (requires { c.on_clock(m); }) c.on_clock(m);
    });
    if (done) break;
    std::apply([&](auto&... l) { (detail::drain_latched(l, c, log), ...); }, latched);
    std::apply([&](auto&... i) { (detail::drain(i, in, gate, log), ...); }, ins);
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
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      const auto publish = [&](auto& port, auto& box) {
        if (box.send && !port.writer->publish(box.msg))
          log.error("publishing " + std::string(port.writer->topic().name) + " step " +
                    std::to_string(k) + " failed");
      };
      (publish(std::get<I>(outs), std::get<I>(boxes)), ...);
    }
    (std::make_index_sequence<std::tuple_size_v<BoxesT>>{});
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
  return 0;
}

/// A node's main: parses `argv` against the schema of `kind` (run_node), then runs the component
/// of the scenario the node's parameters name, one of Cs. A scenario none of them flies is refused
/// with one line.
template <class... Cs>
int run_components(std::string_view kind, int argc, char** argv) {
  return run_node(kind, argc, argv, [kind](const launch::NodeArguments& args, NodeLog& log) {
    const std::string scenario = args.parameters.text("scenario");
    int code = -1;
    const auto try_one = [&]<class C>() {
      if (code >= 0 || scenario != C::scenario) return;
      C component(args.parameters);
      code = run_step_node(args, log, component);
    };
    (try_one.template operator()<Cs>(), ...);
    if (code < 0) refuse_scenario(args.parameters, "corvus-" + std::string(kind));
    return code;
  });
}

}  // namespace corvus::graph
