// The small_body MDP in process (seed paper 001, Herrmann & Schaub, Sec. II.F-II.J): the reward of
// eq. 18 on hand-built counts and over whole episodes, the observation of eq. 16 and its POMDP
// variant, the executive, the safety spec's solved rules on hand-built states, the EKF in the
// loop, determinism, no allocation per step, and a short PPO run through the trainer.
// Expectations restate the paper's numbers here (|T| = 10, |M| = 500, R_ast = 250 m, μ_ast = 4.892,
// A = B = C = D = 0.25, F = 1), never stored outputs.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "nodes/corvus/allocation_counter.hpp"
#include "nodes/executive/small_body_executive.hpp"
#include "nodes/shield/small_body_shield_inputs.hpp"
#include "policy/env/small_body_env.hpp"
#include "policy/env/training_env.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "policy/observation/small_body_observation.hpp"
#include "policy/ppo/train_config.hpp"
#include "policy/ppo/trainer.hpp"

namespace corvus {
namespace {

using policy::SmallBodyEnv;
using policy::SmallBodyObservationVariant;
using policy::SmallBodyRewardCounts;
using policy::SmallBodyRewardWeights;
using sim::small_body::SmallBodyAction;

constexpr double kRadius = 250.0;                             // Table 6
constexpr double kMu = 4.892;                                 // Table 6
constexpr int kTargets = 10;                                  // |T|, Sec. II.B
constexpr int kPointsPerMap = 500;                            // |M|, Sec. II.B
constexpr double kA = 0.25, kB = 0.25, kC = 0.25, kD = 0.25;  // Sec. IV.C
constexpr double kF = 1.0;

int act(SmallBodyAction a) {
  return static_cast<int>(a);
}

SmallBodyEnv make_env(const std::vector<std::string>& overrides = {}, bool shield = true) {
  return SmallBodyEnv(policy::load_small_body_setup("", overrides),
                      shield::Shield::embedded("small_body"), {shield});
}

// ==================================================================== eq. 18 on hand-built steps

TEST(SmallBodyReward, EachTermOfEq18IsPaidOnlyForItsMode) {
  const SmallBodyRewardWeights w;  // A = B = C = D = 0.25, F = 1
  SmallBodyRewardCounts c;
  c.new_images = 3;
  c.new_map_points = 150;
  c.new_downlinked_images = 2;
  c.new_downlinked_map_points = 300;
  // Image: A / |T| per newly imaged target.
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::image), c, w), kA / kTargets * 3);
  // Map: B / (3 |M|) per newly collected point.
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::map), c, w),
                   kB / (3.0 * kPointsPerMap) * 150);
  // Downlink: C / |T| per newly downlinked image + D / (3 |M|) per newly downlinked point.
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::downlink), c, w),
                   kC / kTargets * 2 + kD / (3.0 * kPointsPerMap) * 300);
  // "otherwise": charge, the eight moves and the navigation update earn nothing.
  for (const SmallBodyAction a :
       {SmallBodyAction::charge, SmallBodyAction::waypoint_a, SmallBodyAction::waypoint_e,
        SmallBodyAction::waypoint_h, SmallBodyAction::navigation_update})
    EXPECT_EQ(policy::small_body_reward(act(a), c, w), 0.0) << act(a);
  // Nothing new, nothing paid.
  EXPECT_EQ(policy::small_body_reward(act(SmallBodyAction::image), SmallBodyRewardCounts{}, w),
            0.0);
  // The whole of a term is its constant: all targets imaged pay A, all 3 x 500 points pay B.
  SmallBodyRewardCounts all;
  all.new_images = kTargets;
  all.new_map_points = 3 * kPointsPerMap;
  all.new_downlinked_images = kTargets;
  all.new_downlinked_map_points = 3 * kPointsPerMap;
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::image), all, w), kA);
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::map), all, w), kB);
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::downlink), all, w), kC + kD);
  // The constants are the config's (here A = 1, C = 0.5, D = 0).
  SmallBodyRewardWeights other;
  other.image = 1.0;
  other.image_downlink = 0.5;
  other.map_downlink = 0.0;
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::image), c, other), 0.3);
  EXPECT_DOUBLE_EQ(policy::small_body_reward(act(SmallBodyAction::downlink), c, other), 0.1);
}

TEST(SmallBodyReward, AFailureIsMinusFWhateverElseHappened) {
  SmallBodyRewardCounts c;
  c.new_images = 5;
  c.new_map_points = 400;
  c.failed = true;
  const SmallBodyRewardWeights w;
  for (int a = 0; a < sim::small_body::small_body_action_count; ++a)
    EXPECT_EQ(policy::small_body_reward(a, c, w), -kF) << a;
  SmallBodyRewardWeights half;
  half.failure = 0.5;
  EXPECT_EQ(policy::small_body_reward(act(SmallBodyAction::map), c, half), -0.5);
}

TEST(SmallBodyReward, CountsAndFailureCausesComeFromTheTelemetry) {
  sim::SmallBodyTelemetry tm;
  tm.new_images = 1;
  tm.new_map_points = {10, 20, 30};
  tm.new_downlinked_images = 2;
  tm.new_downlinked_map_points = {1, 2, 3};
  SmallBodyRewardCounts c = policy::small_body_reward_counts(tm);
  EXPECT_EQ(c.new_images, 1);
  EXPECT_EQ(c.new_map_points, 60);  // Σ_j Σ_k H(m_jk) over the three maps
  EXPECT_EQ(c.new_downlinked_images, 2);
  EXPECT_EQ(c.new_downlinked_map_points, 6);
  EXPECT_FALSE(c.failed);
  EXPECT_EQ(policy::small_body_failure_cause(tm), policy::SmallBodyFailureCause::none);
  // Eq. 19, each flag alone, then the order when several hold.
  tm.delta_v_exhausted = true;
  EXPECT_EQ(policy::small_body_failure_cause(tm), policy::SmallBodyFailureCause::delta_v_exhausted);
  tm.collision = true;
  EXPECT_EQ(policy::small_body_failure_cause(tm), policy::SmallBodyFailureCause::collision);
  tm.buffer_full = true;
  EXPECT_EQ(policy::small_body_failure_cause(tm), policy::SmallBodyFailureCause::buffer_full);
  tm.battery_empty = true;
  EXPECT_EQ(policy::small_body_failure_cause(tm), policy::SmallBodyFailureCause::battery_empty);
  EXPECT_TRUE(policy::small_body_reward_counts(tm).failed);
}

