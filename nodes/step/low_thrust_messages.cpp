#include "nodes/step/low_thrust_messages.hpp"

#include "nodes/step/message_checks.hpp"
#include "sim/low_thrust/sims_flanagan.hpp"

namespace corvus::graph {

std::array<double, 3> to_array(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d to_vector(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

void fill_low_thrust_truth(const sim::LowThrustTelemetry& tm, const LowThrustSi& si,
                           std::uint64_t trajectory_hash, msg::Truth& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(std::llround(tm.time * si.time_s * 1e9));
  m.frame(msg::FRAME_INERTIAL);
  m.position_m(to_array(tm.state.position * si.length_m));
  m.velocity_m_s(to_array(tm.state.velocity * si.velocity_m_s));
  m.mass_kg(tm.state.mass * si.mass_kg);
  m.trajectory_hash(trajectory_hash);
}

void fill_low_thrust_measurement(const sim::LowThrustTelemetry& tm, const LowThrustSi& si,
                                 msg::Measurement& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(std::llround(tm.time * si.time_s * 1e9));
  m.valid(msg::MEASURED_POSITION | msg::MEASURED_VELOCITY);
  m.frame(msg::FRAME_INERTIAL);
  m.position_m(to_array(tm.state.position * si.length_m));
  m.velocity_m_s(to_array(tm.state.velocity * si.velocity_m_s));
}

void fill_low_thrust_resources(const sim::LowThrustTelemetry& tm, const LowThrustSi& si,
                               msg::Resources& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(std::llround(tm.time * si.time_s * 1e9));
  m.mass_kg(tm.state.mass * si.mass_kg);
  m.propellant_kg((1.0 - tm.state.mass) * si.mass_kg);
}

void fill_low_thrust_science(const sim::LowThrustTelemetry& tm, double last_reward,
                             msg::Science& m) {
  m.header().step(tm.step);
  m.previous_mode(-1);  // earth_imaging's
  m.reward(last_reward);
}

Eigen::Vector3d requested_impulse_m_s(const Eigen::Vector3d& action, double observed_mass,
                                      const sim::LowThrustScenario& scenario,
                                      const LowThrustSi& si) {
  const double limit =
      sim::low_thrust::max_impulse(scenario.max_thrust, observed_mass, scenario.segment_time());
  return sim::low_thrust::impulse_of_action(action, limit) * si.velocity_m_s;
}

std::optional<std::string> check_low_thrust_measurement(const msg::Measurement& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.frame() != msg::FRAME_INERTIAL) return std::string("frame is not FRAME_INERTIAL");
  if (!finite(m.position_m()) || !finite(m.velocity_m_s()))
    return std::string("non-finite position or velocity");
  return std::nullopt;
}

std::optional<std::string> check_low_thrust_resources(const msg::Resources& m) {
  if (auto r = check_header(m.header())) return r;
  if (!finite(m.mass_kg()) || !(m.mass_kg() > 0.0))
    return std::string("mass_kg is not a finite value > 0");
  return std::nullopt;
}

std::optional<std::string> check_low_thrust_estimate(const msg::Estimate& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.state().size() != 7)
    return "state has " + std::to_string(m.state().size()) + " values, expected 7 ([r, v, m])";
  if (!finite(m.state()) || !(m.state()[6] > 0.0))
    return std::string("the observation is not finite or its mass is not > 0");
  return std::nullopt;
}

namespace {
/// An impulse (a request or a command): ACTION_DELTA_V with a finite impulse.
template <class M>
std::optional<std::string> check_impulse(const M& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.action_kind() != msg::ACTION_DELTA_V)
    return std::string("action_kind is not ACTION_DELTA_V");
  if (!finite(m.delta_v_m_s())) return std::string("non-finite delta_v_m_s");
  return std::nullopt;
}
}  // namespace

std::optional<std::string> check_low_thrust_request(const msg::Request& m) {
  return check_impulse(m);
}

std::optional<std::string> check_low_thrust_command(const msg::Command& m) {
  return check_impulse(m);
}

std::optional<std::string> check_low_thrust_config(const msg::FswConfig& m) {
  if (auto r = check_header(m.header())) return r;
  if (!finite(m.delta_v_m_s())) return std::string("non-finite delta_v_m_s");
  return std::nullopt;
}

std::optional<std::string> check_thruster_fault(const msg::ThrusterFault& m) {
  if (m.header().source().size() == 0) return std::string("no header.source");
  if (m.fault_id() == 0) {
    if (m.steps() != 0 || m.cancelled())
      return std::string("fault_id 0 is the end-of-scripted-faults marker: steps must be 0");
    return std::nullopt;
  }
  if (m.start_step() < 0 || m.start_step() >= 1'000'000'000)
    return "start_step " + std::to_string(m.start_step()) + " outside [0, 1e9)";
  if (m.steps() < 1 || m.steps() > 10'000)
    return "steps " + std::to_string(m.steps()) + " outside [1, 10000]";
  return std::nullopt;
}

sim::low_thrust::MissedThrust missed_thrust_of(const msg::ThrusterFault& m) {
  if (m.fault_id() == 0 || m.cancelled()) return {};
  return {static_cast<int>(m.start_step()), m.steps()};
}

}  // namespace corvus::graph
