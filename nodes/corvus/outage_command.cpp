// corvus outage inject: announce a ground-station outage on /ground/outage (DESIGN.md, "Command
// line"; small_body's DSN outage drill, 001 Sec. IV.D). The sim refuses downlink through the
// station while the outage lasts and the ground schedule the policy sees drops its windows. An
// outage planned before the nodes start belongs in the launch file (the ground node's `outages`),
// whose TRANSIENT_LOCAL history late joiners receive; this verb is for drills on a running graph.
//
// Success is the ground's: every matched reader acknowledging the sample is not enough (a recorder
// or `topic echo` acknowledges too), so the verb then waits for a /ground/schedule revision that
// lists the outage among those in force (or, for --cancel, no longer lists it) and fails, naming
// what the ground last published, when none comes within --wait.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "corvus/msg/ground.h"
#include "nodes/corvus/commands.hpp"
#include "nodes/dds/tool_names.hpp"
#include "nodes/corvus/inject_support.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/launch/node_schema.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::cli {
namespace {

struct OutageOptions {
  std::string station;
  double start_s = 0.0;
  std::optional<double> duration_s;
  std::optional<std::uint32_t> id;
  std::string reason = "injected by corvus outage";
  bool cancel = false;
  std::optional<int> domain_id;
  double wait_s = 5.0;
  int min_readers = 1;
};

// The same outage gets the same id, so a repeat (or its --cancel) names the same outage; above the
// ids of a launch file's scripted outages (1..n).
std::uint32_t outage_id(const OutageOptions& o) {
  return injection_id(o.station + "|" + std::to_string(std::llround(o.start_s * 1e9)) + "|" +
                      std::to_string(o.duration_s ? std::llround(*o.duration_s * 1e9) : -1));
}

/// Whether a /ground/schedule revision shows `out` taken: listed among the outages in force with
/// its interval, or for a cancellation not listed. Waits up to `wait`; on failure prints one line
/// naming the last revision seen.
bool ground_applied(dds::Participant& participant, const msg::Outage& out,
                    std::chrono::nanoseconds wait, double wait_s, std::uint32_t& revision) {
  dds::Reader schedules(participant, dds::topics::ground_schedule);
  const auto deadline = std::chrono::steady_clock::now() + wait;
  msg::Schedule s;
  std::optional<msg::Schedule> last;
  while (true) {
    while (schedules.take(s)) {
      bool listed = false;
      for (const msg::OutageInForce& f : s.outages())
        listed = listed || (f.outage_id() == out.outage_id() && f.start_ns() == out.start_ns() &&
                            f.end_ns() == out.end_ns());
      if (listed != out.cancelled()) {
        revision = s.revision();
        return true;
      }
      last = s;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    schedules.wait_for_data(
        std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(100)));
  }
  if (last) {
    std::fprintf(stderr,
                 "corvus outage inject: the ground did not %s outage %u within %.3g s: its "
                 "schedule revision %u lists %zu outage(s) in force (the ground's log says why)\n",
                 out.cancelled() ? "revoke" : "apply", out.outage_id(), wait_s, last->revision(),
                 last->outages().size());
  } else {
    std::fprintf(stderr,
                 "corvus outage inject: outage %u was acknowledged but no /ground/schedule came "
                 "within %.3g s: no ground node took it (is the graph's ground running?)\n",
                 out.outage_id(), wait_s);
  }
  return false;
}

int inject(const OutageOptions& o) {
  if (!launch::is_ground_station(o.station))
    throw config::ConfigError("outage inject --station " + o.station +
                              ": expected one of: " + launch::ground_station_names());
  if (!std::isfinite(o.start_s) || o.start_s < 0.0)
    throw config::ConfigError("outage inject --start: expected sim seconds >= 0");
  if (o.duration_s && !(std::isfinite(*o.duration_s) && *o.duration_s > 0.0))
    throw config::ConfigError("outage inject --duration: expected sim seconds > 0");

  msg::Outage out;
  out.header().source() = "corvus-outage";
  out.outage_id(o.id ? *o.id : outage_id(o));
  out.station() = o.station.c_str();
  out.start_ns(std::llround(o.start_s * 1e9));
  out.end_ns(o.duration_s ? std::llround((o.start_s + *o.duration_s) * 1e9) : -1);
  out.cancelled(o.cancel);
  out.reason() = o.reason.c_str();

  std::uint32_t confirmed_revision = 0;
  const auto applied = [&](dds::Participant& participant, std::chrono::nanoseconds wait) {
    return ground_applied(participant, out, wait, o.wait_s, confirmed_revision);
  };
  const int readers = publish_confirmed(
      dds::topics::ground_outage, out, out.outage_id(),
      {"outage inject", dds::tool_names::outage.data(), "outage", "a graph", o.domain_id, o.wait_s, o.min_readers},
      applied);
  if (readers < 0) return 1;
  char end[48] = "until further notice";
  if (o.duration_s) std::snprintf(end, sizeof end, "%.3f s", o.start_s + *o.duration_s);
  std::printf(
      "%s outage %u: station %s, sim time [%.3f s, %s) to %d reader(s); the ground's schedule "
      "revision %u %s it\n",
      o.cancel ? "cancelled" : "published", out.outage_id(), o.station.c_str(), o.start_s, end,
      readers, confirmed_revision, o.cancel ? "no longer lists" : "lists");
  return 0;
}

}  // namespace

Command add_outage_command(CLI::App& app) {
  auto opts = std::make_shared<OutageOptions>();
  CLI::App* outage = app.add_subcommand("outage", "Inject ground-station outages into a graph");
  outage->require_subcommand(1);
  CLI::App* cmd = outage->add_subcommand("inject", "Publish an outage on /ground/outage");
  cmd->add_option("--station", opts->station, "Station name, or 'all'")->required();
  // At most 1e9 s (31 years) each: sim nanoseconds are int64.
  cmd->add_option("--start", opts->start_s, "Start, sim seconds since the scenario epoch")
      ->required()
      ->check(finite_range(0.0, 1e9));
  cmd->add_option("--duration", opts->duration_s, "Sim seconds (omitted: until further notice)")
      ->check(finite_range(1e-9, 1e9));
  cmd->add_option("--id", opts->id, "Outage id (default: derived from station, start, duration)")
      ->check(non_empty());
  cmd->add_option("--reason", opts->reason, "Why, for logs and bags");
  cmd->add_flag("--cancel", opts->cancel, "Revoke the outage with this id instead");
  add_injection_options(*cmd, opts->domain_id, opts->wait_s, opts->min_readers);
  return [opts]() { return inject(*opts); };
}

}  // namespace corvus::cli
