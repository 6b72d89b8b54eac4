// corvus-nav: navigation as a node. earth_imaging flies a declared truth pass-through (kind
// ESTIMATE_TRUTH): once /sim/measurement, /sim/resources, /sim/science and /sim/truth of step k
// are all in, it publishes /nav/estimate k carrying every value the observation builder and the
// shield read, copied bit for bit (no recomputation), so a graph run matches an in-process run.
#include <chrono>
#include <cstdint>
#include <string>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/earth_imaging_messages.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/node_runtime.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_readers.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus {
namespace {
using std::chrono::steady_clock;

int run_nav(const launch::NodeArguments& args, graph::NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  // Readers beyond the graph's own to wait for (the recorder of `corvus launch --record`).
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  if (p.text("scenario") == "small_body") return graph::run_small_body_nav(args, log);
  graph::require_earth_imaging(p, "corvus-nav");
  // earth_imaging's observation needs no estimator (000 Sec. V feeds the agent the simulator's
  // states); the EKF (nodes/nav/ekf.hpp) is small_body's.
  if (p.text("mode") != "truth" && p.text("mode") != "auto")
    throw config::ConfigError("corvus-nav --param: mode: '" + p.text("mode") +
                              "' is the small_body estimator; earth_imaging flies truth");

  dds::install_shutdown_handlers();
  dds::Participant participant(graph::participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for policy and shield");
  dds::Writer estimate_w(participant, dds::topics::nav_estimate);
  // The policy and the shield read the estimate; both must be there before the sim starts.
  if (!graph::wait_for_step_readers(estimate_w, "earth_imaging", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  graph::Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, graph::waking<msg::Clock>(wake));
  dds::Reader meas_r(participant, dds::topics::sim_measurement,
                     graph::waking<msg::Measurement>(wake));
  dds::Reader res_r(participant, dds::topics::sim_resources, graph::waking<msg::Resources>(wake));
  dds::Reader sci_r(participant, dds::topics::sim_science, graph::waking<msg::Science>(wake));
  dds::Reader truth_r(participant, dds::topics::sim_truth,
                      graph::waking<msg::Truth>(wake, graph::reliable_truth_qos()));
  if (!graph::wait_for_upstream(log, clock_r, meas_r, res_r, sci_r, truth_r))
    return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING, "truth pass-through");

  graph::StepGate gate;
  msg::Clock clock;
  msg::Measurement meas_scratch;
  msg::Resources res_scratch;
  msg::Science sci_scratch;
  msg::Truth truth_scratch;
  graph::Slot<msg::Measurement> meas;
  graph::Slot<msg::Resources> res;
  graph::Slot<msg::Science> sci;
  graph::Slot<msg::Truth> truth;
  msg::Estimate estimate;
  estimate.header().source() = args.name.c_str();
  bool done = false;

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    if (graph::take_clocks(clock_r, clock, gate, log, [](const msg::Clock&) {})) done = true;
    if (done) break;
    graph::drain_into(meas_r, meas_scratch, meas, gate, log, graph::check_measurement);
    graph::drain_into(res_r, res_scratch, res, gate, log, graph::check_resources);
    graph::drain_into(sci_r, sci_scratch, sci, gate, log, graph::check_science);
    graph::drain_into(truth_r, truth_scratch, truth, gate, log, graph::check_truth);
    // The final /sim/truth (the end of the episode) has no other inputs; it is dropped here.
    meas.drop_older(gate.expected());
    res.drop_older(gate.expected());
    sci.drop_older(gate.expected());
    truth.drop_older(gate.expected());
    if (!meas.ready || !res.ready || !sci.ready || !truth.ready) continue;

    const std::int64_t k = gate.expected();
    graph::fill_truth_estimate(meas.msg, res.msg, sci.msg, truth.msg, estimate);
    if (!estimate_w.publish(estimate))
      log.error("publishing /nav/estimate step " + std::to_string(k) + " failed");
    heartbeat.set_step(k, estimate.header().sim_time_ns());
    gate.finished(k);
    meas.ready = res.ready = sci.ready = truth.ready = false;
  }
  return 0;
}

}  // namespace
}  // namespace corvus

int main(int argc, char** argv) {
  return corvus::graph::run_node("nav", argc, argv, corvus::run_nav);
}
