// Tests for sim/small_body: the asteroid's orbit (Kepler's equation, eqs. 2–3), the Hill-frame
// dynamics (eqs. 1–6) and their Jacobian, the asteroid's spin, the waypoint grid and its moves,
// waypoint feedback control (eqs. 7–8) and the simpleNav-style measurement error model (Table 2).
// Every expectation is checked against an independent reference: a published worked example, a
// finite difference, an analytic solution, a conserved quantity, or a statistic derived from the
// model's parameters — never against a stored output of the code itself.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"
#include "sim/orbit/two_body.hpp"
#include "sim/small_body/asteroid_orbit.hpp"
#include "sim/small_body/gauss_markov.hpp"
#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/waypoint_control.hpp"
#include "sim/small_body/waypoints.hpp"

namespace corvus::sim::small_body {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// Reference constants restated from the paper (Tables 5, 6 and Sec. II.C), not read from the code.
constexpr double kMuAst = 4.892;                 // Table 6
constexpr double kAu = 149597870700.0;           // IAU 2012
constexpr double kMuSun = 1.32712440018e20;      // IAU 2009
constexpr double kSemiMajorAxis = 1.1259 * kAu;  // Table 6
constexpr double kEccentricity = 0.016975;       // Table 6

HillState make_state(const Eigen::Vector3d& r, const Eigen::Vector3d& v) {
  HillState x;
  x << r, v;
  return x;
}

// A circular orbit of radius r about the asteroid, in the plane spanned by r̂ and ŝ.
HillState circular_orbit_state(const Eigen::Vector3d& r, const Eigen::Vector3d& in_plane) {
  const Eigen::Vector3d h_hat = r.cross(in_plane).normalized();
  const Eigen::Vector3d v_hat = h_hat.cross(r).normalized();
  return make_state(r, std::sqrt(kMuAst / r.norm()) * v_hat);
}

// ---------------------------------------------------------------- Kepler's equation, eqs. 2–3

TEST(KeplerEquation, MatchesValladoExample2_1) {
  // Vallado, Fundamentals of Astrodynamics 4th ed., Example 2-1: M = 235.4°, e = 0.4 →
  // E = 3.848 661 745 rad = 220.512 074 767 522°.
  const double ecc_anomaly = solve_kepler_equation(235.4 * kDeg, 0.4);
  EXPECT_NEAR(ecc_anomaly / kDeg, 220.512074767522, 1e-10);
}

TEST(KeplerEquation, MatchesCurtisExamples3_2And3_3) {
  // Curtis, Orbital Mechanics for Engineering Students, Examples 3.2 and 3.3: e = 0.37255,
  // T = 18834 s. Ex. 3.2: θ = 120° ↔ E = 1.7281 rad, M = 1.3601 rad. Ex. 3.3: t = 3 h after
  // perigee, M = 3.6029 rad, E = 3.4794 rad, θ = 193.2°. Tolerances follow the printed digits
  // (the book truncates: M = 3.60297…, E = 3.47948…).
  const double e = 0.37255;
  const double e_120 = eccentric_anomaly_from_true_anomaly(120.0 * kDeg, e);
  EXPECT_NEAR(e_120, 1.7281, 1e-4);
  EXPECT_NEAR(e_120 - e * std::sin(e_120), 1.3601, 1e-4);

  const double mean_anomaly = 2.0 * kPi * 10800.0 / 18834.0;
  EXPECT_NEAR(mean_anomaly, 3.6029, 1e-4);
  const double ecc_anomaly = solve_kepler_equation(mean_anomaly, e);
  EXPECT_NEAR(ecc_anomaly, 3.4794, 1e-4);
  EXPECT_NEAR(true_anomaly_from_eccentric_anomaly(ecc_anomaly, e) / kDeg, 193.2, 0.05);
}

TEST(KeplerEquation, SolvesEveryRevolutionContinuously) {
  for (const double e : {0.0, 0.016975, 0.3, 0.9, 0.99}) {
    double previous = -1e300;
    for (double m = -20.0; m <= 20.0; m += 0.01) {
      const double ecc_anomaly = solve_kepler_equation(m, e);
      EXPECT_NEAR(ecc_anomaly - e * std::sin(ecc_anomaly), m, 1e-12) << "e=" << e << " M=" << m;
      EXPECT_GT(ecc_anomaly, previous);  // monotone, so no jump at the ±π seams
      previous = ecc_anomaly;
      // f(E) agrees with the half-angle formula tan(f/2) = √((1+e)/(1−e)) tan(E/2).
      const double f = true_anomaly_from_eccentric_anomaly(ecc_anomaly, e);
      const double half_angle =
          2.0 * std::atan(std::sqrt((1.0 + e) / (1.0 - e)) * std::tan(0.5 * ecc_anomaly));
      EXPECT_NEAR(std::remainder(f - half_angle, 2.0 * kPi), 0.0, 1e-9);
      EXPECT_NEAR(eccentric_anomaly_from_true_anomaly(f, e), ecc_anomaly, 1e-11);
    }
  }
  EXPECT_THROW(solve_kepler_equation(1.0, 1.0), std::invalid_argument);
}

TEST(AsteroidOrbit, StartsAtTable6TrueAnomalyAndMatchesTwoBodyGeometry) {
  const AsteroidOrbit orbit;
  EXPECT_NEAR(orbit.true_anomaly_rad(0.0), 357.30 * kDeg, 1e-13);
  EXPECT_NEAR(orbit.period_s(), 2.0 * kPi * std::sqrt(std::pow(kSemiMajorAxis, 3) / kMuSun), 1e-6);
  for (const double t : {0.0, 3.0e5, 7.0 * 86400.0, 2.0e7, 1.0e8}) {
    SCOPED_TRACE(t);
    const AsteroidOrbitState s = orbit.state(t);
    const CartesianState helio = orbit.heliocentric_state(t);
    // The sun distance is the heliocentric radius, and Ḟ (eq. 2) is h / r² of the same state
    // (computed by the independent elements → Cartesian conversion of sim/orbit).
    EXPECT_NEAR(s.sun_distance_m, helio.position_m.norm(), 1e-6 * 1e-6 * kAu);
    const double h = helio.position_m.cross(helio.velocity_m_s).norm();
    EXPECT_NEAR(s.true_anomaly_rate_rad_s, h / helio.position_m.squaredNorm(),
                1e-12 * s.true_anomaly_rate_rad_s);
    // Hill frame: orthonormal, ô1 along the sun→asteroid radius, ô3 along the orbit normal.
    const Eigen::Matrix3d dcm = orbit.hill_to_inertial(t);
    EXPECT_LT((dcm.transpose() * dcm - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(dcm.determinant(), 1.0, 1e-14);
    EXPECT_NEAR(dcm.col(0).dot(helio.position_m.normalized()), 1.0, 1e-14);
    EXPECT_EQ(s.sun_direction_hill, Eigen::Vector3d(-1.0, 0.0, 0.0));
  }
}

TEST(AsteroidOrbit, TrueAnomalyRateAndAccelerationMatchFiniteDifferences) {
  const AsteroidOrbit orbit;
  const double h = 600.0;  // s; central differences, O(h²) error ≈ (nh)² ≈ 1e-8 relative
  double worst_rate = 0.0, worst_accel = 0.0;
  // Includes t ≈ 8.3 days, where F passes 360° (Table 6 starts at 357.30°).
  for (double t = 0.0; t <= 4.0e7; t += 7.3e5) {
    const AsteroidOrbitState s = orbit.state(t);
    const double rate_fd =
        (orbit.true_anomaly_rad(t + h) - orbit.true_anomaly_rad(t - h)) / (2 * h);
    const double accel_fd =
        (orbit.state(t + h).true_anomaly_rate_rad_s - orbit.state(t - h).true_anomaly_rate_rad_s) /
        (2 * h);
    worst_rate = std::max(worst_rate, std::abs(rate_fd / s.true_anomaly_rate_rad_s - 1.0));
    // F̈ scales as 2 e n² (it passes through zero at the apses): compare against that scale.
    const double accel_scale = 2.0 * kEccentricity * std::pow(orbit.mean_motion_rad_s(), 2);
    worst_accel =
        std::max(worst_accel, std::abs(accel_fd - s.true_anomaly_accel_rad_s2) / accel_scale);
  }
  std::printf("[ metric ] true-anomaly rate vs FD: max rel err %.2e; acceleration: %.2e\n",
              worst_rate, worst_accel);
  EXPECT_LT(worst_rate, 1e-7);
  EXPECT_LT(worst_accel, 1e-6);
}

// ---------------------------------------------------------------- Hill-frame dynamics, eqs. 1–6

TEST(HillDynamics, SrpAndTidalTermsHaveThePapersMagnitudeAndDirection) {
  const HillDynamics dynamics;
  const AsteroidOrbitState frame = dynamics.frame(0.0);
  // Eq. 6 by hand: P0 (1 + ρ) A (1 AU)² / (M d²), away from the sun (+ô1).
  const double d = kSemiMajorAxis * (1 - kEccentricity * kEccentricity) /
                   (1 + kEccentricity * std::cos(357.30 * kDeg));
  const double srp = 4.56e-6 * 1.4 * 2.0 / 330.0 * (kAu / d) * (kAu / d);
  EXPECT_NEAR(frame.sun_distance_m, d, 1e-6 * d * 1e-6);
  const Eigen::Vector3d a_srp = dynamics.srp_acceleration(frame);
  EXPECT_NEAR(a_srp.x(), srp, 1e-12 * srp);
  EXPECT_EQ(a_srp.y(), 0.0);
  EXPECT_EQ(a_srp.z(), 0.0);
  // Eq. 5 with d̂ = −ô1: μ_sun / d³ (2x, −y, −z).
  const Eigen::Vector3d r(300.0, -400.0, 500.0);
  const Eigen::Vector3d tidal = dynamics.sun_tidal_acceleration(frame, r);
  const Eigen::Vector3d want = kMuSun / (d * d * d) * Eigen::Vector3d(600.0, 400.0, -500.0);
  EXPECT_LT((tidal - want).norm(), 1e-12 * want.norm());
  // It is the linearisation of the exact differential attraction of the sun.
  const Eigen::Vector3d sun = -d * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d exact =
      kMuSun * ((sun - r) / std::pow((sun - r).norm(), 3) - sun / std::pow(d, 3));
  EXPECT_LT((tidal - exact).norm(), 1e-7 * want.norm());
}

TEST(HillDynamics, CircularOrbitStaysCircularWithEnergyConservedWithoutSunOrRotation) {
  HillDynamicsParameters p;
  p.sun_gravity = false;
  p.solar_radiation_pressure = false;
  p.frame_rotation = false;
  const HillDynamics dynamics(AsteroidOrbit{}, p);
  const double radius = 750.0;
  HillState x =
      circular_orbit_state(radius * Eigen::Vector3d(0.6, 0.0, 0.8), Eigen::Vector3d::UnitY());
  const auto energy = [](const HillState& s) {
    return 0.5 * s.tail<3>().squaredNorm() - kMuAst / s.head<3>().norm();
  };
  const double energy0 = energy(x);
  EXPECT_NEAR(energy0, -kMuAst / (2.0 * radius), 1e-15);  // vis-viva
  const double period = 2.0 * kPi * std::sqrt(radius * radius * radius / kMuAst);
  const int steps = static_cast<int>(std::ceil(period / 10.0));
  const double dt = period / steps;
  const HillState x0 = x;
  double max_energy_drift = 0.0, max_radius_error = 0.0;
  for (int k = 0; k < steps; ++k) {
    x = dynamics.rk4_step(k * dt, x, Eigen::Vector3d::Zero(), dt);
    max_energy_drift = std::max(max_energy_drift, std::abs(energy(x) / energy0 - 1.0));
    max_radius_error = std::max(max_radius_error, std::abs(x.head<3>().norm() - radius));
  }
  std::printf(
      "[ metric ] circular orbit, 1 period at %.1f s: energy drift %.2e, radius err %.2e m, "
      "closure %.2e m\n",
      dt, max_energy_drift, max_radius_error, (x.head<3>() - x0.head<3>()).norm());
  EXPECT_LT(max_energy_drift, 1e-10);
  EXPECT_LT(max_radius_error, 1e-6);
  EXPECT_LT((x.head<3>() - x0.head<3>()).norm(), 1e-5);
}

TEST(HillDynamics, JacobiIntegralConservedForCircularAsteroidOrbit) {
  // With e = 0, Ḟ = n is constant and F̈ = 0, d = a and d̂ = −ô1 are fixed in O: every term of
  // eq. 1 except the (workless) Coriolis term derives from a potential, so
  //   J = ½|ṙ|² − ½n²(x² + y²) − μ/r − ½ μ_sun/a³ (2x² − y² − z²) − a_srp x
  // is conserved. All constants are restated here from the paper.
  AsteroidOrbitElements elements;
  elements.eccentricity = 0.0;
  const HillDynamics dynamics{AsteroidOrbit(elements), HillDynamicsParameters{}};
  const double n = std::sqrt(kMuSun / std::pow(kSemiMajorAxis, 3));
  const double tidal = kMuSun / std::pow(kSemiMajorAxis, 3);
  const double srp = 4.56e-6 * 1.4 * 2.0 / 330.0 * std::pow(kAu / kSemiMajorAxis, 2);
  const auto jacobi = [&](const HillState& s) {
    const double x = s[0], y = s[1], z = s[2];
    return 0.5 * s.tail<3>().squaredNorm() - 0.5 * n * n * (x * x + y * y) -
           kMuAst / s.head<3>().norm() - 0.5 * tidal * (2 * x * x - y * y - z * z) - srp * x;
  };
  HillState x =
      circular_orbit_state(Eigen::Vector3d(400.0, 500.0, 380.0), Eigen::Vector3d::UnitZ());
  const double j0 = jacobi(x);
  const double dt = 10.0;
  const int steps = 8000;  // 80,000 s, about 1.4 orbits about the asteroid
  double max_drift = 0.0;
  for (int k = 0; k < steps; ++k) {
    x = dynamics.rk4_step(k * dt, x, Eigen::Vector3d::Zero(), dt);
    max_drift = std::max(max_drift, std::abs(jacobi(x) / j0 - 1.0));
  }
  // The SRP term alone is ~7e-3 of J and the tidal and centrifugal terms ~2e-6: a wrong sign or
  // factor in any of them would break conservation by orders of magnitude more than this.
  std::printf("[ metric ] Jacobi integral (e = 0, all terms on), 80,000 s: rel drift %.2e\n",
              max_drift);
  EXPECT_LT(max_drift, 1e-10);
}

TEST(HillDynamics, MatchesInertialTwoBodyMotionOnTheEccentricTable6Orbit) {
  // Sun gravity and SRP off: relative to the asteroid, in a non-rotating frame, the spacecraft
  // follows a Kepler orbit about it. O turns by F(t) − F(0) about ô3 relative to that frame
  // (Table 6's e makes Ḟ vary and F̈ ≠ 0), so r_N = R(F − F0) r_O and
  // v_N = R(F − F0)(ṙ_O + Ḟ ô3 × r_O). Propagate both ways and compare: this checks the
  // Coriolis, centrifugal and Euler terms of eq. 1, signs included, and energy in the inertial
  // reconstruction.
  HillDynamicsParameters p;
  p.sun_gravity = false;
  p.solar_radiation_pressure = false;
  const HillDynamics dynamics(AsteroidOrbit{}, p);
  const AsteroidOrbit& orbit = dynamics.orbit();
  const double t0 = 2.0e6;  // an epoch with F̈ well away from zero
  const auto to_inertial = [&](double t, const HillState& s) {
    const double angle = orbit.true_anomaly_rad(t) - orbit.true_anomaly_rad(0.0);
    const Eigen::Matrix3d rot =
        Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d omega(0.0, 0.0, orbit.state(t).true_anomaly_rate_rad_s);
    return CartesianState{rot * s.head<3>(),
                          rot * (s.tail<3>() + omega.cross(Eigen::Vector3d(s.head<3>())))};
  };
  HillState x =
      make_state(Eigen::Vector3d(500.0, -300.0, 450.0), Eigen::Vector3d(0.02, 0.05, -0.03));
  CartesianState inertial = to_inertial(t0, x);
  const double energy0 = specific_orbital_energy(inertial, kMuAst);
  ASSERT_LT(energy0, 0.0);
  const double dt = 10.0;
  double max_energy_drift = 0.0, max_position_diff = 0.0;
  for (int k = 0; k < 20000; ++k) {  // 200,000 s
    const double t = t0 + k * dt;
    x = dynamics.rk4_step(t, x, Eigen::Vector3d::Zero(), dt);
    propagate_two_body_rk4(inertial, kMuAst, dt);
    const CartesianState reconstructed = to_inertial(t + dt, x);
    max_energy_drift = std::max(
        max_energy_drift, std::abs(specific_orbital_energy(reconstructed, kMuAst) / energy0 - 1));
    max_position_diff =
        std::max(max_position_diff, (reconstructed.position_m - inertial.position_m).norm());
  }
  std::printf(
      "[ metric ] Hill vs inertial two-body, 200,000 s: energy drift %.2e, max |Δr| %.2e m\n",
      max_energy_drift, max_position_diff);
  EXPECT_LT(max_energy_drift, 1e-9);
  EXPECT_LT(max_position_diff, 1e-5);
}

TEST(HillDynamics, AnalyticJacobianMatchesCentralDifferences) {
  const HillDynamics dynamics;
  const HillState states[] = {
      make_state(Eigen::Vector3d(750.0, 0.0, 0.0), Eigen::Vector3d(0.0, 0.08, 0.0)),
      make_state(Eigen::Vector3d(-300.0, 520.0, 410.0), Eigen::Vector3d(0.03, -0.02, 0.05)),
      make_state(Eigen::Vector3d(120.0, -260.0, -700.0), Eigen::Vector3d(-0.1, 0.2, 0.01)),
  };
  double worst = 0.0;
  for (const double t : {0.0, 1.0e6, 2.5e7}) {
    for (const HillState& x : states) {
      const HillJacobian a = dynamics.jacobian(t, x);
      HillJacobian fd;
      for (int j = 0; j < 6; ++j) {
        const double h = j < 3 ? 1e-2 : 1e-4;  // m, m/s
        HillState xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        fd.col(j) = (dynamics.derivative(t, xp) - dynamics.derivative(t, xm)) / (2 * h);
      }
      // Relative to each block's size (∂r̈/∂r ~ μ/r³ ≈ 1e-8 s⁻², ∂r̈/∂ṙ ~ 2Ḟ ≈ 3e-7 s⁻¹).
      const double err_rr =
          (a.block<3, 3>(3, 0) - fd.block<3, 3>(3, 0)).norm() / a.block<3, 3>(3, 0).norm();
      const double err_rv =
          (a.block<3, 3>(3, 3) - fd.block<3, 3>(3, 3)).norm() / a.block<3, 3>(3, 3).norm();
      EXPECT_LT((a.topRows<3>() - fd.topRows<3>()).norm(), 1e-9);  // [0 I]
      worst = std::max({worst, err_rr, err_rv});
    }
  }
  std::printf("[ metric ] Jacobian vs central FD: max block-relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-7);
}

TEST(HillDynamics, PropagatorIsFourthOrderAndAllocationFree) {
  const HillDynamics dynamics;
  const HillState x0 =
      circular_orbit_state(Eigen::Vector3d(0.0, 750.0, 0.0), Eigen::Vector3d::UnitX());
  const Eigen::Vector3d u(1e-6, -2e-6, 5e-7);
  const HillState fine = dynamics.propagate(0.0, x0, u, 20000.0, 12.5);
  const HillState coarse = dynamics.propagate(0.0, x0, u, 20000.0, 25.0);
  const HillState coarser = dynamics.propagate(0.0, x0, u, 20000.0, 50.0);
  const double ratio = (coarser - coarse).head<3>().norm() / (coarse - fine).head<3>().norm();
  EXPECT_GT(ratio, 14.0);  // 2⁴ = 16 for a fourth-order method
  EXPECT_LT(ratio, 18.0);

  HillState x = x0;
  const std::uint64_t before = heap_allocation_count();
  for (int k = 0; k < 100; ++k) x = dynamics.rk4_step(10.0 * k, x, u, 10.0);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
  EXPECT_TRUE(x.allFinite());
}

TEST(AsteroidRotation, TurnsAtTheSiderealRateInInertialSpace) {
  const AsteroidOrbit orbit;
  const AsteroidRotation rotation(orbit);
  const double spin = 2.0 * kPi / (4.297461 * 3600.0);  // Table 6
  EXPECT_NEAR(rotation.spin_rate_rad_s(), spin, 1e-18);
  const Eigen::Vector3d e1_inertial0 =
      orbit.hill_to_inertial(0.0) * rotation.body_to_hill(0.0).col(0);
  for (const double t : {1000.0, 4000.0, 15470.86, 86400.0, 604800.0}) {
    const Eigen::Matrix3d c = rotation.body_to_hill(t);
    EXPECT_LT((c.transpose() * c - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_EQ(c.col(2), Eigen::Vector3d::UnitZ());  // pole along the orbit normal
    // In inertial space (orbit plane fixed) the prime meridian has turned by ω_spin t.
    const Eigen::Vector3d e1_inertial = orbit.hill_to_inertial(t) * c.col(0);
    const Eigen::Vector3d pole = orbit.hill_to_inertial(t).col(2);
    const double turned =
        std::atan2(pole.dot(e1_inertial0.cross(e1_inertial)), e1_inertial0.dot(e1_inertial));
    EXPECT_NEAR(std::remainder(turned - spin * t, 2 * kPi), 0.0, 1e-9) << t;
    // Rate relative to O: ω_spin − Ḟ, against a central difference of the angle.
    const double fd =
        (rotation.rotation_angle_rad(t + 1.0) - rotation.rotation_angle_rad(t - 1.0)) / 2;
    EXPECT_NEAR(rotation.angular_velocity_hill_rad_s(t).z(), fd, 1e-12);
  }
}

// ---------------------------------------------------------------- waypoints (Figs. 3 and 5)

TEST(Waypoints, ThirtySixDistinctPointsAtThreeBodyRadii) {
  std::set<std::pair<long, long>> angles;
  std::vector<Eigen::Vector3d> points;
  for (int flat = 0; flat < 36; ++flat) {
    const WaypointIndex w = waypoint_from_flat_index(flat);
    EXPECT_EQ(waypoint_flat_index(w), flat);
    const Eigen::Vector3d r = waypoint_hill_position_m(w);
    EXPECT_NEAR(r.norm(), 3.0 * 250.0, 1e-12);
    // ψ from ô3 and θ from ô1, recovered from the position.
    const double psi = std::acos(r.z() / r.norm()) / kDeg;
    double theta = std::atan2(r.y(), r.x()) / kDeg;
    if (theta < 0) theta += 360.0;
    angles.insert({std::lround(psi), std::lround(theta)});
    for (const Eigen::Vector3d& q : points) EXPECT_GT((q - r).norm(), 100.0);
    points.push_back(r);
  }
  EXPECT_EQ(angles.size(), 36u);
  std::set<long> polar, azimuth;
  for (const auto& [p, a] : angles) {
    polar.insert(p);
    azimuth.insert(a);
  }
  EXPECT_EQ(polar, (std::set<long>{15, 45, 75, 105, 135, 165}));
  EXPECT_EQ(azimuth, (std::set<long>{30, 90, 150, 210, 270, 330}));
  // The mapping local solar times 10:00, 14:00, 18:00 (θ = LST × 15°/h) are grid azimuths.
  for (const long lst_h : {10, 14, 18}) EXPECT_TRUE(azimuth.count(lst_h * 15)) << lst_h;
  EXPECT_THROW(waypoint_from_flat_index(36), std::out_of_range);
}

TEST(Waypoints, EightNeighbourMovesWrapAroundTheGrid) {
  // Sec. II.H a)–h) as (Δψ, Δθ) in degrees.
  const int want[8][2] = {{30, 0},  {30, 60},   {0, 60},  {-30, 60},
                          {-30, 0}, {-30, -60}, {0, -60}, {30, -60}};
  for (int flat = 0; flat < 36; ++flat) {
    const WaypointIndex from = waypoint_from_flat_index(flat);
    std::set<int> neighbours;
    for (int m = 0; m < 8; ++m) {
      const WaypointMove move = all_waypoint_moves[m];
      const WaypointIndex to = apply_waypoint_move(from, move);
      neighbours.insert(waypoint_flat_index(to));
      // Expected angles, wrapped into ψ ∈ [0°, 180°) and θ ∈ [0°, 360°).
      double psi = waypoint_polar_angle_rad(from) / kDeg + want[m][0];
      double theta = waypoint_azimuth_rad(from) / kDeg + want[m][1];
      psi = std::fmod(psi + 180.0, 180.0);
      theta = std::fmod(theta + 360.0, 360.0);
      EXPECT_NEAR(waypoint_polar_angle_rad(to) / kDeg, psi, 1e-9);
      EXPECT_NEAR(waypoint_azimuth_rad(to) / kDeg, theta, 1e-9);
      // The opposite move (m + 4) undoes it.
      EXPECT_EQ(apply_waypoint_move(to, all_waypoint_moves[(m + 4) % 8]), from);
    }
    EXPECT_EQ(neighbours.size(), 8u);
    EXPECT_FALSE(neighbours.count(flat));
  }
  // Explicit wrapped transitions (Fig. 5): past the last polar angle and the last azimuth.
  const WaypointIndex corner{5, 5};  // ψ = 165°, θ = 330°
  EXPECT_EQ(apply_waypoint_move(corner, WaypointMove::polar_plus), (WaypointIndex{0, 5}));
  EXPECT_EQ(apply_waypoint_move(corner, WaypointMove::azimuth_plus), (WaypointIndex{5, 0}));
  EXPECT_EQ(apply_waypoint_move(corner, WaypointMove::polar_plus_azimuth_plus),
            (WaypointIndex{0, 0}));
  EXPECT_EQ(apply_waypoint_move(WaypointIndex{0, 0}, WaypointMove::polar_minus_azimuth_minus),
            (WaypointIndex{5, 5}));
}

TEST(Waypoints, ChangeAllowedOnlyEightThousandSecondsAfterTheLast) {
  WaypointSelector selector(WaypointIndex{2, 3}, 0.0);
  EXPECT_FALSE(selector.request(WaypointMove::polar_plus, 0.0).has_value());
  EXPECT_FALSE(selector.request(WaypointMove::polar_plus, 7999.999).has_value());
  EXPECT_EQ(selector.current(), (WaypointIndex{2, 3}));
  const auto first = selector.request(WaypointMove::polar_plus, 8000.0);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, (WaypointIndex{3, 3}));
  EXPECT_EQ(selector.previous(), (WaypointIndex{2, 3}));
  EXPECT_EQ(selector.last_change_time_s(), 8000.0);
  // Decision steps of 2000 s: the next three requests are ignored, the fourth is taken.
  for (const double t : {10000.0, 12000.0, 14000.0}) {
    EXPECT_FALSE(selector.request(WaypointMove::azimuth_minus, t).has_value()) << t;
  }
  EXPECT_TRUE(selector.request(WaypointMove::azimuth_minus, 16000.0).has_value());
  EXPECT_EQ(selector.current(), (WaypointIndex{3, 2}));
  EXPECT_EQ(selector.previous(), (WaypointIndex{3, 3}));
}

// ---------------------------------------------------------------- waypoint control, eqs. 7–8

TEST(WaypointControl, ConvergesToTheNeighbourWaypointWithinAboutTwoHours) {
  const HillDynamics dynamics;  // full Table 6 dynamics
  WaypointController controller(dynamics);
  const WaypointIndex from{2, 2}, to = apply_waypoint_move(from, WaypointMove::polar_plus);
  const Eigen::Vector3d r_ref = waypoint_hill_position_m(to);
  controller.set_reference(r_ref);
  HillState x = make_state(waypoint_hill_position_m(from), Eigen::Vector3d::Zero());
  const double initial_error = (x.head<3>() - r_ref).norm();
  const double dt = 0.5;  // zero-order-hold control step (K2 = 1 s⁻¹ needs ≪ 2 s)
  double previous_error = initial_error, error_at_two_hours = 0.0;
  bool monotone = true;
  for (int k = 0; k < 80000; ++k) {  // 40,000 s ≈ 20 slow time constants
    const double t = k * dt;
    const Eigen::Vector3d u = controller.command(t, x);
    controller.record(u, dt);
    x = dynamics.rk4_step(t, x, u, dt);
    if ((k + 1) % 200 == 0) {  // every 100 s
      const double error = (x.head<3>() - r_ref).norm();
      if (error > previous_error + 1e-9 && t > 100.0 && error > 0.05) monotone = false;
      previous_error = error;
    }
    if (k + 1 == 14400) error_at_two_hours = (x.head<3>() - r_ref).norm();
  }
  // Closed loop Δr̈ = f(x_ref) − K1Δr − K2Δṙ: slow pole s1 = (−K2 + √(K2² − 4K1))/2 ≈ −5.0e-4 s⁻¹,
  // so after 2 h the error is ≈ e^{s1 t} ≈ 2.7 % of the initial one; at the end it has settled
  // on the offset Δr = K1⁻¹ f(x_ref), f ≈ −μ r_ref/|r_ref|³ (SRP, tidal, frame terms < 1 %).
  const double s1 = (-1.0 + std::sqrt(1.0 - 4.0 * 5e-4)) / 2.0;
  const Eigen::Vector3d offset = -kMuAst * r_ref / std::pow(r_ref.norm(), 3) / 5e-4;
  const Eigen::Vector3d final_error = x.head<3>() - r_ref;
  std::printf(
      "[ metric ] waypoint move %.1f m: error after 2 h %.2f m (e^{s1 t}·e0 = %.2f m), "
      "final offset %.4f m (K1⁻¹ f(x_ref) = %.4f m), ΔV %.4f m/s\n",
      initial_error, error_at_two_hours, initial_error * std::exp(s1 * 7200.0), final_error.norm(),
      offset.norm(), controller.delta_v_used_m_s());
  EXPECT_TRUE(monotone);
  EXPECT_NEAR(error_at_two_hours, initial_error * std::exp(s1 * 7200.0), 0.05 * error_at_two_hours);
  EXPECT_LT(error_at_two_hours, 0.05 * initial_error);
  EXPECT_LT((final_error - offset).norm(), 0.02 * offset.norm());
  EXPECT_LT(x.tail<3>().norm(), 1e-6);
  EXPECT_LT(controller.delta_v_used_m_s(), 40.0);
}

TEST(WaypointControl, DeltaVEqualsTheAnalyticIntegralOfTheControlMagnitude) {
  // With f ≈ 0 (a vanishing μ, no sun, no SRP, no rotation) eq. 7 gives the linear closed loop
  // ë = −K1 e − K2 ė. From e(0) = −D, ė(0) = 0 along one axis: e = c1 e^{s1 t} + c2 e^{s2 t},
  // c1 = −D s2/(s2 − s1), c2 = D s1/(s2 − s1), u = ë changes sign once, at
  // t* = ln(s2/s1)/(s1 − s2), so ∫|u| dt = 2 |ė(t*)|.
  HillDynamicsParameters p;
  p.asteroid_mu_m3_s2 = 1e-30;
  p.sun_gravity = false;
  p.solar_radiation_pressure = false;
  p.frame_rotation = false;
  const HillDynamics dynamics(AsteroidOrbit{}, p);
  WaypointController controller(dynamics);
  const Eigen::Vector3d r_ref(750.0, 0.0, 0.0);
  const double distance = 100.0;
  controller.set_reference(r_ref);
  HillState x = make_state(r_ref - distance * Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero());
  const double k1 = 5e-4, k2 = 1.0;
  const double s1 = (-k2 + std::sqrt(k2 * k2 - 4 * k1)) / 2,
               s2 = (-k2 - std::sqrt(k2 * k2 - 4 * k1)) / 2;
  const double c1 = -distance * s2 / (s2 - s1), c2 = distance * s1 / (s2 - s1);
  const double t_star = std::log(s2 / s1) / (s1 - s2);
  const double delta_v_analytic =
      2.0 * std::abs(c1 * s1 * std::exp(s1 * t_star) + c2 * s2 * std::exp(s2 * t_star));
  const double dt = 0.05;
  double integral_by_hand = 0.0;
  for (int k = 0; k < 400000; ++k) {  // 20,000 s ≈ 10 slow time constants
    const Eigen::Vector3d u = controller.command(k * dt, x);
    controller.record(u, dt);
    integral_by_hand += u.norm() * dt;
    x = dynamics.rk4_step(k * dt, x, u, dt);
  }
  std::printf("[ metric ] ΔV of a %.0f m move: accounted %.6f m/s, analytic ∫|u|dt %.6f m/s\n",
              distance, controller.delta_v_used_m_s(), delta_v_analytic);
  EXPECT_NEAR(controller.delta_v_used_m_s(), delta_v_analytic, 2e-3 * delta_v_analytic);
  EXPECT_NEAR(controller.delta_v_used_m_s(), integral_by_hand, 1e-12);
  EXPECT_NEAR(controller.delta_v_remaining_m_s(), 40.0 - controller.delta_v_used_m_s(), 1e-12);
  EXPECT_FALSE(controller.budget_exhausted());
}

TEST(WaypointControl, DeadBandDropsFeedbackOnErrorsWithinIt) {
  const HillDynamics dynamics;
  WaypointControlParameters p;
  p.position_dead_band_m = 5.0;  // Table 2 1σ, as the paper does for noisy measurements
  p.velocity_dead_band_m_s = 0.001;
  WaypointController controller(dynamics, p);
  const Eigen::Vector3d r_ref(0.0, 750.0, 0.0);
  controller.set_reference(r_ref);
  const double t = 1000.0;
  const auto gravity_difference = [&](const HillState& x) {
    HillState ref = make_state(r_ref, Eigen::Vector3d::Zero());
    return Eigen::Vector3d(
        -(dynamics.natural_acceleration(t, x) - dynamics.natural_acceleration(t, ref)));
  };
  // Inside both bands: only the f(x) − f(x_ref) term of eq. 7 remains.
  const HillState inside =
      make_state(r_ref + Eigen::Vector3d(3.0, -2.0, 1.0), Eigen::Vector3d(4e-4, 0, 0));
  EXPECT_LT((controller.command(t, inside) - gravity_difference(inside)).norm(), 1e-18);
  // Outside the position band the dead zone passes the error beyond it: K1 (6 − 5) m along x,
  // and the velocity error 3e-3 m/s beyond its 1e-3 band, K2 · 2e-3 m/s along y.
  const HillState outside =
      make_state(r_ref + Eigen::Vector3d(6.0, 0.0, 0.0), Eigen::Vector3d(0.0, 3e-3, 0.0));
  const Eigen::Vector3d want = gravity_difference(outside) - 5e-4 * Eigen::Vector3d(1.0, 0.0, 0.0) -
                               Eigen::Vector3d(0.0, 2e-3, 0.0);
  EXPECT_LT((controller.command(t, outside) - want).norm(), 1e-15);
  // Continuous at the edge: the feedback just past the band is K1 times the excess, not K1 · 5 m
  // (a threshold there made the control chatter on noisy estimates and tripled Table 7's ΔV).
  const HillState edge =
      make_state(r_ref + Eigen::Vector3d(0.0, 0.0, 5.0 + 1e-6), Eigen::Vector3d::Zero());
  EXPECT_LT((controller.command(t, edge) - gravity_difference(edge)).norm(), 5e-4 * 1e-6 * 1.001);
  EXPECT_EQ(dead_zone(Eigen::Vector3d(0.0, 0.0, -2.0), 2.0), Eigen::Vector3d::Zero());
  EXPECT_LT(
      (dead_zone(Eigen::Vector3d(3.0, 0.0, -4.0), 1.0) - Eigen::Vector3d(2.4, 0.0, -3.2)).norm(),
      1e-15);
  // No allocation in a control step.
  const std::uint64_t before = heap_allocation_count();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 100; ++k) sum += controller.command(t + k, outside);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
  EXPECT_TRUE(sum.allFinite());
}

// ---------------------------------------------------------------- measurement errors, Table 2

// Autocorrelation of the second-order Gauss–Markov process (Brown & Hwang, Sec. 2.9):
// R(τ) = s² e^{−aτ}(cos aτ + sin aτ), a = ω0/√2.
double gm2_autocorrelation(double sigma, double omega0, double lag) {
  const double a = omega0 / std::numbers::sqrt2;
  return sigma * sigma * std::exp(-a * lag) * (std::cos(a * lag) + std::sin(a * lag));
}

TEST(NavMeasurementErrors, StationaryStatisticsMatchTheParameters) {
  // Table 2 σ and walk bounds; ω0 raised from the default so that a short seeded run holds many
  // correlation times (the statistics being checked do not depend on ω0 otherwise).
  NavErrorParameters p;
  p.walk_natural_frequency_rad_s = 0.02;  // 1/a ≈ 71 s
  const double dt = 10.0;
  const int steps = 200000;
  NavMeasurementErrorModel model(p, derive_stream_seed(42, nav_measurement_stream));
  const int lag_steps = 7;  // τ = 70 s ≈ 1/a
  HillState sum_total = HillState::Zero(), sum_sq_total = HillState::Zero();
  HillState sum_sq_walk = HillState::Zero(), sum_sq_white = HillState::Zero();
  HillState sum_lag_walk = HillState::Zero(), sum_lag1_white = HillState::Zero();
  // Ring of the last lag_steps walks: slot k % lag_steps holds b_{k − lag_steps} at step k.
  std::vector<HillState> walk_history(lag_steps, HillState::Zero());
  HillState previous_white = HillState::Zero();
  for (int k = 0; k < steps; ++k) {
    const HillState e = model.sample(dt);
    const HillState b = model.walk();
    const HillState w = model.white();
    EXPECT_LT((e - b - w).norm(), 1e-15 * (1 + e.norm()));
    sum_total += e;
    sum_sq_total += e.cwiseProduct(e);
    sum_sq_walk += b.cwiseProduct(b);
    sum_sq_white += w.cwiseProduct(w);
    if (k > 0) sum_lag1_white += w.cwiseProduct(previous_white);
    if (k >= lag_steps) sum_lag_walk += b.cwiseProduct(walk_history[k % lag_steps]);
    walk_history[k % lag_steps] = b;
    previous_white = w;
  }
  const HillState white_sigma = (HillState() << 5, 5, 5, 1e-3, 1e-3, 1e-3).finished();
  const HillState walk_sigma = (HillState() << 1, 1, 1, 1e-3, 1e-3, 1e-3).finished() / 3.0;
  double worst_total = 0, worst_walk = 0, worst_white = 0, worst_corr = 0;
  for (int i = 0; i < 6; ++i) {
    const double var_total = sum_sq_total[i] / steps;
    const double want_total = white_sigma[i] * white_sigma[i] + walk_sigma[i] * walk_sigma[i];
    worst_total = std::max(worst_total, std::abs(var_total / want_total - 1));
    worst_walk = std::max(worst_walk,
                          std::abs(sum_sq_walk[i] / steps / (walk_sigma[i] * walk_sigma[i]) - 1));
    worst_white = std::max(
        worst_white, std::abs(sum_sq_white[i] / steps / (white_sigma[i] * white_sigma[i]) - 1));
    // Mean zero within 4 standard errors: σ/√N for the white part, s √(2/(a T)) for the walk
    // (its correlation integrates to 1/a over the run length T).
    const double a = 0.02 / std::numbers::sqrt2;
    const double standard_error = white_sigma[i] / std::sqrt(double(steps)) +
                                  walk_sigma[i] * std::sqrt(2.0 / (a * steps * dt));
    EXPECT_LT(std::abs(sum_total[i] / steps), 4.0 * standard_error) << i;
    const double corr = sum_lag_walk[i] / (steps - lag_steps);
    const double want_corr = gm2_autocorrelation(walk_sigma[i], 0.02, lag_steps * dt);
    worst_corr = std::max(worst_corr, std::abs(corr - want_corr) / (walk_sigma[i] * walk_sigma[i]));
    // The white part is uncorrelated from one sample to the next.
    EXPECT_LT(std::abs(sum_lag1_white[i] / (steps - 1)) / (white_sigma[i] * white_sigma[i]), 0.01);
  }
  std::printf(
      "[ metric ] Gauss-Markov (%d samples): var rel err total %.3f, walk %.3f, white %.3f; "
      "walk R(70 s)/s² err %.3f (want %.3f)\n",
      steps, worst_total, worst_walk, worst_white, worst_corr,
      gm2_autocorrelation(1.0, 0.02, 70.0));
  EXPECT_LT(worst_total, 0.02);
  EXPECT_LT(worst_walk, 0.05);
  EXPECT_LT(worst_white, 0.02);
  EXPECT_LT(worst_corr, 0.05);
  // R handed to the EKF is the white covariance, and the walk stays within its Table 2 bound
  // (its 3σ) nearly all of the time.
  EXPECT_EQ(model.white_noise_covariance().diagonal(), white_sigma.cwiseProduct(white_sigma));
}

TEST(NavMeasurementErrors, DefaultWalkStaysWithinItsBoundsAndRunsAreSeeded) {
  NavMeasurementErrorModel a(NavErrorParameters{}, 7), b(NavErrorParameters{}, 7),
      c(NavErrorParameters{}, 8);
  long outside = 0, samples = 0;
  bool same_ab = true, same_ac = true;
  for (int k = 0; k < 50000; ++k) {
    const HillState ea = a.sample(10.0), eb = b.sample(10.0), ec = c.sample(10.0);
    same_ab = same_ab && (ea == eb);
    same_ac = same_ac && (ea == ec);
    const HillState walk = a.walk();
    for (int i = 0; i < 6; ++i) {
      const double bound = i < 3 ? 1.0 : 1e-3;  // Table 2 walk bounds
      outside += std::abs(walk[i]) > bound;
      ++samples;
    }
  }
  EXPECT_TRUE(same_ab);
  EXPECT_FALSE(same_ac);
  // 3σ: 0.27 % outside for a Gaussian; allow for the long correlation time of the default walk.
  EXPECT_LT(static_cast<double>(outside) / samples, 0.02);
  const std::uint64_t before = heap_allocation_count();
  for (int k = 0; k < 100; ++k) (void)a.sample(10.0);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
}

}  // namespace
}  // namespace corvus::sim::small_body
