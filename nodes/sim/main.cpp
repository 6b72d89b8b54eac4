// corvus-sim: the earth_imaging dynamics simulator as a node (DESIGN.md, "One decision step, as
// data"; "Time"). Per decision step k it publishes /sim/clock, /sim/measurement, /sim/resources,
// /sim/science and /sim/truth for k, takes /fsw/config of step k, then integrates the step and
// books it exactly as EarthImagingEnv::step does.
// - lockstep: waits for /fsw/config of k (deadline config_deadline_s); on a miss it holds the last
//   configuration and says so.
// - paced: step k starts at wall t0 + k dt / rate and the sim never waits; /sim/clock also ticks
//   clock_hz times a wall second; a configuration that misses its step is counted late and the
//   last one is held.
// At the end of the episode it publishes /sim/clock with episode_done, writes the mission summary
// (the JSON of `corvus eval --episodes 1` plus a "graph" object: nodes/graph/mission_stats.hpp)
// and exits 0.
#include <chrono>
#include <cstdint>
#include <mutex>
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
#include "nodes/step/earth_imaging_messages.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_io.hpp"
#include "policy/env/earth_imaging_env.hpp"
#include "policy/env/earth_imaging_setup.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "sim/base/atomic_file.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus {
namespace {
using std::chrono::steady_clock;

int run_sim(const launch::NodeArguments& args, graph::NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  // Readers beyond the graph's own to wait for (the recorder of `corvus launch --record`).
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  if (p.text("scenario") == "small_body") return graph::run_small_body_sim(args, log);
  graph::require_earth_imaging(p, "corvus-sim");
  const bool paced = p.text("mode") == "paced";
  const double rate = paced ? p.number("rate") : 0.0;
  const double clock_hz = paced ? p.number("clock_hz") : 0.0;
  const std::uint64_t seed = p.unsigned_integer("seed");
  const auto config_deadline = graph::seconds(p.number("config_deadline_s"));
  const std::string summary = p.has("summary") ? p.text("summary") : std::string();
  const sim::EarthImagingScenario scenario = graph::load_scenario(p);
  const shield::Shield rules = shield::Shield::embedded("earth_imaging");
  const executive::EarthImagingExecutive safe_executive(
      policy::earth_imaging_executive_params(scenario));
  const sim::FswConfiguration safe_config = safe_executive.safe_configuration();
  sim::EarthImagingSim world(scenario);

  dds::install_shutdown_handlers();
  dds::Participant participant(graph::participant_options(args));
  const graph::PeerStart peer_start(participant, p);
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the graph");

  dds::Writer clock_w(participant, dds::topics::sim_clock);
  dds::Writer meas_w(participant, dds::topics::sim_measurement);
  dds::Writer res_w(participant, dds::topics::sim_resources);
  dds::Writer sci_w(participant, dds::topics::sim_science);
  // Truth is telemetry (BEST_EFFORT) in the table; offered RELIABLE here so the truth
  // pass-through navigation can lockstep on it (a RELIABLE writer also serves BEST_EFFORT readers).
  dds::WriterOptions truth_options;
  truth_options.qos = graph::reliable_truth_qos();
  dds::Writer truth_w(participant, dds::topics::sim_truth, truth_options);
  graph::Wakeup wake;
  dds::Reader config_r(participant, dds::topics::fsw_config,
                       graph::waking<msg::FswConfig>(wake, graph::deep_history_qos()));
  // The policy's name, for the summary (as `corvus eval` names the policy file).
  std::mutex policy_mutex;
  std::string policy_name = "graph";
  bool have_policy_name = false;
  dds::ReaderOptions<msg::Request> request_options;
  request_options.on_sample = [&](const msg::Request& r, const auto&) {
    std::lock_guard lock(policy_mutex);
    if (!have_policy_name && !graph::check_request(r) && r.policy().size() > 0) {
      policy_name = r.policy().to_string();
      have_policy_name = true;
    }
  };
  dds::Reader request_r(participant, dds::topics::policy_request, request_options);

  // Start: every reader of step 0 must be there (state streams are VOLATILE). The nodes create
  // their upstream readers only after their own writers matched, so this covers the whole chain.
  if (!graph::wait_for_step_readers(clock_w, "earth_imaging", observers, log) ||
      !graph::wait_for_step_readers(meas_w, "earth_imaging", observers, log) ||
      !graph::wait_for_step_readers(res_w, "earth_imaging", observers, log) ||
      !graph::wait_for_step_readers(sci_w, "earth_imaging", observers, log) ||
      !graph::wait_for_step_readers(truth_w, "earth_imaging", observers, log))
    return dds::shutdown_requested() ? 0 : 1;
  if (!graph::wait_for_writers(config_r, 1, log)) return dds::shutdown_requested() ? 0 : 1;
  // Every peer's readers have matched their writers (wait_for_upstream): step 0 reaches them all.
  if (!peer_start.wait(log)) return dds::shutdown_requested() ? 0 : 1;
  heartbeat.set_state(msg::NODE_RUNNING);
  log.info("graph matched; flying seed " + std::to_string(seed));

  // Episode start, as EarthImagingEnv::reset.
  world.reset(sim::draw_earth_imaging_initial_state(scenario, seed));
  double t_a = scenario.image_a_interval_s;  // EarthImagingExecutive::reset sets T_A, T_B
  double t_b = scenario.image_b_interval_s;
  double last_reward = 0.0;
  int previous_mode = -1;
  bool shield_enabled = true;
  policy::EarthImagingMetricsAccumulator metrics(seed, rules.state_count(),
                                                 scenario.decision_step_s, world.telemetry());

  msg::Clock clock;
  clock.header().source() = args.name.c_str();
  clock.scenario() = "earth_imaging";
  clock.episode_seed(seed);
  clock.step_duration_ns(std::llround(scenario.decision_step_s * 1e9));
  clock.last_step(scenario.episode_steps - 1);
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
  policy::EarthImagingStepInfo info;
  int steps = 0;
  int missed = 0;
  bool done = false;
  bool in_safe_mode = false;
  // Paced: a boundary per step and clock_hz ticks a wall second, plus slack.
  const double episode_wall_s =
      paced ? scenario.episode_steps * scenario.decision_step_s / rate : 0.0;
  graph::MissionGraphStats stats(
      rate, scenario.episode_steps,
      paced ? static_cast<std::size_t>(episode_wall_s * clock_hz) + scenario.episode_steps + 16
            : 0);
  const auto publish_boundary = [&](bool episode_done) {
    const sim::EarthImagingTelemetry& tm = world.telemetry();
    clock.header().step(tm.step);
    clock.header().sim_time_ns(tm.time_ns);
    clock.episode_done(episode_done);
    bool ok = clock_w.publish(clock);
    graph::fill_truth(tm, world.trajectory_hash(), truth);
    ok = truth_w.publish(truth) && ok;
    if (!episode_done) {
      graph::fill_measurement(tm, meas);
      graph::fill_resources(tm, res);
      graph::fill_science(tm, scenario, t_a, t_b, last_reward, sci);
      ok = meas_w.publish(meas) && ok;
      ok = res_w.publish(res) && ok;
      ok = sci_w.publish(sci) && ok;
    }
    heartbeat.set_step(tm.step, tm.time_ns);
    return ok;
  };

  // Books step k on `config` (the executive's /fsw/config of k, or nullptr: hold the last
  // configuration, as DESIGN.md "Time" says, and report it) and integrates it, exactly as
  // EarthImagingEnv::step does.
  sim::FswConfiguration held = safe_config;  // before any configuration arrives: the safe one
  const auto fly_step = [&](const msg::FswConfig* config_in) {
    const std::int64_t k = world.telemetry().step;
    info = policy::EarthImagingStepInfo{};
    info.step = k;
    info.in_access = world.telemetry().target_view.in_access;
    sim::FswConfiguration config;
    if (config_in != nullptr) {
      const msg::ExecutiveRecord& r = config_in->record();
      config = graph::to_configuration(*config_in, scenario.decision_step_s);
      info.requested_action = r.requested_mode();
      info.commanded_action = r.commanded_mode();
      info.executed_action = r.executed_mode();
      info.shield_override = r.overridden();
      info.shield_state = r.shield_state();
      info.mode_switch = r.mode_switch();
      info.mode_switch_failed = r.mode_switch_failed();
      info.preferred.mask = static_cast<std::uint8_t>(r.preferred_mode_mask());
      info.image_a = r.image_a();
      info.image_b = r.image_b();
      info.matched_preference = r.matched_preference();
      if (k == 0) shield_enabled = r.shield_state() >= 0 || config_in->safe_mode();
      t_a = r.time_since_capture_s()[0];
      t_b = r.time_since_capture_s()[1];
    } else {
      ++missed;
      heartbeat.set_state(msg::NODE_SAFE_MODE, "no /fsw/config: holding the last configuration");
      config = held;
      info.requested_action = info.commanded_action = info.executed_action = held.mode;
      info.mode_switch = previous_mode >= 0 && held.mode != previous_mode;
      executive::ImagingFsm fsm({scenario.image_a_interval_s, scenario.image_b_interval_s});
      fsm.reset(t_a, t_b);
      info.preferred = fsm.preferred();
      fsm.advance(static_cast<executive::ImagingMode>(held.mode), info.in_access,
                  scenario.decision_step_s);
      t_a = fsm.time_since_image_a_s();
      t_b = fsm.time_since_image_b_s();
    }
    previous_mode = info.executed_action;
    held = config;
    world.advance(config);
    ++steps;
    const policy::EarthImagingStepEnd end = policy::finish_earth_imaging_step(world, steps, info);
    metrics.add(info, world.telemetry());
    last_reward = info.reward;
    done = end.terminated || end.truncated;
  };
  // Takes the waiting /fsw/config samples; a well-formed one of step k (the step being flown and
  // not flown yet) is copied to config_msg and true returned. One of a step already flown is late.
  const auto take_config = [&](std::int64_t k, bool flown) {
    return graph::take_step_config(config_r, scratch, config_msg, k, flown, stats, log,
                                   graph::check_config);
  };
  const auto seconds_since = [](steady_clock::time_point t) {
    return std::chrono::duration<double>(steady_clock::now() - t).count();
  };

  const auto wall_start = steady_clock::now();
  if (!paced) {
    // Lockstep: publish k, wait for /fsw/config of k (bounded by the deadline), integrate.
    while (!done) {
      const std::int64_t k = world.telemetry().step;
      if (!publish_boundary(false)) log.error("publishing step " + std::to_string(k) + " failed");
      const auto published = steady_clock::now();
      const bool have = graph::await_step_config(wake, published + config_deadline,
                                                 [&] { return take_config(k, false); });
      if (dds::shutdown_requested()) {
        log.info("shutdown requested at step " + std::to_string(k) + "; no summary written");
        return 0;
      }
      if (have) {
        stats.config_received(k, seconds_since(published), config_msg.safe_mode());
        if (config_msg.safe_mode() != in_safe_mode) {
          in_safe_mode = config_msg.safe_mode();
          log.info(std::string(in_safe_mode ? "the executive is in its safe mode"
                                            : "the executive left its safe mode") +
                   " at step " + std::to_string(k));
        }
      } else {
        stats.config_missing(k);
        log.error("no /fsw/config for step " + std::to_string(k) + " within " +
                  std::to_string(p.number("config_deadline_s")) +
                  " s; holding the last configuration");
      }
      fly_step(have ? &config_msg : nullptr);
    }
  } else {
    // Paced: step k starts at wall t0 + k dt / rate and the sim never waits. /sim/clock also
    // ticks clock_hz times a wall second, each tick on its own schedule, carrying the sim time it
    // stands for. A step is integrated as soon as its configuration arrives, or at its end
    // holding the last configuration.
    graph::PacedSchedule pace(rate, clock_hz);
    const double dt = scenario.decision_step_s;
    std::int64_t k = 0;
    stats.clock_published(pace.lateness_s(0.0));
    auto published = steady_clock::now();
    if (!publish_boundary(false)) log.error("publishing step 0 failed");
    bool flown = false;
    const auto poll = [&] {
      if (take_config(k, flown)) {
        stats.config_received(k, seconds_since(published), config_msg.safe_mode());
        fly_step(&config_msg);
        flown = true;
      }
    };
    const auto tick = [&](double sim_s) {
      clock.header().step(k);
      clock.header().sim_time_ns(std::llround(sim_s * 1e9));
      clock.episode_done(false);
      stats.clock_published(pace.lateness_s(sim_s));
      if (!clock_w.publish(clock)) log.error("publishing a /sim/clock tick failed");
    };
    while (true) {
      const double end_s = static_cast<double>(k + 1) * dt;
      if (!pace.wait_until(
              static_cast<double>(k) * dt, [end_s] { return end_s; }, wake, poll, tick)) {
        log.info("shutdown requested at step " + std::to_string(k) + "; no summary written");
        return 0;
      }
      // End of step k.
      poll();  // arrived at the last moment
      if (!flown) {
        stats.config_missing(k);
        log.error("no /fsw/config for step " + std::to_string(k) +
                  " before its end; holding the last configuration");
        fly_step(nullptr);
      }
      if (done) break;
      k = world.telemetry().step;
      flown = false;
      stats.clock_published(pace.lateness_s(end_s));  // lateness of the schedule, not of DDS
      published = steady_clock::now();
      if (!publish_boundary(false)) log.error("publishing step " + std::to_string(k) + " failed");
    }
  }
  const double wall_s = std::chrono::duration<double>(steady_clock::now() - wall_start).count();
  stats.finish(steps, wall_s);

  // End of the episode: tell the graph, write the summary, exit.
  if (!publish_boundary(true)) log.error("publishing the end of the episode failed");
  policy::EarthImagingEvalResult result;
  {
    std::lock_guard lock(policy_mutex);
    result.policy = policy_name;
  }
  result.site = scenario.site.name;
  result.shield_enabled = shield_enabled;
  for (int i = 0; i < rules.state_count(); ++i) result.rule_names.push_back(rules.state_name(i));
  result.episodes.push_back(metrics.finish(world.trajectory_hash()));
  char line[160];
  std::snprintf(line, sizeof line,
                "episode done: %d steps in %.3f s wall, return %.6g, %d missed configs, "
                "trajectory hash %016llx",
                steps, wall_s, result.episodes.front().episode_return, missed,
                static_cast<unsigned long long>(world.trajectory_hash()));
  log.info(line);
  if (!summary.empty()) {
    write_file_atomically(
        summary, graph::summary_with_graph(policy::earth_imaging_eval_json(result), stats));
    log.info("wrote " + summary);
  }
  heartbeat.set_state(msg::NODE_STOPPING, "episode done");
  if (!clock_w.wait_for_acknowledgments(std::chrono::seconds(2)))
    log.info("not every reader acknowledged the end of the episode");
  return 0;
}

}  // namespace
}  // namespace corvus

int main(int argc, char** argv) {
  return corvus::graph::run_node("sim", argc, argv, corvus::run_sim);
}
