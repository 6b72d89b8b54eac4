// Tests of the small_body scenario file and its simulator (seed paper 001, Herrmann & Schaub).
// Every expectation is checked against an independent reference — the paper's numbers restated
// here, an analytic solution of the closed loop of eqs. 7-8, a geometric construction of the map
// points in view done here by hand, or the Table 5 rates — never against a stored output.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"
#include "sim/scenarios/small_body_scenario.hpp"
#include "sim/scenarios/small_body_sim.hpp"

namespace corvus::embedded {
std::optional<std::string_view> scenario_text(std::string_view name);
}

namespace corvus::sim {
namespace {

using small_body::SmallBodyAction;
using small_body::WaypointIndex;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// Reference values restated from the paper (and the IAU), not read from the code.
constexpr double kAu = 149597870700.0;                 // IAU 2012
constexpr double kSunMu = 1.32712440018e20;            // m³/s²
constexpr double kSemiMajorAxis = 1.1259 * kAu;        // Table 6
constexpr double kEccentricity = 0.016975;             // Table 6
constexpr double kTrueAnomaly0 = 357.30 * kDeg;        // Table 6
constexpr double kRadius = 250.0;                      // Table 6
constexpr double kMuAst = 4.892;                       // Table 6
constexpr double kRotationPeriod = 4.297461 * 3600.0;  // Table 6
constexpr double kWaypointRadius = 750.0;              // Sec. II.B: 3 R_ast
constexpr double kK1 = 5e-4, kK2 = 1.0;                // eq. 8
constexpr double kP0 = 4.56e-6, kRho = 0.4;            // Sec. II.C
constexpr double kArea = 2.0, kMass = 330.0;           // A_sc (the authors'), Table 5 mass
constexpr double kMapRateBps = 8e6;                    // Table 5
constexpr double kTransmitterBps = 120e6;              // Table 5
constexpr double kDay = 86400.0, kWindow = 10000.0;    // the prescribed DSN windows
constexpr double kWeek = 7.0 * kDay;

const SmallBodyScenario& scenario() {
  static const SmallBodyScenario s = load_small_body_scenario("", {});
  return s;
}

// The configuration of a mode at a fixed waypoint (no move), with a chosen duration.
SmallBodyConfiguration mode(SmallBodyAction action, const WaypointIndex& waypoint,
                            double duration_s) {
  small_body::WaypointSelector selector(waypoint, 0.0, 0.0);
  SmallBodyConfiguration c = small_body_configuration(scenario(), action, selector, 0.0);
  c.waypoint = waypoint;
  c.duration_s = duration_s;
  return c;
}

// Flies `action` in steps of at most `step_s` until the sim time reaches `until_s`.
void fly_until(SmallBodySim& sim, SmallBodyAction action, const WaypointIndex& waypoint,
               double until_s, double step_s = 2000.0) {
  while (sim.time_s() < until_s - 1e-9)
    sim.advance(mode(action, waypoint, std::min(step_s, until_s - sim.time_s())));
}

Eigen::Vector3d waypoint_position(const WaypointIndex& w) {
  // ᴼr_w = r_w (sin ψ cos θ, sin ψ sin θ, cos ψ), ψ = 15° + 30° i, θ = 30° + 60° j (Fig. 3).
  const double psi = (15.0 + 30.0 * w.polar_index) * kDeg;
  const double theta = (30.0 + 60.0 * w.azimuth_index) * kDeg;
  return kWaypointRadius * Eigen::Vector3d(std::sin(psi) * std::cos(theta),
                                           std::sin(psi) * std::sin(theta), std::cos(psi));
}

// Eq. 2 with p = a(1 − e²): the Hill frame's rate at the epoch.
double true_anomaly_rate_at_epoch() {
  const double p = kSemiMajorAxis * (1.0 - kEccentricity * kEccentricity);
  const double one_plus = 1.0 + kEccentricity * std::cos(kTrueAnomaly0);
  return std::sqrt(kSunMu / (p * p * p)) * one_plus * one_plus;
}

// The natural acceleration of eq. 1 at a held waypoint, to 1e-6 of its size: asteroid gravity
// (eq. 4) and SRP (eq. 6, away from the sun, +ô1); the tidal and frame terms are ~1e-11 m/s².
Eigen::Vector3d natural_acceleration_at(const Eigen::Vector3d& r) {
  const double p = kSemiMajorAxis * (1.0 - kEccentricity * kEccentricity);
  const double d = p / (1.0 + kEccentricity * std::cos(kTrueAnomaly0));
  const double srp = kP0 * (1.0 + kRho) * kArea * kAu * kAu / (kMass * d * d);
  return -kMuAst * r / std::pow(r.norm(), 3) + srp * Eigen::Vector3d::UnitX();
}

std::string error_of(const std::vector<std::string>& overrides) {
  try {
    load_small_body_scenario("", overrides);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

// ========================================================================= the scenario file

TEST(SmallBodyScenario, TheFileCarriesThePapersTables) {
  const SmallBodyScenario& s = scenario();
  EXPECT_EQ(s.source, "small_body.yaml");
  EXPECT_EQ(s.epoch_utc, small_body::default_epoch_utc);
  EXPECT_DOUBLE_EQ(s.horizon_s, kWeek);
  EXPECT_DOUBLE_EQ(s.control_step_s, 1.0);
  // Table 6.
  EXPECT_DOUBLE_EQ(s.asteroid_orbit.semi_major_axis_m, kSemiMajorAxis);
  EXPECT_DOUBLE_EQ(s.asteroid_orbit.eccentricity, kEccentricity);
  EXPECT_DOUBLE_EQ(s.asteroid_orbit.inclination_rad, 0.0027666 * kDeg);
  EXPECT_DOUBLE_EQ(s.asteroid_orbit.raan_rad, 177.42 * kDeg);
  EXPECT_DOUBLE_EQ(s.asteroid_orbit.arg_periapsis_rad, 284.26 * kDeg);
  EXPECT_DOUBLE_EQ(s.asteroid_orbit.true_anomaly_at_epoch_rad, kTrueAnomaly0);
  EXPECT_DOUBLE_EQ(s.asteroid_body.radius_m, kRadius);
  EXPECT_DOUBLE_EQ(s.asteroid_body.rotation_period_s, kRotationPeriod);
  EXPECT_DOUBLE_EQ(s.dynamics.asteroid_mu_m3_s2, kMuAst);
  // Sec. II.C and Table 5.
  EXPECT_DOUBLE_EQ(s.dynamics.reflectivity, kRho);
  EXPECT_DOUBLE_EQ(s.dynamics.solar_pressure_1au_n_m2, kP0);
  EXPECT_DOUBLE_EQ(s.dynamics.spacecraft_mass_kg, kMass);
  EXPECT_EQ(s.dimensions_m, Eigen::Vector3d(1.38, 1.04, 1.58));
  EXPECT_DOUBLE_EQ(s.control.delta_v_budget_m_s, 40.0);
  EXPECT_DOUBLE_EQ(s.power.panel_area_m2, 1.0);
  EXPECT_DOUBLE_EQ(s.power.panel_efficiency, 0.20);
  EXPECT_DOUBLE_EQ(s.power.instrument_power_w, 30.0);
  EXPECT_DOUBLE_EQ(s.power.transmitter_power_w, 15.0);
  EXPECT_DOUBLE_EQ(s.power.battery_capacity_wh, 100.0);
  EXPECT_DOUBLE_EQ(s.data.capacity_bits, 1e12);
  EXPECT_DOUBLE_EQ(s.data.instrument_rate_bps, 8e6);
  EXPECT_DOUBLE_EQ(s.data.map_instrument_rate_bps, kMapRateBps);
  EXPECT_DOUBLE_EQ(s.data.transmitter_rate_bps, kTransmitterBps);
  // Eq. 8, Sec. II.B and II.H.
  EXPECT_EQ(s.control.position_gain_s2, kK1 * Eigen::Matrix3d::Identity());
  EXPECT_EQ(s.control.velocity_gain_s, kK2 * Eigen::Matrix3d::Identity());
  EXPECT_DOUBLE_EQ(s.waypoint_radius_m, kWaypointRadius);
  EXPECT_DOUBLE_EQ(s.waypoint_change_interval_s, 8000.0);
  EXPECT_DOUBLE_EQ(s.nominal_mode_duration_s, 2000.0);
  EXPECT_DOUBLE_EQ(s.map_mode_duration_s, 4000.0);
  EXPECT_DOUBLE_EQ(s.navigation_mode_duration_s, 1000.0);
  // Table 3.
  EXPECT_DOUBLE_EQ(s.mapping.min_elevation_rad, 45.0 * kDeg);
  EXPECT_DOUBLE_EQ(s.mapping.half_field_of_view_rad, 22.5 * kDeg);
  EXPECT_DOUBLE_EQ(s.mapping.azimuth_tolerance_rad, 1.0 * kDeg);
  EXPECT_DOUBLE_EQ(s.imaging.min_elevation_rad, 60.0 * kDeg);
  EXPECT_DOUBLE_EQ(s.imaging.max_attitude_error, 0.1);
  // Table 2; the dead band of Sec. IV.C is its 1σ.
  EXPECT_DOUBLE_EQ(s.navigation.position_sigma_m, 5.0);
  EXPECT_DOUBLE_EQ(s.navigation.velocity_sigma_m_s, 0.001);
  EXPECT_DOUBLE_EQ(s.navigation.position_walk_bound_m, 1.0);
  EXPECT_DOUBLE_EQ(s.navigation.velocity_walk_bound_m_s, 0.001);
  EXPECT_DOUBLE_EQ(s.control.position_dead_band_m, 5.0);
  EXPECT_DOUBLE_EQ(s.control.velocity_dead_band_m_s, 0.001);
  // DSN: three stations, 10°, 10,000 s every 24 h.
  EXPECT_EQ(s.dsn_schedule.stations, small_body::all_dsn_stations);
  EXPECT_DOUBLE_EQ(s.dsn_min_elevation_rad, 10.0 * kDeg);
  EXPECT_DOUBLE_EQ(s.dsn_schedule.window_duration_s, kWindow);
  EXPECT_DOUBLE_EQ(s.dsn_schedule.period_s, kDay);
  EXPECT_EQ(s.observation, SmallBodyObservation::truth);
  EXPECT_EQ(s.init_azimuth_indices, (std::vector<int>{0, 1, 5}));  // 30°, 90°, 330°
}

TEST(SmallBodyScenario, OverridesApplyAndEveryRefusalNamesTheFileAndKey) {
  const SmallBodyScenario noisy = load_small_body_scenario(
      "",
      {"observation=noisy", "attitude.model=prescribed", "attitude.torque_saturation=per_wheel"});
  EXPECT_EQ(noisy.observation, SmallBodyObservation::noisy);
  EXPECT_EQ(noisy.attitude_model, SmallBodyAttitudeModel::prescribed);
  EXPECT_EQ(noisy.torque_saturation, WheelTorqueSaturation::per_wheel);
  EXPECT_EQ(load_small_body_scenario("", {}).torque_saturation,
            WheelTorqueSaturation::keep_direction);

  const std::vector<std::pair<std::string, std::string>> refusals = {
      {"spacecraft.massa=1",
       "--set spacecraft.massa=1: unknown key 'spacecraft.massa' in "
       "small_body.yaml"},
      {"spacecraft.mass_kg=-1", "--set spacecraft.mass_kg=-1: spacecraft.mass_kg:"},
      {"spacecraft.mass_kg=heavy", "spacecraft.mass_kg: expected a finite number"},
      {"observation=maybe", "observation: 'maybe' is not one of: truth, noisy"},
      {"attitude.model=magic", "attitude.model: 'magic' is not one of"},
      {"attitude.torque_saturation=clip", "attitude.torque_saturation: 'clip' is not one of"},
      {"episode.control_step_s=1.5", "episode.control_step_s: must be a whole multiple"},
      {"episode.science_step_s=2.5", "episode.science_step_s: must be a whole multiple"},
      {"control.velocity_gain_s=2", "control.velocity_gain_s: K2"},
      {"dsn.stations=[canberra, perth]", "dsn.stations: 'perth' is not one of"},
      {"dsn.stations=[madrid, madrid]", "dsn.stations: 'madrid' is listed twice"},
      {"dsn.window_duration_s=90000", "dsn.window_duration_s: exceeds period_s"},
      {"waypoints.radius_m=200", "waypoints.radius_m: must be outside the asteroid"},
      {"modes.map_duration_s=4000.5", "modes.map_duration_s: must be a whole multiple"},
      {"randomization.initial_azimuth_deg=[31]",
       "randomization.initial_azimuth_deg: '31' is not a waypoint grid angle"},
      {"randomization.charge_fraction_max=0.4",
       "randomization.charge_fraction_min: exceeds charge_fraction_max"},
      {"spacecraft.secondary_axis_b=[0, 0, 2]",
       "spacecraft.secondary_axis_b: must not be parallel"},
      {"mapping.azimuth_tolerance_deg=45", "mapping.azimuth_tolerance_deg:"},
      {"imaging.target_layout=grid", "imaging.target_layout: 'grid' is not one of"},
      {"epoch_utc=yesterday", "epoch_utc:"},
  };
  for (const auto& [set, expected] : refusals) {
    const std::string error = error_of({set});
    EXPECT_NE(error.find(expected), std::string::npos) << set << " gave: " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << "one line: " << error;
  }

  // A file with an unknown key and one with a wrong scenario name: the error names the file.
  const std::string text(*embedded::scenario_text("small_body.yaml"));
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::filesystem::path file = dir / "corvus_small_body_unknown_key.yaml";
  {
    std::string bad = text;
    bad.replace(bad.find("mapping:"), 8, "mapping:\n  swath_deg: 3.0");
    std::ofstream(file) << bad;
  }
  std::string error;
  try {
    load_small_body_scenario(file.string(), {});
  } catch (const config::ConfigError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find(file.string() + ": mapping.swath_deg: unknown key"), std::string::npos)
      << error;
  std::filesystem::remove(file);
  std::string other = text;
  other.replace(other.find("scenario: small_body"), 20, "scenario: earth_imaging");
  try {
    parse_small_body_scenario(config::Document::parse(other, "bad.yaml"));
    ADD_FAILURE() << "a wrong scenario name was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: scenario: expected 'small_body'"),
              std::string::npos)
        << e.what();
  }
}

// ==================================================================== holding a waypoint

TEST(SmallBodySim, ChargingForAWeekOnAWaypointCostsWhatHoldingItCosts) {
  // Charge mode only, 7 days, from rest on waypoint (ψ 75°, θ 30°) with a half-full battery.
  const WaypointIndex waypoint{2, 0};
  SmallBodySim sim(scenario());
  SmallBodyInitialState init = small_body_state_at_waypoint(scenario(), waypoint);
  init.charge_fraction = 0.5;
  sim.reset(init);
  const Eigen::Vector3d r_w = waypoint_position(waypoint);
  double worst_offset = 0.0;
  while (sim.time_s() < kWeek) {
    sim.advance(mode(SmallBodyAction::charge, waypoint, std::min(2000.0, kWeek - sim.time_s())));
    worst_offset = std::max(worst_offset, (sim.telemetry().hill_state.head<3>() - r_w).norm());
  }
  const SmallBodyTelemetry& tm = sim.telemetry();
  // Holding a waypoint, eq. 7 settles at u = −f(x): |u| = |f(x_w)| ≈ μ/r² = 8.70e-6 m/s², so
  // ΔV ≈ |f(x_w)| · 7 d ≈ 5.3 m/s, and Δr = K1⁻¹ f(x_w) ≈ 1.7 cm toward the body.
  const Eigen::Vector3d f = natural_acceleration_at(r_w);
  const double delta_v_expected = f.norm() * kWeek;
  const Eigen::Vector3d offset_expected = f / kK1;
  std::printf(
      "[ metric ] charge-only week at waypoint: dV %.4f m/s (|f(x_w)| T = %.4f m/s, |f| = %.3e "
      "m/s^2), offset %.4f m (K1^-1 f = %.4f m), worst %.4f m, charge %.6f\n",
      tm.delta_v_used_m_s, delta_v_expected, f.norm(), (tm.hill_state.head<3>() - r_w).norm(),
      offset_expected.norm(), worst_offset, tm.charge_fraction);
  EXPECT_NEAR(tm.delta_v_used_m_s, delta_v_expected, 2e-3 * delta_v_expected);
  EXPECT_NEAR(tm.delta_v_used_m_s, 5.3, 0.1);
  EXPECT_LT((tm.hill_state.head<3>() - r_w - offset_expected).norm(), 1e-3);
  EXPECT_LT(worst_offset, 0.05);
  EXPECT_LT(tm.hill_state.tail<3>().norm(), 1e-6);
  EXPECT_DOUBLE_EQ(tm.charge_fraction, 1.0);
  EXPECT_EQ(tm.stored_bits, 0);
  EXPECT_EQ(tm.targets_imaged, 0);
  for (int j = 0; j < small_body::map_count; ++j) EXPECT_EQ(tm.map_points_collected[j], 0);
  EXPECT_FALSE(tm.failed());
  EXPECT_EQ(tm.step, 303);
}

TEST(SmallBodySim, AWaypointMoveFollowsTheClosedLoopOfEqs7And8) {
  // Eq. 7 cancels f(x) − f(x_ref), so the loop is linear: Δr̈ = f(x_ref) − K1 Δr − K2 Δṙ.
  // With e = Δr − K1⁻¹ f(x_ref): e(t) = e0 (s2 e^{s1 t} − s1 e^{s2 t}) / (s2 − s1), the poles
  // s1,2 = (−K2 ± √(K2² − 4 K1)) / 2 (s1 ≈ −5.0e-4 s⁻¹: "about 2 h", Sec. II.D).
  const WaypointIndex from{2, 0}, to{2, 1};  // θ 30° → 90° at ψ 75°: a 724-m chord
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), from));
  fly_until(sim, SmallBodyAction::charge, from, 20000.0);  // settle on the first waypoint
  const double t0 = sim.time_s();
  const Eigen::Vector3d r_to = waypoint_position(to);
  const Eigen::Vector3d offset = natural_acceleration_at(r_to) / kK1;
  const Eigen::Vector3d e0 = sim.telemetry().hill_state.head<3>() - r_to - offset;
  const double s1 = (-kK2 + std::sqrt(kK2 * kK2 - 4.0 * kK1)) / 2.0;
  const double s2 = (-kK2 - std::sqrt(kK2 * kK2 - 4.0 * kK1)) / 2.0;
  const auto predicted_error = [&](double t) {
    return Eigen::Vector3d(offset +
                           e0 * (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s2 - s1));
  };
  // Time at which the predicted distance to the waypoint falls below 1 m (bisection).
  double lo = 0.0, hi = 40000.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (predicted_error(mid).norm() > 1.0 ? lo : hi) = mid;
  }
  const double t_within_1m = hi;

  SmallBodyConfiguration move = mode(SmallBodyAction::waypoint_c, to, 500.0);
  bool first = true;
  double worst_relative = 0.0, distance_at_8000 = 0.0;
  std::optional<double> reached_1m;
  while (sim.time_s() - t0 < 20000.0) {
    sim.advance(move);
    const SmallBodyTelemetry& tm = sim.telemetry();
    if (first) {
      EXPECT_EQ(tm.waypoint, to);
      EXPECT_EQ(tm.previous_waypoint, from);
      EXPECT_LT((tm.previous_waypoint_hill_m - waypoint_position(from)).norm(), 1e-9);
      EXPECT_LT((tm.waypoint_hill_m - r_to).norm(), 1e-9);
      first = false;
    }
    const double t = sim.time_s() - t0;
    const Eigen::Vector3d error = tm.hill_state.head<3>() - r_to;
    const Eigen::Vector3d predicted = predicted_error(t);
    worst_relative =
        std::max(worst_relative, (error - predicted).norm() / (predicted - offset).norm());
    EXPECT_LT((error - predicted).norm(), 0.01 * (predicted - offset).norm() + 0.02) << t;
    if (!reached_1m && error.norm() <= 1.0) reached_1m = t;
    if (std::abs(t - 8000.0) < 1e-6) distance_at_8000 = error.norm();
  }
  std::printf(
      "[ metric ] waypoint move %.1f m: within 1 m after %.0f s (predicted %.0f s); %.2f m left "
      "at the 8000-s rule; worst deviation from the linear prediction %.3f %%\n",
      e0.norm(), reached_1m.value_or(-1.0), t_within_1m, distance_at_8000, 100.0 * worst_relative);
  ASSERT_TRUE(reached_1m.has_value());
  EXPECT_LE(*reached_1m, t_within_1m + 500.0);  // boundaries every 500 s
  EXPECT_GT(*reached_1m, t_within_1m - 500.0);
  EXPECT_LT(distance_at_8000, 0.03 * e0.norm());  // "about 2 h" and the 8000-s rule
  EXPECT_FALSE(sim.telemetry().failed());
}

