// The low_thrust scenario's messages (seed paper 002): what each component checks on the samples
// it takes and how the simulator's non-dimensional state goes on the wire. Positions, velocities,
// impulses and masses travel in SI (m, m/s, kg: inertial, heliocentric) for the tools; navigation's
// estimate also carries the observation of eq. 15 in the paper's units in its `state` sequence
// ([r, v, m], 7 values), which the policy builds on.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "corvus/msg/fault.h"
#include "corvus/msg/fsw.h"
#include "corvus/msg/nav.h"
#include "corvus/msg/policy.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "sim/scenarios/low_thrust_scenario.hpp"
#include "sim/scenarios/low_thrust_sim.hpp"

namespace corvus::graph {

/// The SI value of one non-dimensional unit of each quantity.
struct LowThrustSi {
  double length_m = 0.0;
  double velocity_m_s = 0.0;
  double mass_kg = 0.0;
  double time_s = 0.0;
  explicit LowThrustSi(const sim::LowThrustUnits& u)
      : length_m(u.length_km * 1e3),
        velocity_m_s(u.velocity_km_s * 1e3),
        mass_kg(u.mass_kg),
        time_s(u.time_s) {}
};

std::array<double, 3> to_array(const Eigen::Vector3d& v);
Eigen::Vector3d to_vector(const std::array<double, 3>& a);

/// Boundary k: the true state for recording, the measured position and velocity (true: the
/// observation noise of eqs 18-19 is navigation's), the mass and the reward of the step flown.
void fill_low_thrust_truth(const sim::LowThrustTelemetry& tm, const LowThrustSi& si,
                           std::uint64_t trajectory_hash, msg::Truth& m);
void fill_low_thrust_measurement(const sim::LowThrustTelemetry& tm, const LowThrustSi& si,
                                 msg::Measurement& m);
void fill_low_thrust_resources(const sim::LowThrustTelemetry& tm, const LowThrustSi& si,
                               msg::Resources& m);
void fill_low_thrust_science(const sim::LowThrustTelemetry& tm, double last_reward,
                             msg::Science& m);

/// The impulse the policy requests for a normalised action (eq. 9): clipped to [−1, 1]³ and
/// scaled to ΔV_max,k at the observed mass `observed_mass` (eq. 8), in m/s. The policy node and
/// the in-process environment (the agent in its place) both request it so.
Eigen::Vector3d requested_impulse_m_s(const Eigen::Vector3d& action, double observed_mass,
                                      const sim::LowThrustScenario& scenario,
                                      const LowThrustSi& si);

std::optional<std::string> check_low_thrust_measurement(const msg::Measurement& m);
std::optional<std::string> check_low_thrust_resources(const msg::Resources& m);
/// An estimate with the 7-value observation of eq. 15 and a positive mass.
std::optional<std::string> check_low_thrust_estimate(const msg::Estimate& m);
/// An impulse request (ACTION_DELTA_V) with a finite impulse.
std::optional<std::string> check_low_thrust_request(const msg::Request& m);
std::optional<std::string> check_low_thrust_command(const msg::Command& m);
std::optional<std::string> check_low_thrust_config(const msg::FswConfig& m);
/// A thruster fault: a source, and either the ground's end-of-scripted-faults marker (fault_id 0,
/// no steps) or an event of 1 … 10,000 segments from a step in [0, 10^9).
std::optional<std::string> check_thruster_fault(const msg::ThrusterFault& m);
/// The missed-thrust event of a fault (its segments), or of the marker (none).
sim::low_thrust::MissedThrust missed_thrust_of(const msg::ThrusterFault& m);

}  // namespace corvus::graph
