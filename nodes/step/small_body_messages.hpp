// The small_body scenario on the message set (seed paper 001; DESIGN.md "One decision step, as
// data"): the checks each small_body node applies to what it takes, and the conversions between
// the simulator's, the filter's and the executive's values and the messages. Every value a node
// flies on crosses as the double the in-process environment computed (no recomputation), so a
// graph run matches an in-process run bit for bit.
//   /sim/measurement  the Table 2 measurement (Hill frame), the navigation-mode flag and the
//                     flight software's propagated state (what the EKF continues from)
//   /sim/resources    charge, eclipse, energy, data buffer
//   /sim/science      the eq. 16 science state and the step's H terms (SmallBodyScience)
//   /sim/truth        the true Hill state and the trajectory hash
//   /nav/estimate     the state the flight software holds (truth, measurement or EKF x̂⁺) and P
//   /fsw/config       the executive's configuration and what it decided
//   /ground/schedule  the DSN windows with their stations (0: dropped by an outage)
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "corvus/msg/fsw.h"
#include "corvus/msg/ground.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/policy.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "nodes/executive/small_body_executive.hpp"
#include "nodes/nav/ekf.hpp"
#include "policy/env/small_body_setup.hpp"
#include "policy/observation/small_body_observation.hpp"
#include "sim/scenarios/small_body_sim.hpp"

namespace corvus::graph {

// ---- checks: nullopt if well-formed, else the reason -------------------------------------------
// `actions`: the action count of the setup (12, or 13 with the navigation update).
std::optional<std::string> check_small_body_measurement(const msg::Measurement& m);
std::optional<std::string> check_small_body_resources(const msg::Resources& m);
std::optional<std::string> check_small_body_science(const msg::Science& m);
std::optional<std::string> check_small_body_truth(const msg::Truth& m);
std::optional<std::string> check_small_body_estimate(const msg::Estimate& m);
std::optional<std::string> check_small_body_request(const msg::Request& m, int actions);
std::optional<std::string> check_small_body_command(const msg::Command& m, int actions);
std::optional<std::string> check_small_body_config(const msg::FswConfig& m, int actions);
std::optional<std::string> check_small_body_schedule(const msg::Schedule& m);

// ---- sim -> /sim/* (step k, at the decision boundary) -------------------------------------------
void fill_small_body_measurement(const sim::SmallBodyTelemetry& tm,
                                 const sim::SmallBodyScenario& scenario, msg::Measurement& m);
void fill_small_body_resources(const sim::SmallBodyTelemetry& tm,
                               const sim::SmallBodyScenario& scenario, msg::Resources& m);
/// `waypoint_change_time_s`: the executive's last waypoint change (8000-s rule) at step k;
/// `reward`: of the step that ended at k.
void fill_small_body_science(const sim::SmallBodyTelemetry& tm, double waypoint_change_time_s,
                             double reward, msg::Science& m);
void fill_small_body_truth(const sim::SmallBodyTelemetry& tm, std::uint64_t trajectory_hash,
                           msg::Truth& m);

/// The Hill states the messages carry.
sim::small_body::HillState measured_hill_state(const msg::Measurement& m);
sim::small_body::HillState propagated_hill_state(const msg::Measurement& m);
/// Φ of the flight software's arc over the step (row-major in the message).
nav::StateMatrix propagated_transition(const msg::Measurement& m);
sim::small_body::HillState truth_hill_state(const msg::Truth& m);
sim::small_body::HillState estimate_hill_state(const msg::Estimate& m);
sim::small_body::HillState estimate_covariance_diagonal(const msg::Estimate& m);

// ---- nav -> /nav/estimate ----------------------------------------------------------------------
/// `kind`: ESTIMATE_TRUTH (truth pass-through), ESTIMATE_UPDATED (a measurement was used: the
/// EKF update, or the measurement itself for the noisy observation) or ESTIMATE_PROPAGATED.
void fill_small_body_estimate(const msg::Header& boundary, std::uint8_t kind,
                              std::int64_t measurement_step,
                              const sim::small_body::HillState& state,
                              const nav::StateMatrix& covariance, msg::Estimate& e);

// ---- policy: the observation builder's inputs from the boundary's messages ----------------------
/// The inputs of build_small_body_observation (eq. 16), from the estimate (state, P), the science
/// and resources of the same step, and the ground-station indicator (Sec. II.G) of the schedule
/// flown. The policy component and the in-process environment both build the observation so.
policy::SmallBodyObservationInputs small_body_observation_inputs(const msg::Estimate& estimate,
                                                                 const msg::Science& science,
                                                                 const msg::Resources& resources,
                                                                 double ground_station_indicator);

// ---- ground -> /ground/schedule -----------------------------------------------------------------
/// An outage in force as the schedule carries it (sim seconds; end infinity: until further notice).
struct ScheduledOutage {
  std::uint32_t id = 0;
  sim::DsnOutage outage;
};
/// Windows and outages in sim seconds <-> the message (ns; whole seconds survive the round trip
/// exactly).
void fill_small_body_schedule(std::span<const sim::small_body::DownlinkWindow> windows,
                              std::uint32_t revision, std::span<const ScheduledOutage> outages,
                              double data_rate_bps, double min_elevation_rad, msg::Schedule& m);
std::vector<sim::small_body::DownlinkWindow> schedule_windows(const msg::Schedule& m);
std::vector<sim::DsnOutage> schedule_outages(const msg::Schedule& m);

// ---- executive -> /fsw/config -------------------------------------------------------------------
struct SmallBodyRecord {
  int requested_mode = 0;
  int commanded_mode = 0;
  bool overridden = false;
  int shield_state = -1;
  bool waypoint_move = false;
  bool waypoint_changed = false;
  double waypoint_change_time_s = 0.0;
};
/// `waypoint_radius_m`: the scenario's r_w, for waypoint_position_m (the sim flies the index).
void fill_small_body_config(const sim::SmallBodyConfiguration& c, const SmallBodyRecord& record,
                            double waypoint_radius_m, msg::FswConfig& m);
sim::SmallBodyConfiguration to_small_body_configuration(const msg::FswConfig& m);

/// The number of actions of the setup (12, or 13 with the navigation update).
int small_body_action_count(const policy::SmallBodySetup& setup);

}  // namespace corvus::graph