TEST(SmallBodySim, TheControllerActsOnTheFlightSoftwaresEstimateWhenAsked) {
  // The flight software believes it is 10 m further along ô1 than it is and holds its belief on
  // the waypoint: the truth settles 10 m short of it (the controller cannot see the error). The
  // estimate is re-anchored every T = 100 s; within a step the flight software propagates it with
  // the same dynamics and control, so its error drifts only by the gravity gradient G (eq. 4):
  // ë = G b. Averaged over a step the velocity error G b T/2 enters eq. 7 through K2, so the
  // truth settles at r_w − b + K1⁻¹ (f(x_w) − G b (1 + K2 T/2)) (2 cm from r_w − b).
  const WaypointIndex waypoint{2, 0};
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), waypoint));
  const Eigen::Vector3d bias(10.0, 0.0, 0.0);
  while (sim.time_s() < 30000.0) {
    SmallBodyConfiguration c = mode(SmallBodyAction::charge, waypoint, 100.0);
    c.control_on_estimate = true;
    c.navigation_estimate = sim.telemetry().hill_state;
    c.navigation_estimate.head<3>() += bias;
    sim.advance(c);
  }
  const Eigen::Vector3d r_w = waypoint_position(waypoint);
  const Eigen::Vector3d r_hat = r_w.normalized();
  const Eigen::Matrix3d gradient = kMuAst / std::pow(kWaypointRadius, 3) *
                                   (3.0 * r_hat * r_hat.transpose() - Eigen::Matrix3d::Identity());
  const Eigen::Vector3d expected =
      r_w - bias +
      (natural_acceleration_at(r_w) - gradient * bias * (1.0 + kK2 * 100.0 / 2.0)) / kK1;
  EXPECT_LT((sim.telemetry().hill_state.head<3>() - expected).norm(), 3e-3)
      << sim.telemetry().hill_state.head<3>().transpose();
  // The same flight on the truth holds the waypoint itself.
  SmallBodySim truth(scenario());
  truth.reset(small_body_state_at_waypoint(scenario(), waypoint));
  fly_until(truth, SmallBodyAction::charge, waypoint, 30000.0);
  EXPECT_LT((truth.telemetry().hill_state.head<3>() - r_w).norm(), 0.02);
}