// Over an episode without failure every product is new exactly once (eq. 20), so the return is
// A·imaged/|T| + B·mapped/(3|M|) + C·downlinked/|T| + D·downlinked points/(3|M|) of the end state.
TEST(SmallBodyReward, AnEpisodesReturnIsEq18SummedOverItsProducts) {
  SmallBodyEnv env = make_env();
  auto baseline = policy::make_small_body_baseline_policy();
  const policy::SmallBodyEpisodeMetrics m = policy::run_small_body_episode(env, *baseline, 7);
  ASSERT_FALSE(m.failed);
  const double mapped = std::accumulate(m.map_collected.begin(), m.map_collected.end(), 0);
  const double sent = std::accumulate(m.map_downlinked.begin(), m.map_downlinked.end(), 0);
  const double expected = kA * m.images_collected / kTargets + kB * mapped / (3.0 * kPointsPerMap) +
                          kC * m.images_downlinked / kTargets + kD * sent / (3.0 * kPointsPerMap);
  EXPECT_NEAR(m.episode_return, expected, 1e-12);
  EXPECT_GT(m.images_collected, 0);
  EXPECT_GT(mapped, 0);
  EXPECT_DOUBLE_EQ(m.days, 7.0);  // truncated at the 7-day horizon
  std::printf("[ metric ] baseline episode: return %.4f, dV %.2f m/s, images %d/%d, map %g/%g\n",
              m.episode_return, m.delta_v_m_s, m.images_collected, m.images_downlinked, mapped,
              sent);
}

TEST(SmallBodyReward, AFailureEndsTheEpisodeWithMinusF) {
  // A 1-GB buffer overflows during the first map step at the 6 PM station (32 Gbit per map step).
  SmallBodyEnv env = make_env({"data.buffer_capacity_gb=1"}, false);
  env.reset(3);
  const policy::SmallBodyStepResult r = env.step(act(SmallBodyAction::map));
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.reward, -kF);
  EXPECT_EQ(r.info->failure, policy::SmallBodyFailureCause::buffer_full);
  EXPECT_TRUE(env.done());
  EXPECT_THROW(env.step(0), std::logic_error);
}

// ============================================================================ observation

policy::SmallBodyObservationInputs hand_built_inputs() {
  policy::SmallBodyObservationInputs in;
  in.state << 750.0, -250.0, 125.0, 0.14, -0.07, 0.0;
  in.nearest_target_hill_m = Eigen::Vector3d(0.0, 250.0, 0.0);
  in.waypoint_hill_m = Eigen::Vector3d(-750.0, 0.0, 0.0);
  in.previous_waypoint_hill_m = Eigen::Vector3d(0.0, 0.0, 500.0);
  in.targets_imaged = 4;
  in.targets_downlinked = 3;
  for (int j = 0; j < 3; ++j)
    for (int g = 0; g < 3; ++g) in.map_region_fraction[j][g] = 0.1 * (3 * j + g);
  in.charge_fraction = 0.8;
  in.in_eclipse = true;
  in.buffer_fraction = 0.25;
  in.delta_v_used_m_s = 10.0;
  in.ground_station_indicator = 0.5;
  in.covariance_diagonal << 1e-7, 100.0, 1e7, 1e-5, 0.0, 1e5;
  return in;
}

policy::SmallBodyObservationScales paper_scales() {
  policy::SmallBodyObservationScales s;
  s.radius_m = kRadius;
  s.velocity_m_s = std::sqrt(kMu / kRadius);
  s.target_count = kTargets;
  s.delta_v_budget_m_s = 40.0;  // Table 5
  return s;
}

TEST(SmallBodyObservation, Eq16IsNormalisedByTheBodyRadiusAndTheResourceMaxima) {
  std::array<double, 31> out{};
  policy::build_small_body_observation(hand_built_inputs(), paper_scales(),
                                       SmallBodyObservationVariant::truth, out);
  const double v = std::sqrt(kMu / kRadius);  // 0.1399 m/s
  const std::array<double, 31> expected = {
      3.0,      -1.0,      0.5,                   // r_sc / R_ast
      0.14 / v, -0.07 / v, 0.0,                   // v_sc / sqrt(mu / R_ast)
      0.0,      1.0,       0.0,                   // nearest target
      -3.0,     0.0,       0.0,                   // current waypoint
      0.0,      0.0,       2.0,                   // previous waypoint
      0.4,      0.3,                              // imaged, downlinked / |T|
      0.0,      0.1,       0.2,  0.3,  0.4, 0.5,  // map regions (6 PM, 2 PM)
      0.6,      0.7,       0.8,                   // (10 AM)
      0.8,      1.0,       0.25, 0.25, 0.5};  // charge, eclipse, buffer, dV / 40, ground station
  for (std::size_t i = 0; i < out.size(); ++i)
    EXPECT_NEAR(out[i], expected[i], 1e-12) << policy::small_body_observation_names_full[i];
  // 31 names, one per value.
  EXPECT_EQ(policy::small_body_observation_names(SmallBodyObservationVariant::truth).size(), 31u);
  // The noisy and ekf_estimate variants keep the truth's layout, so a truth-trained policy flies
  // them (Table 7).
  for (const auto variant :
       {SmallBodyObservationVariant::noisy, SmallBodyObservationVariant::ekf_estimate}) {
    std::array<double, 31> same{};
    policy::build_small_body_observation(hand_built_inputs(), paper_scales(), variant, same);
    EXPECT_EQ(same, out);
    EXPECT_TRUE(std::ranges::equal(policy::small_body_observation_names(variant),
                                   policy::small_body_observation_names_full));
  }
  // A wrong output size is refused.
  std::array<double, 28> short_out{};
  EXPECT_THROW(policy::build_small_body_observation(hand_built_inputs(), paper_scales(),
                                                    SmallBodyObservationVariant::truth, short_out),
               std::invalid_argument);
}

