// The sim's components (DESIGN.md, "Components, topology, runners"; "Time"): the dynamics of one
// scenario, DDS-free, over the message set's plain data types. A sim component
//   - reset(seed): the episode's initial state (boundary 0);
//   - fill_boundary(out, episode_done): /sim/clock, /sim/truth, /sim/measurement, /sim/resources
//     and /sim/science of the current boundary k (what it sends at the end of the episode is the
//     scenario's: the final boundary in full for small_body, whose navigation reports its last
//     estimate; the clock and the truth for earth_imaging);
//   - fly(config): step k on the executive's /fsw/config of k, or with nullptr on the held
//     configuration (DESIGN.md "Time": a missing configuration holds the last one); the step is
//     then booked once, by the scenario (sim/scenarios/*_mdp.hpp: reward, failure, the horizon),
//     and info() says what happened.
// The sim runner (nodes/graph/sim_node.hpp) makes it a node, lockstep or paced; the in-process
// environments (policy/env) step the same component between the executive's and navigation's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "corvus/msg/fault.h"
#include "corvus/msg/fsw.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/sim.h"
#include "nodes/executive/earth_imaging_executive.hpp"
#include "nodes/executive/small_body_executive.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/step/earth_imaging_messages.hpp"
#include "nodes/step/low_thrust_messages.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "nodes/step/step_component.hpp"
#include "policy/env/earth_imaging_step.hpp"
#include "policy/env/small_body_setup.hpp"
#include "policy/env/small_body_step.hpp"
#include "sim/scenarios/earth_imaging_sim.hpp"
#include "sim/scenarios/low_thrust_mdp.hpp"
#include "sim/scenarios/low_thrust_sim.hpp"
#include "sim/scenarios/small_body_sim.hpp"

namespace corvus::sim {

/// What a sim component publishes at a boundary, in publishing order.
using SimBoundary =
    graph::Outboxes<msg::Clock, msg::Truth, msg::Measurement, msg::Resources, msg::Science>;

inline auto sim_outputs() {
  using graph::output;
  return std::tuple{output<msg::Clock>(), output<msg::Truth>(graph::ReaderHistory::reliable_truth),
                    output<msg::Measurement>(), output<msg::Resources>(), output<msg::Science>()};
}

/// 000: the spacecraft over the target of the site flown, 4-mode executive, T_A/T_B carried by the
/// executive's record.
class EarthImagingSimComponent {
 public:
  static constexpr std::string_view participant = "sim";
  static constexpr std::string_view scenario = "earth_imaging";
  /// At the end of the episode only /sim/clock (episode_done) and /sim/truth go out.
  static constexpr bool final_boundary_in_full = false;

  explicit EarthImagingSimComponent(const EarthImagingScenario& scenario);
  explicit EarthImagingSimComponent(const launch::ParameterSet& p);

  auto inputs() const {
    return std::tuple{
        graph::input<msg::FswConfig>(graph::check_config, graph::ReaderHistory::deep)};
  }
  auto outputs() const { return sim_outputs(); }

  void reset(std::uint64_t seed);
  void fill_boundary(SimBoundary& out, bool episode_done) const;
  /// A well-formed configuration of the step about to be flown against what the sim knows: the
  /// scenario's step duration, the mode table (000 Sec. III), the mode-switch model and the
  /// imaging FSM's record (eqs 2-4) recomputed from the sim's own T_A, T_B and access. nullopt:
  /// consistent; otherwise why it is refused (the graph's sim drops it and holds the last one).
  std::optional<std::string> check_step(const msg::FswConfig& config) const;
  void fly(const msg::FswConfig* config);
  /// The hardware watchdog tripped: the held configuration becomes the scenario's declared safe
  /// one (the executive's safe mode: charge, the panel at the Sun) until a configuration arrives.
  void hold_safe_configuration() { held_ = safe_config_; }
  static constexpr std::string_view safe_configuration_name = "charge, sun pointing";

  std::int64_t step() const { return world_.telemetry().step; }
  double time_s() const { return static_cast<double>(world_.telemetry().time_ns) * 1e-9; }
  /// How long the step flies on the held configuration (paced: when a missing one is due).
  double held_duration_s() const { return scenario_.decision_step_s; }
  bool done() const { return done_; }
  int steps_taken() const { return steps_; }
  int max_steps() const { return scenario_.episode_steps; }
  double horizon_s() const { return scenario_.episode_steps * scenario_.decision_step_s; }
  /// The shield flew the episode (the executive's first record says so).
  bool shield_enabled() const { return shield_enabled_; }
  const policy::EarthImagingStepInfo& info() const { return info_; }
  /// Whether the step flown ended the episode, and how.
  const policy::EarthImagingStepEnd& step_end() const { return end_; }
  const EarthImagingSim& world() const { return world_; }
  const EarthImagingScenario& scenario_config() const { return scenario_; }

