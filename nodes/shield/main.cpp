// corvus-shield: the safety-spec shield as a node. On /policy/request k, /sim/resources k (charge
// and wheel speeds) and /nav/estimate k (body rate) it runs Shield::filter with the policy's
// probabilities as the ranking — the call the in-process environment makes — and publishes
// /shield/command k, plus a /shield/event for each override. enabled=false passes requests through.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/earth_imaging_messages.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/node_runtime.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_io.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/shield/earth_imaging_shield_inputs.hpp"
#include "nodes/shield/shield.hpp"
#include "policy/env/earth_imaging_env.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus {
namespace {
using std::chrono::steady_clock;

int run_shield(const launch::NodeArguments& args, graph::NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  // Readers beyond the graph's own to wait for (the recorder of `corvus launch --record`).
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  if (p.text("scenario") == "small_body") return graph::run_small_body_shield(args, log);
  graph::require_earth_imaging(p, "corvus-shield");
  const bool enabled = p.boolean("enabled");
  const shield::Shield safety = p.has("spec") ? shield::Shield::from_file(p.text("spec"))
                                              : shield::Shield::embedded("earth_imaging");
  if (safety.action_count() != graph::kEarthImagingModes)
    throw config::ConfigError("corvus-shield --param: spec: declares " +
                              std::to_string(safety.action_count()) + " actions, expected 4");
  for (int a = 0; a < graph::kEarthImagingModes; ++a) {
    if (safety.action_name(a) != policy::earth_imaging_action_names[a])
      throw config::ConfigError("corvus-shield --param: spec: action " + std::to_string(a) +
                                " is '" + safety.action_name(a) + "', expected '" +
                                std::string(policy::earth_imaging_action_names[a]) + "'");
  }
  const shield::EarthImagingShieldInputs inputs(safety);

  dds::install_shutdown_handlers();
  dds::Participant participant(graph::participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the executive");
  dds::Writer command_w(participant, dds::topics::shield_command);
  dds::Writer event_w(participant, dds::topics::shield_event);
  if (!graph::wait_for_step_readers(command_w, "earth_imaging", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  graph::Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, graph::waking<msg::Clock>(wake));
  dds::Reader request_r(participant, dds::topics::policy_request,
                        graph::waking<msg::Request>(wake, graph::deep_history_qos()));
  dds::Reader resources_r(participant, dds::topics::sim_resources,
                          graph::waking<msg::Resources>(wake));
  dds::Reader estimate_r(participant, dds::topics::nav_estimate,
                         graph::waking<msg::Estimate>(wake));
  if (!graph::wait_for_upstream(log, clock_r, request_r, resources_r, estimate_r))
    return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING);

  graph::StepGate gate;
  msg::Clock clock;
  msg::Request request_scratch;
  msg::Resources resources_scratch;
  msg::Estimate estimate_scratch;
  graph::Slot<msg::Request> request;
  graph::Slot<msg::Resources> resources;
  graph::Slot<msg::Estimate> estimate;
  msg::Command command;
  command.header().source() = args.name.c_str();
  command.action_kind(msg::ACTION_MODE);
  msg::ShieldEvent event;
  event.header().source() = args.name.c_str();
  event.kind(msg::SHIELD_EVENT_OVERRIDE);
  const std::uint32_t all_allowed = (1u << graph::kEarthImagingModes) - 1;
  bool done = false;

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    if (graph::take_clocks(clock_r, clock, gate, log, [](const msg::Clock&) {})) done = true;
    if (done) break;
    graph::drain_into(request_r, request_scratch, request, gate, log, graph::check_request);
    graph::drain_into(resources_r, resources_scratch, resources, gate, log, graph::check_resources);
    graph::drain_into(estimate_r, estimate_scratch, estimate, gate, log, graph::check_estimate);
    request.drop_older(gate.expected());
    resources.drop_older(gate.expected());
    estimate.drop_older(gate.expected());
    if (!request.ready || !resources.ready || !estimate.ready) continue;

    const std::int64_t k = gate.expected();
    const int requested = request.msg.mode();
    shield::Shield::Decision d{requested, false, -1, requested};
    shield::Telemetry tm;
    std::uint32_t allowed = all_allowed;
    if (enabled) {
      tm = inputs.make(resources.msg.charge_fraction(), resources.msg.max_wheel_speed_fraction(),
                       resources.msg.wheel_speed_norm_fraction(),
                       estimate.msg.body_rate_norm_rad_s());
      d = safety.filter(requested, request.msg.probabilities(), tm);
      allowed = safety.allowed_mask(d.state);
    }
    const graph::ShieldVerdict verdict{requested, d.action, d.overridden, enabled ? d.state : -1,
                                       allowed};
    graph::publish_shield_verdict(command_w, event_w, k, request.msg.header().sim_time_ns(),
                                  verdict, safety, tm.view(), command, event, log);
    graph::settle_for_observers(command_w, observers, log);
    heartbeat.set_step(k, command.header().sim_time_ns());
    gate.finished(k);
    request.ready = resources.ready = estimate.ready = false;
  }
  return 0;
}

}  // namespace
}  // namespace corvus

int main(int argc, char** argv) {
  return corvus::graph::run_node("shield", argc, argv, corvus::run_shield);
}