TEST(SmallBodyObservation, ThePomdpHasNoMapStatesAndClampsTheLogCovariance) {
  const auto names = policy::small_body_observation_names(SmallBodyObservationVariant::ekf);
  ASSERT_EQ(names.size(), 28u);  // 31 − 9 map states + 6 log-variances
  EXPECT_EQ(policy::small_body_observation_size(SmallBodyObservationVariant::ekf), 28u);
  for (const std::string_view n : names) EXPECT_EQ(n.find("map_"), std::string_view::npos) << n;
  std::array<double, 28> out{};
  policy::build_small_body_observation(hand_built_inputs(), paper_scales(),
                                       SmallBodyObservationVariant::ekf, out);
  std::array<double, 31> full{};
  policy::build_small_body_observation(hand_built_inputs(), paper_scales(),
                                       SmallBodyObservationVariant::truth, full);
  // The first 17 values and the 5 resource values are the full layout's, the maps left out.
  for (int i = 0; i < 17; ++i) EXPECT_EQ(out[i], full[i]) << names[i];
  for (int i = 0; i < 5; ++i) EXPECT_EQ(out[17 + i], full[26 + i]) << names[17 + i];
  // log10(diag P) / 5, clamped to [-1, 1] (Sec. II.G): 1e-7 -> -1.4 -> -1; 100 -> 0.4;
  // 1e7 -> 1.4 -> 1; 1e-5 -> -1; 0 -> -1; 1e5 -> 1.
  const std::array<double, 6> expected = {-1.0, 0.4, 1.0, -1.0, -1.0, 1.0};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(out[22 + k], expected[k], 1e-12) << names[22 + k];
  EXPECT_EQ(names[22], "log_var_r_x");
  EXPECT_EQ(names[27], "log_var_v_z");
  EXPECT_NEAR(policy::small_body_log_variance_observation(10.0), 0.2, 1e-15);
  EXPECT_TRUE(std::isnan(policy::small_body_log_variance_observation(std::nan(""))));
}

TEST(SmallBodyObservation, TheEnvironmentFillsEachVariantFromItsSource) {
  const double v = std::sqrt(kMu / kRadius);
  {  // truth: r, v of the simulator's truth.
    SmallBodyEnv env = make_env();
    const auto obs = env.reset(11);
    ASSERT_EQ(obs.size(), 31u);
    const sim::SmallBodyTelemetry& tm = env.sim().telemetry();
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(obs[k], tm.hill_state[k] / kRadius);
      EXPECT_DOUBLE_EQ(obs[3 + k], tm.hill_state[3 + k] / v);
      EXPECT_DOUBLE_EQ(obs[9 + k], tm.waypoint_hill_m[k] / kRadius);
    }
    EXPECT_EQ(obs[26], tm.charge_fraction);
  }
  {  // noisy: the Table 2 measurement, which differs from the truth.
    SmallBodyEnv env = make_env({"mdp.observation=noisy"});
    env.reset(11);
    const auto obs = env.step(act(SmallBodyAction::charge)).observation;
    const sim::SmallBodyTelemetry& tm = env.sim().telemetry();
    EXPECT_DOUBLE_EQ(obs[0], tm.measurement[0] / kRadius);
    EXPECT_NE(tm.measurement[0], tm.hill_state[0]);
  }
  {  // ekf: the EKF's estimate and its covariance.
    SmallBodyEnv env = make_env({"mdp.observation=ekf", "mdp.navigation_action=true"});
    env.reset(11);
    const auto obs = env.step(act(SmallBodyAction::charge)).observation;
    ASSERT_EQ(obs.size(), 28u);
    EXPECT_EQ(env.action_count(), 13);
    EXPECT_DOUBLE_EQ(obs[0], env.ekf().state()[0] / kRadius);
    for (int k = 0; k < 6; ++k)
      EXPECT_DOUBLE_EQ(obs[22 + k],
                       std::clamp(std::log10(env.ekf().covariance()(k, k)) / 5.0, -1.0, 1.0));
  }
}

TEST(SmallBodyObservation, HoldingAWaypointOnNoisyMeasurementsCostsAboutTheHoverDeltaV) {
  // Holding a waypoint at r = 3 R_ast costs |u| ≈ μ/r² (eq. 7 settles with K1 Δr = f(x_ref)):
  // 4.892 / 750² m/s² over a 2000-s step, 0.0174 m/s. On the truth that is all; on the Table 2
  // measurement with the dead band, the flight software's state jumps by the ~9-m error at each
  // boundary and the dead zone lets the controller chase only the part beyond 5 m (the paper:
  // 9.5 m/s with simpleNav against 9.4 on the truth, Table 7).
  const double hover_per_step = kMu / (3.0 * kRadius * 3.0 * kRadius) * 2000.0;
  for (const bool noisy : {false, true}) {
    SmallBodyEnv env = make_env(
        noisy ? std::vector<std::string>{"mdp.observation=noisy"} : std::vector<std::string>{},
        false);
    env.reset(1000);
    constexpr int kSteps = 40;
    for (int k = 0; k < kSteps; ++k)
      ASSERT_FALSE(env.step(act(SmallBodyAction::charge)).terminated);
    const double per_step = env.sim().telemetry().delta_v_used_m_s / kSteps;
    std::printf("[ metric ] hold on %s: %.5f m/s per step (hover %.5f)\n",
                noisy ? "noisy" : "truth", per_step, hover_per_step);
    if (noisy) {
      // Measured 1.28x; a threshold dead band (the whole error switched on at 5 m) gave 3.9x.
      EXPECT_LT(per_step, 1.5 * hover_per_step);
      EXPECT_GT(per_step, hover_per_step);  // the noise does cost something
    } else {
      EXPECT_NEAR(per_step, hover_per_step, 1e-3 * hover_per_step);
    }
  }
}

