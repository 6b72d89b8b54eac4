// corvus-sim for small_body (seed paper 001; DESIGN.md "One decision step, as data", "Time"):
// the SmallBodySim as a node. Per decision step k it publishes /sim/clock,
// /sim/measurement, /sim/resources, /sim/science and /sim/truth for k, takes /fsw/config of k,
// applies the newest /ground/schedule (the DSN windows with the outages in force), integrates the
// step and books it as SmallBodyEnv::step does (reward eq. 18, failure eq. 19, the 7-day horizon).
// - lockstep: waits for /fsw/config of k (config_deadline_s); on a miss it holds the last
//   configuration and says so.
// - paced: boundary k is published when its sim time is due (wall t0 + t_k / rate) and the sim
//   never waits; /sim/clock also ticks clock_hz times a wall second. The configuration of k is
//   flown the moment it arrives (the step then ends at t_k + its mode's duration); with none by
//   the end of the held configuration's step, the held one is flown and counted missing. The final
// boundary is published in full, so navigation reports its last estimate (the position error of
// the last step); then /sim/clock says episode_done, the mission summary (the JSON of `corvus eval
// --scenario small_body --episodes 1` plus the "graph" object) is written and the node exits 0.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/mission_stats.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/paced_schedule.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/graph/step_config_intake.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "nodes/step/step_io.hpp"
#include "policy/env/small_body_env.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "sim/base/atomic_file.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::graph {
namespace {
using std::chrono::steady_clock;
// Sec. II.H: at most 7 days of 1000-s navigation steps, plus the final boundary.
constexpr int kMaxSteps = 700;
}  // namespace

