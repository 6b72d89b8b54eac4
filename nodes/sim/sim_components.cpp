#include "nodes/sim/sim_components.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "nodes/executive/imaging_fsm.hpp"
#include "policy/env/earth_imaging_setup.hpp"
#include "sim/small_body/waypoints.hpp"

namespace corvus::sim {
namespace {

/// /sim/clock of boundary `step` (the runner sets time_mode and pace_rate once).
void fill_clock(std::string_view scenario, std::uint64_t seed, std::int64_t step_duration_ns,
                std::int64_t last_step, std::int64_t step, std::int64_t sim_time_ns,
                bool episode_done, graph::Outbox<msg::Clock>& clock) {
  clock.msg.scenario() = scenario.data();  // the components' names are literals
  clock.msg.episode_seed(seed);
  clock.msg.step_duration_ns(step_duration_ns);
  clock.msg.last_step(last_step);
  clock.msg.header().step(step);
  clock.msg.header().sim_time_ns(sim_time_ns);
  clock.msg.episode_done(episode_done);
  clock.send = true;
}

}  // namespace

// ---- earth_imaging ------------------------------------------------------------------------------

EarthImagingSimComponent::EarthImagingSimComponent(const EarthImagingScenario& scenario)
    : scenario_(scenario),
      world_(scenario_),
      safe_config_(
          executive::EarthImagingExecutive(policy::earth_imaging_executive_params(scenario_))
              .safe_configuration()),
      held_(safe_config_) {}

EarthImagingSimComponent::EarthImagingSimComponent(const launch::ParameterSet& p)
    : EarthImagingSimComponent(graph::load_scenario(p)) {}

void EarthImagingSimComponent::reset(std::uint64_t seed) {
  seed_ = seed;
  world_.reset(draw_earth_imaging_initial_state(scenario_, seed));
  // The executive starts the episode with T_A, T_B at the scenario's intervals (eq. 4).
  t_a_ = scenario_.image_a_interval_s;
  t_b_ = scenario_.image_b_interval_s;
  last_reward_ = 0.0;
  previous_mode_ = -1;
  shield_enabled_ = true;
  held_ = safe_config_;  // before any configuration arrives: the safe one
  info_ = policy::EarthImagingStepInfo{};
  end_ = policy::EarthImagingStepEnd{};
  steps_ = 0;
  done_ = false;
}

void EarthImagingSimComponent::fill_boundary(SimBoundary& out, bool episode_done) const {
  const EarthImagingTelemetry& tm = world_.telemetry();
  fill_clock(scenario, seed_, std::llround(scenario_.decision_step_s * 1e9),
             scenario_.episode_steps - 1, tm.step, tm.time_ns, episode_done,
             graph::outbox<msg::Clock>(out));
  auto& truth = graph::outbox<msg::Truth>(out);
  graph::fill_truth(tm, world_.trajectory_hash(), truth.msg);
  truth.send = true;
  auto& meas = graph::outbox<msg::Measurement>(out);
  auto& res = graph::outbox<msg::Resources>(out);
  auto& sci = graph::outbox<msg::Science>(out);
  meas.send = res.send = sci.send = !episode_done;
  if (episode_done) return;
  graph::fill_measurement(tm, meas.msg);
  graph::fill_resources(tm, res.msg);
  graph::fill_science(tm, scenario_, t_a_, t_b_, previous_mode_, last_reward_, sci.msg);
}

std::optional<std::string> EarthImagingSimComponent::check_step(const msg::FswConfig& m) const {
  const std::int64_t step_ns = std::llround(scenario_.decision_step_s * 1e9);
  if (m.duration_ns() != step_ns)
    return "duration_ns " + std::to_string(m.duration_ns()) + " is not the scenario's step (" +
           std::to_string(step_ns) + ")";
  const msg::ExecutiveRecord& r = m.record();
  const int executed = r.executed_mode();
  if (executed != m.mode()) return std::string("record: executed_mode is not the mode configured");
  // The mode-switch model: the commanded mode, or the previous one when the switch failed.
  const bool kept = r.mode_switch_failed() && previous_mode_ >= 0 &&
                    r.commanded_mode() != previous_mode_ && executed == previous_mode_;
  if (executed != r.commanded_mode() && !kept)
    return std::string("record: executed_mode is neither the commanded mode nor a failed switch's");
  if (r.mode_switch() != (previous_mode_ >= 0 && executed != previous_mode_))
    return std::string("record: mode_switch disagrees with the previous mode flown");
  // Table of modes (000 Sec. III).
  const FswConfiguration table = executive::ModeExecutive({scenario_.decision_step_s, {}})
                                     .configure(static_cast<executive::ImagingMode>(executed));
  if (m.pointing() != static_cast<std::uint8_t>(table.pointing) ||
      m.instrument() != static_cast<std::uint8_t>(table.instrument) ||
      m.momentum_dump() != table.momentum_dump)
    return "pointing, instrument or momentum_dump is not mode " + std::to_string(executed) + "'s";
  // The imaging FSM from the sim's own counters and access (eqs 2-4).
  const bool in_access = world_.telemetry().target_view.in_access;
  if (r.in_access() != in_access) return std::string("record: in_access disagrees with the sim");
  executive::ImagingFsm fsm({scenario_.image_a_interval_s, scenario_.image_b_interval_s});
  fsm.reset(t_a_, t_b_);
  const executive::PreferredModes preferred = fsm.preferred();
  const auto mode = static_cast<executive::ImagingMode>(executed);
  const bool took = fsm.advance(mode, in_access, scenario_.decision_step_s);
  if (r.preferred_mode_mask() != preferred.mask || r.image_a() != (took && executed == 0) ||
      r.image_b() != (took && executed == 1) ||
      r.matched_preference() != (took && preferred.contains(mode)) ||
      r.time_since_capture_s().size() != 2 ||
      r.time_since_capture_s()[0] != fsm.time_since_image_a_s() ||
      r.time_since_capture_s()[1] != fsm.time_since_image_b_s())
    return std::string(
        "record: the images or T_A, T_B disagree with the imaging FSM (eqs 2-4) on the sim's "
        "state");
  return std::nullopt;
}

void EarthImagingSimComponent::fly(const msg::FswConfig* config_in) {
  const std::int64_t k = world_.telemetry().step;
  policy::EarthImagingStepInfo& info = info_;
  info = policy::EarthImagingStepInfo{};
  info.step = k;
  info.in_access = world_.telemetry().target_view.in_access;
  FswConfiguration config;
  if (config_in != nullptr) {
    // The decision of step k as the executive recorded it.
    const msg::ExecutiveRecord& r = config_in->record();
    config = graph::to_configuration(*config_in, scenario_.decision_step_s);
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
    if (k == 0) shield_enabled_ = r.shield_state() >= 0 || config_in->safe_mode();
    t_a_ = r.time_since_capture_s()[0];
    t_b_ = r.time_since_capture_s()[1];
  } else {
    // The held configuration; the imaging FSM (eqs 2-4) runs on in it.
    config = held_;
    info.requested_action = info.commanded_action = info.executed_action = held_.mode;
    info.mode_switch = previous_mode_ >= 0 && held_.mode != previous_mode_;
    executive::ImagingFsm fsm({scenario_.image_a_interval_s, scenario_.image_b_interval_s});
    fsm.reset(t_a_, t_b_);
    info.preferred = fsm.preferred();
    fsm.advance(static_cast<executive::ImagingMode>(held_.mode), info.in_access,
                scenario_.decision_step_s);
    t_a_ = fsm.time_since_image_a_s();
    t_b_ = fsm.time_since_image_b_s();
  }
  previous_mode_ = info.executed_action;
  held_ = config;
  world_.advance(config);
  ++steps_;
  end_ = policy::finish_earth_imaging_step(world_, steps_, info);
  last_reward_ = info.reward;
  done_ = end_.terminated || end_.truncated;
}

// ---- small_body ---------------------------------------------------------------------------------

SmallBodySimComponent::SmallBodySimComponent(const policy::SmallBodySetup& setup)
    : setup_(setup),
      actions_(graph::small_body_action_count(setup_)),
      world_(setup_.scenario),
      checker_(setup_.scenario, policy::small_body_flight_state(setup_.mdp.observation),
               setup_.mdp.navigation_action) {}

SmallBodySimComponent::SmallBodySimComponent(const launch::ParameterSet& p)
    : SmallBodySimComponent(graph::load_small_body_setup(p)) {}

void SmallBodySimComponent::on_latched(const msg::Schedule& schedule, graph::NodeLog& log) {
  if (revision_ && *revision_ == schedule.revision()) return;
  fly_schedule(schedule);
  log.info("flying DSN schedule revision " + std::to_string(*revision_) + " (" +
           std::to_string(schedule.outages_applied()) + " outage(s) in force)");
}

void SmallBodySimComponent::fly_schedule(const msg::Schedule& schedule) {
  world_.set_downlink_windows(graph::schedule_windows(schedule));
  outages_ = graph::schedule_outages(schedule);
  revision_ = schedule.revision();
}

int SmallBodySimComponent::max_steps() const {
  const SmallBodyScenario& s = setup_.scenario;
  const double shortest =
      std::min({s.nominal_mode_duration_s, s.map_mode_duration_s, s.navigation_mode_duration_s});
  return static_cast<int>(std::ceil(s.horizon_s / shortest)) + 1;
}

void SmallBodySimComponent::reset(std::uint64_t seed) {
  seed_ = seed;
  const SmallBodyInitialState initial = draw_small_body_initial_state(setup_.scenario, seed);
  world_.reset(initial);
  // The executive counts the start as its last waypoint change: the 8000-s rule's clock starts.
  waypoint_change_time_s_ = world_.time_s();
  last_reward_ = 0.0;
  shield_enabled_ = true;
  // Before any configuration arrives the held one is the safe mode's: charge on the waypoint.
  small_body::WaypointSelector start(initial.waypoint, world_.time_s(),
                                     setup_.scenario.waypoint_change_interval_s);
  held_ = small_body_configuration(setup_.scenario, small_body::SmallBodyAction::charge, start,
                                   world_.time_s());
  info_ = policy::SmallBodyStepInfo{};
  end_ = policy::SmallBodyStepEnd{};
  steps_ = 0;
  done_ = false;
}

void SmallBodySimComponent::fill_boundary(SimBoundary& out, bool episode_done) const {
  const SmallBodyTelemetry& tm = world_.telemetry();
  // The steps last 1000-4000 s: neither their length nor their count is known ahead.
  fill_clock(scenario, seed_, 0, -1, tm.step, tm.time_ns, episode_done,
             graph::outbox<msg::Clock>(out));
  auto& truth = graph::outbox<msg::Truth>(out);
  auto& meas = graph::outbox<msg::Measurement>(out);
  auto& res = graph::outbox<msg::Resources>(out);
  auto& sci = graph::outbox<msg::Science>(out);
  truth.send = meas.send = res.send = sci.send = !episode_done;
  if (episode_done) return;
  graph::fill_small_body_measurement(tm, setup_.scenario, meas.msg);
  graph::fill_small_body_resources(tm, setup_.scenario, res.msg);
  graph::fill_small_body_science(tm, waypoint_change_time_s_, last_reward_, sci.msg);
  graph::fill_small_body_truth(tm, world_.trajectory_hash(), truth.msg);
}

std::optional<std::string> SmallBodySimComponent::check_step(const msg::FswConfig& m) const {
  const msg::ExecutiveRecord& r = m.record();
  if (r.executed_mode() != m.mode() || r.commanded_mode() != m.mode())
    return std::string("record: commanded and executed modes are not the mode configured");
  // The executive's configuration of this mode from the sim's state (Sec. II.H).
  const double now_s = ns_to_seconds(world_.telemetry().time_ns);
  executive::SmallBodyExecutive& exec = checker_;
  exec.reset(held_.waypoint, waypoint_change_time_s_);
  const executive::SmallBodyExecutiveStep ex =
      exec.step(m.mode(), now_s, small_body::HillState::Zero());
  const SmallBodyConfiguration& c = ex.config;
  const std::int64_t duration_ns = std::llround(c.duration_s * 1e9);
  if (m.duration_ns() != duration_ns)
    return "duration_ns " + std::to_string(m.duration_ns()) + " is not mode " +
           std::to_string(m.mode()) + "'s step (" + std::to_string(duration_ns) + ")";
  if (m.waypoint() != small_body::waypoint_flat_index(c.waypoint) ||
      r.waypoint_move() != ex.waypoint_move || r.waypoint_changed() != ex.waypoint_changed ||
      r.waypoint_change_time_s() != exec.waypoints().last_change_time_s())
    return std::string("waypoint or its record disagrees with the 8000-s rule on the sim's state");
  const SmallBodyConfiguration got = graph::to_small_body_configuration(m);
  if (got.pointing != c.pointing || got.instrument != c.instrument ||
      got.transmitter_on != c.transmitter_on || got.navigation_update != c.navigation_update ||
      m.momentum_dump())
    return "pointing, instrument, transmitter or nav_update is not mode " +
           std::to_string(m.mode()) + "'s (Table 4)";
  if (m.control_on_estimate() != c.control_on_estimate ||
      m.control_dead_band() != c.control_dead_band)
    return std::string("control_on_estimate or control_dead_band is not the scenario's");
  return std::nullopt;
}

void SmallBodySimComponent::hold_safe_configuration() {
  // The executive's safe configuration from the sim's state (the waypoint it holds, cut at the
  // horizon); the flight software's navigation set-up stays as the last configuration had it.
  checker_.reset(held_.waypoint, waypoint_change_time_s_);
  SmallBodyConfiguration safe =
      checker_.safe_configuration(world_.time_s(), held_.navigation_estimate);
  safe.control_on_estimate = held_.control_on_estimate;
  safe.control_dead_band = held_.control_dead_band;
  safe.navigation_estimate = held_.navigation_estimate;
  held_ = safe;
}

void SmallBodySimComponent::fly(const msg::FswConfig* config_in) {
  policy::SmallBodyStepInfo& info = info_;
  info = policy::SmallBodyStepInfo{};
  info.step = world_.telemetry().step;
  SmallBodyConfiguration config;
  if (config_in != nullptr) {
    // The decision of step k as the executive recorded it.
    config = graph::to_small_body_configuration(*config_in);
    const msg::ExecutiveRecord& r = config_in->record();
    info.requested_action = r.requested_mode();
    info.commanded_action = r.commanded_mode();
    info.shield_override = r.overridden();
    info.shield_state = r.shield_state();
    info.waypoint_move = r.waypoint_move();
    info.waypoint_changed = r.waypoint_changed();
    waypoint_change_time_s_ = r.waypoint_change_time_s();
    if (info.step == 0) shield_enabled_ = r.shield_state() >= 0 || config_in->safe_mode();
  } else {
    config = held_;
    info.requested_action = info.commanded_action = held_.mode;
  }
  held_ = config;
  info.duration_s = config.duration_s;
  world_.advance(config);
  ++steps_;
  end_ = policy::finish_small_body_step(world_, setup_.mdp, info);
  last_reward_ = info.reward;
  done_ = end_.terminated || end_.truncated;
}

// ---- low_thrust ---------------------------------------------------------------------------------

LowThrustSimComponent::LowThrustSimComponent(const LowThrustScenario& scenario)
    : scenario_(scenario), si_(scenario_.units), world_(scenario_) {}

LowThrustSimComponent::LowThrustSimComponent(const launch::ParameterSet& p)
    : LowThrustSimComponent(graph::load_low_thrust_scenario(p)) {}

void LowThrustSimComponent::reset(std::uint64_t seed) {
  seed_ = seed;
  world_.reset(seed);
  drawn_ = world_.missed_thrust();
  if (injected_) world_.set_missed_thrust(injected_->event);
  info_ = LowThrustStepInfo{};
}

void LowThrustSimComponent::on_latched(const msg::ThrusterFault& fault, graph::NodeLog& log) {
  if (fault.fault_id() == 0) {
    scripted_faults_in_ = true;
    return;
  }
  low_thrust::InjectedMissedThrust f{fault.fault_id(), graph::missed_thrust_of(fault),
                                     fault.cancelled(), fault.header().source().to_string()};
  if (f.cancelled) {
    if (!injected_ || injected_->fault_id != f.fault_id) {
      log.info("/fault/thruster: cancellation of fault " + std::to_string(f.fault_id) +
               ", which is not in force: ignored");
      return;
    }
    injected_.reset();
    world_.set_missed_thrust(drawn_);
    log.info("/fault/thruster: fault " + std::to_string(f.fault_id) + " cancelled");
  } else {
    injected_ = f;
    world_.set_missed_thrust(f.event);
    log.info("/fault/thruster: fault " + std::to_string(f.fault_id) + " from " + f.source +
             ": segments " + std::to_string(f.event.first_step) + "-" +
             std::to_string(f.event.first_step + f.event.steps - 1) + " missed");
  }
  faults_.push_back(std::move(f));
}

void LowThrustSimComponent::fill_boundary(SimBoundary& out, bool episode_done) const {
  const LowThrustTelemetry& tm = world_.telemetry();
  fill_clock(scenario, seed_, std::llround(scenario_.segment_time() * si_.time_s * 1e9),
             scenario_.segments - 1, tm.step, std::llround(tm.time * si_.time_s * 1e9),
             episode_done, graph::outbox<msg::Clock>(out));
  auto& truth = graph::outbox<msg::Truth>(out);
  graph::fill_low_thrust_truth(tm, si_, world_.trajectory_hash(), truth.msg);
  truth.send = true;
  auto& meas = graph::outbox<msg::Measurement>(out);
  auto& res = graph::outbox<msg::Resources>(out);
  auto& sci = graph::outbox<msg::Science>(out);
  meas.send = res.send = sci.send = !episode_done;
  if (episode_done) return;
  graph::fill_low_thrust_measurement(tm, si_, meas.msg);
  graph::fill_low_thrust_resources(tm, si_, res.msg);
  graph::fill_low_thrust_science(tm, info_.outcome.reward, sci.msg);
}

std::optional<std::string> LowThrustSimComponent::check_step(const msg::FswConfig& m) const {
  const std::int64_t segment_ns = std::llround(scenario_.segment_time() * si_.time_s * 1e9);
  if (m.duration_ns() != segment_ns)
    return "duration_ns " + std::to_string(m.duration_ns()) + " is not one segment (" +
           std::to_string(segment_ns) + ")";
  return std::nullopt;
}

void LowThrustSimComponent::fly(const msg::FswConfig* config) {
  info_ = LowThrustStepInfo{};
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
  if (config != nullptr) {
    impulse = graph::to_vector(config->delta_v_m_s()) / si_.velocity_m_s;
    info_.shield_override = config->record().overridden();
  } else {
    info_.held = true;
  }
  world_.advance(impulse);
  info_.record = world_.last_step();
  info_.outcome = low_thrust_step_outcome(world_);
}

}  // namespace corvus::sim