TEST(SmallBodySim, FlightTransitionCarriesTheEstimateErrorAcrossAMove) {
  // Truth and flight software fly the same commanded control, so their difference e = x − x̂
  // obeys ė = f(x) − f(x̂) ≈ A(x̂) e: to first order e(T) = Φ e(0) with Φ along the flight
  // software's own arc (Algorithm 1 lines 4-7), whatever the control did. In a step that flies
  // towards the next waypoint (over 300 m, asserted below) that arc is far from the coasting arc
  // from x̂(0), and the coasting Φ (here by central
  // differences of the uncontrolled propagation) mispredicts e. The residual of the flight Φ is
  // the second-order term, ≈ ½ |∂²f/∂r²| |e|² T² ≈ 9 μ/r⁴ |e|² T² / 2 ≈ 2e-3 m for |e| ≈ 3 m.
  const WaypointIndex from{2, 0};
  const WaypointIndex to{2, 1};  // one azimuth step: 60° at 750 m
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), from));
  small_body::HillState error;
  error << 1.0, -1.0, 0.5, 1e-4, 0.0, -1e-4;
  SmallBodyConfiguration c = mode(SmallBodyAction::charge, to, 2000.0);
  c.control_on_estimate = true;
  c.navigation_estimate = sim.telemetry().hill_state - error;
  const small_body::HillState estimate0 = c.navigation_estimate;
  const double t0_s = sim.time_s();
  sim.advance(c);
  const SmallBodyTelemetry& tm = sim.telemetry();
  const small_body::HillState error_end = tm.hill_state - tm.flight_state;
  const small_body::HillState flight_prediction = tm.flight_transition * error;
  EXPECT_LT((error_end - flight_prediction).head<3>().norm(), 2e-3)
      << error_end.transpose() << " vs " << flight_prediction.transpose();
  EXPECT_LT((error_end - flight_prediction).tail<3>().norm(), 2e-6);  // 2e-3 m / 1000 s
  // The estimate moved: the flight software flew it to the new waypoint.
  EXPECT_GT((tm.flight_state.head<3>() - estimate0.head<3>()).norm(), 300.0);

  small_body::HillJacobian coasting;
  for (int j = 0; j < 6; ++j) {
    const double h = j < 3 ? 1e-2 : 1e-5;
    small_body::HillState plus = estimate0, minus = estimate0;
    plus[j] += h;
    minus[j] -= h;
    coasting.col(j) =
        (sim.dynamics().propagate(t0_s, plus, Eigen::Vector3d::Zero(), 2000.0, 1.0) -
         sim.dynamics().propagate(t0_s, minus, Eigen::Vector3d::Zero(), 2000.0, 1.0)) /
        (2.0 * h);
  }
  const small_body::HillState coasting_prediction = coasting * error;
  EXPECT_GT((error_end - coasting_prediction).head<3>().norm(),
            20.0 * (error_end - flight_prediction).head<3>().norm())
      << "coasting " << coasting_prediction.transpose();
}

