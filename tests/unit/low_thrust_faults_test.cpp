// The low_thrust scenario's bad values and faults: a NaN or infinite thrust in any message of the
// step is rejected by the check its reader applies; a bad scenario override is refused before a
// launch starts, naming the key; the ground's scripted fault and its marker; the sim's thruster
// honouring an injected missed-thrust event (the impulses of those segments are not flown, the
// episode's own event comes back when the fault is cancelled); the environment with an injected
// event against the same event drawn by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "nodes/ground/ground_components.hpp"
#include "nodes/sim/sim_components.hpp"
#include "nodes/step/low_thrust_messages.hpp"
#include "policy/env/low_thrust_env.hpp"
#include "policy/launch_checks.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace {

using namespace corvus;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class M>
void stamp(M& m) {
  m.header().source() = "test";
  m.header().step(3);
}

TEST(LowThrustBadValues, ANonFiniteThrustIsRejectedOnEveryTopicOfTheStep) {
  for (const double bad : {kNan, kInf, -kInf}) {
    msg::FswConfig config;
    stamp(config);
    config.delta_v_m_s({1.0, bad, 0.0});
    const auto c = graph::check_low_thrust_config(config);
    ASSERT_TRUE(c.has_value());
    EXPECT_NE(c->find("delta_v_m_s"), std::string::npos) << *c;

    msg::Request request;
    stamp(request);
    request.action_kind(msg::ACTION_DELTA_V);
    request.delta_v_m_s({bad, 0.0, 0.0});
    EXPECT_TRUE(graph::check_low_thrust_request(request).has_value());

    msg::Command command;
    stamp(command);
    command.action_kind(msg::ACTION_DELTA_V);
    command.delta_v_m_s({0.0, 0.0, bad});
    EXPECT_TRUE(graph::check_low_thrust_command(command).has_value());

    msg::Estimate estimate;
    stamp(estimate);
    estimate.state({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, bad});
    EXPECT_TRUE(graph::check_low_thrust_estimate(estimate).has_value());
  }
  // The well-formed ones pass (the checks are not refusing everything).
  msg::FswConfig config;
  stamp(config);
  config.delta_v_m_s({1.0, -2.0, 0.5});
  EXPECT_FALSE(graph::check_low_thrust_config(config).has_value());
}

TEST(LowThrustBadValues, TheEnvironmentAndTheSimRefuseANonFiniteImpulse) {
  policy::LowThrustEnv env(sim::load_low_thrust_scenario("", {}), {});
  env.reset(1);
  const std::array<double, 3> nan_action{0.1, kNan, 0.0};
  EXPECT_THROW(env.step(nan_action), std::invalid_argument);
  sim::LowThrustSim s(sim::load_low_thrust_scenario("", {}));
  EXPECT_THROW(s.advance(Eigen::Vector3d(kNan, 0.0, 0.0)), std::invalid_argument);
}