 private:
  EarthImagingScenario scenario_;
  EarthImagingSim world_;
  FswConfiguration safe_config_;
  FswConfiguration held_;
  std::uint64_t seed_ = 0;
  double t_a_ = 0.0;  // the executive's T_A, T_B after the step (its record), eq. 4
  double t_b_ = 0.0;
  double last_reward_ = 0.0;
  int previous_mode_ = -1;
  bool shield_enabled_ = true;
  policy::EarthImagingStepInfo info_;
  policy::EarthImagingStepEnd end_;
  int steps_ = 0;
  bool done_ = false;
};

/// 001: the spacecraft about the Bennu-like asteroid; flies the DSN schedule the ground publishes
/// (/ground/schedule, the outages in force), the steps last the mode's duration (Sec. II.H).
class SmallBodySimComponent {
 public:
  static constexpr std::string_view participant = "sim";
  static constexpr std::string_view scenario = "small_body";
  /// The final boundary goes out in full, so navigation reports its last estimate (the position
  /// error of the last step); then /sim/clock says episode_done.
  static constexpr bool final_boundary_in_full = true;
  explicit SmallBodySimComponent(const policy::SmallBodySetup& setup);
  explicit SmallBodySimComponent(const launch::ParameterSet& p);

  auto inputs() const {
    const int actions = actions_;
    return std::tuple{graph::input<msg::FswConfig>(
        [actions](const msg::FswConfig& m) { return graph::check_small_body_config(m, actions); },
        graph::ReaderHistory::deep)};
  }
  auto latched() const {
    return std::tuple{
        graph::input<msg::Schedule>(graph::check_small_body_schedule, graph::ReaderHistory::deep)};
  }
  auto outputs() const { return sim_outputs(); }
  /// A new revision of the DSN schedule: its windows are flown from the next step on.
  void on_latched(const msg::Schedule& schedule, graph::NodeLog& log);
  /// The schedule's windows are flown from the next step on, whatever its revision (the
  /// in-process environment hands it the ground component's plan).
  void fly_schedule(const msg::Schedule& schedule);
  /// The sim has a schedule to fly (the episode cannot start without one).
  bool ready_to_start() const { return revision_.has_value(); }
  /// The outages in force of the schedule flown, as the ground lists them (the summary's record).
  const std::vector<DsnOutage>& outages() const { return outages_; }

  void reset(std::uint64_t seed);
  void fill_boundary(SimBoundary& out, bool episode_done) const;
  /// A well-formed configuration of the step about to be flown against what the sim knows: the
  /// executive's configuration of its mode recomputed from the sim's waypoint, the executive's
  /// last waypoint change and the time (Sec. II.H: Table 4, the mode durations cut at the
  /// horizon, the 8000-s rule), and the scenario's navigation set-up. nullopt: consistent.
  std::optional<std::string> check_step(const msg::FswConfig& config) const;
  void fly(const msg::FswConfig* config);
  /// The hardware watchdog tripped: the held configuration becomes the executive's safe mode
  /// (Sec. II.H item 1: charge, sun pointing, instruments and transmitter off, the waypoint held)
  /// until a configuration arrives.
  void hold_safe_configuration();
  static constexpr std::string_view safe_configuration_name = "charge, sun pointing";

  std::int64_t step() const { return world_.telemetry().step; }
  double time_s() const { return world_.time_s(); }
  double held_duration_s() const { return held_.duration_s; }
  /// The episode ends only at the horizon or a failure (Sec. II.H): no step cap.
  bool done() const { return done_; }
  int steps_taken() const { return steps_; }
  /// The most steps the horizon holds: every step at least the shortest mode's duration.
  int max_steps() const;
  double horizon_s() const { return setup_.scenario.horizon_s; }
  bool shield_enabled() const { return shield_enabled_; }
  int action_count() const { return actions_; }
  const policy::SmallBodyStepInfo& info() const { return info_; }
  const policy::SmallBodyStepEnd& step_end() const { return end_; }
  const SmallBodySim& world() const { return world_; }
  SmallBodySim& world() { return world_; }
  const policy::SmallBodySetup& setup() const { return setup_; }

