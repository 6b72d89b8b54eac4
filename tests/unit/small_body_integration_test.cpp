// The fast integration of the small_body simulator (`episode.integration: fast`,
// small_body_sim.hpp) against its independent references: the 1-s RK4 of everything
// (`episode.integration: reference`) flying the same configurations, the analytic solution of the
// zero-order-hold closed loop of eqs. 7-8 (the discrete loop is linear: eq. 7 cancels f(x) −
// f(x_ref)), and the exact shadow function for the shortcut that skips it.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/attitude/mrp.hpp"
#include "sim/random.hpp"
#include "sim/scenarios/small_body_scenario.hpp"
#include "sim/scenarios/small_body_sim.hpp"
#include "sim/sun.hpp"

namespace corvus::sim {
namespace {

using small_body::SmallBodyAction;

SmallBodyScenario scenario_with(std::vector<std::string> overrides, bool fast) {
  overrides.push_back(std::string("episode.integration=") + (fast ? "fast" : "reference"));
  return load_small_body_scenario("", overrides);
}

// A scripted tour through every mode (waypoint moves round the body in azimuth through the three
// map stations, maps, images, downlinks in the windows, navigation steps), the configurations built
// from the action and the time only, so two sims fed the same tour fly the same configurations.
constexpr std::array<int, 20> kTour = {3, 9, 11, 0,  10, 9, 3, 9,  11, 12,
                                       9, 1, 9,  10, 3,  9, 5, 11, 9,  0};

struct Boundary {
  small_body::HillState x;
  AttitudeState attitude;
  double delta_v = 0.0, generated_wh = 0.0, consumed_wh = 0.0, charge_wh = 0.0;
  std::array<int, small_body::map_count> map_points{};
  int images = 0;
  std::int64_t downlinked_bits = 0;
};

// Flies the tour for the week; `estimate_offset` > 0 flies eq. 7 on an estimate that far off the
// truth (re-anchored each step, as the EKF's would be), `dead_band` with the Sec. II.D dead band.
std::vector<Boundary> fly_tour(const SmallBodyScenario& s, std::uint64_t seed,
                               double estimate_offset, bool dead_band) {
  SmallBodySim sim(s);
  sim.reset(draw_small_body_initial_state(s, seed));
  small_body::WaypointSelector selector(sim.telemetry().waypoint, 0.0,
                                        s.waypoint_change_interval_s);
  std::vector<Boundary> out;
  std::int64_t downlinked = 0;
  for (int k = 0; sim.time_s() < s.horizon_s - 1e-9; ++k) {
    const auto action = static_cast<SmallBodyAction>(kTour[k % kTour.size()]);
    SmallBodyConfiguration c = small_body_configuration(s, action, selector, sim.time_s());
    c.duration_s = std::min(c.duration_s, s.horizon_s - sim.time_s());
    if (estimate_offset > 0.0) {
      c.control_on_estimate = true;
      c.navigation_estimate = sim.telemetry().hill_state;
      c.navigation_estimate.head<3>() += estimate_offset * Eigen::Vector3d(0.6, -0.8, 0.0);
      c.navigation_estimate.tail<3>() += Eigen::Vector3d(2e-3, 0.0, -1e-3);
    }
    c.control_dead_band = dead_band;
    sim.advance(c);
    const SmallBodyTelemetry& tm = sim.telemetry();
    downlinked += tm.downlinked_bits;
    out.push_back({tm.hill_state, tm.attitude, tm.delta_v_used_m_s, 0.0, 0.0, tm.charge_wh,
                   tm.map_points_collected, tm.targets_imaged, downlinked});
    out.back().generated_wh =
        (out.size() > 1 ? out[out.size() - 2].generated_wh : 0.0) + tm.energy_generated_wh;
    out.back().consumed_wh =
        (out.size() > 1 ? out[out.size() - 2].consumed_wh : 0.0) + tm.energy_consumed_wh;
  }
  return out;
}

void expect_same_week(const char* what, const std::vector<Boundary>& fast,
                      const std::vector<Boundary>& ref) {
  ASSERT_EQ(fast.size(), ref.size());
  double dr = 0.0, dv = 0.0, dsigma = 0.0;
  for (std::size_t k = 0; k < fast.size(); ++k) {
    dr = std::max(dr, (fast[k].x.head<3>() - ref[k].x.head<3>()).norm());
    dv = std::max(dv, (fast[k].x.tail<3>() - ref[k].x.tail<3>()).norm());
    dsigma =
        std::max(dsigma, mrp_subtract(fast[k].attitude.sigma_bn, ref[k].attitude.sigma_bn).norm());
  }
  const Boundary& f = fast.back();
  const Boundary& r = ref.back();
  std::printf(
      "[ metric ] %s, %zu steps: max |dr| %.2e m, |dv| %.2e m/s, |dsigma| %.2e at the boundaries; "
      "dV %.6f vs %.6f m/s; generated %.4f vs %.4f Wh, consumed %.4f vs %.4f Wh, charge %.4f vs "
      "%.4f Wh; map %d %d %d vs %d %d %d; images %d vs %d; downlinked %.6e vs %.6e bit\n",
      what, fast.size(), dr, dv, dsigma, f.delta_v, r.delta_v, f.generated_wh, r.generated_wh,
      f.consumed_wh, r.consumed_wh, f.charge_wh, r.charge_wh, f.map_points[0], f.map_points[1],
      f.map_points[2], r.map_points[0], r.map_points[1], r.map_points[2], f.images, r.images,
      static_cast<double>(f.downlinked_bits), static_cast<double>(r.downlinked_bits));
  // Translation: the fast step drops only the change of f inside a control step (≤ 1e-7 m/s² in
  // the first second of a move, ≤ 1e-9 m/s² after); eq. 7 cancels it at the next step, so what is
  // left is of the order of a steady disturbance of 1e-9 m/s² over K1: a few µm, and 1e-9 m/s.
  EXPECT_LT(dr, 1e-3) << what;
  EXPECT_LT(dv, 1e-6) << what;
  // ΔV = Σ |u| h over the same control steps: |u| differs by the same 1e-9 m/s² at most.
  EXPECT_LT(std::abs(f.delta_v - r.delta_v), 1e-3) << what;
  // Attitude: the quasi-static one is within settle_attitude_error (1e-4) of the settled one, and
  // the boundary falls after the slew has settled (hundreds of seconds into a 1000-4000 s step).
  EXPECT_LT(dsigma, 1e-3) << what;
  // Energy: the quasi-static power sums the same panel and loads at the science steps' ends; the
  // transients it drops (|σ| ≤ 1e-4 of torque K σ ≤ 7e-4 N·m at ≤ 630 rad/s for ~17 s per slew,
  // ~150 slews) are at most 0.5 Wh a week, and the panel's cos changes by below 1e-8.
  EXPECT_LT(std::abs(f.generated_wh - r.generated_wh), 0.5) << what;
  EXPECT_LT(std::abs(f.consumed_wh - r.consumed_wh), 0.5) << what;
  EXPECT_LT(std::abs(f.charge_wh - r.charge_wh), 1.0) << what;
  // Science: the same checks at the same instants from states 1e-3 m and 1e-4 rad apart: a map
  // point can change only within 1e-4 rad of a cone's edge.
  for (int j = 0; j < small_body::map_count; ++j)
    EXPECT_LE(std::abs(f.map_points[j] - r.map_points[j]), 2) << what << " map " << j;
  EXPECT_EQ(f.images, r.images) << what;
  EXPECT_NEAR(static_cast<double>(f.downlinked_bits), static_cast<double>(r.downlinked_bits),
              1e-3 * static_cast<double>(r.downlinked_bits) + 120e6 * 10.0)
      << what;
}

TEST(SmallBodyIntegration, FastFliesTheWeekOfTheOneSecondReferenceOnTheTruth) {
  for (std::uint64_t seed : {5001u, 5002u}) {
    const auto fast = fly_tour(scenario_with({}, true), seed, 0.0, false);
    const auto ref = fly_tour(scenario_with({}, false), seed, 0.0, false);
    expect_same_week(("truth, seed " + std::to_string(seed)).c_str(), fast, ref);
  }
}

TEST(SmallBodyIntegration, FastFliesTheWeekOfTheOneSecondReferenceOnAnEstimate) {
  const auto fast = fly_tour(scenario_with({}, true), 5003, 8.0, false);
  const auto ref = fly_tour(scenario_with({}, false), 5003, 8.0, false);
  expect_same_week("estimate 8 m off", fast, ref);
}

TEST(SmallBodyIntegration, FastFliesTheWeekOfTheOneSecondReferenceWithTheDeadBand) {
  const auto fast = fly_tour(scenario_with({}, true), 5004, 8.0, true);
  const auto ref = fly_tour(scenario_with({}, false), 5004, 8.0, true);
  expect_same_week("estimate 8 m off, dead band", fast, ref);
}

TEST(SmallBodyIntegration, AMoveFollowsTheAnalyticZeroOrderHoldLoop) {
  // Eq. 7 cancels f(x) − f(x_ref), so per control step h the acceleration held is
  // a_k = f(x_ref) − K1 Δr_k − K2 Δv_k and, per axis, z = (Δr − f_ref/K1, Δv) obeys
  // z_{k+1} = M z_k, M = [[1 − K1 h²/2, h − K2 h²/2], [−K1 h, 1 − K2 h]]. By Cayley–Hamilton
  // M^k = (λ1^k (M − λ2 I) − λ2^k (M − λ1 I)) / (λ1 − λ2), λ the roots of λ² − tr λ + det. With
  // the sun's tide, SRP and the frame's rotation off, f_ref = −μ r_ref / r³ is constant.
  const std::vector<std::string> linear = {"environment.sun_gravity=false",
                                           "environment.solar_radiation_pressure=false"};
  const SmallBodyScenario s = scenario_with(linear, true);
  const double k1 = 5e-4, k2 = 1.0, h = 1.0, mu = 4.892;
  const double tr = 2.0 - k1 * h * h / 2.0 - k2 * h;
  const double det = 1.0 - k2 * h + k1 * h * h / 2.0;
  const double l1 = (tr + std::sqrt(tr * tr - 4.0 * det)) / 2.0;
  const double l2 = (tr - std::sqrt(tr * tr - 4.0 * det)) / 2.0;
  Eigen::Matrix2d m;
  m << 1.0 - k1 * h * h / 2.0, h - k2 * h * h / 2.0, -k1 * h, 1.0 - k2 * h;
  const auto power = [&](double k) {
    return Eigen::Matrix2d((std::pow(l1, k) * (m - l2 * Eigen::Matrix2d::Identity()) -
                            std::pow(l2, k) * (m - l1 * Eigen::Matrix2d::Identity())) /
                           (l1 - l2));
  };

  const small_body::WaypointIndex from{2, 0}, to{2, 1};
  SmallBodySim sim(s);
  SmallBodySim ref(scenario_with(linear, false));
  sim.reset(small_body_state_at_waypoint(s, from));
  ref.reset(small_body_state_at_waypoint(s, from));
  const Eigen::Vector3d r_to = small_body::waypoint_hill_position_m(to, s.waypoint_radius_m);
  const Eigen::Vector3d f_ref = -mu * r_to / std::pow(r_to.norm(), 3);
  // z_0 per axis from the start (at rest on `from`).
  const Eigen::Vector3d r0 = sim.telemetry().hill_state.head<3>();
  small_body::WaypointSelector selector(from, -1e9, 0.0);
  SmallBodyConfiguration c = small_body_configuration(s, SmallBodyAction::charge, selector, 0.0);
  c.waypoint = to;
  c.duration_s = 1000.0;
  double worst_fast = 0.0, worst_ref = 0.0, worst_v = 0.0;
  for (int k = 1; k <= 12; ++k) {
    sim.advance(c);
    ref.advance(c);
    const double t = sim.time_s();
    Eigen::Vector3d r_pred, v_pred;
    const Eigen::Matrix2d mk = power(t / h);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d z0(r0[i] - r_to[i] - f_ref[i] / k1, 0.0);
      const Eigen::Vector2d z = mk * z0;
      r_pred[i] = r_to[i] + f_ref[i] / k1 + z[0];
      v_pred[i] = z[1];
    }
    worst_fast = std::max(worst_fast, (sim.telemetry().hill_state.head<3>() - r_pred).norm());
    worst_v = std::max(worst_v, (sim.telemetry().hill_state.tail<3>() - v_pred).norm());
    worst_ref = std::max(worst_ref, (ref.telemetry().hill_state.head<3>() - r_pred).norm());
  }
  std::printf(
      "[ metric ] %.0f-m move against the analytic ZOH loop (lambda %.6f, %.3e): fast %.2e m "
      "(%.2e m/s), 1-s RK4 %.2e m\n",
      (r0 - r_to).norm(), l1, l2, worst_fast, worst_v, worst_ref);
  // The fast step is the held acceleration itself: it is the analytic loop to rounding (the
  // frame's rotation, Ḟ² r ≈ 2e-11 m/s² and 2Ḟ v ≈ 1e-7 m/s², is the only term f(x) keeps
  // changing inside a step, and eq. 7 cancels it at the next one).
  EXPECT_LT(worst_fast, 1e-4);
  EXPECT_LT(worst_v, 1e-7);
  // The RK4 reference integrates that change too: it stays as close.
  EXPECT_LT(worst_ref, 1e-3);
}

TEST(SmallBodyIntegration, TheSunlitShortcutNeverSkipsAShadow) {
  // certainly_sunlit(r, reach) must imply eclipse_factor == 1 everywhere within reach.
  const SmallBodyScenario s = scenario_with({}, true);
  const small_body::AsteroidOrbit orbit(s.asteroid_orbit, s.sun_mu_m3_s2);
  small_body::SmallBodyPower power(orbit, s.power, 50.0);
  Random rng(77);
  int certain = 0, checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d r(rng.uniform(-1000.0, 1000.0), rng.uniform(-600.0, 600.0),
                            rng.uniform(-600.0, 600.0));
    if (r.norm() < 260.0) continue;
    const double reach = rng.uniform(0.0, 30.0);
    if (!power.certainly_sunlit(r, reach)) continue;
    ++certain;
    for (int j = 0; j < 8; ++j) {
      Eigen::Vector3d d(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      const Eigen::Vector3d p = r + reach * d.normalized() * rng.uniform();
      ++checked;
      ASSERT_EQ(power.eclipse_factor(0.0, p), 1.0) << p.transpose() << " reach " << reach;
    }
  }
  EXPECT_GT(certain, 10000);
  // And it is not trivially true: positions in the shadow are never certain.
  EXPECT_FALSE(power.certainly_sunlit(Eigen::Vector3d(700.0, 0.0, 0.0), 0.0));
  EXPECT_FALSE(power.certainly_sunlit(Eigen::Vector3d(700.0, 240.0, 0.0), 0.0));
  EXPECT_FALSE(power.certainly_sunlit(Eigen::Vector3d(700.0, 260.0, 0.0), 5.0));
  std::printf("[ metric ] sunlit shortcut: %d of 20000 positions certain, %d points checked\n",
              certain, checked);
}

}  // namespace
}  // namespace corvus::sim
