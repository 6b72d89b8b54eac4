// A step component (DESIGN.md, "Components, topology, runners"): one participant of one scenario,
// DDS-free, over the message set's plain data types. It declares the inputs it reads for decision
// step k and the outputs it writes, and says what to do with the inputs of one step; the graph
// runner (nodes/graph/step_node.hpp) makes the endpoints, assembles each step by header.step and
// publishes. A component C provides:
//
//   static constexpr std::string_view participant;   // its row of the scenario's topology
//   static constexpr std::string_view scenario;
//   explicit C(const launch::ParameterSet& node_parameters);   // throws config::ConfigError
//   std::string_view starting_detail() const;        // the heartbeat's detail while starting
//   std::string running_detail() const;              // and once running
//   auto inputs() const;    // std::tuple of input<Message>(check[, history]): the step inputs
//   auto latched() const;   // the same for TRANSIENT_LOCAL inputs (optional)
//   auto outputs() const;   // std::tuple of output<Message>(): the first is the step output
//   void on_clock(const msg::Clock&);                       // optional: every accepted clock
//   void on_latched(const Message&, NodeLog&);              // per latched input type
//   bool ready(const StepInputs<...>& in, std::int64_t k) const;  // optional; default: all in
//   StepOutcome step(std::int64_t k, const StepInputs<...>& in, Outboxes<...>& out, NodeLog&);
//
// Every message type names one topic (nodes/dds/topics.hpp), so a component declares its inputs
// and outputs by type. What it declares is checked against the topology when the node starts.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "corvus/msg/fault.h"
#include "corvus/msg/fsw.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/policy.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "nodes/step/node_runtime.hpp"  // NodeLog

