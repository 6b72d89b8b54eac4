// Components alone, no DDS (nodes/*/..._components.hpp), and the in-process runner's check of its
// call order against the topology (policy/env/in_process_runner.hpp).
//  - The sim component holds the last configuration when none comes (DESIGN.md, "Time"): a step
//    flown on nothing is the step flown on the configuration before it again, state for state.
//  - The sim refuses a configuration of its current step that its own state contradicts (the
//    scenario's step length, the mode table, the executive's record replayed on the sim's state),
//    and accepts the executive's own.
//  - A component whose step input is written later in the step than it runs is refused when the
//    runner is built, naming the participant and the topic.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "corvus/msg/fsw.h"
#include "corvus/msg/shield.h"
#include "corvus/msg/sim.h"
#include "nodes/scenario_components.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/step_component.hpp"
#include "policy/env/in_process_runner.hpp"
#include "policy/env/small_body_setup.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace {

using namespace corvus;

/// The shield's command of `mode` for step k (no shield state: off).
msg::Command mode_command(std::int64_t k, int mode) {
  msg::Command command;
  command.header().step(k);
  command.mode(mode);
  command.requested_mode(mode);
  command.shield_state(-1);
  return command;
}

/// The executive's /fsw/config of the sim's current step for a command of `mode`.
msg::FswConfig configuration_for(const sim::EarthImagingSimComponent& sim,
                                 executive::EarthImagingExecutiveComponent& executive, int mode) {
  sim::SimBoundary boundary;
  sim.fill_boundary(boundary, false);
  executive::EarthImagingExecutiveComponent::Inputs in;
  in.put(graph::outbox<msg::Science>(boundary).msg);
  in.put(mode_command(sim.step(), mode));
  executive::EarthImagingExecutiveComponent::Out out;
  graph::NodeLog log = graph::NodeLog::quiet();
  executive.step(sim.step(), in, out, log);
  EXPECT_TRUE(graph::outbox<msg::FswConfig>(out).send);
  return graph::outbox<msg::FswConfig>(out).msg;
}

TEST(EarthImagingSimComponent, AStepWithoutAConfigurationFliesTheLastOneAgain) {
  const sim::EarthImagingScenario scenario = sim::load_earth_imaging_scenario("", {});
  for (const int mode : {0, 2, 3}) {  // image_a, charge, momentum_dump
    sim::EarthImagingSimComponent held(scenario);
    sim::EarthImagingSimComponent resent(scenario);
    executive::EarthImagingExecutiveComponent executive(scenario);
    held.reset(11);
    resent.reset(11);
    executive.reset(11);
    const msg::FswConfig first = configuration_for(held, executive, mode);
    held.fly(&first);
    resent.fly(&first);
    ASSERT_EQ(held.world().trajectory_hash(), resent.world().trajectory_hash());
    // Step 1: one sim hears nothing and holds; the other is sent step 0's configuration again.
    held.fly(nullptr);
    resent.fly(&first);
    EXPECT_EQ(held.step(), 2);
    EXPECT_EQ(held.world().trajectory_hash(), resent.world().trajectory_hash()) << "mode " << mode;
    EXPECT_EQ(held.info().executed_action, first.record().executed_mode());
    EXPECT_EQ(held.world().telemetry().charge_fraction, resent.world().telemetry().charge_fraction);
  }
}


// The executive's /fsw/config of the sim's current small_body step for a command of `mode`, on an
// estimate equal to the truth.
msg::FswConfig small_body_configuration_for(const sim::SmallBodySimComponent& sim,
                                            executive::SmallBodyExecutiveComponent& executive,
                                            int mode) {
  sim::SimBoundary boundary;
  sim.fill_boundary(boundary, false);
  executive::SmallBodyExecutiveComponent::Inputs in;
  in.put(graph::outbox<msg::Science>(boundary).msg);
  in.put(graph::outbox<msg::Measurement>(boundary).msg);
  msg::Estimate estimate;
  estimate.header().step(sim.step());
  const msg::Truth& truth = graph::outbox<msg::Truth>(boundary).msg;
  estimate.state().resize(6);
  estimate.covariance().assign(36, 0.0);
  for (std::size_t i = 0; i < 3; ++i) {
    estimate.state()[i] = truth.position_m()[i];
    estimate.state()[i + 3] = truth.velocity_m_s()[i];
  }
  for (std::size_t i = 0; i < 6; ++i) estimate.covariance()[7 * i] = 1.0;
  in.put(estimate);
  in.put(mode_command(sim.step(), mode));
  executive::SmallBodyExecutiveComponent::Out out;
  graph::NodeLog log = graph::NodeLog::quiet();
  executive.step(sim.step(), in, out, log);
  EXPECT_TRUE(graph::outbox<msg::FswConfig>(out).send);
  return graph::outbox<msg::FswConfig>(out).msg;
}