// ============================================================================ mapping

// The map points a spacecraft at rest at `sc_hill` sees at the instants t0 + k·dt, k = 1..n,
// pointing its instrument at the asteroid's centre: the Fibonacci lattice of Sec. II.B built
// here, the body turning about ô3 at ω_spin − Ḟ (Table 6, eq. 2), and Table 3's 45° elevation and
// 22.5° half field of view checked by hand.
int map_points_in_view(const Eigen::Vector3d& sc_hill, double t0, double dt, int n) {
  constexpr int kPoints = 500;
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  std::array<Eigen::Vector3d, kPoints> points;
  for (int i = 0; i < kPoints; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kPoints;
    const double rho = std::sqrt(1.0 - z * z);
    points[i] = kRadius * Eigen::Vector3d(rho * std::cos(golden_angle * i),
                                          rho * std::sin(golden_angle * i), z);
  }
  const double turn_rate = 2.0 * kPi / kRotationPeriod - true_anomaly_rate_at_epoch();
  std::array<bool, kPoints> seen{};
  for (int k = 1; k <= n; ++k) {
    const double angle = turn_rate * (t0 + k * dt);  // body-fixed ê1 from ô1 about ô3
    const Eigen::Vector3d sc_body =
        Eigen::AngleAxisd(-angle, Eigen::Vector3d::UnitZ()).toRotationMatrix() * sc_hill;
    const Eigen::Vector3d boresight = -sc_body.normalized();
    for (int i = 0; i < kPoints; ++i) {
      const Eigen::Vector3d line = points[i] - sc_body;  // spacecraft → point
      const double range = line.norm();
      const bool elevation_ok = -points[i].normalized().dot(line) / range >= std::sin(45.0 * kDeg);
      const bool in_fov = boresight.dot(line) / range >= std::cos(22.5 * kDeg);
      if (elevation_ok && in_fov) seen[i] = true;
    }
  }
  return static_cast<int>(std::count(seen.begin(), seen.end(), true));
}