int run_small_body_sim(const launch::NodeArguments& args, NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  const bool paced = p.text("mode") == "paced";
  const double rate = paced ? p.number("rate") : 0.0;
  const double clock_hz = paced ? p.number("clock_hz") : 0.0;
  const std::uint64_t seed = p.unsigned_integer("seed");
  const auto config_deadline = seconds(p.number("config_deadline_s"));
  const std::string summary = p.has("summary") ? p.text("summary") : std::string();
  const policy::SmallBodySetup setup = load_small_body_setup(p);
  const sim::SmallBodyScenario& scenario = setup.scenario;
  const int actions = small_body_action_count(setup);
  const shield::Shield rules = shield::Shield::embedded("small_body");
  sim::SmallBodySim world(scenario);

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  const PeerStart peer_start(participant, p);
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the graph");
  dds::Writer clock_w(participant, dds::topics::sim_clock);
  dds::Writer meas_w(participant, dds::topics::sim_measurement);
  dds::Writer res_w(participant, dds::topics::sim_resources);
  dds::Writer sci_w(participant, dds::topics::sim_science);
  dds::WriterOptions truth_options;
  truth_options.qos = reliable_truth_qos();
  dds::Writer truth_w(participant, dds::topics::sim_truth, truth_options);
  Wakeup wake;
  dds::Reader config_r(participant, dds::topics::fsw_config,
                       waking<msg::FswConfig>(wake, deep_history_qos()));
  dds::Reader estimate_r(participant, dds::topics::nav_estimate,
                         waking<msg::Estimate>(wake, deep_history_qos()));
  dds::Reader schedule_r(participant, dds::topics::ground_schedule,
                         waking<msg::Schedule>(wake, deep_history_qos()));
  dds::Reader request_r(participant, dds::topics::policy_request,
                        waking<msg::Request>(wake, deep_history_qos()));
  std::string policy_name = "graph";  // the policy file's name, from its requests

  // Start: every reader of step 0 (state streams are VOLATILE), the executive, and the ground's
  // schedule (the DSN windows this episode flies).
  if (!wait_for_step_readers(clock_w, "small_body", observers, log) ||
      !wait_for_step_readers(meas_w, "small_body", observers, log) ||
      !wait_for_step_readers(res_w, "small_body", observers, log) ||
      !wait_for_step_readers(sci_w, "small_body", observers, log) ||
      !wait_for_step_readers(truth_w, "small_body", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  if (!wait_for_writers(config_r, 1, log) || !wait_for_writers(schedule_r, 1, log))
    return dds::shutdown_requested() ? 0 : 1;
  msg::Schedule schedule;
  std::optional<std::uint32_t> revision;
  const auto take_schedule = [&] {
    while (schedule_r.take(schedule)) {
      if (auto why = check_small_body_schedule(schedule)) {
        log.reject(schedule_r.topic().name, schedule.header().step(), *why);
        continue;
      }
      if (revision && *revision == schedule.revision()) continue;
      world.set_downlink_windows(schedule_windows(schedule));
      revision = schedule.revision();
      log.info("flying DSN schedule revision " + std::to_string(*revision) + " (" +
               std::to_string(schedule.outages_applied()) + " outage(s) in force)");
    }
  };
  const auto schedule_until = steady_clock::now() + kMatchTimeout;
  while (!revision && !dds::shutdown_requested() && steady_clock::now() < schedule_until) {
    wake.wait(std::chrono::milliseconds(20));
    take_schedule();
  }
  if (!revision) {
    log.error("no /ground/schedule within " + std::to_string(kMatchTimeout.count()) + " s");
    return dds::shutdown_requested() ? 0 : 1;
  }
  // Every peer's readers have matched their writers (wait_for_upstream): step 0 reaches them all.
  if (!peer_start.wait(log)) return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING);
  log.info("graph matched; flying seed " + std::to_string(seed));

  // Episode start, as SmallBodyEnv::reset (the executive counts the start as its last waypoint
  // change: the 8000-s rule's clock starts here).
  const sim::SmallBodyInitialState initial = sim::draw_small_body_initial_state(scenario, seed);
  world.reset(initial);
  double waypoint_change_time_s = world.time_s();
  double last_reward = 0.0;
  bool shield_enabled = true;
  policy::SmallBodyMetricsAccumulator metrics(seed, rules.state_count(), actions,
                                              world.telemetry());
  metrics.track_downlink_windows(world.schedule().windows(), scenario.horizon_s);
  // The Sec. IV.F bins, as `corvus eval` keeps them (small_body_tracks_covariance_bins).
  const bool covariance_bins =
      setup.mdp.navigation_action && policy::small_body_observation_uses_ekf(setup.mdp.observation);
  if (covariance_bins) metrics.track_covariance_bins();

  msg::Clock clock;
  clock.header().source() = args.name.c_str();
  clock.scenario() = "small_body";
  clock.episode_seed(seed);
  clock.last_step(-1);  // the steps last 1000-4000 s: the count is not known ahead
  clock.time_mode(paced ? msg::TIME_MODE_PACED : msg::TIME_MODE_LOCKSTEP);
  clock.pace_rate(rate);
  msg::Measurement meas;
  meas.header().source() = args.name.c_str();
  msg::Resources res;
  res.header().source() = args.name.c_str();
  msg::Science sci;
  sci.header().source() = args.name.c_str();
  msg::Truth truth;
  truth.header().source() = args.name.c_str();
  msg::FswConfig config_msg;
  msg::FswConfig scratch;
  msg::Estimate estimate;
  // Paced: clock_hz ticks a wall second over the horizon, plus the boundaries and slack.
  MissionGraphStats stats(
      rate, kMaxSteps,
      paced ? static_cast<std::size_t>(scenario.horizon_s / rate * clock_hz) + kMaxSteps + 16 : 0);
  int steps = 0;
  int missed = 0;
  bool done = false;
  bool in_safe_mode = false;

  const auto publish_boundary = [&](bool episode_done) {
    const sim::SmallBodyTelemetry& tm = world.telemetry();
    clock.header().step(tm.step);
    clock.header().sim_time_ns(tm.time_ns);
    clock.step_duration_ns(0);
    clock.episode_done(episode_done);
    bool ok = true;
    if (!episode_done) {
      fill_small_body_measurement(tm, scenario, meas);
      fill_small_body_resources(tm, scenario, res);
      fill_small_body_science(tm, waypoint_change_time_s, last_reward, sci);
      fill_small_body_truth(tm, world.trajectory_hash(), truth);
      ok = clock_w.publish(clock) && ok;
      ok = truth_w.publish(truth) && ok;
      ok = meas_w.publish(meas) && ok;
      ok = res_w.publish(res) && ok;
      ok = sci_w.publish(sci) && ok;
    } else {
      ok = clock_w.publish(clock);
    }
    heartbeat.set_step(tm.step, tm.time_ns);
    return ok;
  };
  // The side streams the sim books but does not fly on: /nav/estimate (the flight software's
  // state, for the position error, and its P, for the Sec. IV.F bins) and /policy/request (the
  // probabilities, for the Fig. 12 window means). The newest of each is kept.
  msg::Request request;
  std::optional<sim::small_body::HillState> estimate_state;
  sim::small_body::HillState estimate_diag = sim::small_body::HillState::Zero();
  std::int64_t estimate_step = -1;
  std::int64_t request_step = -1;
  std::vector<double> probabilities(static_cast<std::size_t>(actions), 0.0);
  const auto take_side_streams = [&] {
    while (estimate_r.take(estimate)) {
      if (check_small_body_estimate(estimate) || estimate.header().step() < estimate_step) continue;
      estimate_step = estimate.header().step();
      estimate_state = estimate_hill_state(estimate);
      estimate_diag = estimate_covariance_diagonal(estimate);
    }
    while (request_r.take(request)) {
      if (check_small_body_request(request, actions) || request.header().step() < request_step)
        continue;
      request_step = request.header().step();
      for (int a = 0; a < actions; ++a)
        probabilities[static_cast<std::size_t>(a)] = request.probabilities()[a];
      if (request.policy().size() > 0) policy_name = request.policy().to_string();
    }
  };
  // Waits up to `grace` for the estimate of step k (it is published before the configuration).
  const auto estimate_of = [&](std::int64_t k, std::chrono::nanoseconds grace) {
    const auto until = steady_clock::now() + grace;
    take_side_streams();
    while (estimate_step < k && !dds::shutdown_requested() && steady_clock::now() < until) {
      wake.wait(std::chrono::milliseconds(5));
      take_side_streams();
    }
    return estimate_step == k;
  };
  const auto check_config = [actions](const msg::FswConfig& m) {
    return check_small_body_config(m, actions);
  };
  const auto take_config = [&](std::int64_t k, bool flown) {
    return take_step_config(config_r, scratch, config_msg, k, flown, stats, log, check_config);
  };

  // Before any configuration arrives the held one is the safe mode's: charge on the waypoint.
  sim::small_body::WaypointSelector start_selector(initial.waypoint, world.time_s(),
                                                   scenario.waypoint_change_interval_s);
  sim::SmallBodyConfiguration held = sim::small_body_configuration(
      scenario, sim::small_body::SmallBodyAction::charge, start_selector, world.time_s());
  policy::SmallBodyStepInfo info;
  sim::SmallBodyTelemetry after;  // the boundary a step ended on, until its estimate arrives
  bool pending = false;

  const auto wall_start = steady_clock::now();
  // The position error of the step that ended at k, from the flight software's state at k.
  const auto book_pending = [&](std::int64_t k) {
    info.position_error_m = estimate_step == k && estimate_state
                                ? (estimate_state->head<3>() - after.hill_state.head<3>()).norm()
                                : std::nan("");
    metrics.add(info, after);
    pending = false;
  };
  // Books step k on the configuration taken (`have`, in config_msg) or, without one, the held
  // configuration (as DESIGN.md "Time" says, and reported), and integrates it as
  // SmallBodyEnv::step does. `published` is when boundary k went out.
  const auto fly_step = [&](std::int64_t k, bool have, steady_clock::time_point published) {
    info = policy::SmallBodyStepInfo{};
    info.step = k;
    sim::SmallBodyConfiguration config;
    if (have) {
      stats.config_received(k,
                            std::chrono::duration<double>(steady_clock::now() - published).count(),
                            config_msg.safe_mode());
      if (config_msg.safe_mode() != in_safe_mode) {
        in_safe_mode = config_msg.safe_mode();
        log.info(std::string(in_safe_mode ? "the executive is in its safe mode"
                                          : "the executive left its safe mode") +
                 " at step " + std::to_string(k));
      }
      config = to_small_body_configuration(config_msg);
      const msg::ExecutiveRecord& r = config_msg.record();
      info.requested_action = r.requested_mode();
      info.commanded_action = r.commanded_mode();
      info.shield_override = r.overridden();
      info.shield_state = r.shield_state();
      info.waypoint_move = r.waypoint_move();
      info.waypoint_changed = r.waypoint_changed();
      waypoint_change_time_s = r.waypoint_change_time_s();
      if (k == 0) shield_enabled = r.shield_state() >= 0 || config_msg.safe_mode();
    } else {
      ++missed;
      stats.config_missing(k);
      heartbeat.set_state(msg::NODE_SAFE_MODE, "no /fsw/config: holding the last configuration");
      config = held;
      info.requested_action = info.commanded_action = held.mode;
    }
    metrics.add_decision(
        info.requested_action,
        request_step == k ? std::span<const double>(probabilities) : std::span<const double>(),
        estimate_step == k ? estimate_diag.norm() : std::nan(""));
    held = config;
    info.duration_s = config.duration_s;
    world.advance(config);
    ++steps;
    const policy::SmallBodyStepEnd end = policy::finish_small_body_step(world, setup.mdp, info);
    last_reward = info.reward;
    done = end.terminated || end.truncated;
    const sim::SmallBodyTelemetry& tm = world.telemetry();
    after = tm;
    pending = true;
  };
  // Before step k is flown: navigation's estimate of k books the step that ended at k (a live
  // navigation publishes it before the configuration), then the newest schedule is applied (an
  // outage announced meanwhile takes effect from this step).
  const auto before_step = [&](std::int64_t k, std::chrono::nanoseconds estimate_grace) {
    estimate_of(k, estimate_grace);
    if (pending) book_pending(k);
    take_schedule();
  };
  // After boundary k: at the episode's end, navigation's last estimate books the last step.
  const auto final_boundary = [&](std::int64_t k) {
    if (!done && steps < kMaxSteps) return false;
    estimate_of(k, config_deadline);
    if (pending) book_pending(k);
    return true;
  };

  if (!paced) {
    while (true) {
      const std::int64_t k = world.telemetry().step;
      if (!publish_boundary(false)) log.error("publishing step " + std::to_string(k) + " failed");
      const auto published = steady_clock::now();
      if (final_boundary(k)) break;
      const bool have = await_step_config(wake, published + config_deadline,
                                          [&] { return take_config(k, false); });
      if (dds::shutdown_requested()) {
        log.info("shutdown requested at step " + std::to_string(k) + "; no summary written");
        return 0;
      }
      before_step(k, have && !config_msg.safe_mode() ? std::chrono::milliseconds(200)
                                                     : std::chrono::milliseconds(0));
      if (!have)
        log.error("no /fsw/config for step " + std::to_string(k) + " within " +
                  std::to_string(p.number("config_deadline_s")) +
                  " s; holding the last configuration");
      fly_step(k, have, published);
    }
  } else {
    // Paced: boundary k is due at its sim time; the step is flown when its configuration comes,
    // and ends at its own end (t_k + the mode's duration); without one it ends at the held
    // configuration's end, flown on the held configuration.
    PacedSchedule pace(rate, clock_hz);
    const double t_start_s = world.time_s();
    std::int64_t k = world.telemetry().step;
    bool flown = false;
    double begin_s = 0.0;
    stats.clock_published(pace.lateness_s(0.0));
    auto published = steady_clock::now();
    if (!publish_boundary(false)) log.error("publishing step 0 failed");
    const auto poll = [&] {
      if (flown || !take_config(k, false)) return;
      // The estimate of k, if it is not in yet, only while the step still has wall time.
      const auto left = pace.due(begin_s + held.duration_s) - steady_clock::now();
      before_step(k, !config_msg.safe_mode()
                         ? std::clamp<std::chrono::nanoseconds>(
                               std::chrono::duration_cast<std::chrono::nanoseconds>(left),
                               std::chrono::nanoseconds(0), std::chrono::milliseconds(200))
                         : std::chrono::nanoseconds(0));
      fly_step(k, true, published);
      flown = true;
    };
    const auto tick = [&](double sim_s) {
      clock.header().step(k);
      clock.header().sim_time_ns(std::llround((t_start_s + sim_s) * 1e9));
      clock.episode_done(false);
      stats.clock_published(pace.lateness_s(sim_s));
      if (!clock_w.publish(clock)) log.error("publishing a /sim/clock tick failed");
    };
    // Until a configuration is flown the step ends with the held one's duration.
    const auto end_s = [&] {
      return flown ? world.time_s() - t_start_s : begin_s + held.duration_s;
    };
    while (true) {
      if (!pace.wait_until(begin_s, end_s, wake, poll, tick)) {
        log.info("shutdown requested at step " + std::to_string(k) + "; no summary written");
        return 0;
      }
      poll();  // arrived at the last moment
      if (!flown) {
        before_step(k, std::chrono::milliseconds(0));
        log.error("no /fsw/config for step " + std::to_string(k) +
                  " before its end; holding the last configuration");
        fly_step(k, false, published);
      }
      k = world.telemetry().step;
      begin_s = world.time_s() - t_start_s;
      flown = false;
      stats.clock_published(pace.lateness_s(begin_s));  // lateness of the schedule, not of DDS
      published = steady_clock::now();
      if (!publish_boundary(false)) log.error("publishing step " + std::to_string(k) + " failed");
      if (final_boundary(k)) break;
    }
  }
  const double wall_s = std::chrono::duration<double>(steady_clock::now() - wall_start).count();
  stats.finish(steps, wall_s);

  // End of the episode: tell the graph, write the summary, exit.
  if (!publish_boundary(true)) log.error("publishing the end of the episode failed");
  policy::SmallBodyEvalResult result;
  result.policy = policy_name;
  result.observation =
      std::string(policy::small_body_observation_variant_name(setup.mdp.observation));
  result.navigation_action = setup.mdp.navigation_action;
  result.outages = {};  // the ground's schedule is flown, not outages (it holds their effect)
  result.probabilities = true;
  result.covariance_bins = covariance_bins;
  result.shield_enabled = shield_enabled;
  for (int i = 0; i < rules.state_count(); ++i) result.rule_names.push_back(rules.state_name(i));
  result.action_names = policy::small_body_action_names(setup.mdp.navigation_action);
  result.episodes.push_back(metrics.finish(world.trajectory_hash()));
  char line[200];
  std::snprintf(line, sizeof line,
                "episode done: %d steps in %.3f s wall, return %.6g, %d missed configs, "
                "trajectory hash %016llx",
                steps, wall_s, result.episodes.front().episode_return, missed,
                static_cast<unsigned long long>(world.trajectory_hash()));
  log.info(line);
  if (!summary.empty()) {
    write_file_atomically(summary, summary_with_graph(policy::small_body_eval_json(result), stats));
    log.info("wrote " + summary);
  }
  heartbeat.set_state(msg::NODE_STOPPING, "episode done");
  if (!clock_w.wait_for_acknowledgments(std::chrono::seconds(2)))
    log.info("not every reader acknowledged the end of the episode");
  return 0;
}

}  // namespace corvus::graph
