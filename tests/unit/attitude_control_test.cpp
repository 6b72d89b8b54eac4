// Closed-loop attitude control (MRP feedback + reaction wheels), guidance, momentum dumping and
// power models, checked against closed-form geometry and conservation of impulse and energy.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "sim/attitude/attitude_error.hpp"
#include "sim/attitude/guidance.hpp"
#include "sim/attitude/momentum_dumping.hpp"
#include "sim/attitude/mrp.hpp"
#include "sim/attitude/mrp_feedback.hpp"
#include "sim/attitude/reaction_wheels.hpp"
#include "sim/attitude/rigid_body_wheels.hpp"
#include "sim/power.hpp"

namespace corvus::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMuEarth = 3.986004418e14;  // m^3/s^2
constexpr double kControlPeriodS = 1.0;
constexpr double kDynamicsStepS = 0.5;

const ReactionWheelParams kWheels{0.0796, 0.2, 3000.0 * 2.0 * kPi / 60.0, 5.0, 0.8};
const MrpFeedbackGains kGains{7.0, 35.0};

Eigen::Matrix3d spacecraft_inertia() {
  return box_inertia_kg_m2(330.0, Eigen::Vector3d(1.38, 1.04, 1.58));
}

struct ControlLog {
  double max_abs_wheel_speed = 0.0;
  double max_abs_motor_torque = 0.0;
  bool saturated = false;
};

// One control period: feedback torque computed at the period start, wheel torque limited and held
// (zero-order hold) over two RK4 dynamics steps.
void control_period(const RigidBodyWithWheels& body, AttitudeState& state,
                    const AttitudeReference& reference, const Eigen::Vector3d& external_torque_b,
                    const Eigen::Vector3d& known_external_torque_b, ControlLog& log) {
  const AttitudeTrackingError error =
      attitude_tracking_error(state.sigma_bn, state.omega_bn_b_rad_s, reference);
  const Eigen::Vector3d l_r =
      mrp_feedback_control_torque(error, state.omega_bn_b_rad_s, body.inertia(),
                                  body.wheel_momentum_b(state), known_external_torque_b, kGains);
  const Eigen::Vector3d u_cmd = wheel_motor_torque_min_norm(l_r);
  const Eigen::Vector3d u = limit_wheel_torque(u_cmd, state.wheel_speed_rad_s, kWheels);
  log.saturated = log.saturated || (u - u_cmd).norm() > 0.0;
  log.max_abs_motor_torque = std::max(log.max_abs_motor_torque, u.cwiseAbs().maxCoeff());
  for (double t = 0.0; t < kControlPeriodS - 1e-9; t += kDynamicsStepS) {
    body.step(state, u, external_torque_b, kDynamicsStepS);
  }
  log.max_abs_wheel_speed =
      std::max(log.max_abs_wheel_speed, state.wheel_speed_rad_s.cwiseAbs().maxCoeff());
}

// Keplerian orbit with elements a, e, inclination, RAAN, argument of periapsis (Kepler's equation
// solved by Newton iteration); time from periapsis.
struct Orbit {
  double a_m;
  double e;
  Eigen::Matrix3d perifocal_to_inertial;