TEST(SmallBodySim, MappingInAMapsAzimuthBandCollectsThePointsInView) {
  // Waypoint (ψ 75°, θ 270°): the 6 PM station of map 0 (Sec. II.B, Fig. 3a).
  const WaypointIndex station{2, 4};
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), station));
  // A navigation update first points the instrument at the asteroid (no instrument on).
  sim.advance(mode(SmallBodyAction::navigation_update, station, 1000.0));
  EXPECT_EQ(sim.telemetry().stored_bits, 0);
  const double t0 = sim.time_s();
  sim.advance(mode(SmallBodyAction::map, station, 4000.0));
  const SmallBodyTelemetry& tm = sim.telemetry();
  const int expected = map_points_in_view(waypoint_position(station), t0, 10.0, 400);
  std::printf("[ metric ] one 4000-s map at the 6 PM station: %d points (by hand %d)\n",
              tm.new_map_points[0], expected);
  EXPECT_GT(expected, 50);
  EXPECT_NEAR(tm.new_map_points[0], expected, 2);
  EXPECT_EQ(tm.new_map_points[1], 0);
  EXPECT_EQ(tm.new_map_points[2], 0);
  EXPECT_EQ(tm.map_points_collected[0], tm.new_map_points[0]);
  // Region fractions of Sec. II.G add up to the points collected.
  double in_regions = 0.0;
  for (int g = 0; g < small_body::map_region_count; ++g)
    in_regions += tm.map_region_fraction[0][g] * sim.maps().region_size(g);
  EXPECT_NEAR(in_regions, tm.map_points_collected[0], 1e-9);
  // 8 Mbps for 4000 s, all in map 0's partition (Table 5).
  EXPECT_EQ(tm.stored_bits, static_cast<std::int64_t>(kMapRateBps * 4000.0));
  EXPECT_EQ(sim.storage().stored_bits(small_body::map_partition(0)), tm.stored_bits);
  EXPECT_NEAR(tm.buffer_fraction, 3.2e10 / 1e12, 1e-15);
  // The map instrument faces the panel away from the sun: 30 W + wheels from the battery.
  EXPECT_LT(tm.charge_fraction, 1.0 - 4000.0 * 30.0 / 3600.0 / 100.0 + 1e-4);
  EXPECT_FALSE(tm.failed());
}