 private:
  policy::SmallBodySetup setup_;
  int actions_;
  SmallBodySim world_;
  /// The executive's logic, which check_step replays on the sim's state (scratch).
  mutable executive::SmallBodyExecutive checker_;
  std::optional<std::uint32_t> revision_;
  std::vector<DsnOutage> outages_;
  SmallBodyConfiguration held_;
  std::uint64_t seed_ = 0;
  double waypoint_change_time_s_ = 0.0;  // the executive's record: the 8000-s rule's clock
  double last_reward_ = 0.0;
  bool shield_enabled_ = true;
  policy::SmallBodyStepInfo info_;
  policy::SmallBodyStepEnd end_;
  int steps_ = 0;
  bool done_ = false;
};

/// 002: the Sims-Flanagan Earth-Mars transfer; each step is one segment (t_f / N) opened by the
/// impulse of the executive's configuration.
class LowThrustSimComponent {
 public:
  static constexpr std::string_view participant = "sim";
  static constexpr std::string_view scenario = "low_thrust";
  /// At the end of the episode only /sim/clock (episode_done) and /sim/truth go out.
  static constexpr bool final_boundary_in_full = false;

  explicit LowThrustSimComponent(const LowThrustScenario& scenario);
  explicit LowThrustSimComponent(const launch::ParameterSet& p);

  auto inputs() const {
    return std::tuple{
        graph::input<msg::FswConfig>(graph::check_low_thrust_config, graph::ReaderHistory::deep)};
  }
  /// /fault/thruster: the ground's scripted faults and its end-of-scripted-faults marker, then
  /// whatever `corvus fault inject` sends.
  auto latched() const {
    return std::tuple{graph::input<msg::ThrusterFault>(graph::check_thruster_fault,
                                                       graph::ReaderHistory::deep)};
  }
  auto outputs() const { return sim_outputs(); }
  /// A checked fault: its event replaces the episode's missed thrust (the newest applies; the
  /// segments already flown stay as they were); a cancellation of the event in force restores the
  /// episode's own. The marker lets the episode start.
  void on_latched(const msg::ThrusterFault& fault, graph::NodeLog& log);
  /// The ground's scripted faults are in (the episode cannot start before).
  bool ready_to_start() const { return scripted_faults_in_; }
  /// Every fault the thruster took, in order (the mission summary's record).
  const std::vector<low_thrust::InjectedMissedThrust>& faults() const { return faults_; }

  void reset(std::uint64_t seed);
  void fill_boundary(SimBoundary& out, bool episode_done) const;
  /// A well-formed configuration against the scenario: one segment long (t_f / N).
  std::optional<std::string> check_step(const msg::FswConfig& config) const;
  /// Step k on the configuration's impulse; without one the segment is a coast (the held
  /// configuration of a thruster is off: repeating an impulse would spend propellant nobody
  /// commanded).
  void fly(const msg::FswConfig* config);
  /// The hardware watchdog tripped: the thruster is off (a coast), as it is already on a held
  /// configuration.
  void hold_safe_configuration() {}
  static constexpr std::string_view safe_configuration_name = "thruster off (coast)";

  std::int64_t step() const { return world_.telemetry().step; }
  double time_s() const { return world_.telemetry().time * si_.time_s; }
  double held_duration_s() const { return scenario_.segment_time() * si_.time_s; }
  bool done() const { return world_.done(); }
  int steps_taken() const { return static_cast<int>(world_.telemetry().step); }
  int max_steps() const { return scenario_.segments; }
  double horizon_s() const { return scenario_.transfer_time * si_.time_s; }
  const LowThrustStepInfo& info() const { return info_; }
  const LowThrustSim& world() const { return world_; }
  LowThrustSim& world() { return world_; }
  const LowThrustScenario& scenario_config() const { return scenario_; }
  const graph::LowThrustSi& si() const { return si_; }

 private:
  LowThrustScenario scenario_;
  graph::LowThrustSi si_;
  LowThrustSim world_;
  std::uint64_t seed_ = 0;
  LowThrustStepInfo info_;
  low_thrust::MissedThrust drawn_;  // the episode's own event (none outside the MTE environments)
  std::optional<low_thrust::InjectedMissedThrust> injected_;  // the fault in force
  std::vector<low_thrust::InjectedMissedThrust> faults_;
  bool scripted_faults_in_ = false;
};

}  // namespace corvus::sim
