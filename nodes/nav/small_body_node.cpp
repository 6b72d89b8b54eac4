// corvus-nav for small_body (seed paper 001, Sec. II.E, Algorithm 1): per decision boundary k it
// publishes /nav/estimate k, the state the flight software flies on, with its covariance.
//   mode truth        the true Hill state, declared as such (the Table 7 "Nominal" observation)
//   mode measurement  the Table 2 measurement itself (the "SimpleNav" observation)
//   mode ekf          the EKF, exactly as SmallBodyEnv::catch_up_filter runs it: the flight
//                     software's propagated state as x̂⁻ and its Φ (both on /sim/measurement), P⁻
//                     by eq. 9 with Q of eq. 10, then the update (eqs. 11-14) at every boundary,
//                     or, with the navigation action, only after a navigation step.
// mode auto (the default) picks the one that serves the setup's mdp.observation; an explicit mode
// that does not is refused. The filter starts at step 0 as the environment's reset does (x̂0 = truth
// + the Sec. II.E initial error drawn from the episode seed, P0 of Sec. II.E). A nav node that
// joins later (a respawn after a crash) has no step 0: it re-initialises from the latest
// measurement with P0 and says so.
#include <chrono>
#include <cstdint>
#include <string>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/message_checks.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/small_body_messages.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/nav/ekf.hpp"
#include "policy/env/small_body_env.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/random.hpp"
#include "sim/time.hpp"

namespace corvus::graph {

int run_small_body_nav(const launch::NodeArguments& args, NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  const policy::SmallBodySetup setup = load_small_body_setup(p);
  const policy::SmallBodyObservationVariant variant = setup.mdp.observation;
  const executive::SmallBodyFlightState flight = policy::small_body_flight_state(variant);
  const std::string expected(policy::small_body_navigation_mode(variant));
  const std::string mode = p.text("mode") == "auto" ? expected : p.text("mode");
  if (mode != expected)
    throw config::ConfigError("corvus-nav --param: mode: '" + mode + "' does not serve the '" +
                              std::string(policy::small_body_observation_variant_name(variant)) +
                              "' observation (mdp.observation); it needs mode: " + expected);
  const bool every_boundary = !setup.mdp.navigation_action;
  const sim::SmallBodySim model(setup.scenario);  // the dynamics the filter propagates with
  nav::SmallBodyEkf ekf(model.dynamics(), policy::small_body_ekf_parameters(setup));
  const nav::StateMatrix p0 = nav::initial_covariance();
  const nav::StateMatrix measurement_covariance = ekf.parameters().measurement_noise;

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for policy, shield, executive and sim");
  dds::Writer estimate_w(participant, dds::topics::nav_estimate);
  // Policy, shield and executive fly on the estimate; the sim books the position error from it.
  if (!wait_for_step_readers(estimate_w, "small_body", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  dds::Reader meas_r(participant, dds::topics::sim_measurement,
                     waking<msg::Measurement>(wake, deep_history_qos()));
  dds::Reader truth_r(participant, dds::topics::sim_truth,
                      waking<msg::Truth>(wake, reliable_truth_qos()));
  if (!wait_for_upstream(log, clock_r, meas_r, truth_r)) return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING, mode);

  StepGate gate;
  msg::Clock clock;
  msg::Measurement meas_scratch;
  msg::Truth truth_scratch;
  Slot<msg::Measurement> meas;
  Slot<msg::Truth> truth;
  msg::Estimate estimate;
  estimate.header().source() = args.name.c_str();
  std::uint64_t seed = 0;
  bool have_seed = false;
  bool initialized = false;
  bool done = false;

  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(20));
    const auto on_clock = [&](const msg::Clock& c) {
      if (!have_seed) {
        seed = c.episode_seed();
        have_seed = true;
      }
    };
    if (take_clocks(clock_r, clock, gate, log, on_clock)) done = true;
    if (done) break;
    drain_into(meas_r, meas_scratch, meas, gate, log, check_small_body_measurement);
    drain_into(truth_r, truth_scratch, truth, gate, log, check_small_body_truth);
    meas.drop_older(gate.expected());
    truth.drop_older(gate.expected());
    const std::int64_t k = gate.expected();
    // The truth is read for the truth pass-through and for the filter's start at step 0 only.
    const bool need_truth =
        flight == executive::SmallBodyFlightState::truth || (!initialized && k == 0);
    if (!meas.ready || (need_truth && !truth.ready) || !have_seed) continue;

    const msg::Measurement& m = meas.msg;
    const double t_s = sim::ns_to_seconds(m.header().sim_time_ns());
    switch (flight) {
      case executive::SmallBodyFlightState::truth:
        fill_small_body_estimate(m.header(), msg::ESTIMATE_TRUTH, k, truth_hill_state(truth.msg),
                                 p0, estimate);
        break;
      case executive::SmallBodyFlightState::measurement:
        fill_small_body_estimate(m.header(), msg::ESTIMATE_UPDATED, k, measured_hill_state(m),
                                 measurement_covariance, estimate);
        break;
      case executive::SmallBodyFlightState::estimate: {
        std::uint8_t kind = msg::ESTIMATE_PROPAGATED;
        std::int64_t used = -1;
        if (!initialized && k == 0) {
          // SmallBodyEnv::reset: Algorithm 1 line 1 with the Sec. II.E initial error.
          sim::Random rng(
              sim::derive_stream_seed(seed, policy::small_body_ekf_initial_error_stream));
          ekf.initialize(t_s, nav::perturbed_initial_estimate(truth_hill_state(truth.msg), rng),
                         p0);
        } else if (!initialized) {
          ekf.initialize(t_s, measured_hill_state(m), p0);
          kind = msg::ESTIMATE_UPDATED;
          used = k;
          log.info("joined at step " + std::to_string(k) +
                   ": the filter re-initialised from that step's measurement with P0");
        } else {
          // SmallBodyEnv::catch_up_filter.
          ekf.adopt_propagation(t_s, propagated_hill_state(m), propagated_transition(m));
          if (every_boundary || m.navigation_mode()) {
            ekf.update(measured_hill_state(m));
            kind = msg::ESTIMATE_UPDATED;
            used = k;
          }
        }
        initialized = true;
        fill_small_body_estimate(m.header(), kind, used, ekf.state(), ekf.covariance(), estimate);
        break;
      }
    }
    if (!estimate_w.publish(estimate))
      log.error("publishing /nav/estimate step " + std::to_string(k) + " failed");
    heartbeat.set_step(k, m.header().sim_time_ns());
    gate.finished(k);
    meas.ready = truth.ready = false;
  }
  return 0;
}

}  // namespace corvus::graph
