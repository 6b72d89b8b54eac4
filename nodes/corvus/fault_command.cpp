// corvus fault inject: announce a fault on a running graph (issue 14's missed-thrust drill; seed
// paper 002, "Missed Thrust Events"). `--missed-thrust --start-step K --steps N` publishes a
// /fault/thruster event: the sim's thruster misses the impulses of segments K … K + N − 1 (the
// segments already flown stay as they were). A fault planned before the nodes start belongs in the
// launch file (the ground's `missed_thrust_start_step`), whose marker the sim waits for; this verb
// is for drills on a running graph. Success means every matched reader acknowledged the sample.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "corvus/msg/fault.h"
#include "nodes/corvus/commands.hpp"
#include "nodes/dds/tool_names.hpp"
#include "nodes/corvus/inject_support.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::cli {
namespace {

struct FaultOptions {
  bool missed_thrust = false;
  std::int64_t start_step = -1;
  int steps = 1;
  std::optional<std::uint32_t> id;
  std::string reason = "injected by corvus fault";
  bool cancel = false;
  std::optional<int> domain_id;
  double wait_s = 5.0;
  int min_readers = 1;
};

// The same injection gets the same id, so a repeat (or its --cancel) names the same fault; above
// the ground's scripted ids (0 the marker, 1 the scripted fault).
std::uint32_t fault_id(const FaultOptions& o) {
  return injection_id("missed_thrust|" + std::to_string(o.start_step) + "|" +
                      std::to_string(o.steps));
}

int inject(const FaultOptions& o) {
  if (!o.missed_thrust)
    throw config::ConfigError("fault inject: name the fault (--missed-thrust)");
  if (o.start_step < 0)
    throw config::ConfigError("fault inject --start-step: expected the first segment missed, >= 0");
  if (o.id && *o.id < 2)
    throw config::ConfigError("fault inject --id: 0 and 1 are the ground's; expected >= 2");

  msg::ThrusterFault f;
  f.header().source() = "corvus-fault";
  f.fault_id(o.id ? *o.id : fault_id(o));
  f.start_step(o.start_step);
  f.steps(o.steps);
  f.cancelled(o.cancel);
  f.reason() = o.reason.c_str();

  const int readers = publish_confirmed(dds::topics::fault_thruster, f, f.fault_id(),
                                        {"fault inject", dds::tool_names::fault.data(), "fault",
                                         "a low_thrust graph", o.domain_id, o.wait_s,
                                         o.min_readers});
  if (readers < 0) return 1;
  std::printf("%s missed-thrust fault %u: segments %lld-%lld to %d reader(s)\n",
              o.cancel ? "cancelled" : "published", f.fault_id(),
              static_cast<long long>(o.start_step),
              static_cast<long long>(o.start_step + o.steps - 1), readers);
  return 0;
}

}  // namespace

Command add_fault_command(CLI::App& app) {
  auto opts = std::make_shared<FaultOptions>();
  CLI::App* fault = app.add_subcommand("fault", "Inject faults into a running graph");
  fault->require_subcommand(1);
  CLI::App* cmd = fault->add_subcommand("inject", "Publish a fault (/fault/thruster)");
  cmd->add_flag("--missed-thrust", opts->missed_thrust,
                "A missed-thrust event: the thruster misses segments K ... K+N-1");
  cmd->add_option("--start-step", opts->start_step, "K, the first segment missed")
      ->required()
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{999'999'999}));
  cmd->add_option("--steps", opts->steps, "N, the segments missed")
      ->check(CLI::Range(1, 10'000))
      ->capture_default_str();
  cmd->add_option("--id", opts->id, "Fault id (default: derived from the event)")
      ->check(non_empty());
  cmd->add_option("--reason", opts->reason, "Why, for logs and bags");
  cmd->add_flag("--cancel", opts->cancel, "Revoke the fault with this id instead");
  add_injection_options(*cmd, opts->domain_id, opts->wait_s, opts->min_readers);
  return [opts]() { return inject(*opts); };
}

}  // namespace corvus::cli