TEST(LowThrustBadValues, ALaunchWithABadOverrideIsRefusedBeforeItStartsNamingTheKey) {
  const launch::ParameterSet none;
  for (const std::string set : {"transfer.segments=0", "transfer.transfer_time_days=-1",
                                "transfer.max_thrust_n=.nan"}) {
    try {
      policy::check_scenario_node("sim", none, {set}, "low_thrust");
      ADD_FAILURE() << set << " accepted";
    } catch (const config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(set.substr(0, set.find('='))), std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(policy::check_scenario_node("sim", none, {"environment=control"}, "low_thrust"));
}

TEST(LowThrustFaults, TheGroundAnnouncesItsScriptedFaultThenTheMarker) {
  const ground::LowThrustGroundComponent none(std::nullopt);
  ASSERT_EQ(none.scripted_faults().size(), 1u);
  EXPECT_EQ(none.scripted_faults()[0].fault_id(), 0u);
  EXPECT_FALSE(graph::check_thruster_fault(none.scripted_faults()[0]).has_value());

  const ground::LowThrustGroundComponent one(sim::low_thrust::MissedThrust{20, 3});
  ASSERT_EQ(one.scripted_faults().size(), 2u);
  const msg::ThrusterFault& f = one.scripted_faults()[0];
  EXPECT_EQ(f.fault_id(), 1u);
  EXPECT_EQ(f.start_step(), 20);
  EXPECT_EQ(f.steps(), 3);
  EXPECT_FALSE(graph::check_thruster_fault(f).has_value());
  EXPECT_EQ(one.scripted_faults()[1].fault_id(), 0u);
}

TEST(LowThrustFaults, TheSimStartsOnlyAfterTheMarkerAndHonoursTheNewestFault) {
  // The MTE environment, whose episode draws its own event: the injected one replaces it, and a
  // cancellation brings it back.
  const sim::LowThrustScenario scenario =
      sim::load_low_thrust_scenario("", {"environment=missed_thrust"});
  sim::LowThrustSimComponent c(scenario);
  graph::NodeLog log = graph::NodeLog::quiet();
  c.reset(7);
  const sim::low_thrust::MissedThrust drawn = c.world().missed_thrust();
  ASSERT_EQ(drawn.steps, 1);  // a single MTE in every realisation of this environment
  EXPECT_FALSE(c.ready_to_start());
  const ground::LowThrustGroundComponent ground(sim::low_thrust::MissedThrust{5, 2});
  for (const msg::ThrusterFault& f : ground.scripted_faults()) c.on_latched(f, log);
  EXPECT_TRUE(c.ready_to_start());
  EXPECT_EQ(c.world().missed_thrust().first_step, 5);
  EXPECT_EQ(c.world().missed_thrust().steps, 2);
  // The event survives the episode's reset (it was injected for the mission).
  c.reset(7);
  EXPECT_EQ(c.world().missed_thrust().first_step, 5);
  // Fly to the event: the commanded impulse of segments 5 and 6 is not applied, 7's is.
  msg::FswConfig config;
  stamp(config);
  config.delta_v_m_s({100.0, 0.0, 0.0});
  for (int k = 0; k < 8; ++k) {
    c.fly(&config);
    const bool missed = k == 5 || k == 6;
    EXPECT_EQ(c.info().record.missed_thrust, missed) << k;
    EXPECT_EQ(c.info().record.applied.norm() == 0.0, missed) << k;
  }
  // Cancelling it restores the episode's own event.
  msg::ThrusterFault cancel = ground.scripted_faults()[0];
  cancel.cancelled(true);
  c.on_latched(cancel, log);
  EXPECT_EQ(c.world().missed_thrust().first_step, drawn.first_step);
  ASSERT_EQ(c.faults().size(), 2u);
  EXPECT_FALSE(c.faults()[0].cancelled);
  EXPECT_TRUE(c.faults()[1].cancelled);
}

TEST(LowThrustFaults, AnInjectedEventInProcessIsTheSameEpisodeAsTheSimFlyingItByHand) {
  // The environment with the fault injected, against the bare simulator with the same event set
  // directly: the same trajectory, bit for bit.
  const sim::LowThrustScenario scenario = sim::load_low_thrust_scenario("", {});
  policy::LowThrustEnvOptions options;
  options.missed_thrust_fault = sim::low_thrust::MissedThrust{10, 4};
  policy::LowThrustEnv env(scenario, options);
  env.reset(3);
  sim::LowThrustSim bare(scenario);
  bare.reset(3);
  bare.set_missed_thrust({10, 4});
  const std::array<double, 3> action{0.5, -0.2, 0.1};
  while (!env.done()) {
    const double observed_mass = env.observation()[6];
    env.step(action);
    const Eigen::Vector3d impulse =
        graph::requested_impulse_m_s(Eigen::Vector3d(0.5, -0.2, 0.1), observed_mass, scenario,
                                     graph::LowThrustSi(scenario.units)) /
        (scenario.units.velocity_km_s * 1e3);
    bare.advance(impulse);
  }
  EXPECT_EQ(env.trajectory_hash(), bare.trajectory_hash());
  EXPECT_EQ(env.faults().size(), 1u);
}

}  // namespace