// ============================================================================== executive

TEST(SmallBodyExecutive, ModesBecomeConfigurationsWithTheWaypointRuleAndTheFlightState) {
  const sim::SmallBodyScenario s = sim::load_small_body_scenario("", {});
  const sim::small_body::WaypointIndex start{2, 0};
  sim::small_body::HillState estimate = sim::small_body::HillState::Zero();
  estimate[0] = 123.0;
  executive::SmallBodyExecutive ex(s, executive::SmallBodyFlightState::truth, false);
  ex.reset(start, 0.0);
  EXPECT_EQ(ex.action_count(), 12);
  EXPECT_THROW(ex.step(12, 0.0, estimate), std::out_of_range);  // no navigation action
  // A move before 8000 s is refused: the waypoint is held (Sec. II.H).
  auto refused = ex.step(act(SmallBodyAction::waypoint_c), 7999.0, estimate);
  EXPECT_TRUE(refused.waypoint_move);
  EXPECT_FALSE(refused.waypoint_changed);
  EXPECT_EQ(refused.config.waypoint, start);
  EXPECT_FALSE(refused.config.control_on_estimate);
  // At 8000 s it is applied: c) θ + 60°.
  auto moved = ex.step(act(SmallBodyAction::waypoint_c), 8000.0, estimate);
  EXPECT_TRUE(moved.waypoint_changed);
  EXPECT_EQ(moved.config.waypoint, (sim::small_body::WaypointIndex{2, 1}));
  EXPECT_EQ(ex.time_since_waypoint_change_s(9000.0), 1000.0);
  // Durations of Sec. II.H, and the last step cut at the 7-day horizon.
  EXPECT_EQ(ex.step(act(SmallBodyAction::map), 10000.0, estimate).config.duration_s, 4000.0);
  EXPECT_EQ(ex.step(act(SmallBodyAction::image), 10000.0, estimate).config.duration_s, 2000.0);
  EXPECT_EQ(ex.step(act(SmallBodyAction::map), 604000.0, estimate).config.duration_s, 800.0);
  // Safe mode: charge, sun pointing, nothing on, the waypoint held.
  const sim::SmallBodyConfiguration safe = ex.safe_configuration(20000.0, estimate);
  EXPECT_EQ(safe.mode, act(SmallBodyAction::charge));
  EXPECT_EQ(safe.pointing, sim::small_body::PointingReference::sun);
  EXPECT_EQ(safe.instrument, sim::SmallBodyInstrument::off);
  EXPECT_FALSE(safe.transmitter_on);
  EXPECT_EQ(safe.waypoint, ex.waypoints().current());
  // The measurement: the controller acts on it with the dead band; the estimate: without.
  executive::SmallBodyExecutive noisy(s, executive::SmallBodyFlightState::measurement, false);
  noisy.reset(start);
  const auto n = noisy.step(0, 0.0, estimate).config;
  EXPECT_TRUE(n.control_on_estimate && n.control_dead_band);
  EXPECT_EQ(n.navigation_estimate[0], 123.0);
  executive::SmallBodyExecutive ekf(s, executive::SmallBodyFlightState::estimate, true);
  ekf.reset(start);
  EXPECT_EQ(ekf.action_count(), 13);
  const auto e = ekf.step(act(SmallBodyAction::navigation_update), 0.0, estimate).config;
  EXPECT_TRUE(e.control_on_estimate);
  EXPECT_FALSE(e.control_dead_band);
  EXPECT_TRUE(e.navigation_update);
  EXPECT_EQ(e.duration_s, 1000.0);
}

// ================================================================================ the shield

struct Rules {
  shield::Shield shield = shield::Shield::embedded("small_body");
  shield::SmallBodyShieldInputs inputs{shield};

  int state(const shield::SmallBodyShieldState& s) const { return shield.classify(inputs.make(s)); }
  std::string state_name(const shield::SmallBodyShieldState& s) const {
    return shield.state_name(state(s));
  }
  /// The allowed actions by name.
  std::vector<std::string> allowed(const shield::SmallBodyShieldState& s) const {
    std::vector<std::string> names;
    const std::uint32_t mask = shield.allowed_mask(state(s));
    for (int a = 0; a < shield.action_count(); ++a)
      if (mask & (1u << a)) names.push_back(shield.action_name(a));
    return names;
  }
};

shield::SmallBodyShieldState nominal() {
  shield::SmallBodyShieldState s;
  s.charge_fraction = 0.8;
  s.buffer_fraction = 0.3;
  s.delta_v_fraction = 0.2;
  s.range_radii = 3.0;
  s.waypoint_polar_deg = 75.0;
  s.waypoint_change_allowed = true;
  return s;
}

std::vector<std::string> all_but(std::vector<std::string> removed) {
  std::vector<std::string> names;
  for (const std::string& n : policy::small_body_action_names(true))
    if (std::find(removed.begin(), removed.end(), n) == removed.end()) names.push_back(n);
  return names;
}

TEST(SmallBodyShield, TheSpecLoadsSolvesAndMatchesTheActionSpace) {
  const Rules r;
  EXPECT_EQ(r.shield.action_count(), 13);
  const std::vector<std::string> names = policy::small_body_action_names(true);
  for (int a = 0; a < 13; ++a) EXPECT_EQ(r.shield.action_name(a), names[a]);
  EXPECT_EQ(r.shield.game().horizon_steps(), 302);  // 604,800 s / 2000 s
  // Every non-failure state keeps a recovery: its minimal failure probability is 0.
  for (int s = 0; s < r.shield.state_count(); ++s) {
    if (s == r.shield.failure_state()) continue;
    EXPECT_EQ(r.shield.game().failure_probability(s), 0.0) << r.shield.state_name(s);
  }
}

