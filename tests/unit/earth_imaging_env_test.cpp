// The earth_imaging environment: the paper's stated geometry (30 min Boulder access, no eclipse),
// determinism, shield and failure behaviour, observation content, and no allocation per step.
#include <gtest/gtest.h>

#include <thread>

#include "nodes/corvus/allocation_counter.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"

namespace corvus {
namespace {

using policy::EarthImagingEnv;

EarthImagingEnv make_env(const std::vector<std::string>& overrides = {}, bool shield = true) {
  return EarthImagingEnv(sim::load_earth_imaging_scenario("", overrides),
                         shield::Shield::embedded("earth_imaging"), {shield});
}

struct Passes {
  int passes = 0;
  int steps_in_view = 0;
};

Passes passes_of(const sim::EarthImagingSim& sim) {
  Passes p;
  bool previous = false;
  for (int k = 0; k < sim.scenario().episode_steps; ++k) {
    const bool in = sim.step_in_access(k);
    if (in && !previous) ++p.passes;
    p.steps_in_view += in;
    previous = in;
  }
  return p;
}

// 000 Sec. VI.A: "almost exactly 30 minutes of viewing time over Boulder".
TEST(EarthImagingEnv, BoulderPassGivesAboutThirtyMinutesOfAccess) {
  const EarthImagingEnv env = make_env();
  const Passes p = passes_of(env.sim());
  EXPECT_EQ(p.passes, 1);
  const double minutes = p.steps_in_view * env.scenario().decision_step_s / 60.0;
  EXPECT_GE(minutes, 27.0);
  EXPECT_LE(minutes, 33.0);
  EXPECT_EQ(env.sim().access_steps_per_episode(), p.steps_in_view);
}

// The generalisation targets of Sec. VI.C-D are seen during an episode too.
TEST(EarthImagingEnv, IndianOceanAndLunarTargetsArePassedOver) {
  for (const char* site : {"site=indian_ocean", "site=lunar"}) {
    const EarthImagingEnv env = make_env({site});
    const Passes p = passes_of(env.sim());
    EXPECT_EQ(p.passes, 1) << site;
    EXPECT_GE(p.steps_in_view * 3, 21) << site;
    EXPECT_LE(p.steps_in_view * 3, 36) << site;
  }
}

// 000 Sec. VI.A: the Table II orbit "is never in eclipse".
TEST(EarthImagingEnv, TableIIOrbitSeesNoEclipseOverAnEpisode) {
  EarthImagingEnv env = make_env();
  env.reset(3);
  int steps = 0;
  while (!env.done()) {
    EXPECT_EQ(env.sim().telemetry().eclipse_factor, 1.0) << "step " << steps;
    env.step(2);
    ++steps;
  }
  EXPECT_EQ(steps, 90);
}

std::uint64_t hash_of_episode(EarthImagingEnv& env, std::uint64_t seed) {
  const auto pi = policy::make_baseline_policy();
  return policy::run_earth_imaging_episode(env, *pi, seed).trajectory_hash;
}

TEST(EarthImagingEnv, SameSeedSameTrajectoryDifferentSeedDifferent) {
  EarthImagingEnv a = make_env();
  EarthImagingEnv b = make_env();
  const std::uint64_t h1 = hash_of_episode(a, 11);
  const std::uint64_t h2 = hash_of_episode(b, 11);
  const std::uint64_t h3 = hash_of_episode(a, 12);
  EXPECT_EQ(h1, h2);
  EXPECT_NE(h1, h3);
  EXPECT_EQ(hash_of_episode(a, 11), h1);  // reset restores everything
}

TEST(EarthImagingEnv, InstancesSideBySideInThreadsMatchSequentialRuns) {
  std::uint64_t sequential[2];
  {
    EarthImagingEnv env = make_env();
    sequential[0] = hash_of_episode(env, 21);
    sequential[1] = hash_of_episode(env, 22);
  }
  std::uint64_t threaded[2] = {0, 0};
  std::thread t0([&] {
    EarthImagingEnv env = make_env();
    threaded[0] = hash_of_episode(env, 21);
  });
  std::thread t1([&] {
    EarthImagingEnv env = make_env();
    threaded[1] = hash_of_episode(env, 22);
  });
  t0.join();
  t1.join();
  EXPECT_EQ(threaded[0], sequential[0]);
  EXPECT_EQ(threaded[1], sequential[1]);
}

TEST(EarthImagingEnv, NoHeapAllocationPerStepAfterReset) {
  EarthImagingEnv env = make_env();
  env.reset(5);
  const std::array<double, 4> preference = {0.4, 0.3, 0.2, 0.1};
  const std::uint64_t before = heap_allocation_count();
  int steps = 0;
  while (!env.done()) {
    env.step(steps % 4, preference);
    ++steps;
  }
  EXPECT_EQ(heap_allocation_count() - before, 0u) << "over " << steps << " steps";
}

// Table I low power: a start below 20 % charge turns an imaging request into charging.
TEST(EarthImagingEnv, ShieldOverridesImagingWhenChargeIsLow) {
  EarthImagingEnv env = make_env(
      {"randomization.charge_fraction_min=0.15", "randomization.charge_fraction_max=0.15"});
  env.reset(1);
  const std::array<double, 4> preference = {1.0, 0.9, 0.1, 0.2};
  const auto r = env.step(0, preference);
  EXPECT_TRUE(r.info->shield_override);
  EXPECT_EQ(r.info->requested_action, 0);
  EXPECT_EQ(r.info->commanded_action, 2);
  EXPECT_EQ(env.safety_shield().state_name(r.info->shield_state), "low_power");
  // With the shield off the request goes through.
  EarthImagingEnv off = make_env(
      {"randomization.charge_fraction_min=0.15", "randomization.charge_fraction_max=0.15"}, false);
  off.reset(1);
  const auto r_off = off.step(0, preference);
  EXPECT_FALSE(r_off.info->shield_override);
  EXPECT_EQ(r_off.info->commanded_action, 0);
}

// The shield's purpose (000 Sec. IV): a random policy meets wheel-overspeed failures without it
// (slews put the norm of the wheel speeds on one wheel) and none with it, on the same seeds.
TEST(EarthImagingEnv, ShieldPreventsTheFailuresARandomPolicyMeetsWithoutIt) {
  const auto random = policy::make_random_policy();
  EarthImagingEnv shielded = make_env({}, true);
  EarthImagingEnv unshielded = make_env({}, false);
  int failures_on = 0, failures_off = 0, overrides = 0;
  for (std::uint64_t seed = 5000; seed < 5300; ++seed) {
    const auto on = policy::run_earth_imaging_episode(shielded, *random, seed);
    failures_on += on.failed;
    for (int o : on.overrides_by_rule) overrides += o;
    failures_off += policy::run_earth_imaging_episode(unshielded, *random, seed).failed;
  }
  EXPECT_EQ(failures_on, 0);
  EXPECT_GT(failures_off, 0);
  EXPECT_GT(overrides, 0);
}

// With no solar generation the loads drain a nearly empty battery: failure, -1, episode ends.
TEST(EarthImagingEnv, EmptyBatteryIsAFailureWithPenalty) {
  EarthImagingEnv env =
      make_env({"randomization.charge_fraction_min=0.001",
                "randomization.charge_fraction_max=0.001", "spacecraft.solar_panel.area_m2=0"},
               false);
  env.reset(1);
  // 0.05 Wh at >= 5 W nominal lasts at most 36 s: empty within the first step.
  const auto r = env.step(0);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_DOUBLE_EQ(r.reward, -1.0);
  EXPECT_EQ(r.info->failure, policy::FailureCause::battery_empty);
  EXPECT_TRUE(env.done());
  EXPECT_THROW(env.step(0), std::logic_error);
}

// Energy balance over a step: the battery changes by generated minus consumed energy.
TEST(EarthImagingEnv, BatteryChangeEqualsGeneratedMinusConsumedEnergy) {
  EarthImagingEnv env =
      make_env({"randomization.charge_fraction_min=0.5", "randomization.charge_fraction_max=0.5"});
  env.reset(2);
  for (int action : {2, 0, 3, 1}) {
    const double before = env.sim().telemetry().charge_wh;
    env.step(action);
    const auto& tm = env.sim().telemetry();
    EXPECT_NEAR(tm.charge_wh - before, tm.energy_generated_wh - tm.energy_consumed_wh, 1e-9);
    // Loads: at least the nominal 5 W over 180 s (0.25 Wh), plus 5 W when imaging.
    const double loads_wh = (5.0 + (action <= 1 ? 5.0 : 0.0)) * 180.0 / 3600.0;
    EXPECT_GE(tm.energy_consumed_wh, loads_wh);
  }
}

TEST(EarthImagingEnv, ObservationIsTheTwelveScaledValuesOfSectionV) {
  EarthImagingEnv env = make_env();
  env.reset(4);
  env.step(2);
  const auto obs = env.observation();
  const auto& tm = env.sim().telemetry();
  const double r_eq = env.sim().body().equatorial_radius_m;
  // Canonical units (eqs 7-8): |r_can| * r_eq is the slant range.
  const Eigen::Vector3d r_can(obs[0], obs[1], obs[2]);
  EXPECT_NEAR(r_can.norm() * r_eq, tm.target_view.range_m, 1e-6 * tm.target_view.range_m);
  EXPECT_DOUBLE_EQ(obs[6], tm.attitude_error_norm);
  EXPECT_DOUBLE_EQ(obs[7], tm.body_rate_norm_rad_s / 0.01);
  EXPECT_DOUBLE_EQ(obs[8], tm.max_wheel_speed_fraction);
  EXPECT_DOUBLE_EQ(obs[9], tm.charge_fraction);
  // Both images were due at reset (t = T_A = T_B = 360 s); one charging step later each grew by
  // 180 s, scaled by T_B.
  EXPECT_DOUBLE_EQ(obs[10], (360.0 + 180.0) / 360.0);
  EXPECT_DOUBLE_EQ(obs[11], (360.0 + 180.0) / 360.0);
  // Ten more steps without imaging: both counters pass the 720 s cap and read 2.
  for (int k = 0; k < 10; ++k) env.step(2);
  EXPECT_DOUBLE_EQ(env.observation()[10], 2.0);
  EXPECT_DOUBLE_EQ(env.observation()[11], 2.0);
  for (double v : obs) EXPECT_LT(std::abs(v), 5.0);  // order 1
}

}  // namespace
}  // namespace corvus