TEST(SmallBodySim, MappingOutsideEveryBandCollectsNothingButFillsTheBuffer) {
  const WaypointIndex off_band{2, 5};  // θ 330°: no map's local solar time
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), off_band));
  sim.advance(mode(SmallBodyAction::navigation_update, off_band, 1000.0));
  sim.advance(mode(SmallBodyAction::map, off_band, 4000.0));
  const SmallBodyTelemetry& tm = sim.telemetry();
  for (int j = 0; j < small_body::map_count; ++j) {
    EXPECT_EQ(tm.new_map_points[j], 0);
    EXPECT_EQ(tm.map_points_collected[j], 0);
  }
  EXPECT_EQ(tm.stored_bits, static_cast<std::int64_t>(kMapRateBps * 4000.0));
  EXPECT_EQ(sim.storage().stored_bits(small_body::unattributed_map_partition), tm.stored_bits);
}

// ============================================================================ imaging

TEST(SmallBodySim, ImagesAreTakenOnlyOfTargetsThatCanRiseSixtyDegrees) {
  // A day of image modes on the waypoint (ψ 75°, θ 90°): the sub-spacecraft latitude is 15°, and
  // Table 3's 60° elevation needs a central angle ≤ 20.4° (cos(α + 60°) = (R/r) cos 60°), so only
  // targets within 20.4° (+ the 1.7-cm hold offset) of latitude 15° can ever be imaged.
  const WaypointIndex waypoint{2, 1};
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), waypoint));
  const double alpha = std::acos(kRadius / kWaypointRadius * std::cos(60.0 * kDeg)) - 60.0 * kDeg;
  int images = 0;
  while (sim.time_s() < kDay) {
    const int nearest = sim.telemetry().nearest_target;
    sim.advance(mode(SmallBodyAction::image, waypoint, 2000.0));
    const SmallBodyTelemetry& tm = sim.telemetry();
    if (tm.new_images > 0) {
      EXPECT_EQ(tm.new_images, 1);
      ASSERT_GE(nearest, 0);
      EXPECT_TRUE(sim.targets().imaged(nearest)) << "the target imaged is the nearest one";
    }
    images += tm.new_images;
  }
  int reachable = 0;
  for (int i = 0; i < small_body::imaging_target_count; ++i) {
    const Eigen::Vector3d& p = sim.targets().positions_body_m()[i];
    const double latitude = std::asin(p.z() / p.norm());
    const bool can_rise = std::abs(latitude - 15.0 * kDeg) <= alpha + 1e-4;
    if (!can_rise) {
      EXPECT_FALSE(sim.targets().imaged(i)) << i;
    }
    reachable += can_rise;
  }
  std::printf(
      "[ metric ] a day of imaging at latitude 15 deg: %d images (%d targets can rise "
      "60 deg)\n",
      images, reachable);
  EXPECT_GT(images, 0);
  EXPECT_EQ(images, sim.telemetry().targets_imaged);
  EXPECT_EQ(sim.telemetry().stored_bits,
            static_cast<std::int64_t>(8e6 * 2000.0) * sim.telemetry().step);
}

// ============================================================================ downlink

TEST(SmallBodySim, DownlinkMovesNothingOutsideAWindowAndEmptiesTheBufferInOne) {
  const WaypointIndex station{2, 4};
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), station));
  sim.advance(mode(SmallBodyAction::map, station, 4000.0));
  const std::int64_t stored = sim.telemetry().stored_bits;
  const int collected = sim.telemetry().map_points_collected[0];
  ASSERT_EQ(stored, static_cast<std::int64_t>(kMapRateBps * 4000.0));
  ASSERT_GT(collected, 0);

  // Outside the first window [76400, 86400) nothing moves.
  sim.advance(mode(SmallBodyAction::downlink, station, 2000.0));
  EXPECT_EQ(sim.telemetry().downlinked_bits, 0);
  EXPECT_EQ(sim.telemetry().link_time_s, 0.0);
  EXPECT_EQ(sim.telemetry().stored_bits, stored);
  EXPECT_EQ(sim.telemetry().map_points_downlinked[0], 0);
  EXPECT_LT(sim.telemetry().ground_station_indicator, 1.0);
  fly_until(sim, SmallBodyAction::charge, station, kDay - kWindow - 2000.0);
  sim.advance(mode(SmallBodyAction::downlink, station, 2000.0));  // slews to the Earth
  EXPECT_EQ(sim.telemetry().downlinked_bits, 0);
  EXPECT_DOUBLE_EQ(sim.time_s(), kDay - kWindow);
  EXPECT_DOUBLE_EQ(sim.telemetry().ground_station_indicator, 1.0);

  // Inside: 120 Mbps (Table 5) while the antenna is on the Earth.
  sim.advance(mode(SmallBodyAction::downlink, station, 200.0));
  EXPECT_DOUBLE_EQ(sim.telemetry().link_time_s, 200.0);
  EXPECT_EQ(sim.telemetry().downlinked_bits, static_cast<std::int64_t>(kTransmitterBps * 200.0));
  EXPECT_EQ(sim.telemetry().stored_bits, stored - static_cast<std::int64_t>(kTransmitterBps * 200));
  const int downlinked_first = sim.telemetry().map_points_downlinked[0];
  EXPECT_EQ(sim.telemetry().new_downlinked_map_points[0], downlinked_first);
  EXPECT_GT(downlinked_first, 0);  // the oldest 75 % of the map data went first
  EXPECT_LT(downlinked_first, collected);
  sim.advance(mode(SmallBodyAction::downlink, station, 2000.0));
  EXPECT_EQ(sim.telemetry().stored_bits, 0);
  EXPECT_EQ(sim.telemetry().downlinked_bits,
            stored - static_cast<std::int64_t>(kTransmitterBps * 200));
  EXPECT_EQ(sim.telemetry().map_points_downlinked[0], collected);
  EXPECT_EQ(sim.telemetry().new_downlinked_map_points[0], collected - downlinked_first);
  EXPECT_EQ(sim.storage().downlinked_bits(small_body::map_partition(0)), stored);
  EXPECT_FALSE(sim.telemetry().failed());
}

