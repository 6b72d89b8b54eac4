#include "nodes/executive/executive_components.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "nodes/step/node_runtime.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "policy/env/earth_imaging_setup.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/time.hpp"

namespace corvus::executive {
namespace {

/// Stamps the configuration of step k: on the command of k, or without one on the safe mode.
graph::StepOutcome stamp_config(std::int64_t k, std::int64_t sim_time_ns, bool have_command,
                                std::string_view missing, double deadline_s,
                                std::string_view why_safe, msg::FswConfig& out) {
  out.header().step(k);
  out.header().sim_time_ns(sim_time_ns);
  out.command_step(have_command ? k : -1);
  out.safe_mode(!have_command);
  graph::StepOutcome outcome{sim_time_ns};
  if (!have_command) {
    char within[48];
    std::snprintf(within, sizeof within, " within %g s", deadline_s);
    outcome.safe_mode = true;
    outcome.safe_mode_reason = "no " + std::string(missing) + " for step " + std::to_string(k) +
                               within + ": safe mode (" + std::string(why_safe) + ")";
  }
  return outcome;
}

ImagingMode parse_safe_mode(const launch::ParameterSet& p) {
  const std::optional<ImagingMode> mode = policy::earth_imaging_mode_by_name(p.text("safe_mode"));
  if (!mode)
    throw config::ConfigError("corvus-executive --param: safe_mode: '" + p.text("safe_mode") +
                              "' is not one of: image_a, image_b, charge, momentum_dump");
  return *mode;
}

}  // namespace

EarthImagingExecutiveComponent::EarthImagingExecutiveComponent(
    const sim::EarthImagingScenario& scenario, ImagingMode safe_mode, std::string safe_mode_name,
    double deadline_s)
    : safe_mode_(safe_mode),
      safe_mode_name_(std::move(safe_mode_name)),
      deadline_s_(deadline_s),
      command_deadline_(graph::seconds(deadline_s_)),
      exec_(policy::earth_imaging_executive_params(scenario, safe_mode_)) {}

EarthImagingExecutiveComponent::EarthImagingExecutiveComponent(
    const sim::EarthImagingScenario& scenario)
    : EarthImagingExecutiveComponent(scenario, ImagingMode::charge, "charge", 2.0) {}

EarthImagingExecutiveComponent::EarthImagingExecutiveComponent(const launch::ParameterSet& p)
    : EarthImagingExecutiveComponent(graph::load_scenario(p), parse_safe_mode(p),
                                     p.text("safe_mode"), p.number("command_deadline_s")) {}

void EarthImagingExecutiveComponent::on_clock(const msg::Clock& c) {
  if (!seed_) seed_ = c.episode_seed();
  // Paced, a configuration matters only if it reaches the sim within its step: the deadline is at
  // most half the step's wall time (else, with a deadline longer than a step, every new step's
  // science would restart the wait and safe mode would never come).
  if (c.time_mode() == msg::TIME_MODE_PACED && c.pace_rate() > 0.0) {
    const double half_step_s =
        0.5 * static_cast<double>(c.step_duration_ns()) * 1e-9 / c.pace_rate();
    if (half_step_s < deadline_s_) command_deadline_ = graph::seconds(half_step_s);
  }
}

bool EarthImagingExecutiveComponent::ready(const Inputs& in, std::int64_t) const {
  if (in.get<msg::Science>() == nullptr || !seed_) return false;
  return in.get<msg::Command>() != nullptr ||
         std::chrono::steady_clock::now() - in.arrival<msg::Science>() >= command_deadline_;
}

graph::StepOutcome EarthImagingExecutiveComponent::step(std::int64_t k, const Inputs& in, Out& out,
                                                        graph::NodeLog& log) {
  const msg::Science& science = *in.get<msg::Science>();
  const msg::Command* command = in.get<msg::Command>();
  if (!started_) {
    exec_.reset(*seed_);  // the episode seed seeds the mode-switch failure model
    started_ = true;
    last_step_ = k - 1;
    if (k != 0) log.info("joined the episode at step " + std::to_string(k));
  }
  // The link to the sim was lost: kLinkLossSteps or more steps' science never reached the
  // executive. The first step back is flown in the safe mode, whatever the command says.
  const std::int64_t unheard = k - last_step_ - 1;
  last_step_ = k;
  const bool link_lost = unheard >= kLinkLossSteps;
  if (link_lost) command = nullptr;
  const bool in_access = science.target().in_access();
  const int commanded = command != nullptr ? command->mode() : static_cast<int>(safe_mode_);
  // The step starts from what the sim flew (equal to the executive's own record whenever every
  // configuration was flown; not after steps flown without one).
  const int own_previous = exec_.previous_mode();
  exec_.adopt_flown_state(science.previous_mode(), science.time_since_capture_s()[0],
                          science.time_since_capture_s()[1]);
  if (own_previous >= 0 && own_previous != science.previous_mode())
    log.info("step " + std::to_string(k) + " starts from mode " +
             std::to_string(science.previous_mode()) + " as the sim flew it, not " +
             std::to_string(own_previous));
  const ExecutiveStep ex = exec_.step(commanded, in_access);
  msg::FswConfig& config = graph::outbox<msg::FswConfig>(out).msg;
  graph::fill_config(ex, exec_.fsm(), in_access,
                     command != nullptr ? command->requested_mode() : commanded,
                     command != nullptr && command->overridden(),
                     command != nullptr ? command->shield_state() : -1, config);
  graph::outbox<msg::FswConfig>(out).send = true;
  graph::StepOutcome outcome =
      stamp_config(k, science.header().sim_time_ns(), command != nullptr, "/shield/command",
                   std::chrono::duration<double>(command_deadline_).count(), safe_mode_name_,
                   config);
  if (link_lost)
    outcome.safe_mode_reason = "steps " + std::to_string(k - unheard) + "-" +
                               std::to_string(k - 1) +
                               " never reached the executive (the link to the sim was lost): step " +
                               std::to_string(k) + " in safe mode (" + safe_mode_name_ + ")";
  return outcome;
}

SmallBodyExecutiveComponent::SmallBodyExecutiveComponent(const launch::ParameterSet& p)
    : SmallBodyExecutiveComponent(graph::load_small_body_setup(p), p.number("command_deadline_s")) {
  if (p.text("safe_mode") != "charge")
    throw config::ConfigError("corvus-executive --param: safe_mode: '" + p.text("safe_mode") +
                              "': the small_body executive's safe mode is charge");
}

SmallBodyExecutiveComponent::SmallBodyExecutiveComponent(const policy::SmallBodySetup& setup,
                                                         double command_deadline_s)
    : setup_(setup),
      actions_(graph::small_body_action_count(setup_)),
      deadline_s_(command_deadline_s),
      command_deadline_(graph::seconds(deadline_s_)),
      shortest_mode_s_(
          std::min({setup_.scenario.nominal_mode_duration_s, setup_.scenario.map_mode_duration_s,
                    setup_.scenario.navigation_mode_duration_s})),
      exec_(setup_.scenario, policy::small_body_flight_state(setup_.mdp.observation),
            setup_.mdp.navigation_action) {}

void SmallBodyExecutiveComponent::on_clock(const msg::Clock& c) {
  // Paced, the deadline is at most half the wall time of the shortest mode (the sim holds the last
  // configuration past the end of its step, and with a longer deadline safe mode would come too
  // late to be flown).
  if (c.time_mode() != msg::TIME_MODE_PACED || !(c.pace_rate() > 0.0)) return;
  const double half_step_s = 0.5 * shortest_mode_s_ / c.pace_rate();
  if (half_step_s < deadline_s_) command_deadline_ = graph::seconds(half_step_s);
}

bool SmallBodyExecutiveComponent::ready(const Inputs& in, std::int64_t) const {
  if (in.get<msg::Science>() == nullptr) return false;
  const bool have_estimate = in.get<msg::Estimate>() != nullptr;
  if (in.get<msg::Command>() != nullptr && have_estimate) return true;
  if (std::chrono::steady_clock::now() - in.arrival<msg::Science>() < command_deadline_)
    return false;
  return have_estimate || in.get<msg::Measurement>() != nullptr;  // something to hold on
}

graph::StepOutcome SmallBodyExecutiveComponent::step(std::int64_t k, const Inputs& in, Out& out,
                                                     graph::NodeLog& log) {
  const msg::Science& science = *in.get<msg::Science>();
  const msg::Estimate* estimate = in.get<msg::Estimate>();
  const msg::Command* command = in.get<msg::Command>();
  const bool have_command = command != nullptr && estimate != nullptr;
  const msg::SmallBodyScience& s = science.small_body();
  const double now_s = sim::ns_to_seconds(science.header().sim_time_ns());
  if (!started_) {
    exec_.reset(sim::small_body::waypoint_from_flat_index(s.waypoint()),
                s.waypoint_change_time_s());
    started_ = true;
    if (k != 0) log.info("joined the episode at step " + std::to_string(k));
  }
  const sim::small_body::HillState flight_state =
      estimate != nullptr ? graph::estimate_hill_state(*estimate)
                          : graph::measured_hill_state(*in.get<msg::Measurement>());
  graph::SmallBodyRecord record;
  sim::SmallBodyConfiguration config;
  if (have_command) {
    const SmallBodyExecutiveStep ex = exec_.step(command->mode(), now_s, flight_state);
    config = ex.config;
    record.requested_mode = command->requested_mode();
    record.commanded_mode = command->mode();
    record.overridden = command->overridden();
    record.shield_state = command->shield_state();
    record.waypoint_move = ex.waypoint_move;
    record.waypoint_changed = ex.waypoint_changed;
  } else {
    config = exec_.safe_configuration(now_s, flight_state);
    record.requested_mode = record.commanded_mode = config.mode;
  }
  record.waypoint_change_time_s = exec_.waypoints().last_change_time_s();
  msg::FswConfig& m = graph::outbox<msg::FswConfig>(out).msg;
  graph::fill_small_body_config(config, record, setup_.scenario.waypoint_radius_m, m);
  graph::outbox<msg::FswConfig>(out).send = true;
  return stamp_config(
      k, science.header().sim_time_ns(), have_command, "/shield/command and /nav/estimate",
      deadline_s_,
      estimate != nullptr ? "charge" : "charge, holding the waypoint on the raw measurement", m);
}

LowThrustExecutiveComponent::LowThrustExecutiveComponent(const sim::LowThrustScenario& scenario)
    : segment_ns_(std::llround(scenario.segment_time() * scenario.units.time_s * 1e9)) {}

LowThrustExecutiveComponent::LowThrustExecutiveComponent(const launch::ParameterSet& p)
    : LowThrustExecutiveComponent(graph::load_low_thrust_scenario(p)) {}

graph::StepOutcome LowThrustExecutiveComponent::step(std::int64_t k, const Inputs& in, Out& out,
                                                     graph::NodeLog&) {
  const msg::Command& command = *in.get<msg::Command>();
  msg::FswConfig& config = graph::outbox<msg::FswConfig>(out).msg;
  config.header().step(k);
  config.header().sim_time_ns(command.header().sim_time_ns());
  config.command_step(k);
  config.safe_mode(false);
  config.mode(0);
  config.pointing(msg::POINTING_THRUST);
  config.delta_v_m_s(command.delta_v_m_s());
  config.duration_ns(segment_ns_);
  config.record().overridden(command.overridden());
  config.record().shield_state(command.shield_state());
  graph::outbox<msg::FswConfig>(out).send = true;
  return {command.header().sim_time_ns()};
}

}  // namespace corvus::executive