  Orbit(double a, double ecc, double inc, double raan, double argp)
      : a_m(a),
        e(ecc),
        perifocal_to_inertial((Eigen::AngleAxisd(raan, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(inc, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(argp, Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix()) {}

  void state(double t, Eigen::Vector3d& r, Eigen::Vector3d& v) const {
    const double n = std::sqrt(kMuEarth / (a_m * a_m * a_m));
    const double m = n * t;
    double ea = m;
    for (int i = 0; i < 30; ++i) ea -= (ea - e * std::sin(ea) - m) / (1.0 - e * std::cos(ea));
    const double b = a_m * std::sqrt(1.0 - e * e);
    const Eigen::Vector3d r_p(a_m * (std::cos(ea) - e), b * std::sin(ea), 0.0);
    const double ea_dot = n / (1.0 - e * std::cos(ea));
    const Eigen::Vector3d v_p(-a_m * std::sin(ea) * ea_dot, b * std::cos(ea) * ea_dot, 0.0);
    r = perifocal_to_inertial * r_p;
    v = perifocal_to_inertial * v_p;
  }
};

// ---------------------------------------------------------------------------------------------
// Reaction wheels.

TEST(ReactionWheels, TorqueClippedAndSpeedLimited) {
  const double w_max = kWheels.max_speed_rad_s;
  const Eigen::Vector3d u = limit_wheel_torque(Eigen::Vector3d(0.5, -0.5, 0.1),
                                               Eigen::Vector3d(0.0, 10.0, -5.0), kWheels);
  EXPECT_EQ(u, Eigen::Vector3d(0.2, -0.2, 0.1));
  // At the limit: spinning up is refused, slowing down is allowed.
  const Eigen::Vector3d at_limit(w_max, -w_max, 1.01 * w_max);
  EXPECT_EQ(limit_wheel_torque(Eigen::Vector3d(0.1, -0.1, 0.3), at_limit, kWheels),
            Eigen::Vector3d(0.0, 0.0, 0.0));
  EXPECT_EQ(limit_wheel_torque(Eigen::Vector3d(-0.1, 0.1, -0.3), at_limit, kWheels),
            Eigen::Vector3d(-0.1, 0.1, -0.2));
  // Just below the limit spin-up is still allowed.
  EXPECT_EQ(limit_wheel_torque(Eigen::Vector3d(0.1, 0.0, 0.0),
                               Eigen::Vector3d(w_max * (1.0 - 1e-12), 0.0, 0.0), kWheels),
            Eigen::Vector3d(0.1, 0.0, 0.0));
}

TEST(ReactionWheels, PowerWithoutRegeneration) {
  // 3 x 5 W base; wheel 1 accelerating: 100 rad/s * 0.1 N m / 0.8; wheel 2 braking: base only.
  EXPECT_DOUBLE_EQ(
      wheel_power_w(Eigen::Vector3d(100.0, 200.0, 0.0), Eigen::Vector3d(0.1, -0.2, 0.2), kWheels),
      15.0 + 10.0 / 0.8);
  EXPECT_DOUBLE_EQ(wheel_power_w(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kWheels), 15.0);
}

TEST(ReactionWheels, ScaledCommandKeepsItsDirection) {
  const Eigen::Vector3d command(0.5, -0.25, 0.1);
  const Eigen::Vector3d u = scale_to_torque_limit(command, 0.2);
  EXPECT_NEAR(u.cwiseAbs().maxCoeff(), 0.2, 1e-15);
  EXPECT_LT(u.cross(command).norm(), 1e-15);
  EXPECT_GT(u.dot(command), 0.0);
  EXPECT_NEAR(u[1], -0.1, 1e-15);  // 0.25 * 0.2 / 0.5
  EXPECT_NEAR(u[2], 0.04, 1e-15);
  // Within the limit the command is untouched.
  EXPECT_EQ(scale_to_torque_limit(Eigen::Vector3d(0.2, -0.1, 0.0), 0.2),
            Eigen::Vector3d(0.2, -0.1, 0.0));
  // Per-wheel clipping of the same command is a cube corner's direction instead.
  const Eigen::Vector3d clipped = limit_wheel_torque(command, Eigen::Vector3d::Zero(), kWheels);
  EXPECT_GT(std::acos(clipped.normalized().dot(command.normalized())), 0.3);
}

// Near-half-turn slews with the momentum the small_body wheels can hold (the speeds of the Table 8
// failure, -105/-228/-163 rad/s, about 24 N m s; the authors' HR16 wheels, 6000 rpm), stepped as
// the small_body sim steps them: the feedback at 1-s control periods held over one 1-s RK4 step.
struct HalfTurnSlews {
  int limit_cycles = 0;               ///< starts still beyond |sigma_BR| 0.9 after 2000 s
  double longest_to_tolerance_s = 0;  ///< the slowest start to reach |sigma_BR| < 0.1
  double max_momentum_drift = 0.0;    ///< max |H_N(t) - H_N(0)| / |H_N(0)|
};

HalfTurnSlews half_turn_slews(bool keep_direction) {
  const ReactionWheelParams wheels{0.0796, 0.2, 6000.0 * 2.0 * kPi / 60.0, 0.4, 0.5};
  const RigidBodyWithWheels body(spacecraft_inertia(), wheels);
  const AttitudeReference ref{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                              Eigen::Vector3d::Zero()};
  constexpr int kStarts = 100;
  HalfTurnSlews out;
  for (int i = 0; i < kStarts; ++i) {
    // Rotation axes on a Fibonacci lattice, each start 179 deg from the reference, at rest.
    const double z = 1.0 - (2.0 * i + 1.0) / kStarts;
    const double phi = i * kPi * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d axis(std::sqrt(1.0 - z * z) * std::cos(phi),
                               std::sqrt(1.0 - z * z) * std::sin(phi), z);
    AttitudeState state{axis * std::tan(179.0 * kPi / 180.0 / 4.0), Eigen::Vector3d::Zero(),
                        Eigen::Vector3d(-105.0, -228.0, -163.0)};
    const Eigen::Vector3d h_n0 = body.total_angular_momentum_n(state);
    double reached_s = -1.0;
    double sigma_norm = 1.0;
    for (int k = 0; k < 2000; ++k) {
      const AttitudeTrackingError error =
          attitude_tracking_error(state.sigma_bn, state.omega_bn_b_rad_s, ref);
      sigma_norm = error.sigma_br.norm();
      if (reached_s < 0.0 && sigma_norm < 0.1) reached_s = k;
      const Eigen::Vector3d command = wheel_motor_torque_min_norm(mrp_feedback_control_torque(
          error, state.omega_bn_b_rad_s, body.inertia(), body.wheel_momentum_b(state),
          Eigen::Vector3d::Zero(), kGains));
      const Eigen::Vector3d u = limit_wheel_torque(
          keep_direction ? scale_to_torque_limit(command, wheels.max_torque_n_m) : command,
          state.wheel_speed_rad_s, wheels);
      body.step(state, u, Eigen::Vector3d::Zero(), 1.0);
      out.max_momentum_drift =
          std::max(out.max_momentum_drift,
                   (body.total_angular_momentum_n(state) - h_n0).norm() / h_n0.norm());
    }
    if (sigma_norm > 0.9) ++out.limit_cycles;
    out.longest_to_tolerance_s =
        std::max(out.longest_to_tolerance_s, reached_s < 0.0 ? 1e9 : reached_s);
  }
  return out;
}

TEST(ClosedLoop, HalfTurnWithStoredMomentumNeedsTheCommandsDirection) {
  // Per-wheel clipping: the feedback's cube-corner torque and the gyroscopic torque w x h (up to
  // ~0.6 N m at the rates the slew reaches, three times the limit) hold some starts near 180 deg
  // for the whole 2000-s mode step (2 of these 100; seed 1000 of Table 8 met one and emptied the
  // battery). Scaled commands bring every start inside the imaging tolerance well within a step.
  const HalfTurnSlews clipped = half_turn_slews(false);
  const HalfTurnSlews scaled = half_turn_slews(true);
  EXPECT_GE(clipped.limit_cycles, 1);
  EXPECT_EQ(scaled.limit_cycles, 0);
  EXPECT_LT(scaled.longest_to_tolerance_s, 1000.0);
  // Internal torques only: H_N is conserved up to RK4 truncation at the 1-s step (measured 6e-5;
  // 3e-6 with two 0.5-s steps, the fourth-order ratio).
  EXPECT_LT(scaled.max_momentum_drift, 1e-4);
  EXPECT_LT(clipped.max_momentum_drift, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Guidance and tracking error.

TEST(Guidance, HillFrameOfCircularOrbit) {
  const Orbit orbit(7.0e6, 0.0, 0.9, 0.5, 0.0);
  Eigen::Vector3d r;
  Eigen::Vector3d v;
  orbit.state(1234.0, r, v);
  const AttitudeReference ref = hill_pointing(r, v);
  const Eigen::Matrix3d rn = mrp_to_dcm(ref.sigma_rn);
  EXPECT_LT((rn * r - Eigen::Vector3d(r.norm(), 0.0, 0.0)).norm(), 1e-8);
  EXPECT_LT((rn * v - Eigen::Vector3d(0.0, v.norm(), 0.0)).norm(), 1e-11);
  const double n = std::sqrt(kMuEarth / std::pow(7.0e6, 3));
  EXPECT_LT((rn * ref.omega_rn_n_rad_s - Eigen::Vector3d(0.0, 0.0, n)).norm(), 1e-17);
  EXPECT_LT(ref.domega_rn_n_rad_s2.norm(), 1e-20);
}

TEST(Guidance, HillFrameRatesMatchFiniteDifferencesOnEllipticOrbit) {
  const Orbit orbit(7.5e6, 0.1, 0.9, 0.5, 1.1);
  const double t = 1000.0;
  const double h = 0.05;  // central differences: truncation ~ (w h)^2 / 6 ~ 4e-10 relative
  Eigen::Vector3d r;
  Eigen::Vector3d v;
  AttitudeReference refs[3];
  for (int k = -1; k <= 1; ++k) {
    orbit.state(t + k * h, r, v);
    refs[k + 1] = hill_pointing(r, v);
  }
  // [RN]' = -[w~][RN] with w in R components, so [w~]_N = -[RN]^T [RN]'.
  const Eigen::Matrix3d rn = mrp_to_dcm(refs[1].sigma_rn);
  const Eigen::Matrix3d rn_dot =
      (mrp_to_dcm(refs[2].sigma_rn) - mrp_to_dcm(refs[0].sigma_rn)) / (2 * h);
  const Eigen::Matrix3d w_skew_n = -rn.transpose() * rn_dot;
  const Eigen::Vector3d w_fd(w_skew_n(2, 1), w_skew_n(0, 2), w_skew_n(1, 0));
  const Eigen::Vector3d& w = refs[1].omega_rn_n_rad_s;
  EXPECT_LT((w_fd - w).norm(), 1e-8 * w.norm());
  const Eigen::Vector3d dw_fd = (refs[2].omega_rn_n_rad_s - refs[0].omega_rn_n_rad_s) / (2 * h);
  EXPECT_GT(refs[1].domega_rn_n_rad_s2.norm(), 1e-8);
  EXPECT_LT((dw_fd - refs[1].domega_rn_n_rad_s2).norm(), 1e-6 * dw_fd.norm());
}

TEST(Guidance, AlignBodyAxesTriad) {
  const Eigen::Vector3d sun = Eigen::Vector3d(0.3, -0.7, 0.4).normalized();
  const Eigen::Vector3d secondary_n = Eigen::Vector3d(0.1, 0.2, 1.0);
  const Eigen::Vector3d normal_b(0.0, 0.0, -1.0);
  const Eigen::Vector3d secondary_b(1.0, 0.0, 0.0);
  for (const double s : {1.0, -1.0}) {  // sun and anti-sun pointing
    const AttitudeReference ref = align_body_axes(s * sun, normal_b, secondary_n, secondary_b);
    const Eigen::Matrix3d rn = mrp_to_dcm(ref.sigma_rn);
    EXPECT_LT((rn * (s * sun) - normal_b).norm(), 1e-14);
    // Best achievable secondary alignment with orthogonal body axes: cos = sin(angle(p, s)).
    const Eigen::Vector3d sec_unit = secondary_n.normalized();
    const double best = std::sqrt(1.0 - std::pow(sun.dot(sec_unit), 2));
    EXPECT_NEAR((rn.transpose() * secondary_b).dot(sec_unit), best, 1e-14);
    EXPECT_EQ(ref.omega_rn_n_rad_s, Eigen::Vector3d::Zero());
    EXPECT_EQ(ref.domega_rn_n_rad_s2, Eigen::Vector3d::Zero());
  }
  // Secondary parallel (or nearly) to primary: falls back, primary still exact.
  for (const double eps : {0.0, 1e-12, 1e-8}) {
    const Eigen::Vector3d sec = sun + eps * Eigen::Vector3d(0.0, 1.0, 0.0);
    const AttitudeReference ref = align_body_axes(sun, normal_b, sec, secondary_b);
    ASSERT_TRUE(ref.sigma_rn.allFinite());
    const Eigen::Matrix3d rn = mrp_to_dcm(ref.sigma_rn);
    EXPECT_LT((rn * sun - normal_b).norm(), 1e-14) << eps;
  }
  // Degenerate body axes (secondary body axis along the primary one).
  const AttitudeReference ref = align_body_axes(sun, normal_b, secondary_n, 2.0 * normal_b);
  ASSERT_TRUE(ref.sigma_rn.allFinite());
  EXPECT_LT((mrp_to_dcm(ref.sigma_rn) * sun - normal_b).norm(), 1e-14);
}

TEST(Guidance, LocationPointingPutsBoresightOnTarget) {
  const Eigen::Vector3d sc(7.0e6, 1.0e5, -2.0e5);
  const Eigen::Vector3d target(6.37e6, 3.0e5, 1.0e5);
  const Eigen::Vector3d boresight_b(0.0, 0.0, 1.0);
  const AttitudeReference ref = location_pointing(sc, target, boresight_b, Eigen::Vector3d::UnitZ(),
                                                  Eigen::Vector3d::UnitX());
  const Eigen::Vector3d los_n = (target - sc).normalized();
  EXPECT_LT((mrp_to_dcm(ref.sigma_rn) * los_n - boresight_b).norm(), 1e-14);
}

TEST(AttitudeError, MatchesDcmDefinition) {
  const Eigen::Vector3d sigma_bn(0.2, -0.5, 0.4);
  const Eigen::Vector3d omega_bn_b(0.01, 0.02, -0.03);
  const AttitudeReference ref{Eigen::Vector3d(-0.3, 0.1, 0.6), Eigen::Vector3d(1e-3, -2e-3, 3e-3),
                              Eigen::Vector3d(1e-6, 2e-6, -1e-6)};
  const AttitudeTrackingError err = attitude_tracking_error(sigma_bn, omega_bn_b, ref);
  const Eigen::Matrix3d bn = mrp_to_dcm(sigma_bn);
  const Eigen::Matrix3d br = bn * mrp_to_dcm(ref.sigma_rn).transpose();
  EXPECT_LT((mrp_to_dcm(err.sigma_br) - br).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LE(err.sigma_br.norm(), 1.0);
  EXPECT_LT((err.omega_rn_b_rad_s - bn * ref.omega_rn_n_rad_s).norm(), 1e-18);
  EXPECT_LT((err.omega_br_b_rad_s - (omega_bn_b - bn * ref.omega_rn_n_rad_s)).norm(), 1e-18);
  EXPECT_LT((err.domega_rn_b_rad_s2 - bn * ref.domega_rn_n_rad_s2).norm(), 1e-21);
}

TEST(MrpFeedback, ReducesToPdForInertialReference) {
  AttitudeTrackingError err{Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(0.01, 0.0, -0.02),
                            Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const Eigen::Vector3d l(0.001, 0.002, 0.003);
  const Eigen::Vector3d l_r = mrp_feedback_control_torque(
      err, err.omega_br_b_rad_s, spacecraft_inertia(), Eigen::Vector3d(1.0, 2.0, 3.0), l, kGains);
  const Eigen::Vector3d expected = -7.0 * err.sigma_br - 35.0 * err.omega_br_b_rad_s - l;
  EXPECT_LT((l_r - expected).norm(), 1e-15);
  EXPECT_EQ(wheel_motor_torque_min_norm(l_r), -l_r);
}

// ---------------------------------------------------------------------------------------------
// Closed loop.

TEST(ClosedLoop, LargeSlewToInertialReferenceConverges) {
  const RigidBodyWithWheels body(spacecraft_inertia(), kWheels);
  AttitudeState state{Eigen::Vector3d(0.5, -0.4, 0.3), Eigen::Vector3d(0.01, -0.01, 0.01),
                      Eigen::Vector3d::Zero()};
  const AttitudeReference ref{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                              Eigen::Vector3d::Zero()};
  ControlLog log;
  const Eigen::Vector3d h_n0 = body.total_angular_momentum_n(state);
  for (int k = 0; k < 1500; ++k) {
    control_period(body, state, ref, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), log);
  }
  const AttitudeTrackingError err =
      attitude_tracking_error(state.sigma_bn, state.omega_bn_b_rad_s, ref);
  EXPECT_LT(err.sigma_br.norm(), 1e-6);
  EXPECT_LT(state.omega_bn_b_rad_s.norm(), 1e-7);
  EXPECT_TRUE(log.saturated);  // the slew is torque limited
  EXPECT_LE(log.max_abs_motor_torque, kWheels.max_torque_n_m);
  EXPECT_LT(log.max_abs_wheel_speed, kWheels.max_speed_rad_s);
  // No external torque: the initial body momentum ends up in the wheels.
  // RK4 truncation at 0.5 s with slew rates up to 0.07 rad/s: the drift scales as dt^4
  // (7e-9 relative at 0.5 s, 4.4e-10 at 0.25 s, 2.7e-11 at 0.125 s).
  EXPECT_LT((body.total_angular_momentum_n(state) - h_n0).norm(), 2e-8 * h_n0.norm());
  // At rest at sigma_BN = 0, [BN] = [I3] and all of it sits in the wheels.
  EXPECT_LT((body.wheel_momentum_b(state) - h_n0).norm(), 2e-8 * h_n0.norm());
}

void hill_tracking(double ecc, double& sigma_err, double& omega_err) {
  const Orbit orbit(7.0e6, ecc, 0.9, 0.5, 1.1);
  const RigidBodyWithWheels body(spacecraft_inertia(), kWheels);
  AttitudeState state{Eigen::Vector3d(0.5, -0.4, 0.3), Eigen::Vector3d(0.01, -0.01, 0.01),
                      Eigen::Vector3d::Zero()};
  ControlLog log;
  Eigen::Vector3d r;
  Eigen::Vector3d v;
  sigma_err = 0.0;
  omega_err = 0.0;
  for (int k = 0; k < 3000; ++k) {
    orbit.state(k * kControlPeriodS, r, v);
    const AttitudeReference ref = hill_pointing(r, v);
    if (k >= 1500) {
      const AttitudeTrackingError err =
          attitude_tracking_error(state.sigma_bn, state.omega_bn_b_rad_s, ref);
      sigma_err = std::max(sigma_err, err.sigma_br.norm());
      omega_err = std::max(omega_err, err.omega_br_b_rad_s.norm());
    }
    control_period(body, state, ref, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), log);
  }
  EXPECT_LT(log.max_abs_wheel_speed, kWheels.max_speed_rad_s);
}

TEST(ClosedLoop, HillPointingOnCircularOrbitConverges) {
  double sigma_err;
  double omega_err;
  hill_tracking(0.0, sigma_err, omega_err);
  EXPECT_LT(sigma_err, 1e-6);
  EXPECT_LT(omega_err, 1e-7);
}

TEST(ClosedLoop, HillPointingOnEllipticOrbitConverges) {
  // The reference accelerates (f'' != 0): the [I](w_r' - w x w_r) feed-forward must carry it.
  double sigma_err;
  double omega_err;
  hill_tracking(0.1, sigma_err, omega_err);
  EXPECT_LT(sigma_err, 1e-6);
  EXPECT_LT(omega_err, 1e-7);
}

// ---------------------------------------------------------------------------------------------
// Momentum dumping.

TEST(MomentumDumping, MomentumToDump) {
  const Eigen::Vector3d h(3.0, 0.0, 4.0);
  EXPECT_LT((momentum_to_dump(h, 1.0) - Eigen::Vector3d(-2.4, 0.0, -3.2)).norm(), 1e-15);
  EXPECT_EQ(momentum_to_dump(h, 5.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(momentum_to_dump(h, 6.0), Eigen::Vector3d::Zero());
}

TEST(MomentumDumping, DumperPulsesDeliverTheImpulse) {
  MomentumDumper dumper({0.1, 0.8});
  EXPECT_TRUE(dumper.done());
  dumper.start(Eigen::Vector3d(0.2, -0.05, 0.0));
  EXPECT_FALSE(dumper.done());
  // Axis 1: 0.08 N m s per period at most; axis 2 finished in one pulse of 0.5 s.
  const Eigen::Vector3d first = dumper.torque_over_period(1.0);
  EXPECT_DOUBLE_EQ(first.x(), 0.08);
  EXPECT_DOUBLE_EQ(first.y(), -0.05);
  EXPECT_EQ(first.z(), 0.0);
  const Eigen::Vector3d second = dumper.torque_over_period(1.0);
  EXPECT_DOUBLE_EQ(second.x(), 0.08);
  EXPECT_EQ(second.y(), 0.0);
  EXPECT_EQ(second.z(), 0.0);
  EXPECT_FALSE(dumper.done());
  EXPECT_DOUBLE_EQ(dumper.torque_over_period(1.0).x(), 0.04);
  EXPECT_TRUE(dumper.done());
  EXPECT_EQ(dumper.torque_over_period(1.0), Eigen::Vector3d::Zero());
  // On-time never exceeds the period; stop() abandons.
  dumper.start(Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(dumper.torque_over_period(0.5).x(), 0.1);
  EXPECT_DOUBLE_EQ(dumper.remaining_impulse_n_m_s().x(), 0.95);
  dumper.stop();
  EXPECT_TRUE(dumper.done());
}

TEST(MomentumDumping, ClosedLoopDumpReachesMinimumMomentum) {
  const RigidBodyWithWheels body(spacecraft_inertia(), kWheels);
  const AttitudeReference ref{Eigen::Vector3d(0.1, 0.2, -0.1), Eigen::Vector3d::Zero(),
                              Eigen::Vector3d::Zero()};
  AttitudeState state{ref.sigma_rn, Eigen::Vector3d::Zero(), Eigen::Vector3d(120.0, -90.0, 60.0)};
  const double h_min = 2.0;
  const ThrusterDumpParams thr{0.1, 0.8};
  const double max_pulse_impulse = thr.torque_per_axis_n_m * thr.max_on_time_per_period_s;
  const Eigen::Vector3d h0 = body.wheel_momentum_b(state);
  const Eigen::Vector3d delta_h = momentum_to_dump(h0, h_min);
  MomentumDumper dumper(thr);
  dumper.start(delta_h);
  Eigen::Vector3d delivered = Eigen::Vector3d::Zero();
  ControlLog log;
  double last_h = h0.norm();
  int periods = 0;
  while (!dumper.done()) {
    ASSERT_LT(++periods, 1000);
    const Eigen::Vector3d torque = dumper.torque_over_period(kControlPeriodS);
    EXPECT_LE(torque.cwiseAbs().maxCoeff(), max_pulse_impulse / kControlPeriodS + 1e-18);
    delivered += torque * kControlPeriodS;
    control_period(body, state, ref, torque, torque, log);
    const double h = body.wheel_momentum_b(state).norm();
    EXPECT_LT(h, last_h);
    last_h = h;
  }
  // Impulse delivered equals the requested Delta H.
  EXPECT_LT((delivered - delta_h).norm(), 1e-13);
  EXPECT_NEAR(delivered.norm(), h0.norm() - h_min, 1e-13);
  EXPECT_NEAR(body.wheel_momentum_b(state).norm(), h_min, max_pulse_impulse);
  // Attitude held during the dump (thruster torque fed forward to the wheels).
  EXPECT_LT(attitude_tracking_error(state.sigma_bn, state.omega_bn_b_rad_s, ref).sigma_br.norm(),
            1e-6);
  // Once the attitude has settled, the wheels hold h0 + Delta H exactly.
  for (int k = 0; k < 300; ++k) {
    control_period(body, state, ref, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), log);
  }
  EXPECT_LT((body.wheel_momentum_b(state) - (h0 + delta_h)).norm(), 1e-9);
  EXPECT_NEAR(body.wheel_momentum_b(state).norm(), h_min, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Power.

TEST(Power, SolarPanel) {
  const SolarPanelParams panel{2.0, 0.3, Eigen::Vector3d(0.0, 0.0, 1.0)};
  EXPECT_DOUBLE_EQ(solar_panel_power_w(panel, Eigen::Vector3d(0.0, 0.0, 1.0), 1361.0, 1.0),
                   1361.0 * 2.0 * 0.3);
  EXPECT_EQ(solar_panel_power_w(panel, Eigen::Vector3d(0.0, 0.0, -1.0), 1361.0, 1.0), 0.0);
  EXPECT_EQ(solar_panel_power_w(panel, Eigen::Vector3d(1.0, 0.0, 0.0), 1361.0, 1.0), 0.0);
  const Eigen::Vector3d at_60deg(std::sin(kPi / 3.0), 0.0, std::cos(kPi / 3.0));
  EXPECT_NEAR(solar_panel_power_w(panel, at_60deg, 1361.0, 1.0), 0.5 * 1361.0 * 2.0 * 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(solar_panel_power_w(panel, Eigen::Vector3d(0.0, 0.0, 1.0), 1361.0, 0.25),
                   0.25 * 1361.0 * 2.0 * 0.3);
  EXPECT_EQ(solar_panel_power_w(panel, Eigen::Vector3d(0.0, 0.0, 1.0), 1361.0, 0.0), 0.0);
}

TEST(Power, BatteryIntegratesAndClamps) {
  Battery battery(100.0, 50.0);
  EXPECT_EQ(battery.capacity_wh(), 100.0);
  EXPECT_EQ(battery.charge_wh(), 50.0);
  EXPECT_EQ(battery.charge_fraction(), 0.5);
  battery.apply_net_power(360.0, 100.0);  // +10 Wh
  EXPECT_DOUBLE_EQ(battery.charge_wh(), 60.0);
  battery.apply_net_power(-72.0, 1000.0);  // -20 Wh
  EXPECT_DOUBLE_EQ(battery.charge_wh(), 40.0);
  // 3600 steps of 1 s at 10 W: 10 Wh.
  for (int k = 0; k < 3600; ++k) battery.apply_net_power(10.0, 1.0);
  EXPECT_NEAR(battery.charge_wh(), 50.0, 1e-11);
  battery.apply_net_power(-1.0e6, 3600.0);
  EXPECT_EQ(battery.charge_wh(), 0.0);
  EXPECT_TRUE(battery.empty());
  battery.apply_net_power(-10.0, 1.0);
  EXPECT_EQ(battery.charge_wh(), 0.0);
  battery.apply_net_power(36.0, 100.0);  // +1 Wh from empty
  EXPECT_DOUBLE_EQ(battery.charge_wh(), 1.0);
  EXPECT_FALSE(battery.empty());
  battery.apply_net_power(1.0e6, 3600.0);
  EXPECT_EQ(battery.charge_wh(), 100.0);
  EXPECT_EQ(battery.charge_fraction(), 1.0);
  // Initial charge is clamped too.
  EXPECT_EQ(Battery(10.0, 20.0).charge_wh(), 10.0);
  EXPECT_EQ(Battery(10.0, -1.0).charge_wh(), 0.0);
}

}  // namespace
}  // namespace corvus::sim
