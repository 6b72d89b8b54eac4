// corvus outage inject: announce a ground-station outage on /ground/outage (DESIGN.md, "Command
// line"; small_body's DSN outage drill, 001 Sec. IV.D). The sim refuses downlink through the
// station while the outage lasts and the ground schedule the policy sees drops its windows. An
// outage planned before the nodes start belongs in the launch file (the ground node's `outages`),
// whose TRANSIENT_LOCAL history late joiners receive; this verb is for drills on a running graph.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "corvus/msg/ground.h"
#include "nodes/corvus/commands.hpp"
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

// FNV-1a of the outage's description, above the ids of a launch file's scripted outages (1..n):
// the same injection gets the same id, so a repeat (or its --cancel) names the same outage.
std::uint32_t outage_id(const OutageOptions& o) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const std::string key = o.station + "|" + std::to_string(std::llround(o.start_s * 1e9)) + "|" +
                          std::to_string(o.duration_s ? std::llround(*o.duration_s * 1e9) : -1);
  for (const char c : key) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return 0x10000u + static_cast<std::uint32_t>(h % 0x7fff0000u);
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

  dds::ParticipantOptions po;
  po.name = "corvus-outage";
  po.domain_id = o.domain_id;
  dds::Participant participant(po);
  dds::Writer writer(participant, dds::topics::ground_outage);
  const auto wait =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.wait_s));
  if (!writer.wait_for_readers(o.min_readers, wait)) {
    std::fprintf(stderr,
                 "corvus outage inject: %d reader(s) of /ground/outage matched within %.3g s, "
                 "expected %d (is a graph running on domain %d?); nothing published\n",
                 writer.matched_readers(), o.wait_s, o.min_readers, participant.domain_id());
    return 1;
  }
  if (!writer.publish(out)) {
    std::fprintf(stderr, "corvus outage inject: publishing /ground/outage failed\n");
    return 1;
  }
  if (!writer.wait_for_acknowledgments(wait)) {
    std::fprintf(stderr,
                 "corvus outage inject: not every reader acknowledged outage %u within %.3g s\n",
                 out.outage_id(), o.wait_s);
    return 1;
  }
  char end[48] = "until further notice";
  if (o.duration_s) std::snprintf(end, sizeof end, "%.3f s", o.start_s + *o.duration_s);
  std::printf("%s outage %u: station %s, sim time [%.3f s, %s) to %d reader(s)\n",
              o.cancel ? "cancelled" : "published", out.outage_id(), o.station.c_str(), o.start_s,
              end, writer.matched_readers());
  return 0;
}

}  // namespace

Command add_outage_command(CLI::App& app) {
  auto opts = std::make_shared<OutageOptions>();
  CLI::App* outage = app.add_subcommand("outage", "Inject ground-station outages into a graph");
  outage->require_subcommand(1);
  CLI::App* cmd = outage->add_subcommand("inject", "Publish an outage on /ground/outage");
  cmd->add_option("--station", opts->station, "Station name, or 'all'")->required();
  cmd->add_option("--start", opts->start_s, "Start, sim seconds since the scenario epoch")
      ->required();
  cmd->add_option("--duration", opts->duration_s, "Sim seconds (omitted: until further notice)");
  cmd->add_option("--id", opts->id, "Outage id (default: derived from station, start, duration)");
  cmd->add_option("--reason", opts->reason, "Why, for logs and bags");
  cmd->add_flag("--cancel", opts->cancel, "Revoke the outage with this id instead");
  cmd->add_option("--domain-id", opts->domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, dds::kMaxDomainId));
  cmd->add_option("--wait", opts->wait_s, "Seconds to wait for readers and acknowledgments")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--min-readers", opts->min_readers, "Readers that must be matched")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  return [opts]() { return inject(*opts); };
}

}  // namespace corvus::cli
