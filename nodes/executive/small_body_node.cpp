// corvus-executive for small_body (seed paper 001, Sec. II.H, Table 4): on /shield/command k,
// /nav/estimate k and /sim/science k it runs SmallBodyExecutive::step — the class SmallBodyEnv
// runs — with the state the flight software holds (the estimate) and publishes /fsw/config k: the
// configuration, the waypoint rule's outcome and the shield's verdict for the sim's books. The
// episode starts (reset) on the waypoint and the 8000-s clock /sim/science reports at the first
// step it sees. Without a command for step k within command_deadline_s it flies its safe mode
// (charge: sun pointing, instruments and transmitter off, the waypoint held) with safe_mode =
// true, on the estimate if there is one, else on the step's raw measurement (navigation is down).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/executive/small_body_executive.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/small_body_messages.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_io.hpp"
#include "nodes/graph/step_readers.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/time.hpp"

namespace corvus::graph {

int run_small_body_executive(const launch::NodeArguments& args, NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  if (p.text("safe_mode") != "charge")
    throw config::ConfigError("corvus-executive --param: safe_mode: '" + p.text("safe_mode") +
                              "': the small_body executive's safe mode is charge");
  const double deadline_s = p.number("command_deadline_s");
  auto command_deadline = seconds(deadline_s);
  const policy::SmallBodySetup setup = load_small_body_setup(p);
  const int actions = small_body_action_count(setup);
  const double shortest_mode_s =
      std::min({setup.scenario.nominal_mode_duration_s, setup.scenario.map_mode_duration_s,
                setup.scenario.navigation_mode_duration_s});
  executive::SmallBodyExecutive exec(setup.scenario,
                                     policy::small_body_flight_state(setup.mdp.observation),
                                     setup.mdp.navigation_action);

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the sim");
  dds::Writer config_w(participant, dds::topics::fsw_config);
  if (!wait_for_step_readers(config_w, "small_body", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  dds::Reader science_r(participant, dds::topics::sim_science,
                        waking<msg::Science>(wake, deep_history_qos()));
  dds::Reader measurement_r(participant, dds::topics::sim_measurement,
                            waking<msg::Measurement>(wake, deep_history_qos()));
  dds::Reader estimate_r(participant, dds::topics::nav_estimate,
                         waking<msg::Estimate>(wake, deep_history_qos()));
  dds::Reader command_r(participant, dds::topics::shield_command,
                        waking<msg::Command>(wake, deep_history_qos()));
  if (!wait_for_upstream(log, clock_r, science_r, measurement_r, estimate_r, command_r))
    return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING);

  StepGate gate;
  msg::Clock clock;
  msg::Science science_scratch;
  msg::Measurement measurement_scratch;
  msg::Estimate estimate_scratch;
  msg::Command command_scratch;
  Slot<msg::Science> science;
  Slot<msg::Measurement> measurement;
  Slot<msg::Estimate> estimate;
  Slot<msg::Command> command;
  msg::FswConfig out;
  out.header().source() = args.name.c_str();
  const auto check_command = [actions](const msg::Command& m) {
    return check_small_body_command(m, actions);
  };
  bool started = false;
  bool in_safe_mode = false;
  bool done = false;
  std::chrono::steady_clock::time_point science_arrival{};

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    // Paced, a configuration matters only if it reaches the sim within its step: the deadline is
    // at most half the wall time of the shortest mode (the sim holds the last configuration past
    // the end of its step, and with a longer deadline safe mode would come too late to be flown).
    const auto on_clock = [&](const msg::Clock& c) {
      if (c.time_mode() != msg::TIME_MODE_PACED || !(c.pace_rate() > 0.0)) return;
      const double half_step_s = 0.5 * shortest_mode_s / c.pace_rate();
      if (half_step_s < deadline_s) command_deadline = seconds(half_step_s);
    };
    if (take_clocks(clock_r, clock, gate, log, on_clock)) done = true;
    if (done) break;
    if (drain_into(science_r, science_scratch, science, gate, log, check_small_body_science) > 0)
      science_arrival = std::chrono::steady_clock::now();
    drain_into(measurement_r, measurement_scratch, measurement, gate, log,
               check_small_body_measurement);
    drain_into(estimate_r, estimate_scratch, estimate, gate, log, check_small_body_estimate);
    drain_into(command_r, command_scratch, command, gate, log, check_command);
    science.drop_older(gate.expected());
    measurement.drop_older(gate.expected());
    estimate.drop_older(gate.expected());
    command.drop_older(gate.expected());
    if (!science.ready) continue;

    const std::int64_t k = gate.expected();
    const bool have_command = command.ready && estimate.ready;
    if (!have_command) {
      if (std::chrono::steady_clock::now() - science_arrival < command_deadline) continue;
      if (!estimate.ready && !measurement.ready) continue;  // nothing to hold the waypoint on
    }
    const msg::SmallBodyScience& s = science.msg.small_body();
    const double now_s = sim::ns_to_seconds(science.msg.header().sim_time_ns());
    if (!started) {
      exec.reset(sim::small_body::waypoint_from_flat_index(s.waypoint()),
                 s.waypoint_change_time_s());
      started = true;
      if (k != 0) log.info("joined the episode at step " + std::to_string(k));
    }
    const sim::small_body::HillState flight_state =
        estimate.ready ? estimate_hill_state(estimate.msg) : measured_hill_state(measurement.msg);
    SmallBodyRecord record;
    sim::SmallBodyConfiguration config;
    if (have_command) {
      const executive::SmallBodyExecutiveStep ex =
          exec.step(command.msg.mode(), now_s, flight_state);
      config = ex.config;
      record.requested_mode = command.msg.requested_mode();
      record.commanded_mode = command.msg.mode();
      record.overridden = command.msg.overridden();
      record.shield_state = command.msg.shield_state();
      record.waypoint_move = ex.waypoint_move;
      record.waypoint_changed = ex.waypoint_changed;
    } else {
      config = exec.safe_configuration(now_s, flight_state);
      record.requested_mode = record.commanded_mode = config.mode;
    }
    record.waypoint_change_time_s = exec.waypoints().last_change_time_s();
    fill_small_body_config(config, record, setup.scenario.waypoint_radius_m, out);
    publish_step_config(
        config_w, heartbeat, k, science.msg.header().sim_time_ns(), have_command,
        "/shield/command and /nav/estimate", deadline_s,
        estimate.ready ? "charge" : "charge, holding the waypoint on the raw measurement",
        in_safe_mode, out, log);
    settle_for_observers(config_w, observers, log);
    gate.finished(k);
    science.ready = measurement.ready = estimate.ready = command.ready = false;
  }
  return 0;
}

}  // namespace corvus::graph
