#include "policy/env/low_thrust_env.hpp"

#include <stdexcept>

#include "nodes/step/low_thrust_messages.hpp"

namespace corvus::policy {

LowThrustEnv::LowThrustEnv(const sim::LowThrustScenario& scenario, LowThrustEnvOptions options)
    : runner_([&] { return sim::LowThrustSimComponent(scenario); },
              [&] { return nav::LowThrustNavComponent(scenario); },
              [&] { return shield::LowThrustShieldComponent(scenario, options.shield_enabled); },
              [&] { return executive::LowThrustExecutiveComponent(scenario); }) {
  const ground::LowThrustGroundComponent ground(options.missed_thrust_fault);
  graph::NodeLog log = graph::NodeLog::quiet();
  for (const msg::ThrusterFault& f : ground.scripted_faults()) {
    if (const auto bad = graph::check_thruster_fault(f))
      throw std::invalid_argument("low_thrust: the missed-thrust fault: " + *bad);
    runner_.sim().on_latched(f, log);
  }
}

void LowThrustEnv::build_observation() {
  // Eq. 15 as navigation serves it ([r, v, m], eqs 18-19's noise included), and t_k = k t_f / N.
  const msg::Estimate& e = runner_.message<msg::Estimate>();
  build_low_thrust_observation(e.state(), e.header().step(), scenario().segment_time(),
                               observation_);
}

std::span<const double, low_thrust_observation_size> LowThrustEnv::reset(std::uint64_t seed) {
  runner_.reset(seed);
  build_observation();
  return observation_;
}

LowThrustStepResult LowThrustEnv::step(std::span<const double, low_thrust_action_size> action) {
  if (done()) throw std::logic_error("low_thrust: step() after the episode ended; call reset()");
  const Eigen::Vector3d a(action[0], action[1], action[2]);
  if (!a.allFinite()) throw std::invalid_argument("low_thrust: the action is not finite");
  // The policy node's request: the action scaled at the observed mass (eqs 8-9), in m/s.
  const Eigen::Vector3d impulse_m_s =
      graph::requested_impulse_m_s(a, observation_[6], scenario(), runner_.sim().si());
  runner_.step_on([&](msg::Request& request) {
    request.action_kind(msg::ACTION_DELTA_V);
    request.delta_v_m_s(graph::to_array(impulse_m_s));
  });
  build_observation();
  const sim::LowThrustStepInfo& i = info();
  return {observation_, i.outcome.reward, i.outcome.terminated, false, &i};
}

}  // namespace corvus::policy