TEST(SmallBodySim, AnOutageOverTheThirdWindowDropsItsDownlinkAndTheFourthWindowCarriesIt) {
  const WaypointIndex station{2, 4};
  SmallBodySim sim(scenario());
  sim.reset(small_body_state_at_waypoint(scenario(), station));
  // Sec. IV.D: "a DSN outage is simulated by simply removing the third downlink opportunity".
  const double third_start = 3.0 * kDay - kWindow, third_end = 3.0 * kDay;
  const DsnOutage outage{small_body::all_dsn_stations, third_start, third_end};
  sim.set_outages(std::span<const DsnOutage>(&outage, 1));
  EXPECT_FALSE(sim.schedule().windows()[2].available());
  EXPECT_TRUE(sim.schedule().windows()[1].available());
  EXPECT_TRUE(sim.schedule().windows()[3].available());

  sim.advance(mode(SmallBodyAction::map, station, 4000.0));
  const std::int64_t stored = sim.telemetry().stored_bits;
  const int collected = sim.telemetry().map_points_collected[0];
  ASSERT_GT(collected, 0);
  fly_until(sim, SmallBodyAction::charge, station, third_start);
  std::int64_t moved = 0;
  while (sim.time_s() < third_end) {
    sim.advance(mode(SmallBodyAction::downlink, station, 2000.0));
    moved += sim.telemetry().downlinked_bits;
    EXPECT_EQ(sim.telemetry().link_time_s, 0.0);
    if (sim.time_s() < third_end) {
      EXPECT_EQ(sim.telemetry().ground_station_indicator, 0.0);
    }
  }
  EXPECT_EQ(moved, 0);
  EXPECT_EQ(sim.telemetry().stored_bits, stored);          // nothing lost
  EXPECT_EQ(sim.telemetry().map_points_downlinked[0], 0);  // nothing counted as downlinked
  EXPECT_EQ(sim.storage().downlinked_bits(small_body::map_partition(0)), 0);

  const double fourth_start = 4.0 * kDay - kWindow;
  fly_until(sim, SmallBodyAction::charge, station, fourth_start);
  EXPECT_DOUBLE_EQ(sim.telemetry().ground_station_indicator, 1.0);
  sim.advance(mode(SmallBodyAction::downlink, station, 2000.0));
  EXPECT_EQ(sim.telemetry().downlinked_bits, stored);
  EXPECT_EQ(sim.telemetry().stored_bits, 0);
  EXPECT_EQ(sim.telemetry().new_downlinked_map_points[0], collected);
  EXPECT_EQ(sim.telemetry().map_points_downlinked[0], collected);

  // Clearing the outages restores the prescribed windows.
  sim.set_outages({});
  EXPECT_TRUE(sim.schedule().windows()[2].available());
}

// ============================================================================ eq. 19, eclipse

TEST(SmallBodySim, TheShadowBehindTheAsteroidCutsThePanelOff) {
  // The sun is at −d ô1 (Fig. 2), so the shadow of the 250-m sphere is (nearly, the penumbra is
  // ±3 m wide here) the cylinder of radius R_ast about +ô1 behind the body.
  SmallBodySim sim(scenario());
  SmallBodyInitialState init = small_body_state_at_waypoint(scenario(), WaypointIndex{2, 0});
  init.hill_state.head<3>() = Eigen::Vector3d(600.0, 100.0, 0.0);  // 100 m off the axis
  init.charge_fraction = 0.9;
  sim.reset(init);
  EXPECT_TRUE(sim.telemetry().in_eclipse);
  EXPECT_EQ(sim.telemetry().eclipse_factor, 0.0);
  sim.advance(mode(SmallBodyAction::charge, WaypointIndex{2, 0}, 60.0));  // moves ~10 m
  EXPECT_TRUE(sim.telemetry().in_eclipse);
  EXPECT_EQ(sim.telemetry().energy_generated_wh, 0.0);
  EXPECT_LT(sim.telemetry().charge_fraction, 0.9);
  // In the sun on a waypoint the panel, sun-pointed, gives flux(d) · 1 m² · 0.20 (Table 5).
  SmallBodySim lit(scenario());
  lit.reset(small_body_state_at_waypoint(scenario(), WaypointIndex{2, 0}));
  lit.advance(mode(SmallBodyAction::charge, WaypointIndex{2, 0}, 2000.0));  // slew first
  lit.advance(mode(SmallBodyAction::charge, WaypointIndex{2, 0}, 1000.0));
  const double p = kSemiMajorAxis * (1.0 - kEccentricity * kEccentricity);
  const double d = p / (1.0 + kEccentricity * std::cos(kTrueAnomaly0));
  const double panel_w = 1361.0 * (kAu / d) * (kAu / d) * 1.0 * 0.20;
  EXPECT_FALSE(lit.telemetry().in_eclipse);
  EXPECT_NEAR(lit.telemetry().energy_generated_wh, panel_w * 1000.0 / 3600.0, 1e-3 * panel_w);
}

TEST(SmallBodySim, EveryFailureOfEq19IsRaised) {
  const WaypointIndex station{2, 4};
  {  // Collision: |ᴼr| ≤ R_ast.
    SmallBodySim sim(scenario());
    SmallBodyInitialState init = small_body_state_at_waypoint(scenario(), station);
    init.hill_state.head<3>() = Eigen::Vector3d(0.0, 0.0, 240.0);
    sim.reset(init);
    sim.advance(mode(SmallBodyAction::charge, station, 10.0));
    EXPECT_TRUE(sim.telemetry().collision);
    EXPECT_LE(sim.telemetry().min_range_m, kRadius);
    EXPECT_TRUE(sim.telemetry().failed());
  }
  {  // Battery empty: z == 0 (mapping draws 30 W with the panel turned away from the sun).
    SmallBodySim sim(scenario());
    SmallBodyInitialState init = small_body_state_at_waypoint(scenario(), station);
    init.charge_fraction = 0.05;
    sim.reset(init);
    EXPECT_FALSE(sim.telemetry().failed());
    sim.advance(mode(SmallBodyAction::map, station, 4000.0));
    EXPECT_TRUE(sim.telemetry().battery_empty);
    EXPECT_EQ(sim.telemetry().charge_fraction, 0.0);
  }
  {  // Buffer full: b ≥ 1 (a 1-GB buffer and a 32-Gbit map).
    const SmallBodyScenario small = load_small_body_scenario("", {"data.buffer_capacity_gb=1"});
    SmallBodySim sim(small);
    sim.reset(small_body_state_at_waypoint(small, station));
    sim.advance(mode(SmallBodyAction::map, station, 4000.0));
    EXPECT_TRUE(sim.telemetry().buffer_full);
    EXPECT_DOUBLE_EQ(sim.telemetry().buffer_fraction, 1.0);
    EXPECT_GT(sim.storage().refused_bits(small_body::map_partition(0)), 0);
  }
  {  // ΔV ≥ budget.
    const SmallBodyScenario poor =
        load_small_body_scenario("", {"spacecraft.delta_v_budget_m_s=0.1"});
    SmallBodySim sim(poor);
    sim.reset(small_body_state_at_waypoint(poor, station));
    sim.advance(mode(SmallBodyAction::waypoint_c, WaypointIndex{2, 5}, 2000.0));
    EXPECT_TRUE(sim.telemetry().delta_v_exhausted);
    EXPECT_GE(sim.telemetry().delta_v_used_m_s, 0.1);
  }
}