TEST(EarthImagingSimComponent, RefusesAConfigurationItsOwnStateContradicts) {
  const sim::EarthImagingScenario scenario = sim::load_earth_imaging_scenario("", {});
  sim::EarthImagingSimComponent sim(scenario);
  executive::EarthImagingExecutiveComponent executive(scenario);
  sim.reset(5);
  executive.reset(5);
  for (int k = 0; k < 40; ++k) {  // the executive's own are accepted, step after step
    const msg::FswConfig c = configuration_for(sim, executive, k % 4);
    ASSERT_EQ(sim.check_step(c), std::nullopt) << "step " << k;
    sim.fly(&c);
  }
  const msg::FswConfig good = configuration_for(sim, executive, 0);
  ASSERT_EQ(sim.check_step(good), std::nullopt);
  msg::FswConfig bad = good;
  bad.duration_ns(1'000'000'000'000'000);
  EXPECT_EQ(sim.check_step(bad).value_or(""),
            "duration_ns 1000000000000000 is not the scenario's step (180000000000)");
  bad = good;
  bad.pointing(msg::POINTING_SUN);
  EXPECT_NE(sim.check_step(bad), std::nullopt);
  bad = good;
  bad.record().time_since_capture_s()[0] = 0.0;  // an image A booked that the FSM did not take
  bad.record().image_a(true);
  EXPECT_NE(sim.check_step(bad).value_or("").find("imaging FSM"), std::string::npos);
  bad = good;
  bad.record().executed_mode(2);
  EXPECT_NE(sim.check_step(bad), std::nullopt);
}

TEST(SmallBodySimComponent, RefusesAConfigurationItsOwnStateContradicts) {
  const policy::SmallBodySetup setup = policy::load_small_body_setup("", {});
  sim::SmallBodySimComponent sim(setup);
  executive::SmallBodyExecutiveComponent executive(setup, 10.0);
  sim.reset(7);
  executive.reset(7);
  // Moves (1..8) every other step, some inside the 8000-s rule's interval; map and charge between.
  for (int k = 0; k < 30; ++k) {
    const int mode = k % 2 == 1 ? 1 + k % 8 : (k % 3 == 0 ? 9 : 0);
    const msg::FswConfig c = small_body_configuration_for(sim, executive, mode);
    ASSERT_EQ(sim.check_step(c), std::nullopt) << "step " << k;
    sim.fly(&c);
  }
  const msg::FswConfig good = small_body_configuration_for(sim, executive, 3);
  ASSERT_EQ(sim.check_step(good), std::nullopt);
  msg::FswConfig bad = good;
  bad.duration_ns(1'000'000'000'000'000);
  EXPECT_NE(sim.check_step(bad).value_or("").find("duration_ns 1000000000000000 is not mode 3"),
            std::string::npos);
  bad = good;
  bad.waypoint(good.waypoint() == 0 ? 1 : 0);
  EXPECT_NE(sim.check_step(bad).value_or("").find("8000-s rule"), std::string::npos);
  bad = good;
  bad.record().waypoint_change_time_s(good.record().waypoint_change_time_s() - 9000.0);
  EXPECT_NE(sim.check_step(bad), std::nullopt);
  bad = good;
  bad.transmitter_on(!good.transmitter_on());
  EXPECT_NE(sim.check_step(bad).value_or("").find("Table 4"), std::string::npos);
}

TEST(LowThrustSimComponent, RefusesAConfigurationLongerThanASegment) {
  const sim::LowThrustScenario scenario = sim::load_low_thrust_scenario("", {});
  sim::LowThrustSimComponent sim(scenario);
  executive::LowThrustExecutiveComponent executive(scenario);
  executive::LowThrustExecutiveComponent::Inputs in;
  msg::Command command;
  command.header().step(0);
  command.delta_v_m_s({1.0, 0.0, 0.0});
  in.put(command);
  executive::LowThrustExecutiveComponent::Out out;
  graph::NodeLog log = graph::NodeLog::quiet();
  executive.step(0, in, out, log);
  msg::FswConfig c = graph::outbox<msg::FswConfig>(out).msg;
  EXPECT_EQ(sim.check_step(c), std::nullopt);
  // t_f / N = 348.79 d / 40 (002 Table 1, DESIGN.md).
  EXPECT_EQ(c.duration_ns(), std::llround(348.79 * 86400.0 / 40.0 * 1e9));
  c.duration_ns(c.duration_ns() * 2);
  EXPECT_NE(sim.check_step(c), std::nullopt);
}

// A navigation that reads the shield's command, which the shield writes after navigation runs.
struct NavReadingTheCommand {
  static constexpr std::string_view participant = "nav";
  static constexpr std::string_view scenario = "earth_imaging";
  using Inputs = graph::StepInputs<msg::Command>;
  using Out = graph::Outboxes<msg::Estimate>;
};

struct RowWithNavAfterShield {
  using Sim = sim::EarthImagingSimComponent;
  using Nav = NavReadingTheCommand;
  using Shield = EarthImagingComponents::Shield;
  using Executive = EarthImagingComponents::Executive;
};

TEST(InProcessRunner, RefusesAComponentWhoseInputIsWrittenLaterInTheStep) {
  const sim::EarthImagingScenario scenario = sim::load_earth_imaging_scenario("", {});
  try {
    policy::InProcessRunner<RowWithNavAfterShield> runner(
        [&] { return sim::EarthImagingSimComponent(scenario); },
        [] { return NavReadingTheCommand{}; },
        [] {
          return shield::EarthImagingShieldComponent(shield::Shield::embedded("earth_imaging"),
                                                     true);
        },
        [&] { return executive::EarthImagingExecutiveComponent(scenario); });
    FAIL() << "the runner accepted navigation reading /shield/command";
  } catch (const std::logic_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "earth_imaging: nav reads /shield/command, which no participant before it in the "
              "step writes");
  }
}

TEST(InProcessRunner, TheScenariosRowsAreInTheirTopologysOrder) {
  const sim::EarthImagingScenario scenario = sim::load_earth_imaging_scenario("", {});
  EXPECT_NO_THROW((policy::InProcessRunner<EarthImagingComponents>(
      [&] { return sim::EarthImagingSimComponent(scenario); },
      [] { return nav::EarthImagingNavComponent(); },
      [] {
        return shield::EarthImagingShieldComponent(shield::Shield::embedded("earth_imaging"), true);
      },
      [&] { return executive::EarthImagingExecutiveComponent(scenario); })));
}

}  // namespace
