// The imaging FSM (000 Fig. 3, eqs 2-4), the mode executive's configuration table and the reward
// of eqs 5-6, against hand-worked cases.
#include <algorithm>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "nodes/executive/earth_imaging_executive.hpp"
#include "nodes/executive/imaging_fsm.hpp"
#include "nodes/executive/mode_executive.hpp"
#include "policy/env/earth_imaging_env.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"

namespace corvus {
namespace {

using executive::ImagingFsm;
using executive::ImagingMode;

constexpr double step_s = 180.0;

bool only(executive::PreferredModes p, ImagingMode m) {
  for (int i = 0; i < executive::imaging_mode_count; ++i) {
    const auto mi = static_cast<ImagingMode>(i);
    if (p.contains(mi) != (mi == m)) return false;
  }
  return true;
}

TEST(ImagingFsm, PreferenceFollowsEq4) {
  ImagingFsm fsm({360.0, 540.0});
  fsm.reset(360.0, 540.0);  // both due: A preferred over B
  EXPECT_TRUE(only(fsm.preferred(), ImagingMode::image_a));
  fsm.reset(359.0, 540.0);  // A not due, B due
  EXPECT_TRUE(only(fsm.preferred(), ImagingMode::image_b));
  fsm.reset(359.0, 539.0);  // neither due: charge or dump
  const auto p = fsm.preferred();
  EXPECT_FALSE(p.contains(ImagingMode::image_a));
  EXPECT_FALSE(p.contains(ImagingMode::image_b));
  EXPECT_TRUE(p.contains(ImagingMode::charge));
  EXPECT_TRUE(p.contains(ImagingMode::momentum_dump));
  fsm.reset(1e9, 0.0);  // A due whatever B is
  EXPECT_TRUE(only(fsm.preferred(), ImagingMode::image_a));
}

TEST(ImagingFsm, CountersFollowEqs2And3) {
  ImagingFsm fsm({360.0, 540.0});
  fsm.reset(1000.0, 2000.0);
  // Image A outside the viewing cone is not an image: both counters grow by one step.
  EXPECT_FALSE(fsm.advance(ImagingMode::image_a, false, step_s));
  EXPECT_DOUBLE_EQ(fsm.time_since_image_a_s(), 1180.0);
  EXPECT_DOUBLE_EQ(fsm.time_since_image_b_s(), 2180.0);
  // Image A in view: t_A = t_step, t_B grows.
  EXPECT_TRUE(fsm.advance(ImagingMode::image_a, true, step_s));
  EXPECT_DOUBLE_EQ(fsm.time_since_image_a_s(), 180.0);
  EXPECT_DOUBLE_EQ(fsm.time_since_image_b_s(), 2360.0);
  // Charging in view takes no image.
  EXPECT_FALSE(fsm.advance(ImagingMode::charge, true, step_s));
  EXPECT_DOUBLE_EQ(fsm.time_since_image_a_s(), 360.0);
  EXPECT_TRUE(fsm.advance(ImagingMode::image_b, true, step_s));
  EXPECT_DOUBLE_EQ(fsm.time_since_image_a_s(), 540.0);
  EXPECT_DOUBLE_EQ(fsm.time_since_image_b_s(), 180.0);
}

// The schedule eq. 4 prescribes over n in-view steps: its preferred image, or charge ('x').
std::string fsm_schedule(int n, executive::ImagingRequirements req) {
  ImagingFsm fsm(req);
  fsm.reset(1e6, 1e6);
  std::string schedule;
  for (int k = 0; k < n; ++k) {
    const auto p = fsm.preferred();
    const ImagingMode mode = p.contains(ImagingMode::image_a)   ? ImagingMode::image_a
                             : p.contains(ImagingMode::image_b) ? ImagingMode::image_b
                                                                : ImagingMode::charge;
    schedule += mode == ImagingMode::image_a ? 'A' : mode == ImagingMode::image_b ? 'B' : 'x';
    fsm.advance(mode, true, step_s);
  }
  return schedule;
}

// A pass of 10 steps where the agent always follows the FSM with T_A = 2 steps, T_B = 3 steps:
// worked by hand from eqs 2-4, the preferred sequence is A B A x A B A x A B (x = charge/dump).
TEST(ImagingFsm, FollowingThePreferenceGivesTheHandWorkedPattern) {
  EXPECT_EQ(fsm_schedule(10, {360.0, 540.0}), "ABAxABAxAB");
}

// What eqs 5-6 reward over one pass of N in-view steps with perfect pointing: f = 1 for an image
// of the preferred type, 0.1 for any other image, 0 for charge/dump (a = an off-preference A
// image, x = charge). Worked by hand from eqs 2-4 for T_A = 2 steps, T_B = 3 steps (the earlier
// choice of T_B, kept here as the counter-example):
//   N = 9:  following the FSM, ABAxABAxA, earns 7.0; ABAaBAaBA earns 7 + 2 x 0.1 = 7.2 with
//           7 of its 9 images matching (0.778);
//   N = 10: following the FSM, ABAxABAxAB, earns 8.0; ABAaBAxABA earns 8 + 0.1 = 8.1 with 8 of
//           its 9 images matching (0.889).
struct PassScore {
  double reward = 0.0;
  int images = 0;
  int matched = 0;
};

PassScore score_pass(const std::string& schedule, executive::ImagingRequirements req) {
  ImagingFsm fsm(req);
  fsm.reset(1e6, 1e6);  // long since the last images: the pass opens preferring A
  PassScore s;
  for (const char c : schedule) {
    const auto p = fsm.preferred();
    const ImagingMode mode = c == 'A' || c == 'a'   ? ImagingMode::image_a
                             : c == 'B' || c == 'b' ? ImagingMode::image_b
                                                    : ImagingMode::charge;
    if (mode != ImagingMode::charge) {
      ++s.images;
      const bool match = p.contains(mode);
      s.matched += match ? 1 : 0;
      s.reward += match ? 1.0 : 0.1;  // eq. 6
    }
    fsm.advance(mode, true, step_s);
  }
  return s;
}

// Exhaustive search over all 3^n schedules of A, B and charge.
double best_reward_over_all_schedules(int n, executive::ImagingRequirements req) {
  double best = 0.0;
  std::string schedule(static_cast<std::size_t>(n), 'x');
  int total = 1;
  for (int i = 0; i < n; ++i) total *= 3;
  for (int code = 0; code < total; ++code) {
    int c = code;
    for (int i = 0; i < n; ++i, c /= 3) schedule[static_cast<std::size_t>(i)] = "ABx"[c % 3];
    best = std::max(best, score_pass(schedule, req).reward);
  }
  return best;
}

constexpr executive::ImagingRequirements three_step_b{360.0, 540.0};

TEST(EarthImagingReward, WithThreeStepTbTheRewardOptimumLeavesTheFsm) {
  const PassScore fsm9 = score_pass("ABAxABAxA", three_step_b);
  const PassScore best9 = score_pass("ABAaBAaBA", three_step_b);
  EXPECT_EQ(fsm_schedule(9, three_step_b), "ABAxABAxA");
  EXPECT_NEAR(fsm9.reward, 7.0, 1e-12);
  EXPECT_EQ(fsm9.matched, fsm9.images);
  EXPECT_NEAR(best9.reward, 7.2, 1e-12);
  EXPECT_EQ(best9.images, 9);
  EXPECT_EQ(best9.matched, 7);
  EXPECT_NEAR(best_reward_over_all_schedules(9, three_step_b), 7.2, 1e-12);

  const PassScore fsm10 = score_pass("ABAxABAxAB", three_step_b);
  const PassScore best10 = score_pass("ABAaBAxABA", three_step_b);
  EXPECT_NEAR(fsm10.reward, 8.0, 1e-12);
  EXPECT_NEAR(best10.reward, 8.1, 1e-12);
  EXPECT_EQ(best10.images, 9);
  EXPECT_EQ(best10.matched, 8);
  EXPECT_NEAR(best_reward_over_all_schedules(10, three_step_b), 8.1, 1e-12);
}

// 000 Sec. IV: "the agent receives a maximum cumulative reward of 1 at the end of an episode if it
// takes the correct image type with perfect pointing accuracy at every imaging opportunity". With
// eq. 5's 1/N per step that needs eq. 4 to prefer an image at every one of the N steps of a pass
// flown by the FSM, and Sec. VI.C's agent "switches between imaging modes" within a pass, so both
// types must be preferred in turn. Scanning T_A <= T_B over a 30-s grid, both hold for every pass
// length up to 12 exactly when t_step < T_A <= T_B <= 2 t_step (T_A <= t_step prefers A at every
// step; T_B > 2 t_step leaves charge/dump steps).
TEST(EarthImagingReward, TheMaximumOfOneHoldsExactlyForTaAndTbWithinTwoSteps) {
  int allowed = 0;
  for (double t_a = 30.0; t_a <= 720.0; t_a += 30.0) {
    for (double t_b = t_a; t_b <= 720.0; t_b += 30.0) {
      const executive::ImagingRequirements req{t_a, t_b};
      bool every_step_images = true;
      for (int n = 1; n <= 12; ++n)
        every_step_images = every_step_images && score_pass(fsm_schedule(n, req), req).reward == n;
      const bool alternates = fsm_schedule(12, req).find('B') != std::string::npos;
      const bool within_two_steps = t_a > step_s && t_b <= 2.0 * step_s;
      EXPECT_EQ(every_step_images && alternates, within_two_steps)
          << "T_A " << t_a << " s, T_B " << t_b << " s";
      allowed += within_two_steps ? 1 : 0;
    }
  }
  EXPECT_EQ(allowed, 21);  // T_A in 210..360 s (6 values), T_B from T_A to 360 s: 6+5+...+1
}

TEST(EarthImagingReward, TheScenarioFsmAlternatesAndIsTheRewardOptimum) {
  const auto scenario = sim::load_earth_imaging_scenario("", {});
  const executive::ImagingRequirements req{scenario.image_a_interval_s,
                                           scenario.image_b_interval_s};
  EXPECT_EQ(fsm_schedule(10, req), "ABABABABAB");
  for (int n = 1; n <= 10; ++n) {
    const PassScore fsm = score_pass(fsm_schedule(n, req), req);
    EXPECT_EQ(fsm.matched, n);
    EXPECT_NEAR(best_reward_over_all_schedules(n, req), fsm.reward, 1e-12) << n << " steps";
  }
}

TEST(ModeExecutive, ModesBecomeTheConfigurationsOfSectionIII) {
  const executive::ModeExecutive ex({180.0, ImagingMode::charge});
  const auto a = ex.configure(ImagingMode::image_a);
  EXPECT_EQ(a.pointing, sim::PointingMode::nadir);
  EXPECT_EQ(a.instrument, sim::Instrument::imager_a);
  EXPECT_FALSE(a.momentum_dump);
  EXPECT_DOUBLE_EQ(a.duration_s, 180.0);
  const auto b = ex.configure(ImagingMode::image_b);
  EXPECT_EQ(b.pointing, sim::PointingMode::nadir);
  EXPECT_EQ(b.instrument, sim::Instrument::imager_b);
  const auto c = ex.configure(ImagingMode::charge);
  EXPECT_EQ(c.pointing, sim::PointingMode::sun);
  EXPECT_EQ(c.instrument, sim::Instrument::off);
  EXPECT_FALSE(c.momentum_dump);
  const auto d = ex.configure(ImagingMode::momentum_dump);
  EXPECT_EQ(d.pointing, sim::PointingMode::anti_sun);
  EXPECT_TRUE(d.momentum_dump);
  EXPECT_EQ(ex.configure_safe().mode, static_cast<int>(ImagingMode::charge));
}

// Eqs 5-6 by hand: N = 10 steps in view, f = 1 or 0.1.
TEST(EarthImagingReward, Eqs5And6OnHandBuiltCases) {
  using policy::earth_imaging_imaging_reward;
  // Preferred image, perfect pointing: 1/N.
  EXPECT_DOUBLE_EQ(earth_imaging_imaging_reward(true, true, true, 0.0, 10, 1.0, 0.1), 0.1);
  // Preferred image, eps = 0.5: 0.1 / 1.25 = 0.08.
  EXPECT_DOUBLE_EQ(earth_imaging_imaging_reward(true, true, true, 0.5, 10, 1.0, 0.1), 0.08);
  // Other image type, eps = 0.5: 0.01 / 1.25 = 0.008.
  EXPECT_DOUBLE_EQ(earth_imaging_imaging_reward(true, true, false, 0.5, 10, 1.0, 0.1), 0.008);
  // Outside the cone, or not imaging: 0.
  EXPECT_DOUBLE_EQ(earth_imaging_imaging_reward(false, true, true, 0.0, 10, 1.0, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(earth_imaging_imaging_reward(true, false, true, 0.0, 10, 1.0, 0.1), 0.0);
  // Preferred imaging at every one of the N opportunities with perfect pointing sums to 1.
  double total = 0.0;
  for (int k = 0; k < 7; ++k)
    total += earth_imaging_imaging_reward(true, true, true, 0.0, 7, 1.0, 0.1);
  EXPECT_NEAR(total, 1.0, 1e-15);
}

}  // namespace
}  // namespace corvus

namespace corvus {
namespace {

// The executive adopts what the spacecraft flew before a step (the graph's executive after steps
// it never saw): the mode-switch model compares with the adopted mode, the FSM continues from the
// adopted counters (eqs 2-4), exactly as an executive that had flown those steps itself.
TEST(EarthImagingExecutive, AStepStartsFromTheAdoptedFlownState) {
  const executive::EarthImagingExecutiveParams params{
      step_s, {360.0, 540.0}, 0.0, ImagingMode::charge};
  executive::EarthImagingExecutive flown(params);
  flown.reset(7);
  // The reference: an executive that flew charge for two steps, then images A in view.
  (void)flown.step(static_cast<int>(ImagingMode::image_a), true);
  (void)flown.step(static_cast<int>(ImagingMode::charge), false);
  (void)flown.step(static_cast<int>(ImagingMode::charge), false);
  const double t_a = flown.fsm().time_since_image_a_s();
  const double t_b = flown.fsm().time_since_image_b_s();
  EXPECT_EQ(t_a, 3 * step_s);  // eq. 2: one step for the A's own step, then two of charge
  const executive::ExecutiveStep want = flown.step(static_cast<int>(ImagingMode::image_b), true);

  // One that saw only the first step, then adopts what the sim reports before the fourth.
  executive::EarthImagingExecutive adopted(params);
  adopted.reset(7);
  (void)adopted.step(static_cast<int>(ImagingMode::image_a), true);
  adopted.adopt_flown_state(static_cast<int>(ImagingMode::charge), t_a, t_b);
  EXPECT_EQ(adopted.previous_mode(), static_cast<int>(ImagingMode::charge));
  const executive::ExecutiveStep got = adopted.step(static_cast<int>(ImagingMode::image_b), true);
  EXPECT_EQ(got.mode_switch, want.mode_switch);
  EXPECT_TRUE(got.mode_switch);  // charge -> image B
  EXPECT_EQ(got.executed_mode, want.executed_mode);
  EXPECT_EQ(got.image_b, want.image_b);
  EXPECT_EQ(got.preferred.mask, want.preferred.mask);
  EXPECT_THROW(adopted.adopt_flown_state(4, 0.0, 0.0), std::out_of_range);
}

}  // namespace
}  // namespace corvus