TEST(SmallBodyShield, HandBuiltStatesGetTheRulesOfTheSpec) {
  const Rules r;
  // Nominal: everything.
  EXPECT_EQ(r.state_name(nominal()), "safe");
  EXPECT_EQ(r.allowed(nominal()), all_but({}));
  // Low charge -> charge (and downlink, which turns the same panel within 9 deg of the sun).
  shield::SmallBodyShieldState low = nominal();
  low.charge_fraction = 0.3;
  EXPECT_EQ(r.state_name(low), "low_power");
  EXPECT_EQ(r.allowed(low), (std::vector<std::string>{"charge", "downlink"}));
  // Buffer near full -> downlink or stop collecting.
  shield::SmallBodyShieldState full = nominal();
  full.buffer_fraction = 0.92;
  EXPECT_EQ(r.state_name(full), "buffer_high");
  EXPECT_EQ(r.allowed(full), (std::vector<std::string>{"charge", "downlink", "navigation_update"}));
  // dV near budget -> no more moves.
  shield::SmallBodyShieldState spent = nominal();
  spent.delta_v_fraction = 0.9;
  EXPECT_EQ(r.state_name(spent), "delta_v_high");
  EXPECT_EQ(r.allowed(spent),
            (std::vector<std::string>{"charge", "map", "downlink", "image", "navigation_update"}));
  // Collision risk -> no move across the body: at psi 15 deg the psi - 30 deg moves wrap to
  // 165 deg through the body; at 165 deg the psi + 30 deg moves do.
  shield::SmallBodyShieldState north = nominal();
  north.waypoint_polar_deg = 15.0;
  EXPECT_EQ(r.state_name(north), "north_pole_row");
  EXPECT_EQ(r.allowed(north),
            all_but({"polar_minus_azimuth_plus", "polar_minus", "polar_minus_azimuth_minus"}));
  shield::SmallBodyShieldState south = nominal();
  south.waypoint_polar_deg = 165.0;
  EXPECT_EQ(r.state_name(south), "south_pole_row");
  EXPECT_EQ(r.allowed(south),
            all_but({"polar_plus", "polar_plus_azimuth_plus", "polar_plus_azimuth_minus"}));
  // ... unless the 8000-s rule holds the waypoint anyway (a move then flies as a hold).
  north.waypoint_change_allowed = false;
  EXPECT_EQ(r.state_name(north), "safe");
  // The filter's position uncertainty at the bound (sqrt(tr P_rr) >= 25 m) -> the navigation
  // update only, on a pole row too; below it, nothing changes.
  shield::SmallBodyShieldState uncertain = nominal();
  uncertain.position_sigma_m = 25.0;
  EXPECT_EQ(r.state_name(uncertain), "position_uncertain");
  EXPECT_EQ(r.allowed(uncertain), (std::vector<std::string>{"navigation_update"}));
  uncertain.waypoint_polar_deg = 15.0;
  EXPECT_EQ(r.state_name(uncertain), "position_uncertain");
  uncertain.position_sigma_m = 24.9;
  EXPECT_EQ(r.state_name(uncertain), "north_pole_row");
  // The resources first: a low charge with an uncertain position charges.
  shield::SmallBodyShieldState low_and_uncertain = low;
  low_and_uncertain.position_sigma_m = 60.0;
  EXPECT_EQ(r.state_name(low_and_uncertain), "low_power");
  // sqrt(P_xx + P_yy + P_zz) from the covariance diagonal.
  Eigen::Matrix<double, 6, 1> diagonal;
  diagonal << 9.0, 16.0, 144.0, 1.0, 1.0, 1.0;
  EXPECT_DOUBLE_EQ(shield::small_body_position_sigma_m(diagonal), 13.0);
  // Priority: low charge wins over a full buffer and a spent budget.
  shield::SmallBodyShieldState both = low;
  both.buffer_fraction = 0.95;
  both.delta_v_fraction = 0.95;
  EXPECT_EQ(r.state_name(both), "low_power");
  // Eq. 19: each failure condition, and a NaN reading, classify as failure.
  for (int k = 0; k < 5; ++k) {
    shield::SmallBodyShieldState f = nominal();
    if (k == 0) f.charge_fraction = 0.0;
    if (k == 1) f.buffer_fraction = 1.0;
    if (k == 2) f.delta_v_fraction = 1.0;
    if (k == 3) f.range_radii = 1.0;
    if (k == 4) f.charge_fraction = std::nan("");
    EXPECT_EQ(r.state_name(f), "failure") << k;
  }
  // Post-posed: a map request at low charge becomes the allowed action the agent ranks highest.
  std::array<double, 13> preference{};
  preference[act(SmallBodyAction::map)] = 0.9;
  preference[act(SmallBodyAction::downlink)] = 0.2;
  preference[act(SmallBodyAction::charge)] = 0.1;
  const shield::Shield::Decision d =
      r.shield.filter(act(SmallBodyAction::map), preference, r.inputs.make(low));
  EXPECT_TRUE(d.overridden);
  EXPECT_EQ(d.action, act(SmallBodyAction::downlink));
}

