// What the runners of components share (nodes/graph/step_node.hpp for the components acting on
// step k, nodes/graph/sim_node.hpp for the sim, nodes/graph/ground_node.hpp for the ground): the
// topic of each message type, the DDS endpoints of declared inputs and outputs, and the check of
// what a component declares against its row of the scenario's topology.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "corvus/msg/fsw.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/policy.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/source_gate.hpp"
#include "nodes/step/step_component.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::graph {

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
  else if constexpr (std::is_same_v<M, msg::ThrusterFault>)
    return t::fault_thruster;
  else
    static_assert(sizeof(M) == 0, "no topic carries this message type");
}
// One name per topic: the DDS topics carry the names the DDS-free components know.
template <class... Ms>
constexpr bool same_topic_names() {
  return ((topic_of<Ms>().info.name == topic_name<Ms>()) && ...);
}
static_assert(
    same_topic_names<msg::Clock, msg::Measurement, msg::Resources, msg::Science, msg::Truth,
                     msg::Estimate, msg::Request, msg::Command, msg::ShieldEvent, msg::FswConfig,
                     msg::Schedule, msg::Outage, msg::ThrusterFault>());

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

inline dds::WriterOptions writer_options(ReaderHistory history) {
  dds::WriterOptions options;
  // Truth is telemetry (BEST_EFFORT) in the table; offered RELIABLE so the truth pass-through
  // navigation can lockstep on it (a RELIABLE writer also serves BEST_EFFORT readers).
  if (history == ReaderHistory::reliable_truth) options.qos = reliable_truth_qos();
  return options;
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

/// Takes every waiting sample of an input the node does not step on; each well-formed one of the
/// launch's writer (`sources`) goes to `use`, the others are logged with the reason and dropped.
template <class Port, class Use>
void drain_each(Port& port, SourceGate& sources, NodeLog& log, Use&& use) {
  while (take_from_writer(*port.reader, port.scratch, sources, log)) {
    if (auto why = port.check(port.scratch)) {
      log.reject(port.reader->topic().name, port.scratch.header().step(), *why);
      continue;
    }
    use(port.scratch);
  }
}

/// Takes every waiting sample of a latched input; each well-formed one goes to the component.
template <class Port, class C>
void drain_latched(Port& port, C& c, SourceGate& sources, NodeLog& log) {
  drain_each(port, sources, log, [&](const auto& m) { c.on_latched(m, log); });
}

/// A read of the topology: the topic and how it is read.
struct DeclaredRead {
  std::string_view topic;
  sim::ReadKind kind;
};

/// The topics of a tuple of declared inputs, read as `kind`, appended to `reads`.
template <class Decl>
void add_reads(const Decl& decl, sim::ReadKind kind, std::vector<DeclaredRead>& reads) {
  std::apply(
      [&](const auto&... in) {
        (reads.push_back(
             {topic_of<typename std::remove_cvref_t<decltype(in)>::Message>().info.name, kind}),
         ...);
      },
      decl);
}

/// The topics of a tuple of declared outputs.
template <class Decl>
std::vector<std::string_view> written_topics(const Decl& decl) {
  return std::apply(
      [](const auto&... out) {
        return std::vector<std::string_view>{
            topic_of<typename std::remove_cvref_t<decltype(out)>::Message>().info.name...};
      },
      decl);
}

/// What component `participant` of `scenario` declares it reads and writes, against its row of
/// the topology: a component that reads or writes what the topology does not say (or misses a
/// topic it says) is a programming error, refused before any entity is made.
void check_against_topology(std::string_view scenario, std::string_view participant,
                            const std::vector<DeclaredRead>& reads,
                            const std::vector<std::string_view>& writes);

/// The writers of a tuple of declared outputs, in declaration order.
template <class Decl>
auto make_writers(dds::Participant& participant, const Decl& decl) {
  return std::apply(
      [&](const auto&... o) {
        return std::make_tuple(OutputPort<std::remove_cvref_t<decltype(o)>>{std::make_unique<
            dds::Writer<PubSubOf<typename std::remove_cvref_t<decltype(o)>::Message>>>(
            participant, topic_of<typename std::remove_cvref_t<decltype(o)>::Message>(),
            writer_options(o.history))}...);
      },
      decl);
}

/// The readers of a tuple of declared inputs in declaration order, each waking `wake` unless
/// `wakes` is false (a side stream nothing waits for need not wake the node).
template <class Decl>
auto make_readers(dds::Participant& participant, Wakeup& wake, const Decl& decl,
                  bool wakes = true) {
  return std::apply(
      [&](const auto&... i) {
        [[maybe_unused]] const auto options = [&](const auto& in) {
          using M = typename std::remove_cvref_t<decltype(in)>::Message;
          dds::ReaderOptions<M> o = waking<M>(wake, reader_qos(in.history));
          if (!wakes) o.on_data_available = nullptr;
          return o;
        };
        return std::make_tuple(InputPort<std::remove_cvref_t<decltype(i)>>{
            std::make_unique<
                dds::Reader<PubSubOf<typename std::remove_cvref_t<decltype(i)>::Message>>>(
                participant, topic_of<typename std::remove_cvref_t<decltype(i)>::Message>(),
                options(i)),
            i.check,
            {}}...);
      },
      decl);
}

/// Publishes every outbox marked to send on its writer (same order); false if one failed, which
/// is logged naming the topic and step.
template <class Writers, class Boxes>
bool publish_outboxes(Writers& writers, const Boxes& boxes, std::int64_t k, NodeLog& log) {
  bool ok = true;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    const auto publish = [&](auto& port, const auto& box) {
      if (box.send && !port.writer->publish(box.msg)) {
        log.error("publishing " + std::string(port.writer->topic().name) + " step " +
                  std::to_string(k) + " failed");
        ok = false;
      }
    };
    (publish(std::get<I>(writers), std::get<I>(boxes)), ...);
  }
  (std::make_index_sequence<std::tuple_size_v<Boxes>>{});
  return ok;
}

/// A node's main for the components Cs of one participant: parses `argv` against the schema of
/// `kind` (run_node), builds the one of Cs whose scenario the node's parameters name and returns
/// `run(args, log, component)`. A scenario none of them flies is refused with one line.
template <class... Cs, class Run>
int run_scenario_component(std::string_view kind, int argc, char** argv, Run run) {
  return run_node(kind, argc, argv, [kind, &run](const launch::NodeArguments& args, NodeLog& log) {
    const std::string scenario = args.parameters.text("scenario");
    int code = -1;
    const auto try_one = [&]<class C>() {
      if (code >= 0 || scenario != C::scenario) return;
      C component(args.parameters);
      if (args.check_only) {
        // The component was built from its parameters and files; the profile loads without a
        // participant (nothing joins DDS).
        dds::check_profile(args.profile);
        dds::check_security({}, args.name);
        code = 0;
        return;
      }
      code = run(args, log, component);
    };
    (try_one.template operator()<Cs>(), ...);
    if (code < 0) refuse_scenario(args.parameters, "corvus-" + std::string(kind));
    return code;
  });
}

}  // namespace corvus::graph
