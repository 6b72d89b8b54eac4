// The sim runner (DESIGN.md, "Time"; "Components, topology, runners"): one node body for the sim
// of every scenario, over a sim mission (nodes/sim/sim_missions.hpp: the sim component and its
// book). It does, once for all of them:
//   - the participant, heartbeat, the writers of the boundary (each waits for every reader the
//     topology lists for its topic, plus the launch's observers), the readers of /fsw/config, the
//     latched inputs (the DSN schedule) and the observed side streams, each waking the node;
//   - the start: the executive's writer and every latched input's writer matched, a first sample
//     of every latched input, every peer's readers matched (PeerStart); then reset(seed);
//   - lockstep: publish boundary k, wait for /fsw/config of k (config_deadline_s), fly it; on a
//     miss, hold the last configuration and say so;
//   - paced: boundary k is due at wall t0 + t_k / rate and the sim never waits; /sim/clock also
//     ticks clock_hz times a wall second. A configuration is flown the moment it arrives (the step
//     then ends on its own time); with none by the end of the held configuration's step, the held
//     one is flown and counted missing;
//   - before each step: the observed stream the mission books the last step on (with a grace),
//     then the newest latched samples; at the end: the final boundary, the episode's summary
//     with the mission statistics (`--summary`), the end of the episode on /sim/clock.
// What the mission declares is checked against the sim's row of the topology first.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/graph/component_ports.hpp"
#include "nodes/graph/mission_stats.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/paced_schedule.hpp"
#include "nodes/graph/step_config_intake.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/step/node_runtime.hpp"
#include "sim/base/atomic_file.hpp"