// A wrapped polar move crosses the body (closest approach 750 cos 75° = 194 m < 250 m): without
// the shield it ends the episode in a collision, with it the move is replaced.
TEST(SmallBodyShield, AWrappedPolarMoveCollidesWithoutTheShieldAndIsReplacedWithIt) {
  // A seed that starts on the psi = 165 deg row.
  std::uint64_t seed = 0;
  const sim::SmallBodyScenario s = sim::load_small_body_scenario("", {});
  while (sim::draw_small_body_initial_state(s, seed).waypoint.polar_index != 5) ++seed;
  for (const bool shield_on : {false, true}) {
    SmallBodyEnv env = make_env({}, shield_on);
    env.reset(seed);
    for (int k = 0; k < 4; ++k) env.step(act(SmallBodyAction::charge));          // 8000 s
    policy::SmallBodyStepResult r = env.step(act(SmallBodyAction::waypoint_a));  // psi + 30 deg
    if (shield_on) {
      EXPECT_TRUE(r.info->shield_override);
      EXPECT_EQ(env.safety_shield().state_name(r.info->shield_state), "south_pole_row");
      EXPECT_NE(r.info->commanded_action, act(SmallBodyAction::waypoint_a));
    } else {
      EXPECT_TRUE(r.info->waypoint_changed);
    }
    for (int k = 0; k < 6 && !env.done(); ++k) r = env.step(act(SmallBodyAction::charge));
    if (shield_on) {
      EXPECT_FALSE(env.done());
      EXPECT_GT(env.sim().telemetry().min_range_m, 700.0);
    } else {
      ASSERT_TRUE(r.terminated);
      EXPECT_EQ(r.info->failure, policy::SmallBodyFailureCause::collision);
      EXPECT_EQ(r.reward, -kF);
    }
  }
}

TEST(SmallBodyShield, TheShieldKeepsARandomPolicyAliveThatFailsWithoutIt) {
  auto random = policy::make_small_body_random_policy();
  int failures_off = 0, failures_on = 0;
  for (const bool shield_on : {false, true}) {
    SmallBodyEnv env = make_env({}, shield_on);
    const policy::SmallBodyEvalResult r = policy::evaluate_small_body(env, *random, 4, 100);
    for (const auto& e : r.episodes) (shield_on ? failures_on : failures_off) += e.failed;
  }
  EXPECT_EQ(failures_on, 0);
  EXPECT_GT(failures_off, 0);
}

// The open-loop hover on an estimate is unstable (gravity gradient, e-folding √(r³/2μ) ≈ 6600 s
// at 750 m): a flight that never asks for the navigation update drifts, and most such flights fail
// (into the body, or the control chasing a diverged estimate). The position_uncertain rule forces
// the update when √tr P_rr reaches 25 m: no flight fails, and the filter stays consistent (mean
// NEES after the forced updates against χ²(6)'s mean of 6).
TEST(SmallBodyShield, AFlightThatNeverNavigatesFailsWithoutTheUncertaintyRuleAndNotWithIt) {
  const std::optional<std::string_view> embedded_text =
      embedded::safety_spec_text("small_body.yaml");
  ASSERT_TRUE(embedded_text.has_value());
  std::string text(*embedded_text);
  const std::string marker = "threshold: 25.0}";
  ASSERT_NE(text.find(marker), std::string::npos);
  text.replace(text.find(marker), marker.size(), "threshold: 1.0e9}");
  const shield::Shield without_rule =
      shield::Shield::from_spec_text(text, "small_body.yaml without position_uncertain");
  constexpr int kRuns = 8;
  int failures[2] = {0, 0}, collisions[2] = {0, 0};
  double nees_sum = 0.0;
  int forced = 0;
  for (const bool rule : {false, true}) {
    SmallBodyEnv env(
        policy::load_small_body_setup("", {"mdp.observation=ekf", "mdp.navigation_action=true"}),
        rule ? shield::Shield::embedded("small_body") : without_rule, {true});
    for (int run = 0; run < kRuns; ++run) {
      env.reset(3000 + static_cast<std::uint64_t>(run));
      for (int k = 0; !env.done(); ++k) {
        const int action = k % 12 == 0 ? 1 + (k / 12) % 8 : act(SmallBodyAction::charge);
        env.step(action);
        if (!rule || !env.info().navigation_update) continue;
        EXPECT_TRUE(env.info().shield_override);
        EXPECT_EQ(env.safety_shield().state_name(env.info().shield_state), "position_uncertain");
        const sim::small_body::HillState e = env.ekf().state() - env.sim().telemetry().hill_state;
        nees_sum += e.dot(env.ekf().covariance().ldlt().solve(e));
        ++forced;
      }
      failures[rule] += env.info().failure != policy::SmallBodyFailureCause::none;
      collisions[rule] += env.info().failure == policy::SmallBodyFailureCause::collision;
    }
  }
  EXPECT_GE(failures[0], kRuns / 2);  // measured: 18 of 20 runs of this script fail
  EXPECT_GT(collisions[0], 0);
  EXPECT_EQ(failures[1], 0);
  ASSERT_GT(forced, 10 * kRuns);
  // 97.5 % point of χ²(6·N)/N for N ≈ 300 forced updates is about 6.5; the samples within a run
  // are correlated, so the bound asserted is the mean's 3σ for 8 independent runs: 6 + 3·√(12/8).
  EXPECT_LT(nees_sum / forced, 9.7);
  EXPECT_GT(nees_sum / forced, 2.0);
  std::printf(
      "never navigating: %d of %d fail without the rule (%d collisions), %d with it; %d "
      "forced updates, mean NEES %.2f\n",
      failures[0], kRuns, collisions[0], failures[1], forced, nees_sum / forced);
}

// ============================================================================ the EKF in the loop

TEST(SmallBodyEnvEkf, UpdatesEveryStepKeepTheEstimateOnTheTruth) {
  SmallBodyEnv env = make_env({"mdp.observation=ekf_estimate"});
  auto baseline = policy::make_small_body_baseline_policy();
  const policy::SmallBodyEpisodeMetrics m = policy::run_small_body_episode(env, *baseline, 4);
  EXPECT_FALSE(m.failed);
  EXPECT_EQ(m.navigation_updates, m.steps);  // Sec. IV.C: measurements at every boundary
  // Table 2's sigma is 5 m per axis; the filtered error stays of that order.
  EXPECT_LT(m.mean_position_error_m, 6.0);
  EXPECT_LT(m.max_position_error_m, 30.0);
  EXPECT_GT(m.mean_position_error_m, 0.0);
}

