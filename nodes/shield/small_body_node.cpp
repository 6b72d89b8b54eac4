// corvus-shield for small_body (seed paper 001; nodes/shield/specs/small_body.yaml): on
// /policy/request k, /sim/resources k, /sim/science k and /nav/estimate k it classifies the
// boundary as SmallBodyEnv does (small_body_shield_state: charge, buffer, ΔV against its budget,
// the flight software's range, the waypoint, the 8000-s rule's clock and, with an EKF, the
// position uncertainty √tr P_rr of the estimate's covariance) and filters the request
// with the policy's probabilities as the ranking (filter_small_body_request, the environment's
// call). Publishes /shield/command k and a /shield/event per override. enabled=false passes
// requests through.
#include <array>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/message_checks.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/small_body_messages.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_io.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/shield/shield.hpp"
#include "nodes/shield/small_body_shield_inputs.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/time.hpp"

namespace corvus::graph {

int run_small_body_shield(const launch::NodeArguments& args, NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  const policy::SmallBodySetup setup = load_small_body_setup(p);
  const int actions = small_body_action_count(setup);
  const bool enabled = p.boolean("enabled");
  const shield::Shield safety = p.has("spec") ? shield::Shield::from_file(p.text("spec"))
                                              : shield::Shield::embedded("small_body");
  try {
    shield::check_small_body_spec(safety,
                                  policy::small_body_action_names(setup.mdp.navigation_action));
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(std::string("corvus-shield --param: spec: ") + e.what());
  }
  const shield::SmallBodyShieldInputs inputs(safety);
  const policy::SmallBodyObservationScales scales =
      policy::small_body_observation_scales(setup.scenario);
  const bool uses_filter = policy::small_body_observation_uses_ekf(setup.mdp.observation);

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the executive");
  dds::Writer command_w(participant, dds::topics::shield_command);
  dds::Writer event_w(participant, dds::topics::shield_event);
  if (!wait_for_step_readers(command_w, "small_body", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  dds::Reader request_r(participant, dds::topics::policy_request,
                        waking<msg::Request>(wake, deep_history_qos()));
  dds::Reader resources_r(participant, dds::topics::sim_resources,
                          waking<msg::Resources>(wake, deep_history_qos()));
  dds::Reader science_r(participant, dds::topics::sim_science,
                        waking<msg::Science>(wake, deep_history_qos()));
  dds::Reader estimate_r(participant, dds::topics::nav_estimate,
                         waking<msg::Estimate>(wake, deep_history_qos()));
  if (!wait_for_upstream(log, clock_r, request_r, resources_r, science_r, estimate_r))
    return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING);

  StepGate gate;
  msg::Clock clock;
  msg::Request request_scratch;
  msg::Resources resources_scratch;
  msg::Science science_scratch;
  msg::Estimate estimate_scratch;
  Slot<msg::Request> request;
  Slot<msg::Resources> resources;
  Slot<msg::Science> science;
  Slot<msg::Estimate> estimate;
  msg::Command command;
  command.header().source() = args.name.c_str();
  command.action_kind(msg::ACTION_MODE);
  msg::ShieldEvent event;
  event.header().source() = args.name.c_str();
  event.kind(msg::SHIELD_EVENT_OVERRIDE);
  std::array<double, sim::small_body::small_body_action_count> ranking{};
  const std::uint32_t all_allowed = (1u << actions) - 1;
  const auto check_request = [actions](const msg::Request& m) {
    return check_small_body_request(m, actions);
  };
  bool done = false;

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    if (take_clocks(clock_r, clock, gate, log, [](const msg::Clock&) {})) done = true;
    if (done) break;
    drain_into(request_r, request_scratch, request, gate, log, check_request);
    drain_into(resources_r, resources_scratch, resources, gate, log, check_small_body_resources);
    drain_into(science_r, science_scratch, science, gate, log, check_small_body_science);
    drain_into(estimate_r, estimate_scratch, estimate, gate, log, check_small_body_estimate);
    request.drop_older(gate.expected());
    resources.drop_older(gate.expected());
    science.drop_older(gate.expected());
    estimate.drop_older(gate.expected());
    if (!request.ready || !resources.ready || !science.ready || !estimate.ready) continue;

    const std::int64_t k = gate.expected();
    const int requested = request.msg.mode();
    shield::SmallBodyShieldDecision d{requested, false, -1};
    shield::Telemetry tm;
    std::uint32_t allowed = all_allowed;
    if (enabled) {
      const msg::SmallBodyScience& s = science.msg.small_body();
      const shield::SmallBodyShieldState state = shield::small_body_shield_state(
          resources.msg.charge_fraction(), s.buffer_fraction(), s.delta_v_used_m_s(),
          scales.delta_v_budget_m_s, vector3(estimate.msg.position_m()), scales.radius_m,
          sim::small_body::waypoint_from_flat_index(s.waypoint()), s.waypoint_change_time_s(),
          setup.scenario.waypoint_change_interval_s,
          sim::ns_to_seconds(science.msg.header().sim_time_ns()),
          uses_filter
              ? shield::small_body_position_sigma_m(estimate_covariance_diagonal(estimate.msg))
              : 0.0);
      tm = inputs.make(state);
      d = shield::filter_small_body_request(safety, requested, actions, request.msg.probabilities(),
                                            tm, ranking);
      allowed = safety.allowed_mask(d.state) & all_allowed;
    }
    const ShieldVerdict verdict{requested, d.action, d.overridden, enabled ? d.state : -1, allowed};
    publish_shield_verdict(command_w, event_w, k, request.msg.header().sim_time_ns(), verdict,
                           safety, tm.view(), command, event, log);
    settle_for_observers(command_w, observers, log);
    heartbeat.set_step(k, command.header().sim_time_ns());
    gate.finished(k);
    request.ready = resources.ready = science.ready = estimate.ready = false;
  }
  return 0;
}

}  // namespace corvus::graph
