// The mode executive's step components (nodes/step/step_component.hpp): on the shield's command
// of step k and the boundary it applies to, each turns the command into the flight-software
// configuration of step k (/fsw/config) with the bookkeeping the sim needs to book the step.
// Without a command for step k within command_deadline_s of the boundary's science it flies its
// declared safe mode and says so (safe_mode = true). Paced, the deadline is at most half the wall
// time of a step: a configuration matters only if it reaches the sim within its step.
#pragma once

#include "nodes/step/low_thrust_messages.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>

#include "corvus/msg/fsw.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "nodes/executive/earth_imaging_executive.hpp"
#include "nodes/executive/small_body_executive.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/step/earth_imaging_messages.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "nodes/step/step_component.hpp"
#include "policy/env/small_body_setup.hpp"

namespace corvus::executive {

/// 000: the mode-switch failure model (seeded by the episode seed) and the imaging FSM. After
/// kLinkLossSteps or more steps whose science never reached it (the link to the sim lost), it
/// flies the first step back in its safe mode.
class EarthImagingExecutiveComponent {
 public:
  /// As many missed steps as the sim's default watchdog (watchdog_missed_configs) waits for.
  static constexpr std::int64_t kLinkLossSteps = 3;
  static constexpr std::string_view participant = "executive";
  static constexpr std::string_view scenario = "earth_imaging";
  using Inputs = graph::StepInputs<msg::Science, msg::Command>;
  using Out = graph::Outboxes<msg::FswConfig>;

  /// In process: the charge safe mode, the node's default deadline (never reached in process).
  explicit EarthImagingExecutiveComponent(const sim::EarthImagingScenario& scenario);
  explicit EarthImagingExecutiveComponent(const launch::ParameterSet& p);
  /// The episode of `seed` (the mode-switch failure model's stream) starts at the next step.
  void reset(std::uint64_t seed) {
    seed_ = seed;
    started_ = false;
  }
  const EarthImagingExecutive& logic() const { return exec_; }
  std::string_view starting_detail() const { return "waiting for the sim"; }
  std::string running_detail() const { return ""; }
  auto inputs() const {
    // A deep reader history: /shield/command is KEEP_LAST 1, and a flood of (rejected) samples
    // from a rogue writer must not evict the shield's command before it is taken.
    return std::tuple{graph::input<msg::Science>(graph::check_science),
                      graph::input<msg::Command>(graph::check_command, graph::ReaderHistory::deep)};
  }
  auto outputs() const { return std::tuple{graph::output<msg::FswConfig>()}; }
  void on_clock(const msg::Clock& c);
  bool ready(const Inputs& in, std::int64_t k) const;
  graph::StepOutcome step(std::int64_t k, const Inputs& in, Out& out, graph::NodeLog& log);

 private:
  EarthImagingExecutiveComponent(const sim::EarthImagingScenario& scenario, ImagingMode safe_mode,
                                 std::string safe_mode_name, double deadline_s);

  ImagingMode safe_mode_;
  std::string safe_mode_name_;
  double deadline_s_;
  std::chrono::nanoseconds command_deadline_;
  EarthImagingExecutive exec_;
  std::optional<std::uint64_t> seed_;
  bool started_ = false;
  std::int64_t last_step_ = -1;  ///< the last step whose science reached the executive
};

/// 001: Table 4's configurations, the Sec. II.H durations and the 8000-s rule, on the state the
/// flight software holds (the estimate; without one, the raw measurement holds the waypoint).
class SmallBodyExecutiveComponent {
 public:
  static constexpr std::string_view participant = "executive";
  static constexpr std::string_view scenario = "small_body";
  using Inputs = graph::StepInputs<msg::Science, msg::Measurement, msg::Estimate, msg::Command>;
  using Out = graph::Outboxes<msg::FswConfig>;

  /// In process: the node's default deadline (never reached in process).
  explicit SmallBodyExecutiveComponent(const policy::SmallBodySetup& setup,
                                       double command_deadline_s = 2.0);
  explicit SmallBodyExecutiveComponent(const launch::ParameterSet& p);
  /// The next step starts the episode (the waypoint and the 8000-s rule's clock from its science).
  void reset(std::uint64_t) { started_ = false; }
  const SmallBodyExecutive& logic() const { return exec_; }
  std::string_view starting_detail() const { return "waiting for the sim"; }
  std::string running_detail() const { return ""; }
  auto inputs() const {
    using graph::ReaderHistory;
    const int actions = actions_;
    return std::tuple{
        graph::input<msg::Science>(graph::check_small_body_science, ReaderHistory::deep),
        graph::input<msg::Measurement>(graph::check_small_body_measurement, ReaderHistory::deep),
        graph::input<msg::Estimate>(graph::check_small_body_estimate, ReaderHistory::deep),
        graph::input<msg::Command>(
            [actions](const msg::Command& m) {
              return graph::check_small_body_command(m, actions);
            },
            ReaderHistory::deep)};
  }
  auto outputs() const { return std::tuple{graph::output<msg::FswConfig>()}; }
  void on_clock(const msg::Clock& c);
  bool ready(const Inputs& in, std::int64_t k) const;
  graph::StepOutcome step(std::int64_t k, const Inputs& in, Out& out, graph::NodeLog& log);

 private:
  policy::SmallBodySetup setup_;
  int actions_;
  double deadline_s_;
  std::chrono::nanoseconds command_deadline_;
  double shortest_mode_s_;
  SmallBodyExecutive exec_;
  bool started_ = false;
};

/// 002: the command's impulse as the configuration of segment k (thrust pointing, the segment's
/// length), with the shield's record.
class LowThrustExecutiveComponent {
 public:
  static constexpr std::string_view participant = "executive";
  static constexpr std::string_view scenario = "low_thrust";
  using Inputs = graph::StepInputs<msg::Command>;
  using Out = graph::Outboxes<msg::FswConfig>;

  explicit LowThrustExecutiveComponent(const sim::LowThrustScenario& scenario);
  explicit LowThrustExecutiveComponent(const launch::ParameterSet& p);
  std::string_view starting_detail() const { return "waiting for the sim"; }
  std::string running_detail() const { return ""; }
  auto inputs() const {
    return std::tuple{
        graph::input<msg::Command>(graph::check_low_thrust_command, graph::ReaderHistory::deep)};
  }
  auto outputs() const { return std::tuple{graph::output<msg::FswConfig>()}; }
  graph::StepOutcome step(std::int64_t k, const Inputs& in, Out& out, graph::NodeLog& log);

 private:
  std::int64_t segment_ns_;
};

}  // namespace corvus::executive
