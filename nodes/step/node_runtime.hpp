// What every corvus node executable shares: the node command line (checked against the launcher's
// schema, nodes/launch/node_schema.hpp), one-line logs, the wake-up of the node loop by its
// readers, and the lockstep step discipline of its inputs (DESIGN.md, "Time").
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "corvus/msg/sim.h"
#include "nodes/launch/node_schema.hpp"
#include "policy/env/small_body_setup.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::graph {

/// One-line logs on stderr, "<executable>[<name>]: ...". Rejections are counted per logger and
/// printed for the first 16, then at powers of two, so a rogue publisher cannot flood the log.
class NodeLog {
 public:
  NodeLog(std::string_view executable, std::string_view name);
  /// A log for components stepped in process (the environments): info and rejections are not
  /// printed, errors are.
  static NodeLog quiet() {
    NodeLog log("", "");
    log.quiet_ = true;
    return log;
  }
  void info(std::string_view line) const;
  void error(std::string_view line) const;
  /// "rejected /shield/command step 7: mode 9 is not in 0..3".
  void reject(std::string_view topic, std::int64_t step, std::string_view reason);
  std::uint64_t rejected() const { return rejected_; }

 private:
  std::string prefix_;
  std::uint64_t rejected_ = 0;
  bool quiet_ = false;
};

/// Readers' data-available callbacks notify it; the node loop waits on it.
class Wakeup {
 public:
  void notify();
  /// True if notified since the last wait, false after `timeout`.
  bool wait(std::chrono::nanoseconds timeout);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
};

/// Which decision step a node acts on next. Inputs of an older step are stale; inputs of a step
/// the sim has not announced on /sim/clock (nor the node expects) are from the future; both are
/// rejected. An input of a newer announced step (the node missed steps, e.g. after a respawn)
/// moves the node forward.
class StepGate {
 public:
  void observe_clock(std::int64_t step) {
    if (step > clock_step_) clock_step_ = step;
  }
  std::int64_t expected() const { return expected_; }
  std::int64_t clock_step() const { return clock_step_; }
  /// nullopt if `step` may be acted on (it is >= expected()); else the reason to reject it.
  std::optional<std::string> check(std::int64_t step) const;
  /// Moves to `step` (>= expected()); true if steps were skipped.
  bool move_to(std::int64_t step);
  /// Step `step` was acted on: the next one is expected.
  void finished(std::int64_t step) { expected_ = step + 1; }

 private:
  std::int64_t expected_ = 0;
  std::int64_t clock_step_ = -1;
};

/// nullopt for a well-formed /sim/clock sample, else the reason (every scenario's nodes).
std::optional<std::string> check_clock(const msg::Clock& m);

/// Refuses (config::ConfigError, one line) a scenario the node executables do not fly yet.
void require_earth_imaging(const launch::ParameterSet& parameters, std::string_view node);

/// The earth_imaging scenario with the node's `set` overrides (the launch-wide ones reach every
/// node that reads the scenario, so sim, policy and executive fly the same one).
sim::EarthImagingScenario load_scenario(const launch::ParameterSet& parameters);

/// The small_body setup (scenario and mdp section) with the node's `set` overrides; every
/// small_body node loads the same one (policy/env/small_body_setup.hpp).
policy::SmallBodySetup load_small_body_setup(const launch::ParameterSet& parameters);

/// The low_thrust scenario with the node's `set` overrides; every low_thrust node loads it.
sim::LowThrustScenario load_low_thrust_scenario(const launch::ParameterSet& parameters);

/// Refuses (config::ConfigError) a scenario no body of this node flies.
[[noreturn]] void refuse_scenario(const launch::ParameterSet& parameters, std::string_view node);

/// Runs a node's main: parses `argv` against the schema of `kind` and calls `body`. A bad
/// argument or parameter (config::ConfigError) prints one line and returns 2; any other error
/// prints one line and returns 1.
int run_node(std::string_view kind, int argc, char** argv,
             const std::function<int(const launch::NodeArguments&, NodeLog&)>& body);

/// Seconds as a steady-clock duration (for deadlines from parameters).
inline std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

}  // namespace corvus::graph