TEST(SmallBodyEnvEkf, WithTheNavigationActionOnlyANavigationStepShrinksTheCovariance) {
  SmallBodyEnv env = make_env({"mdp.observation=ekf", "mdp.navigation_action=true"});
  env.reset(2);
  const double p0 = env.ekf().covariance()(0, 0);
  env.step(act(SmallBodyAction::charge));
  const double p1 = env.ekf().covariance()(0, 0);
  EXPECT_FALSE(env.info().navigation_update);
  EXPECT_GT(p1, p0);  // propagated only (eq. 9 + Q)
  env.step(act(SmallBodyAction::charge));
  const double p2 = env.ekf().covariance()(0, 0);
  EXPECT_GT(p2, p1);
  const policy::SmallBodyStepResult r = env.step(act(SmallBodyAction::navigation_update));
  EXPECT_TRUE(r.info->navigation_update);
  EXPECT_EQ(r.info->duration_s, 1000.0);
  const double p3 = env.ekf().covariance()(0, 0);
  EXPECT_LT(p3, 25.0);  // below R = (5 m)^2 after the update
  EXPECT_LT(p3, p2);
}

TEST(SmallBodyEnvEkf, TheFilterIsConsistentOverAMonteCarloWithMovesAndSparseUpdates) {
  // Bar-Shalom's NEES test (Estimation with Applications to Tracking and Navigation, Sec. 5.4.2):
  // over M runs the mean ε̄ of ε = eᵀ P⁻¹ e at a time satisfies M ε̄ ~ χ²(6M) when the filter is
  // consistent. Here the Table 2 error includes its Gauss–Markov walk, updates come only every
  // fifth step (the Table 8 setting), and every tenth step is a waypoint move (60° at 750 m),
  // where the flight software's arc leaves its coasting arc (the shield may turn a move that
  // would wrap over a pole into another one). The script is the same in every run, so the j-th
  // update is at the same time in all of them.
  constexpr int kRuns = 20;
  // The truth has no process noise, so the SNC Q of eq. 10 can only make the filter conservative
  // (ε̄ below 6); what must not happen is overconfidence. Upper 97.5 % point of χ²(120) / 20
  // (chi-square table, 120 dof: 147.35).
  constexpr double kHigh = 147.35 / kRuns;
  SmallBodyEnv env = make_env({"mdp.observation=ekf", "mdp.navigation_action=true"});
  std::vector<double> posterior_sum, prior_sum, update_time_s;
  for (int run = 0; run < kRuns; ++run) {
    env.reset(3000 + static_cast<std::uint64_t>(run));
    int updates = 0;
    for (int k = 0; !env.done(); ++k) {
      const int action = k % 5 == 4    ? act(SmallBodyAction::navigation_update)
                         : k % 10 == 0 ? 1 + (k / 10) % 8  // the eight moves in turn
                                       : act(SmallBodyAction::charge);
      nav::SmallBodyEkf before = env.ekf();
      env.step(action);
      if (!env.info().navigation_update) continue;
      const sim::small_body::HillState truth = env.sim().telemetry().hill_state;
      // The prior: the same filter propagated with the flight software's x̂⁻ and Φ, not updated.
      before.adopt_propagation(env.sim().time_s(), env.sim().telemetry().flight_state,
                               env.sim().telemetry().flight_transition);
      const sim::small_body::HillState e_prior = before.state() - truth;
      const sim::small_body::HillState e = env.ekf().state() - truth;
      if (run == 0) {
        posterior_sum.push_back(0.0);
        prior_sum.push_back(0.0);
        update_time_s.push_back(env.sim().time_s());
      }
      ASSERT_LT(updates, static_cast<int>(posterior_sum.size()));
      ASSERT_EQ(env.sim().time_s(), update_time_s[updates]);
      posterior_sum[updates] += e.dot(env.ekf().covariance().ldlt().solve(e));
      prior_sum[updates] += e_prior.dot(before.covariance().ldlt().solve(e_prior));
      ++updates;
    }
    ASSERT_EQ(updates, static_cast<int>(posterior_sum.size()));
  }
  const int n = static_cast<int>(posterior_sum.size());
  ASSERT_GT(n, 40);  // 7 days of 9000-s cycles (4 × 2000 s + the 1000-s update): 67 updates
  int posterior_not_above = 0, prior_not_above = 0;
  double posterior_mean = 0.0, prior_mean = 0.0;
  for (int j = 0; j < n; ++j) {
    const double post = posterior_sum[j] / kRuns, prior = prior_sum[j] / kRuns;
    posterior_not_above += post <= kHigh;
    prior_not_above += prior <= kHigh;
    posterior_mean += post / n;
    prior_mean += prior / n;
  }
  // A consistent filter stays below the 97.5 % point at 97.5 % of the times (≥ 95 % asserted),
  // before and after the update, and on the mean over all of them; a filter more than 3 times
  // too cautious (ε̄ < 2) would be of no use to the policy that navigates by P.
  EXPECT_GE(posterior_not_above, 0.95 * n) << "mean " << posterior_mean;
  EXPECT_GE(prior_not_above, 0.95 * n) << "mean " << prior_mean;
  EXPECT_LT(posterior_mean, kHigh);
  EXPECT_LT(prior_mean, kHigh);
  EXPECT_GT(posterior_mean, 2.0);
  std::printf(
      "NEES over %d runs at %d updates: after the update %.2f (%d of them <= %.2f), "
      "before it %.2f (%d)\n",
      kRuns, n, posterior_mean, posterior_not_above, kHigh, prior_mean, prior_not_above);
}

// ============================================================== determinism and allocations

struct Flight {
  std::vector<double> rewards;
  std::uint64_t hash = 0;
};

