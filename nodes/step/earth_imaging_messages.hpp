// The earth_imaging mission on the wire: checks of every incoming message (a malformed one is
// rejected with a one-line reason and never acted on) and the conversions between the logic
// objects (sim telemetry, executive decisions, shield decisions) and the messages. Values are
// copied, never recomputed, so a graph run flies exactly the numbers of an in-process run.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "corvus/msg/fsw.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/policy.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "nodes/executive/earth_imaging_executive.hpp"
#include "policy/observation/earth_imaging_observation.hpp"
#include "sim/scenarios/earth_imaging_sim.hpp"

namespace corvus::graph {

inline constexpr int kEarthImagingModes = executive::imaging_mode_count;
inline constexpr int kEarthImagingCounters = 2;  // time_since_capture_s: t_A, t_B

// ---- checks: nullopt if well-formed, else the reason --------------------------------------------
std::optional<std::string> check_clock(const msg::Clock& m);
std::optional<std::string> check_measurement(const msg::Measurement& m);
std::optional<std::string> check_resources(const msg::Resources& m);
std::optional<std::string> check_science(const msg::Science& m);
std::optional<std::string> check_truth(const msg::Truth& m);
std::optional<std::string> check_estimate(const msg::Estimate& m);
std::optional<std::string> check_request(const msg::Request& m);
std::optional<std::string> check_command(const msg::Command& m);
std::optional<std::string> check_config(const msg::FswConfig& m);

// ---- sim -> /sim/* (step k, at the decision boundary)
// ---------------------------------------------
void fill_measurement(const sim::EarthImagingTelemetry& tm, msg::Measurement& m);
void fill_resources(const sim::EarthImagingTelemetry& tm, msg::Resources& m);
/// `t_a`, `t_b`: the executive's FSM counters at step k; `reward`: of the step that ended at k.
/// `previous_mode`: the mode step k-1 flew (-1 before step 0's), as the sim flew it.
void fill_science(const sim::EarthImagingTelemetry& tm, const sim::EarthImagingScenario& s,
                  double t_a, double t_b, int previous_mode, double reward, msg::Science& m);
void fill_truth(const sim::EarthImagingTelemetry& tm, std::uint64_t trajectory_hash, msg::Truth& m);

// ---- nav: truth pass-through
// ----------------------------------------------------------------------
void fill_truth_estimate(const msg::Measurement& meas, const msg::Resources& res,
                         const msg::Science& sci, const msg::Truth& truth, msg::Estimate& e);

// ---- executive -> /fsw/config
// ---------------------------------------------------------------------
/// Configuration and record of step k from the executive's decision and the command it realised.
void fill_config(const executive::ExecutiveStep& ex, const executive::ImagingFsm& fsm_after,
                 bool in_access, int requested_mode, bool overridden, int shield_state,
                 msg::FswConfig& m);
/// The configuration the sim applies; `step_s` is the scenario's decision step, used when the
/// message's duration is that step (so the double is the scenario's, bit for bit).
/// The inputs of build_earth_imaging_observation (000 Sec. III's state), from navigation's
/// estimate of the step. The policy component and the in-process environment both build the
/// observation so.
policy::EarthImagingObservationInputs earth_imaging_observation_inputs(const msg::Estimate& e);

sim::FswConfiguration to_configuration(const msg::FswConfig& m, double step_s);
void fill_config_fields(const sim::FswConfiguration& c, msg::FswConfig& m);

}  // namespace corvus::graph