namespace corvus::graph {

/// The topic a message type is carried on, as users type it (each type has exactly one; the DDS
/// topics of nodes/dds/topics.hpp carry the same names, checked where both are seen).
template <class M>
constexpr std::string_view topic_name() {
  if constexpr (std::is_same_v<M, msg::Clock>)
    return "/sim/clock";
  else if constexpr (std::is_same_v<M, msg::Measurement>)
    return "/sim/measurement";
  else if constexpr (std::is_same_v<M, msg::Resources>)
    return "/sim/resources";
  else if constexpr (std::is_same_v<M, msg::Science>)
    return "/sim/science";
  else if constexpr (std::is_same_v<M, msg::Truth>)
    return "/sim/truth";
  else if constexpr (std::is_same_v<M, msg::Estimate>)
    return "/nav/estimate";
  else if constexpr (std::is_same_v<M, msg::Request>)
    return "/policy/request";
  else if constexpr (std::is_same_v<M, msg::Command>)
    return "/shield/command";
  else if constexpr (std::is_same_v<M, msg::ShieldEvent>)
    return "/shield/event";
  else if constexpr (std::is_same_v<M, msg::FswConfig>)
    return "/fsw/config";
  else if constexpr (std::is_same_v<M, msg::Schedule>)
    return "/ground/schedule";
  else if constexpr (std::is_same_v<M, msg::Outage>)
    return "/ground/outage";
  else if constexpr (std::is_same_v<M, msg::ThrusterFault>)
    return "/fault/thruster";
  else
    static_assert(sizeof(M) == 0, "no topic carries this message type");
}

/// nullopt for a well-formed sample, else the reason it is rejected.
template <class Message>
using Check = std::function<std::optional<std::string>(const Message&)>;

/// The reader history of an input.
enum class ReaderHistory {
  standard,  ///< the topic's QoS row (nodes/dds/qos.hpp)
  /// KEEP_LAST 400 (the most Fast DDS keeps per instance): lockstep inputs survive a burst of
  /// other samples on the topic (a rogue publisher's flood while the node is descheduled on a
  /// loaded machine) until the node takes them.
  deep,
  /// RELIABLE, KEEP_LAST 16: /sim/truth (telemetry, BEST_EFFORT in the table) as the sim offers
  /// it, so the truth pass-through can lockstep on it.
  reliable_truth,
};

/// Reserves every bounded sequence of `m` to its IDL bound (idl/common.idl), so copying messages
/// into it never allocates (the in-process runner's steady state).
template <class M>
void reserve_bounds(M& m) {
  if constexpr (std::is_same_v<M, msg::Measurement>) {
    m.wheel_speed_rad_s().reserve(msg::MAX_WHEELS);
    m.landmarks().reserve(msg::MAX_LANDMARKS);
  } else if constexpr (std::is_same_v<M, msg::Truth>) {
    m.wheel_speed_rad_s().reserve(msg::MAX_WHEELS);
  } else if constexpr (std::is_same_v<M, msg::Science>) {
    m.captures().reserve(msg::MAX_INSTRUMENTS);
    m.time_since_capture_s().reserve(msg::MAX_INSTRUMENTS);
  } else if constexpr (std::is_same_v<M, msg::Estimate>) {
    m.time_since_capture_s().reserve(msg::MAX_INSTRUMENTS);
    m.state().reserve(msg::MAX_STATE_DIM);
    m.covariance().reserve(msg::MAX_COVARIANCE);
  } else if constexpr (std::is_same_v<M, msg::Request>) {
    m.probabilities().reserve(msg::MAX_ACTIONS);
  } else if constexpr (std::is_same_v<M, msg::ShieldEvent>) {
    m.telemetry().reserve(msg::MAX_TELEMETRY);
  } else if constexpr (std::is_same_v<M, msg::FswConfig>) {
    m.record().time_since_capture_s().reserve(msg::MAX_INSTRUMENTS);
  } else if constexpr (std::is_same_v<M, msg::Schedule>) {
    m.windows().reserve(msg::MAX_CONTACTS);
  }
}

/// A declared input: its message type (hence topic), the check of each sample, the history.
template <class M>
struct Input {
  using Message = M;
  Check<M> check;
  ReaderHistory history = ReaderHistory::standard;
};
template <class M>
Input<M> input(Check<M> check, ReaderHistory history = ReaderHistory::standard) {
  return Input<M>{std::move(check), history};
}

/// A declared output, and the QoS its writer offers beyond the topic's row (reliable_truth: the
/// truth pass-through's lockstep; `deep` is the same as standard for a writer).
template <class M>
struct Output {
  using Message = M;
  ReaderHistory history = ReaderHistory::standard;
};
template <class M>
Output<M> output(ReaderHistory history = ReaderHistory::standard) {
  return Output<M>{history};
}

/// The accepted sample of one step input for the step being assembled, and when it came.
template <class Message>
struct StepSlot {
  Message msg;
  bool ready = false;
  std::chrono::steady_clock::time_point arrival{};
};

/// The step inputs of step k as the synchroniser assembled them: each in or not.
template <class... Messages>
class StepInputs {
 public:
  /// The sample of step k of that type, nullptr if it is not in.
  template <class M>
  const M* get() const {
    const StepSlot<M>& s = std::get<StepSlot<M>>(slots_);
    return s.ready ? &s.msg : nullptr;
  }
  /// When the sample of that type came (meaningful once it is in).
  template <class M>
  std::chrono::steady_clock::time_point arrival() const {
    return std::get<StepSlot<M>>(slots_).arrival;
  }
  /// Sets the sample of type M for the step being assembled (the in-process runner's delivery).
  template <class M>
  void put(const M& m) {
    StepSlot<M>& s = std::get<StepSlot<M>>(slots_);
    s.msg = m;
    s.ready = true;
  }
  bool all_ready() const { return (std::get<StepSlot<Messages>>(slots_).ready && ...); }
  template <class M>
  StepSlot<M>& slot() {
    return std::get<StepSlot<M>>(slots_);
  }
  /// Drops the inputs of steps before `expected` (the node moved on).
  void drop_older(std::int64_t expected) {
    (drop(std::get<StepSlot<Messages>>(slots_), expected), ...);
  }
  void clear() { ((std::get<StepSlot<Messages>>(slots_).ready = false), ...); }
  /// reserve_bounds on every slot's message.
  void reserve() { (reserve_bounds(std::get<StepSlot<Messages>>(slots_).msg), ...); }

 private:
  template <class M>
  static void drop(StepSlot<M>& s, std::int64_t expected) {
    if (s.ready && s.msg.header().step() < expected) s.ready = false;
  }
  std::tuple<StepSlot<Messages>...> slots_;
};

/// An output message of the step and whether the component sends it this step. The message keeps
/// its contents (and its sequences their capacity) between steps; the runner stamps its source.
template <class Message>
struct Outbox {
  Message msg;
  bool send = false;
};
template <class... Messages>
using Outboxes = std::tuple<Outbox<Messages>...>;

/// The outbox of type M of `out`.
template <class M, class... Ms>
Outbox<M>& outbox(Outboxes<Ms...>& out) {
  return std::get<Outbox<M>>(out);
}

/// What the component reports of a step it acted on.
struct StepOutcome {
  std::int64_t sim_time_ns = 0;  ///< the heartbeat's time of step k
  /// The node flew the step on its declared fallback (the executive without a command): the
  /// heartbeat says NODE_SAFE_MODE ("no command") until a step is flown normally again, and
  /// `safe_mode_reason` is logged once on entering it.
  bool safe_mode = false;
  std::string safe_mode_reason{};  // {}: no -Wmissing-field-initializers for StepOutcome{t}
};

}  // namespace corvus::graph