Flight fly(const std::vector<std::string>& overrides, std::uint64_t seed) {
  SmallBodyEnv env = make_env(overrides);
  auto baseline = policy::make_small_body_baseline_policy();
  baseline->begin_episode(seed);
  env.reset(seed);
  std::array<double, 13> preference{};
  const std::span<double> p(preference.data(), static_cast<std::size_t>(env.action_count()));
  Flight run;
  while (!env.done()) run.rewards.push_back(env.step(baseline->act(env, p), p).reward);
  run.hash = env.trajectory_hash();
  return run;
}

TEST(SmallBodyEnvDeterminism, SameSeedSameRewardsAndHashDifferentSeedDifferent) {
  for (const std::vector<std::string>& o :
       {std::vector<std::string>{}, std::vector<std::string>{"mdp.observation=noisy"},
        std::vector<std::string>{"mdp.observation=ekf", "mdp.navigation_action=true"}}) {
    const Flight a = fly(o, 21), b = fly(o, 21), c = fly(o, 22);
    EXPECT_EQ(a.rewards, b.rewards);
    EXPECT_EQ(a.hash, b.hash);
    EXPECT_NE(a.hash, c.hash);
  }
}

TEST(SmallBodyEnvDeterminism, NoHeapAllocationPerStepAfterReset) {
  for (const std::vector<std::string>& o :
       {std::vector<std::string>{}, std::vector<std::string>{"mdp.observation=noisy"},
        std::vector<std::string>{"mdp.observation=ekf", "mdp.navigation_action=true"}}) {
    SmallBodyEnv env = make_env(o);
    env.reset(5);
    std::array<double, 13> preference{};
    for (int a = 0; a < 13; ++a) preference[a] = 0.05 * a;
    const std::span<const double> p(preference.data(),
                                    static_cast<std::size_t>(env.action_count()));
    const std::uint64_t before = heap_allocation_count();
    int steps = 0;
    while (!env.done() && steps < 150) {
      env.step(steps % env.action_count(), p);
      ++steps;
    }
    EXPECT_EQ(heap_allocation_count() - before, 0u) << "over " << steps << " steps";
  }
}

// =================================================================== setup, registry, training

TEST(SmallBodySetup, OverridesReachTheScenarioAndTheMdpSectionAndBadOnesAreRefused) {
  const policy::SmallBodySetup s = policy::load_small_body_setup(
      "", {"mdp.observation=ekf", "mdp.reward.image=0.5", "spacecraft.delta_v_budget_m_s=30"});
  EXPECT_EQ(s.mdp.observation, SmallBodyObservationVariant::ekf);
  EXPECT_EQ(s.mdp.reward.image, 0.5);
  EXPECT_EQ(s.scenario.control.delta_v_budget_m_s, 30.0);
  EXPECT_EQ(s.scenario.observation, sim::SmallBodyObservation::noisy);  // the EKF reads it
  const auto message = [](const std::vector<std::string>& o) {
    try {
      policy::load_small_body_setup("", o);
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({"unknown.key=1"}),
            "--set unknown.key=1: unknown key 'unknown' in small_body.yaml");
  EXPECT_NE(message({"mdp.reward.bonus=1"}).find("unknown key 'mdp.reward.bonus'"),
            std::string::npos);
  EXPECT_NE(message({"mdp.observation=psychic"}).find("mdp.observation: 'psychic' is not one of"),
            std::string::npos);
  EXPECT_NE(message({"observation=noisy"}).find("set mdp.observation=noisy"), std::string::npos);
  EXPECT_NE(message({"mdp.reward.failure=-1"}).find("mdp.reward.failure"), std::string::npos);
}

std::string tiny_config(const std::string& overrides) {
  return "scenario: small_body\n"
         "scenario_overrides: " +
         overrides +
         "\n"
         "total_steps: 128\n"
         "num_envs: 2\n"
         "rollout_steps: 32\n"
         "epochs: 2\n"
         "num_minibatches: 2\n"
         "learning_rate: 0.0003\n"
         "reward_scaling: true\n"
         "network: {hidden: [16], activation: tanh}\n";
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SmallBodyTraining, ATinyRunTrainsAndIsTheSameWhateverTheThreadCount) {
  const std::vector<std::string> scenarios = policy::training_scenarios();
  ASSERT_NE(std::find(scenarios.begin(), scenarios.end(), "small_body"), scenarios.end());
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("small_body_env_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const std::string& overrides :
       {std::string("[]"),
        std::string("[\"mdp.observation=ekf\", \"mdp.navigation_action=true\"]")}) {
    const policy::TrainConfig config =
        policy::parse_train_config_text(tiny_config(overrides), "tiny.yaml", scenarios);
    const policy::TrainingEnvFactory factory = [&config](int) {
      return policy::make_training_env(config.scenario, config.scenario_overrides, config.shield);
    };
    std::vector<std::string> files;
    for (const int threads : {1, 2}) {
      policy::TrainerOptions o;
      o.seed = 3;
      o.threads = threads;
      o.progress = nullptr;
      o.code_version = "test";
      o.out_path = (dir / ("t" + std::to_string(threads) + ".policy")).string();
      const policy::TrainResult r = policy::train_ppo(config, factory, o);
      EXPECT_EQ(r.steps, 128);
      files.push_back(read_bytes(o.out_path));
    }
    ASSERT_FALSE(files[0].empty());
    EXPECT_EQ(files[0], files[1]) << overrides;
    // The file records the environment's observation and action spaces and flies in eval.
    const policy::PolicyFile p = policy::load_policy_file((dir / "t1.policy").string());
    SmallBodyEnv env = make_env(config.scenario_overrides);
    EXPECT_EQ(p.observation_names.size(), env.observation_size());
    EXPECT_EQ(static_cast<int>(p.action_names.size()), env.action_count());
    auto network = policy::make_small_body_network_policy((dir / "t1.policy").string(), env);
    const policy::SmallBodyEpisodeMetrics m = policy::run_small_body_episode(env, *network, 9);
    EXPECT_GT(m.steps, 0);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace corvus
