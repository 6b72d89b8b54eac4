// corvus-ground for small_body (seed paper 001, Sec. II.I, IV.D): the DSN contact plan. It
// publishes /ground/schedule (TRANSIENT_LOCAL: a late joiner gets the latest revision) with every
// prescribed downlink window that starts before the horizon plus the indicator's 24-h look-ahead,
// each with the stations that serve it. The launch file's scripted outages are applied before the
// first revision and announced on /ground/outage; every outage that arrives on /ground/outage
// later (`corvus outage inject`) or a cancellation of one gives a new revision. A window an outage
// leaves without a station stays in the plan as dropped (the policy's zero indicator, the sim's
// refused downlink). Runs until /sim/clock reports the end of the episode or SIGINT/SIGTERM.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/graph/small_body_nodes.hpp"
#include "nodes/ground/ground_schedule.hpp"
#include "nodes/step/message_checks.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "nodes/step/step_io.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::graph {
namespace {

// How long the ground takes announced outages before its first schedule (discovery of a writer
// that already runs takes tens of ms over the loopback profile).
constexpr std::chrono::milliseconds kLateOutageSettle{300};

std::optional<ground::OutageNotice> to_notice(const msg::Outage& o, std::string& why) {
  const auto stations = sim::small_body::dsn_stations_by_name(o.station().to_string());
  if (!stations) {
    why = "station '" + o.station().to_string() + "' is not a DSN station (or 'all')";
    return std::nullopt;
  }
  if (o.start_ns() < 0 || (o.end_ns() != -1 && o.end_ns() <= o.start_ns())) {
    why = "end_ns not after start_ns";
    return std::nullopt;
  }
  ground::OutageNotice n;
  n.id = o.outage_id();
  n.stations = *stations;
  n.start_s = static_cast<double>(o.start_ns()) / 1e9;
  n.end_s = o.end_ns() == -1 ? std::numeric_limits<double>::infinity()
                             : static_cast<double>(o.end_ns()) / 1e9;
  n.cancelled = o.cancelled();
  return n;
}

}  // namespace

int run_small_body_ground(const launch::NodeArguments& args, NodeLog& log) {
  const launch::ParameterSet& p = args.parameters;
  const policy::SmallBodySetup setup = load_small_body_setup(p);
  const sim::SmallBodyScenario& scenario = setup.scenario;
  const std::vector<launch::Outage> outages =
      p.has("outages") ? p.outages("outages") : std::vector<launch::Outage>{};
  ground::GroundSchedule plan(
      scenario.dsn_schedule,
      scenario.horizon_s + sim::small_body::ground_station_indicator_horizon_s);
  std::vector<msg::Outage> scripted(outages.size());
  for (std::size_t i = 0; i < outages.size(); ++i) {
    const auto stations = sim::small_body::dsn_stations_by_name(outages[i].station);
    if (!stations)
      throw config::ConfigError("corvus-ground --param: outages: station '" + outages[i].station +
                                "' is not a DSN station (Canberra, Goldstone, Madrid or all)");
    msg::Outage& o = scripted[i];
    fill_scripted_outage(outages[i], static_cast<std::uint32_t>(i + 1), args.name,
                         "scripted outage (launch file)", o);
    std::string why;
    const std::optional<ground::OutageNotice> n = to_notice(o, why);
    if (!n) throw config::ConfigError("corvus-ground --param: outages: " + why);
    plan.apply(*n);
  }

  dds::install_shutdown_handlers();
  dds::Participant participant(participant_options(args));
  dds::HeartbeatPublisher heartbeat(participant);
  dds::Writer schedule_w(participant, dds::topics::ground_schedule);
  dds::Writer outage_w(participant, dds::topics::ground_outage);
  Wakeup wake;
  dds::Reader clock_r(participant, dds::topics::sim_clock, waking<msg::Clock>(wake));
  dds::Reader outage_r(participant, dds::topics::ground_outage,
                       waking<msg::Outage>(wake, deep_history_qos()));

  msg::Schedule schedule;
  schedule.header().source() = args.name.c_str();
  std::int64_t step = 0;
  std::int64_t sim_time_ns = 0;
  const auto publish_schedule = [&] {
    schedule.header().step(step);
    schedule.header().sim_time_ns(sim_time_ns);
    fill_small_body_schedule(plan.windows(), plan.revision(), plan.outages_in_force(),
                             scenario.data.transmitter_rate_bps, scenario.dsn_min_elevation_rad,
                             schedule);
    const bool ok = schedule_w.publish(schedule);
    if (!ok) log.error("publishing /ground/schedule failed");
    int dropped = 0;
    for (const auto& w : plan.windows()) dropped += w.available() ? 0 : 1;
    log.info("schedule revision " + std::to_string(plan.revision()) + ": " +
             std::to_string(plan.windows().size()) + " window(s), " + std::to_string(dropped) +
             " dropped, " + std::to_string(plan.outages_in_force()) + " outage(s) in force");
    return ok;
  };
  msg::Outage outage;
  const auto take_outages = [&] {
    bool changed = false;
    while (outage_r.take(outage)) {
      std::string why;
      std::optional<ground::OutageNotice> n;
      if (auto bad = check_header(outage.header())) {
        why = *bad;
      } else {
        n = to_notice(outage, why);
      }
      if (!n) {
        log.reject(outage_r.topic().name, outage.header().step(), why);
        continue;
      }
      try {
        if (plan.apply(*n)) {
          changed = true;
          log.info(std::string(n->cancelled ? "cancelled" : "applied") + " outage " +
                   std::to_string(n->id) + " (" + outage.station().to_string() + ")");
        }
      } catch (const std::invalid_argument& e) {
        log.reject(outage_r.topic().name, outage.header().step(), e.what());
      }
    }
    return changed;
  };
  // Outages announced before this node started (TRANSIENT_LOCAL: `corvus outage inject` run
  // ahead of the launch) arrive as their writers match: the first revision waits for them a
  // moment, so the episode starts on the plan they make.
  for (const auto until = std::chrono::steady_clock::now() + kLateOutageSettle;
       std::chrono::steady_clock::now() < until && !dds::shutdown_requested();) {
    wake.wait(std::chrono::milliseconds(20));
    (void)take_outages();
  }
  for (std::size_t i = 0; i < scripted.size(); ++i)
    if (!outage_w.publish(scripted[i])) {
      log.error("publishing /ground/outage " + std::to_string(i + 1) + " failed");
      return 1;
    }
  if (!publish_schedule()) return 1;
  heartbeat.set_state(msg::NODE_RUNNING, "small_body DSN plan");

  msg::Clock clock;
  bool done = false;
  while (!done && !dds::shutdown_requested()) {
    wake.wait(std::chrono::milliseconds(100));
    while (clock_r.take(clock)) {
      if (auto why = check_clock(clock)) {
        log.reject(clock_r.topic().name, clock.header().step(), *why);
        continue;
      }
      step = clock.header().step();
      sim_time_ns = clock.header().sim_time_ns();
      heartbeat.set_step(step, sim_time_ns);
      if (clock.episode_done()) done = true;
    }
    const bool changed = take_outages();
    if (changed && !publish_schedule()) return 1;
  }
  return 0;
}

}  // namespace corvus::graph
