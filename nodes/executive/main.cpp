// corvus-executive: the earth_imaging mode executive as a node. On /shield/command k and
// /sim/science k (the target in view at the start of k), with the episode seed from /sim/clock,
// it runs EarthImagingExecutive::step — the class the in-process environment runs — and publishes
// /fsw/config k: the configuration and the bookkeeping the sim needs to book the step. Without a
// command for step k within command_deadline_s it commands its declared safe mode and publishes
// that with safe_mode = true.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/executive/earth_imaging_executive.hpp"
#include "nodes/graph/earth_imaging_messages.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/node_runtime.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_io.hpp"
#include "nodes/graph/step_readers.hpp"
#include "policy/env/earth_imaging_setup.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"

namespace corvus {
namespace {
using std::chrono::steady_clock;

int run_executive(const launch::NodeArguments& args, graph::NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  // Readers beyond the graph's own to wait for (the recorder of `corvus launch --record`).
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  if (p.text("scenario") == "small_body") return graph::run_small_body_executive(args, log);
  graph::require_earth_imaging(p, "corvus-executive");
  const std::optional<executive::ImagingMode> safe_mode =
      policy::earth_imaging_mode_by_name(p.text("safe_mode"));
  if (!safe_mode)
    throw config::ConfigError("corvus-executive --param: safe_mode: '" + p.text("safe_mode") +
                              "' is not one of: image_a, image_b, charge, momentum_dump");
  const double deadline_s = p.number("command_deadline_s");
  auto command_deadline = graph::seconds(deadline_s);

  const sim::EarthImagingScenario scenario = graph::load_scenario(p);
  executive::EarthImagingExecutive exec(
      policy::earth_imaging_executive_params(scenario, *safe_mode));

  dds::install_shutdown_handlers();
  dds::Participant participant(graph::participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the sim");
  dds::Writer config_w(participant, dds::topics::fsw_config);
  // Downstream first: upstream readers are created once /fsw/config reaches the sim, so the sim
  // (which waits for them) never publishes step 0 into a half-connected chain.
  if (!graph::wait_for_step_readers(config_w, "earth_imaging", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  graph::Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, graph::waking<msg::Clock>(wake));
  dds::Reader science_r(participant, dds::topics::sim_science, graph::waking<msg::Science>(wake));
  // A deep reader history: /shield/command is KEEP_LAST 1, and a flood of (rejected) samples from a
  // rogue writer must not evict the shield's command before it is taken.
  dds::Reader command_r(participant, dds::topics::shield_command,
                        graph::waking<msg::Command>(wake, graph::deep_history_qos()));
  if (!graph::wait_for_upstream(log, clock_r, science_r, command_r))
    return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING);

  graph::StepGate gate;
  msg::Clock clock;
  msg::Science science_scratch;
  msg::Command command_scratch;
  graph::Slot<msg::Science> science;
  graph::Slot<msg::Command> command;
  msg::FswConfig out;
  out.header().source() = args.name.c_str();
  std::optional<std::uint64_t> seed;
  bool started = false;
  bool in_safe_mode = false;
  bool done = false;
  steady_clock::time_point science_arrival{};

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    const auto on_clock = [&](const msg::Clock& c) {
      if (!seed) seed = c.episode_seed();
      // Paced, a configuration matters only if it reaches the sim within its step: the deadline
      // is at most half the step's wall time (else, with a deadline longer than a step, every new
      // step's science would restart the wait and safe mode would never come).
      if (c.time_mode() == msg::TIME_MODE_PACED && c.pace_rate() > 0.0) {
        const double half_step_s =
            0.5 * static_cast<double>(c.step_duration_ns()) * 1e-9 / c.pace_rate();
        if (half_step_s < deadline_s) command_deadline = graph::seconds(half_step_s);
      }
    };
    if (graph::take_clocks(clock_r, clock, gate, log, on_clock)) done = true;
    if (done) break;
    if (graph::drain_into(science_r, science_scratch, science, gate, log, graph::check_science) > 0)
      science_arrival = steady_clock::now();
    graph::drain_into(command_r, command_scratch, command, gate, log, graph::check_command);
    science.drop_older(gate.expected());
    command.drop_older(gate.expected());
    if (!science.ready || !seed) continue;

    const std::int64_t k = gate.expected();
    const bool have_command = command.ready;
    if (!have_command && steady_clock::now() - science_arrival < command_deadline) continue;

    if (!started) {
      exec.reset(*seed);  // EarthImagingEnv::reset: the episode seed seeds the switch model
      started = true;
      if (k != 0) log.info("joined the episode at step " + std::to_string(k));
    }
    const bool in_access = science.msg.target().in_access();
    const int commanded = have_command ? command.msg.mode() : static_cast<int>(*safe_mode);
    const executive::ExecutiveStep ex = exec.step(commanded, in_access);
    graph::fill_config(ex, exec.fsm(), in_access,
                       have_command ? command.msg.requested_mode() : commanded,
                       have_command && command.msg.overridden(),
                       have_command ? command.msg.shield_state() : -1, out);
    graph::publish_step_config(config_w, heartbeat, k, science.msg.header().sim_time_ns(),
                               have_command, "/shield/command",
                               std::chrono::duration<double>(command_deadline).count(),
                               p.text("safe_mode"), in_safe_mode, out, log);
    graph::settle_for_observers(config_w, observers, log);
    gate.finished(k);
    science.ready = false;
    command.ready = false;
  }
  return 0;
}

}  // namespace
}  // namespace corvus

int main(int argc, char** argv) {
  return corvus::graph::run_node("executive", argc, argv, corvus::run_executive);
}