namespace corvus::graph {

namespace detail {

template <class M>
auto observed_of(const M& m) {
  if constexpr (requires { m.observed(); }) {
    return m.observed();
  } else {
    return no_ports();
  }
}

/// Takes every waiting sample of an observed side stream; each well-formed one goes to the
/// mission.
template <class Port, class M>
void drain_observed(Port& port, M& m, SourceGate& sources, NodeLog& log) {
  drain_each(port, sources, log, [&](const auto& sample) { m.on_observed(sample, log); });
}

/// The sources the sim's gate rejected and the strangers it saw, into the summary's `graph`.
inline void book_sources(const SourceGate& sources, MissionGraphStats& stats, NodeLog& log) {
  std::vector<MissionGraphStats::Stranger> out;
  const auto entry = [&](const std::string& prefix, const std::string& name) -> auto& {
    for (auto& s : out)
      if (s.guid_prefix == prefix) return s;
    out.push_back({name, prefix, {}, {}});
    return out.back();
  };
  for (const SourceGate::StrangerWriter& w : sources.stranger_writers())
    entry(w.guid_prefix, w.participant).topics_written.push_back(w.topic);
  for (const SourceGate::Rejected& r : sources.rejected()) {
    if (sources.was_bound(r.guid_prefix)) continue;  // a respawn, before it took over
    entry(r.guid_prefix, r.participant).rejected.emplace_back(r.topic, r.samples);
  }
  for (const auto& s : out) {
    std::string topics;
    for (const std::string& t : s.topics_written) topics += (topics.empty() ? "" : ", ") + t;
    log.error("a participant not of this launch, '" + s.participant + "' (" + s.guid_prefix +
              "), offered writers on " + (topics.empty() ? std::string("no topic") : topics));
  }
  sources.log_totals(log);
  stats.strangers(std::move(out), sources.unauthenticated_participants());
}

}  // namespace detail

/// Runs sim mission `m` as the sim node until the end of the episode or a shutdown. Returns the
/// node's exit code.
template <class M>
int run_sim_node(const launch::NodeArguments& args, NodeLog& log, M& m) {
  using std::chrono::steady_clock;
  const launch::ParameterSet& p = args.parameters;
  // Readers beyond the graph's own to wait for (the recorder of `corvus launch --record`).
  const int observers = static_cast<int>(p.unsigned_integer("observers"));
  const bool paced = p.text("mode") == "paced";
  const double rate = paced ? p.number("rate") : 0.0;
  const double clock_hz = paced ? p.number("clock_hz") : 0.0;
  const std::uint64_t seed = p.unsigned_integer("seed");
  const double config_deadline_s = p.number("config_deadline_s");
  const std::uint64_t watchdog_missed = p.unsigned_integer("watchdog_missed_configs");
  const auto config_deadline = seconds(config_deadline_s);
  const std::string summary = p.has("summary") ? p.text("summary") : std::string();

  const auto in_decl = m.inputs();
  const auto latched_decl = latched_of(m);
  const auto observed_decl = detail::observed_of(m);
  const auto out_decl = m.outputs();
  {
    std::vector<DeclaredRead> reads;
    add_reads(in_decl, sim::ReadKind::step, reads);
    add_reads(latched_decl, sim::ReadKind::latched, reads);
    add_reads(observed_decl, sim::ReadKind::observed, reads);
    check_against_topology(M::scenario, M::participant, reads, written_topics(out_decl));
  }
  static_assert(std::tuple_size_v<std::remove_cvref_t<decltype(in_decl)>> == 1,
                "the sim flies one step input: the executive's configuration");
  using Config = typename std::tuple_element_t<0, std::remove_cvref_t<decltype(in_decl)>>::Message;
  using BoxesT = typename MessagesOf<std::remove_cvref_t<decltype(out_decl)>>::Boxes;
  const auto failed = [] { return dds::shutdown_requested() ? 0 : 1; };

  dds::install_shutdown_handlers();
  // Configurations, schedules and observed streams only from the launch's writers
  // (source_gate.hpp); the summary books what was rejected, and the strangers discovery saw.
  SourceGate sources(M::scenario, p, args.name);
  dds::Participant participant = sources.participant(participant_options(args));
  PeerStart peer_start(participant, p,
                       [&sources](const dds::NodeHealth& h) { sources.on_health(h); });
  dds::HeartbeatPublisher heartbeat(participant);
  heartbeat.set_state(msg::NODE_STARTING, "waiting for the graph");
  auto outs = make_writers(participant, out_decl);
  Wakeup wake;
  auto ins = make_readers(participant, wake, in_decl);
  auto latched = make_readers(participant, wake, latched_decl);
  // The side streams wake the node only if it waits for one (the estimate a step is booked on).
  auto observed = make_readers(
      participant, wake, observed_decl, requires { m.awaiting(std::int64_t{}); });
  auto& config_r = *std::get<0>(ins).reader;
  const auto& check_form = std::get<0>(ins).check;
  // Well-formed, and for the step being flown consistent with what the sim knows (its scenario's
  // step durations and the executive's record replayed on the sim's state).
  const auto check_config = [&](const Config& c) -> std::optional<std::string> {
    if (auto why = check_form(c)) return why;
    if constexpr (requires { m.check_step(c); }) {
      if (c.header().step() == m.step()) return m.check_step(c);
    }
    return std::nullopt;
  };

  // Start: every reader of step 0 must be there (state streams are VOLATILE). The nodes create
  // their upstream readers only after their own writers matched, so this covers the whole chain.
  const bool readers = std::apply(
      [&](auto&... o) {
        return (wait_for_step_readers(*o.writer, M::scenario, observers, log) && ...);
      },
      outs);
  if (!readers) return failed();
  const bool writers =
      std::apply([&](auto&... l) { return (wait_for_writers(*l.reader, 1, log) && ...); }, latched);
  if (!wait_for_writers(config_r, 1, log) || !writers) return failed();
  // A first sample of every latched input (the DSN windows this episode flies).
  const auto drain_latched_all = [&] {
    std::apply([&](auto&... l) { (drain_latched(l, m, sources, log), ...); }, latched);
  };
  const auto drain_observed_all = [&] {
    std::apply([&](auto&... o) { (detail::drain_observed(o, m, sources, log), ...); }, observed);
  };
  if constexpr (requires { m.ready_to_start(); }) {
    const auto until = steady_clock::now() + kMatchTimeout;
    while (!m.ready_to_start() && !dds::shutdown_requested() && steady_clock::now() < until) {
      wake.wait(std::chrono::milliseconds(20));
      drain_latched_all();
    }
    if (!m.ready_to_start()) {
      std::string topics;
      std::apply([&](auto&... l) { ((topics += std::string(l.reader->topic().name) + " "), ...); },
                 latched);
      log.error("no " + topics.substr(0, topics.size() - 1) + " within " +
                std::to_string(kMatchTimeout.count()) + " s");
      return failed();
    }
  }
  // Every peer's readers have matched their writers (wait_for_upstream): step 0 reaches them all.
  if (!peer_start.wait(log)) return failed();
  heartbeat.set_state(msg::NODE_RUNNING);
  log.info("graph matched; flying seed " + std::to_string(seed));

  m.reset(seed);
  BoxesT boundary;
  std::apply([&](auto&... b) { ((b.msg.header().source() = args.name.c_str()), ...); }, boundary);
  msg::Clock& clock = outbox<msg::Clock>(boundary).msg;
  clock.time_mode(paced ? msg::TIME_MODE_PACED : msg::TIME_MODE_LOCKSTEP);
  clock.pace_rate(rate);
  Config config_msg;
  Config scratch;
  int missed = 0;
  std::uint64_t missed_in_a_row = 0;  // the watchdog's count
  bool holding = false;               // the last step flew without its configuration
  bool in_safe_mode = false;
  // Paced: clock_hz ticks a wall second over the horizon, plus the boundaries and slack.
  MissionGraphStats stats(
      rate, m.max_steps(),
      paced ? static_cast<std::size_t>(m.horizon_s() / rate * clock_hz) + m.max_steps() + 16 : 0);

  const auto publish_boundary = [&](bool episode_done) {
    m.fill_boundary(boundary, episode_done);
    peer_start.set_step(clock.header().step());
    const bool ok = publish_outboxes(outs, boundary, clock.header().step(), log);
    heartbeat.set_step(clock.header().step(), clock.header().sim_time_ns());
    return ok;
  };
  const auto take_config = [&](std::int64_t k, bool flown) {
    return take_step_config(config_r, scratch, config_msg, k, flown, stats, sources, log,
                            check_config);
  };
  const auto seconds_since = [](steady_clock::time_point t) {
    return std::chrono::duration<double>(steady_clock::now() - t).count();
  };
  // Waits up to `grace` for the observed stream the mission books the step that ended at k on,
  // and with `deciding` for what it books the decision of k with (the policy's request).
  const auto await_observed = [&](std::int64_t k, std::chrono::nanoseconds grace,
                                  bool deciding = false) {
    const auto until = steady_clock::now() + grace;
    drain_observed_all();
    const auto waiting = [&] {
      bool w = false;
      if constexpr (requires { m.awaiting(k); }) w = m.awaiting(k);
      if constexpr (requires { m.awaiting_decision(k); })
        w = w || (deciding && m.awaiting_decision(k));
      return w;
    };
    while (waiting() && !dds::shutdown_requested() && steady_clock::now() < until) {
      wake.wait(std::chrono::milliseconds(5));
      drain_observed_all();
    }
  };
  const auto received = [&](std::int64_t k, steady_clock::time_point published) {
    stats.config_received(k, seconds_since(published), config_msg.safe_mode());
    if (holding) {
      log.info("/fsw/config is back at step " + std::to_string(k) +
               (watchdog_missed > 0 && missed_in_a_row >= watchdog_missed
                    ? ": the watchdog's safe configuration ends"
                    : ""));
      heartbeat.set_state(msg::NODE_RUNNING);
      holding = false;
    }
    missed_in_a_row = 0;
    if (config_msg.safe_mode() != in_safe_mode) {
      in_safe_mode = config_msg.safe_mode();
      log.info(std::string(in_safe_mode ? "the executive is in its safe mode"
                                        : "the executive left its safe mode") +
               " at step " + std::to_string(k));
    }
  };
  // Step k without its configuration: the last one is held (DESIGN.md "Time") and reported.
  const auto fly_held = [&](std::int64_t k, const std::string& why) {
    await_observed(k, std::chrono::nanoseconds(0));
    drain_latched_all();
    ++missed;
    ++missed_in_a_row;
    holding = true;
    stats.config_missing(k);
    // The hardware watchdog: the N-th configuration missed in a row trips it, and that step and
    // every one until a configuration arrives fly the scenario's declared safe configuration.
    const bool watchdog = watchdog_missed > 0 && missed_in_a_row >= watchdog_missed;
    if (watchdog && missed_in_a_row == watchdog_missed) {
      m.hold_safe_configuration();
      heartbeat.set_state(msg::NODE_SAFE_MODE, "watchdog: flying the safe configuration");
      log.error("watchdog: no /fsw/config for " + std::to_string(missed_in_a_row) +
                " steps in a row; flying the safe configuration (" +
                std::string(M::safe_configuration_name) + ") from step " + std::to_string(k));
    } else if (!watchdog) {
      heartbeat.set_state(msg::NODE_SAFE_MODE, "no /fsw/config: holding the last configuration");
      log.error("no /fsw/config for step " + std::to_string(k) + " " + why +
                "; holding the last configuration");
    }
    if (watchdog) stats.watchdog_step(k);
    m.fly(nullptr);
  };
  const auto shutdown_at = [&](std::int64_t k) {
    log.info("shutdown requested at step " + std::to_string(k) + "; no summary written");
    return 0;
  };

  const auto wall_start = steady_clock::now();
  if (!paced) {
    // Lockstep: publish k, wait for /fsw/config of k (bounded by the deadline), fly it.
    while (true) {
      const std::int64_t k = m.step();
      if (!M::final_boundary_in_full && m.done()) break;
      if (!publish_boundary(false)) log.error("publishing step " + std::to_string(k) + " failed");
      const auto published = steady_clock::now();
      if (m.done()) {  // the final boundary: navigation's last estimate books the last step
        await_observed(k, config_deadline);
        break;
      }
      const bool have = await_step_config(wake, published + config_deadline,
                                          [&] { return take_config(k, false); });
      if (dds::shutdown_requested()) return shutdown_at(k);
      if (!have) {
        char within[48];
        std::snprintf(within, sizeof within, "within %f s", config_deadline_s);
        fly_held(k, within);
        continue;
      }
      received(k, published);
      await_observed(
          k, config_msg.safe_mode() ? std::chrono::milliseconds(0) : std::chrono::milliseconds(200),
          true);
      drain_latched_all();
      m.fly(&config_msg);
    }
  } else {
    PacedSchedule pace(rate, clock_hz);
    const double t_start_s = m.time_s();
    std::int64_t k = m.step();
    bool flown = false;
    double begin_s = 0.0;
    stats.clock_published(pace.lateness_s(0.0));
    auto published = steady_clock::now();
    if (!publish_boundary(false)) log.error("publishing step 0 failed");
    const auto poll = [&] {
      if (!take_config(k, flown)) return;
      received(k, published);
      // The observed stream of k, if it is not in yet, only while the step still has wall time.
      const auto left = pace.due(begin_s + m.held_duration_s()) - steady_clock::now();
      await_observed(k,
                     config_msg.safe_mode()
                         ? std::chrono::nanoseconds(0)
                         : std::clamp<std::chrono::nanoseconds>(
                               std::chrono::duration_cast<std::chrono::nanoseconds>(left),
                               std::chrono::nanoseconds(0), std::chrono::milliseconds(200)),
                     true);
      drain_latched_all();
      m.fly(&config_msg);
      flown = true;
    };
    const auto tick = [&](double sim_s) {
      clock.header().step(k);
      clock.header().sim_time_ns(std::llround((t_start_s + sim_s) * 1e9));
      clock.episode_done(false);
      stats.clock_published(pace.lateness_s(sim_s));
      if (!std::get<0>(outs).writer->publish(clock))
        log.error("publishing a /sim/clock tick failed");
    };
    // Until a configuration is flown the step ends with the held one's duration.
    const auto end_s = [&] {
      return flown ? m.time_s() - t_start_s : begin_s + m.held_duration_s();
    };
    while (true) {
      if (!pace.wait_until(begin_s, end_s, wake, poll, tick)) return shutdown_at(k);
      poll();  // arrived at the last moment
      if (!flown) fly_held(k, "before its end");
      if (!M::final_boundary_in_full && m.done()) break;
      k = m.step();
      begin_s = m.time_s() - t_start_s;
      flown = false;
      stats.clock_published(pace.lateness_s(begin_s));  // lateness of the schedule, not of DDS
      published = steady_clock::now();
      if (!publish_boundary(false)) log.error("publishing step " + std::to_string(k) + " failed");
      if (m.done()) {
        await_observed(k, config_deadline);
        break;
      }
    }
  }
  const double wall_s = seconds_since(wall_start);
  stats.finish(m.steps_taken(), wall_s);
  detail::book_sources(sources, stats, log);
  for (const PeerStart::Rejoin& r : peer_start.rejoins()) {
    stats.peer_rejoined(r.node, r.lost_at_step, r.rejoined_at_step);
    log.info(r.node + " rejoined as pid " + std::to_string(r.pid) + " at step " +
             std::to_string(r.rejoined_at_step) +
             (r.lost_at_step >= 0 ? " (lost at step " + std::to_string(r.lost_at_step) + ")" : ""));
  }

  // End of the episode: tell the graph, write the summary, exit.
  if (!publish_boundary(true)) log.error("publishing the end of the episode failed");
  drain_observed_all();
  const auto episode = m.finish_episode();
  char line[200];
  std::snprintf(line, sizeof line,
                "episode done: %d steps in %.3f s wall, return %.6g, %d missed configs, "
                "trajectory hash %016llx",
                m.steps_taken(), wall_s, episode.episode_return, missed,
                static_cast<unsigned long long>(episode.trajectory_hash));
  log.info(line);
  if (!summary.empty()) {
    write_file_atomically(summary, summary_with_graph(episode.json, stats));
    log.info("wrote " + summary);
  }
  heartbeat.set_state(msg::NODE_STOPPING, "episode done");
  if (!std::get<0>(outs).writer->wait_for_acknowledgments(std::chrono::seconds(2)))
    log.info("not every reader acknowledged the end of the episode");
  return 0;
}

/// The sim's main: runs the mission of the node's scenario, one of Ms, on the sim runner.
template <class... Ms>
int run_sim_missions(int argc, char** argv) {
  return run_scenario_component<Ms...>(
      "sim", argc, argv, [](const launch::NodeArguments& args, NodeLog& log, auto& m) {
        return run_sim_node(args, log, m);
      });
}

}  // namespace corvus::graph