// ====================================================================== determinism, speed

// A fixed mission of every mode (a scripted tour, not a policy): map at the mapping stations,
// image, downlink, charge, navigation updates and moves.
constexpr std::array<int, 12> kTour = {0, 9, 11, 3, 0, 12, 9, 10, 11, 3, 0, 10};

struct EpisodeResult {
  std::uint64_t hash = 0;
  int steps = 0;
  double wall_s = 0.0;
  SmallBodyTelemetry last;
};

EpisodeResult fly_episode(const SmallBodyScenario& s, std::uint64_t seed, int max_steps) {
  SmallBodySim sim(s);
  sim.reset(draw_small_body_initial_state(s, seed));
  small_body::WaypointSelector selector(sim.telemetry().waypoint, 0.0,
                                        s.waypoint_change_interval_s);
  EpisodeResult result;
  const auto start = std::chrono::steady_clock::now();
  while (sim.time_s() < s.horizon_s && result.steps < max_steps) {
    const auto action = static_cast<SmallBodyAction>(kTour[result.steps % kTour.size()]);
    SmallBodyConfiguration c = small_body_configuration(s, action, selector, sim.time_s());
    c.duration_s = std::min(c.duration_s, s.horizon_s - sim.time_s());
    sim.advance(c);
    ++result.steps;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.hash = sim.trajectory_hash();
  result.last = sim.telemetry();
  return result;
}

TEST(SmallBodySim, TheSameSeedFliesTheSameTrajectoryAndAnotherSeedDoesNot) {
  const SmallBodyScenario noisy = load_small_body_scenario("", {"observation=noisy"});
  const EpisodeResult a = fly_episode(noisy, 11, 24);
  const EpisodeResult b = fly_episode(noisy, 11, 24);
  const EpisodeResult c = fly_episode(noisy, 12, 24);
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_NE(a.hash, c.hash);
  // The noisy measurement differs from the truth by the Table 2 errors (σ 5 m, walk bound 1 m).
  const Eigen::Vector3d position_error = a.last.measurement.head<3>() - a.last.hill_state.head<3>();
  EXPECT_GT(position_error.norm(), 0.0);
  EXPECT_LT(position_error.cwiseAbs().maxCoeff(), 6.0 * 5.0 + 1.0);
  // With the truth observation the measurement is the truth.
  const EpisodeResult t = fly_episode(scenario(), 11, 3);
  EXPECT_EQ(t.last.measurement, t.last.hill_state);
}

TEST(SmallBodySim, AdvanceDoesNotAllocateAfterReset) {
  const SmallBodyScenario& s = scenario();
  SmallBodySim sim(s);
  sim.reset(draw_small_body_initial_state(s, 5));
  small_body::WaypointSelector selector(sim.telemetry().waypoint, -1e6,
                                        s.waypoint_change_interval_s);
  std::array<SmallBodyConfiguration, small_body::small_body_action_count> configs;
  for (int a = 0; a < small_body::small_body_action_count; ++a) {
    configs[a] = small_body_configuration(s, static_cast<SmallBodyAction>(a), selector, 0.0);
    configs[a].duration_s = 600.0;
  }
  configs[0].control_on_estimate = true;
  configs[0].control_dead_band = true;
  configs[0].navigation_estimate = sim.telemetry().hill_state;
  const DsnOutage outage{small_body::station_bit(small_body::DsnStationId::madrid), 1e5, 2e5};
  const std::uint64_t before = heap_allocation_count();
  for (const SmallBodyConfiguration& c : configs) sim.advance(c);
  sim.set_outages(std::span<const DsnOutage>(&outage, 1));
  for (const SmallBodyConfiguration& c : configs) sim.advance(c);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
}

TEST(SmallBodySim, WallTimeOfASevenDayEpisode) {
  // Printed, not checked (DESIGN.md: performance is measured by `corvus bench`).
  const EpisodeResult rigid = fly_episode(scenario(), 3, 1000);
  const SmallBodyScenario prescribed_scenario =
      load_small_body_scenario("", {"attitude.model=prescribed"});
  const EpisodeResult prescribed = fly_episode(prescribed_scenario, 3, 1000);
  std::printf(
      "[ metric ] 7-day episode, rigid-body attitude: %d decision steps in %.3f s (%.0f steps/s); "
      "prescribed attitude: %d steps in %.3f s (%.0f steps/s)\n",
      rigid.steps, rigid.wall_s, rigid.steps / rigid.wall_s, prescribed.steps, prescribed.wall_s,
      prescribed.steps / prescribed.wall_s);
  std::printf(
      "[ metric ] scripted tour: dV %.2f m/s, images %d/%d downlinked, map points %d %d %d "
      "(downlinked %d %d %d), charge %.2f, buffer %.3f\n",
      rigid.last.delta_v_used_m_s, rigid.last.targets_imaged, rigid.last.targets_downlinked,
      rigid.last.map_points_collected[0], rigid.last.map_points_collected[1],
      rigid.last.map_points_collected[2], rigid.last.map_points_downlinked[0],
      rigid.last.map_points_downlinked[1], rigid.last.map_points_downlinked[2],
      rigid.last.charge_fraction, rigid.last.buffer_fraction);
  EXPECT_GT(rigid.steps, 250);
  EXPECT_DOUBLE_EQ(ns_to_seconds(rigid.last.time_ns), kWeek);
}

}  // namespace
}  // namespace corvus::sim
