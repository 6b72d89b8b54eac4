// The small_body simulation (seed paper 001, Sec. II.C-II.M); see the header for the loops and
// the choices where the paper is silent.
#include "sim/scenarios/small_body_sim.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "sim/attitude/attitude_error.hpp"
#include "sim/attitude/guidance.hpp"
#include "sim/attitude/mrp.hpp"

namespace corvus::sim {
namespace {

using small_body::AsteroidOrbitState;
using small_body::HillState;
using small_body::PointingReference;

constexpr double kSecondsPerHour = 3600.0;

ReactionWheelParams checked_wheels(const ReactionWheelParams& w) {
  if (!(w.spin_inertia_kg_m2 > 0.0) || !(w.max_torque_n_m > 0.0) || !(w.max_speed_rad_s > 0.0))
    throw std::invalid_argument("small_body sim: wheel inertia, torque and speed must be > 0");
  return w;
}

small_body::WaypointControlParameters without_dead_band(small_body::WaypointControlParameters p) {
  p.position_dead_band_m = 0.0;
  p.velocity_dead_band_m_s = 0.0;
  return p;
}

int whole_ratio(double big, double small, const char* what) {
  const long n = std::lround(big / small);
  if (n < 1 || std::abs(big / small - static_cast<double>(n)) > 1e-9)
    throw std::invalid_argument(std::string("small_body sim: ") + what);
  return static_cast<int>(n);
}

// One classical RK4 step of eq. 1 with the control held (zero-order hold), the frame quantities
// (F, Ḟ, F̈, d) given at the start, middle and end of the step: the same arithmetic as
// HillDynamics::rk4_step, with each frame evaluated once instead of once per stage.
HillState rk4_hill(const small_body::HillDynamics& dynamics, const AsteroidOrbitState& start,
                   const AsteroidOrbitState& middle, const AsteroidOrbitState& end,
                   const HillState& x, const Eigen::Vector3d& control_m_s2, double h) {
  const HillState k1 = dynamics.derivative(start, x, control_m_s2);
  const HillState k2 = dynamics.derivative(middle, x + (0.5 * h) * k1, control_m_s2);
  const HillState k3 = dynamics.derivative(middle, x + (0.5 * h) * k2, control_m_s2);
  const HillState k4 = dynamics.derivative(end, x + h * k3, control_m_s2);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// F, Ḟ, F̈ and d of the Hill frame inside one decision step: the quadratic (Lagrange) interpolation
// of their exact values (Kepler's equation) at the start, middle and end of the step. The
// asteroid's orbit takes 1.2 years, so over a 4000-s step the interpolation error (a third
// derivative times T³) is below 1e-13 rad in F and 1e-14 of Ḟ and d — the rounding of Kepler's
// equation itself — and the step needs three Kepler solutions instead of three per second. At
// the end of the step the value is the exact one.
class FrameInterpolant {
 public:
  FrameInterpolant(const AsteroidOrbitState& start, const AsteroidOrbitState& middle,
                   const AsteroidOrbitState& end, double t0_s, double duration_s)
      : start_(start), middle_(middle), end_(end), t0_s_(t0_s), duration_s_(duration_s) {}

  AsteroidOrbitState at(double t_s) const {
    const double tau = (t_s - t0_s_) / duration_s_;
    const double w0 = (1.0 - tau) * (1.0 - 2.0 * tau);
    const double wm = 4.0 * tau * (1.0 - tau);
    const double w1 = tau * (2.0 * tau - 1.0);
    AsteroidOrbitState s = end_;
    s.true_anomaly_rad =
        w0 * start_.true_anomaly_rad + wm * middle_.true_anomaly_rad + w1 * end_.true_anomaly_rad;
    s.true_anomaly_rate_rad_s = w0 * start_.true_anomaly_rate_rad_s +
                                wm * middle_.true_anomaly_rate_rad_s +
                                w1 * end_.true_anomaly_rate_rad_s;
    s.true_anomaly_accel_rad_s2 = w0 * start_.true_anomaly_accel_rad_s2 +
                                  wm * middle_.true_anomaly_accel_rad_s2 +
                                  w1 * end_.true_anomaly_accel_rad_s2;
    s.sun_distance_m =
        w0 * start_.sun_distance_m + wm * middle_.sun_distance_m + w1 * end_.sun_distance_m;
    return s;
  }
  const AsteroidOrbitState& end() const { return end_; }

 private:
  AsteroidOrbitState start_, middle_, end_;
  double t0_s_, duration_s_;
};

void check_waypoint(const small_body::WaypointIndex& w) {
  if (w.polar_index < 0 || w.polar_index >= small_body::waypoint_polar_count ||
      w.azimuth_index < 0 || w.azimuth_index >= small_body::waypoint_azimuth_count)
    throw std::invalid_argument("small_body sim: waypoint index outside the 6 x 6 grid");
}

}  // namespace

// ----------------------------------------------------------------------------- initial states

SmallBodyInitialState small_body_state_at_waypoint(const SmallBodyScenario& scenario,
                                                   const small_body::WaypointIndex& waypoint) {
  check_waypoint(waypoint);
  SmallBodyInitialState init;
  init.waypoint = waypoint;
  init.hill_state.head<3>() =
      small_body::waypoint_hill_position_m(waypoint, scenario.waypoint_radius_m);
  init.charge_fraction = 1.0;
  init.target_positions_body_m =
      small_body::ImagingTargets::lattice_layout(scenario.asteroid_body.radius_m);
  return init;
}

SmallBodyInitialState draw_small_body_initial_state(const SmallBodyScenario& s,
                                                    std::uint64_t seed) {
  if (s.init_polar_indices.empty() || s.init_azimuth_indices.empty())
    throw std::invalid_argument("small_body sim: no initial waypoint to draw from");
  Random rng(derive_stream_seed(seed, streams::initial_state));
  const auto pick = [&rng](const std::vector<int>& from) {
    const auto n = from.size();
    const auto i =
        std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)));
    return from[i];
  };
  SmallBodyInitialState init;
  // Sec. II.M: a random waypoint of the allowed polar angles and azimuths, at rest, plus offsets.
  init.waypoint.polar_index = pick(s.init_polar_indices);
  init.waypoint.azimuth_index = pick(s.init_azimuth_indices);
  init.hill_state.head<3>() =
      small_body::waypoint_hill_position_m(init.waypoint, s.waypoint_radius_m);
  for (int i = 0; i < 3; ++i)
    init.hill_state[i] += rng.uniform(-s.init_position_offset_m, s.init_position_offset_m);
  for (int i = 3; i < 6; ++i)
    init.hill_state[i] += rng.uniform(-s.init_velocity_offset_m_s, s.init_velocity_offset_m_s);
  // The authors' random tumble: attitude, small body rates, wheel speeds; then the charge.
  init.attitude.sigma_bn = s.init_attitude_uniform ? rng.uniform_mrp() : Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    init.attitude.omega_bn_b_rad_s[i] =
        rng.uniform(-s.init_body_rate_max_rad_s, s.init_body_rate_max_rad_s);
  for (int i = 0; i < 3; ++i)
    init.attitude.wheel_speed_rad_s[i] =
        rng.uniform(-s.init_wheel_speed_max_rad_s, s.init_wheel_speed_max_rad_s);
  init.charge_fraction = rng.uniform(s.init_charge_fraction_min, s.init_charge_fraction_max);
  // The imaging targets (science_maps.hpp) and the measurement errors own their own streams.
  Random target_rng(derive_stream_seed(seed, small_body::imaging_target_stream));
  init.target_positions_body_m =
      s.random_target_layout
          ? small_body::ImagingTargets::random_layout(target_rng, s.asteroid_body.radius_m)
          : small_body::ImagingTargets::lattice_layout(s.asteroid_body.radius_m);
  init.measurement_seed = derive_stream_seed(seed, small_body::nav_measurement_stream);
  return init;
}

SmallBodyConfiguration small_body_configuration(const SmallBodyScenario& scenario,
                                                small_body::SmallBodyAction action,
                                                small_body::WaypointSelector& selector,
                                                double now_s) {
  const small_body::ModeConfiguration mode = small_body::mode_configuration(action);
  SmallBodyConfiguration c;
  c.mode = static_cast<int>(action);
  c.pointing = mode.pointing;
  c.instrument = mode.mapping_task   ? SmallBodyInstrument::mapper
                 : mode.imager_power ? SmallBodyInstrument::imager
                                     : SmallBodyInstrument::off;
  c.transmitter_on = mode.transmitter_power || mode.transmitter_data;
  c.navigation_update = mode.navigation_measurements;
  if (mode.waypoint_move) selector.request(*mode.waypoint_move, now_s);
  c.waypoint = selector.current();
  switch (action) {
    case small_body::SmallBodyAction::map:
      c.duration_s = scenario.map_mode_duration_s;
      break;
    case small_body::SmallBodyAction::navigation_update:
      c.duration_s = scenario.navigation_mode_duration_s;
      break;
    default:
      c.duration_s = scenario.nominal_mode_duration_s;
  }
  return c;
}

// ----------------------------------------------------------------------------------- the sim

SmallBodySim::SmallBodySim(const SmallBodyScenario& scenario)
    : scenario_(scenario),
      orbit_(scenario.asteroid_orbit, scenario.sun_mu_m3_s2),
      dynamics_(orbit_, scenario.dynamics),
      rotation_(orbit_, scenario.asteroid_body),
      controller_(dynamics_, without_dead_band(scenario.control)),
      controller_dead_band_(dynamics_, scenario.control),
      maps_(scenario.mapping, scenario.asteroid_body.radius_m),
      targets_(small_body::ImagingTargets::lattice_layout(scenario.asteroid_body.radius_m),
               scenario.imaging),
      storage_(scenario.data),
      power_(orbit_, scenario.power, scenario.power.battery_capacity_wh),
      geometry_(orbit_, small_body::AsteroidOrbit{small_body::earth_orbit_elements()},
                scenario.epoch_utc),
      schedule_(dsn_schedule_of(scenario)),
      nav_errors_(scenario.navigation, 0),
      rigid_body_(box_inertia_kg_m2(scenario.dynamics.spacecraft_mass_kg, scenario.dimensions_m),
                  checked_wheels(scenario.wheels)) {
  dynamics_per_control_ = whole_ratio(scenario.control_step_s, scenario.dynamics_step_s,
                                      "control_step_s must be a whole multiple of dynamics_step_s");
  controls_per_science_ = whole_ratio(scenario.science_step_s, scenario.control_step_s,
                                      "science_step_s must be a whole multiple of control_step_s");
  control_step_ns_ = seconds_to_ns(scenario.control_step_s);
  hill_to_inertial_at_epoch_ = orbit_.hill_to_inertial(0.0);
  true_anomaly_at_epoch_rad_ = orbit_.true_anomaly_rad(0.0);
}

Eigen::Matrix3d SmallBodySim::hill_to_inertial(const AsteroidOrbitState& frame) const {
  // O turns about the inertially fixed orbit normal ô3 by F − F0 (Keplerian orbit), so
  // [N O](t) = [N O](0) · R3(F − F0)ᵀ-as-active-rotation: ô1(t) = cos ΔF ô1(0) + sin ΔF ô2(0).
  const double df = frame.true_anomaly_rad - true_anomaly_at_epoch_rad_;
  const double c = std::cos(df), s = std::sin(df);
  Eigen::Matrix3d rotation;
  rotation << c, -s, 0.0,  //
      s, c, 0.0,           //
      0.0, 0.0, 1.0;
  return hill_to_inertial_at_epoch_ * rotation;
}

Eigen::Matrix3d SmallBodySim::body_to_hill(double t_s, const AsteroidOrbitState& frame) const {
  // AsteroidRotation: φ = φ0 + ω_spin t − (F − F0) about ô3 = ê3 (Table 6: pole = orbit normal).
  const double phi = scenario_.asteroid_body.rotation_angle_at_epoch_rad +
                     rotation_.spin_rate_rad_s() * t_s -
                     (frame.true_anomaly_rad - true_anomaly_at_epoch_rad_);
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d dcm;
  dcm << c, -s, 0.0,  //
      s, c, 0.0,      //
      0.0, 0.0, 1.0;
  return dcm;
}

Eigen::Vector3d SmallBodySim::axis_in_hill(const Eigen::Vector3d& axis_b,
                                           const Eigen::Matrix3d& hill_to_inertial) const {
  // b_O = [O N] [N B] b_B.
  return hill_to_inertial.transpose() * (mrp_to_dcm(attitude_.sigma_bn).transpose() * axis_b);
}

AttitudeReference SmallBodySim::reference_for(PointingReference pointing,
                                              const PointingInputs& in) const {
  // Table 4's pointing tasks (locationPointing, Sec. II.L): one body axis at one direction, the
  // secondary axis toward ô3 (small_body.yaml). Directions are formed in O, then turned into N.
  Eigen::Vector3d direction_hill = -in.fsw_position_hill_m;  // the asteroid's centre
  const Eigen::Vector3d* axis_b = &scenario_.instrument_boresight_b;
  switch (pointing) {
    case PointingReference::sun:
      // Sun at −d ô1 from the asteroid (asteroid_orbit.hpp).
      direction_hill = Eigen::Vector3d(-in.frame.sun_distance_m, 0.0, 0.0) - in.fsw_position_hill_m;
      axis_b = &scenario_.panel_normal_b;
      break;
    case PointingReference::earth:
      direction_hill = earth_direction_hill_;  // 0.12 AU away: the 750-m parallax is ~4e-8 rad
      axis_b = &scenario_.antenna_b;
      break;
    case PointingReference::target:
      if (step_target_)
        direction_hill =
            in.body_to_hill * targets_.positions_body_m()[*step_target_] - in.fsw_position_hill_m;
      break;
    case PointingReference::asteroid:
      break;
  }
  return align_body_axes(in.hill_to_inertial * direction_hill, *axis_b, in.hill_to_inertial.col(2),
                         scenario_.secondary_axis_b);
}

small_body::StationMask SmallBodySim::visible_stations(double t_s) const {
  // Stations of the schedule that see the spacecraft at or above the scenario's mask (one Earth
  // ephemeris and sidereal angle for all three).
  const Eigen::Vector3d earth_to_sc = geometry_.earth_to_spacecraft_equatorial_m(t_s, x_.head<3>());
  const double gmst = geometry_.gmst_rad(t_s);
  small_body::StationMask mask = 0;
  for (int i = 0; i < small_body::dsn_station_count; ++i) {
    const auto id = static_cast<small_body::DsnStationId>(i);
    if (!(scenario_.dsn_schedule.stations & small_body::station_bit(id))) continue;
    if (small_body::dsn_station_elevation_rad(small_body::dsn_station(id), earth_to_sc, gmst) >=
        scenario_.dsn_min_elevation_rad)
      mask |= small_body::station_bit(id);
  }
  return mask;
}

void SmallBodySim::set_outages(std::span<const DsnOutage> outages) {
  if (outages.size() > static_cast<std::size_t>(max_dsn_outages))
    throw std::invalid_argument("small_body sim: more than " + std::to_string(max_dsn_outages) +
                                " outages");
  for (const DsnOutage& o : outages)
    if (!(o.start_s < o.end_s))
      throw std::invalid_argument("small_body sim: an outage needs start_s < end_s");
  outage_count_ = static_cast<int>(outages.size());
  std::copy(outages.begin(), outages.end(), outages_.begin());
  schedule_.restore();
  for (int i = 0; i < outage_count_; ++i)
    schedule_.apply_outage(outages_[i].stations, outages_[i].start_s, outages_[i].end_s);
}

void SmallBodySim::set_downlink_windows(std::span<const small_body::DownlinkWindow> windows) {
  schedule_.set_windows(windows);
  outage_count_ = 0;
}

void SmallBodySim::reset(const SmallBodyInitialState& initial) {
  check_waypoint(initial.waypoint);
  if (!initial.hill_state.allFinite())
    throw std::invalid_argument("small_body sim: the initial Hill state must be finite");
  x_ = initial.hill_state;
  attitude_.sigma_bn = mrp_switch_if_needed(initial.attitude.sigma_bn);
  attitude_.omega_bn_b_rad_s = initial.attitude.omega_bn_b_rad_s;
  attitude_.wheel_speed_rad_s = initial.attitude.wheel_speed_rad_s;
  waypoint_ = initial.waypoint;
  previous_waypoint_ = initial.waypoint;  // the authors' last_waypoint starts as the current one
  const Eigen::Vector3d waypoint_m =
      small_body::waypoint_hill_position_m(waypoint_, scenario_.waypoint_radius_m);
  controller_.set_reference(waypoint_m);
  controller_dead_band_.set_reference(waypoint_m);
  controller_.reset_delta_v();
  targets_ = small_body::ImagingTargets(initial.target_positions_body_m, scenario_.imaging);
  maps_.reset();
  storage_.reset();
  power_.reset(std::clamp(initial.charge_fraction, 0.0, 1.0) * scenario_.power.battery_capacity_wh);
  nav_errors_.reseed(initial.measurement_seed);
  frame_ = dynamics_.frame(0.0);
  earth_direction_hill_ = geometry_.earth_direction_hill(0.0);
  step_target_.reset();
  last_pointing_ = PointingReference::sun;

  telemetry_ = SmallBodyTelemetry{};
  telemetry_.min_range_m = x_.head<3>().norm();
  const PointingInputs in{frame_, hill_to_inertial(frame_), body_to_hill(0.0, frame_),
                          x_.head<3>()};
  // The measurement at the first boundary: a stationary error draw (no time has passed).
  measurement_ = nav_errors_.measure(x_, 0.0);
  update_boundary(reference_for(last_pointing_, in));
  hash_.reset();
  hash_boundary();
}

void SmallBodySim::advance(const SmallBodyConfiguration& config) {
  check_waypoint(config.waypoint);
  const double control_s = scenario_.control_step_s;
  const long controls = std::lround(config.duration_s / control_s);
  if (controls < 1) throw std::invalid_argument("small_body sim: duration below one control step");
  const int substeps = dynamics_per_control_;
  const double dynamics_s = scenario_.dynamics_step_s;
  const SimTimeNs t0_ns = telemetry_.time_ns;
  const double t0_s = ns_to_seconds(t0_ns);
  const double duration_s = ns_to_seconds(controls * control_step_ns_);
  const FrameInterpolant frames(frame_, dynamics_.frame(t0_s + 0.5 * duration_s),
                                dynamics_.frame(t0_s + duration_s), t0_s, duration_s);

  // The waypoint reference (Sec. II.H; the executive has applied the 8000-s rule).
  if (!(config.waypoint == waypoint_)) {
    previous_waypoint_ = waypoint_;
    waypoint_ = config.waypoint;
    const Eigen::Vector3d waypoint_m =
        small_body::waypoint_hill_position_m(waypoint_, scenario_.waypoint_radius_m);
    controller_.set_reference(waypoint_m);
    controller_dead_band_.set_reference(waypoint_m);
  }
  const small_body::WaypointController& controller =
      config.control_dead_band ? controller_dead_band_ : controller_;
  const bool use_estimate = config.control_on_estimate;
  if (use_estimate && !config.navigation_estimate.allFinite())
    throw std::invalid_argument("small_body sim: the navigation estimate must be finite");
  HillState fsw = use_estimate ? config.navigation_estimate : x_;
  // Φ along the flight software's arc, one factor per science step (A at its two ends).
  small_body::HillJacobian transition = small_body::HillJacobian::Identity();
  small_body::HillJacobian jacobian_start =
      use_estimate ? dynamics_.jacobian(frame_, fsw) : small_body::HillJacobian::Zero();
  int controls_since_transition = 0;

  // The step's imaging target: the nearest not-yet-imaged one, as the flight software sees it.
  const bool imager_on = config.instrument == SmallBodyInstrument::imager;
  const bool mapper_on = config.instrument == SmallBodyInstrument::mapper;
  step_target_.reset();
  if (imager_on || config.pointing == PointingReference::target)
    step_target_ =
        targets_.nearest_unimaged(body_to_hill(t0_s, frame_).transpose() * fsw.head<3>());
  const bool imaging = imager_on && step_target_.has_value();
  const PointingReference pointing = config.pointing == PointingReference::target && !step_target_
                                         ? PointingReference::asteroid
                                         : config.pointing;
  const bool transmitter = config.transmitter_on;
  const bool needs_earth = transmitter || pointing == PointingReference::earth;
  if (needs_earth) earth_direction_hill_ = geometry_.earth_direction_hill(t0_s);
  const double cos_pointing_tolerance = std::cos(scenario_.downlink_pointing_tolerance_rad);
  small_body::StationMask visible = small_body::all_dsn_stations;
  if (transmitter && scenario_.dsn_station_visibility) visible = visible_stations(t0_s);
  const bool rigid = scenario_.attitude_model == SmallBodyAttitudeModel::rigid_body;
  const small_body::PowerLoads base_loads{config.instrument != SmallBodyInstrument::off,
                                          transmitter, 0.0};

  SmallBodyTelemetry& tm = telemetry_;
  tm.new_map_points = {};
  tm.new_images = 0;
  tm.downlinked_bits = 0;
  tm.link_time_s = 0.0;
  tm.battery_empty = power_.battery_empty();
  tm.buffer_full = storage_.full();
  tm.collision = false;
  const double generated0_wh = power_.generated_wh();
  const double consumed0_wh = power_.consumed_wh();
  const double radius = scenario_.asteroid_body.radius_m;
  double min_range = x_.head<3>().norm();
  double link_s = 0.0;  // link time not yet downlinked
  int controls_since_science = 0;

  for (long c = 0; c < controls; ++c) {
    const double t_s = ns_to_seconds(t0_ns + c * control_step_ns_);
    const PointingInputs in{frame_, hill_to_inertial(frame_), body_to_hill(t_s, frame_),
                            fsw.head<3>()};

    // Flight software at the control step (zero-order hold): eq. 7 from its state, the pointing
    // reference of the mode, MRP feedback and the wheel torques (Sec. II.L).
    const Eigen::Vector3d control_m_s2 = controller.command(frame_, fsw);
    controller_.record(control_m_s2, control_s);  // ΔV += |u| dt
    const AttitudeReference reference = reference_for(pointing, in);
    Eigen::Vector3d wheel_torque = Eigen::Vector3d::Zero();
    if (rigid) {
      const AttitudeTrackingError error =
          attitude_tracking_error(attitude_.sigma_bn, attitude_.omega_bn_b_rad_s, reference);
      const Eigen::Vector3d torque_b =
          mrp_feedback_control_torque(error, attitude_.omega_bn_b_rad_s, rigid_body_.inertia(),
                                      rigid_body_.wheel_momentum_b(attitude_),
                                      Eigen::Vector3d::Zero(), scenario_.attitude_gains);
      const Eigen::Vector3d command = wheel_motor_torque_min_norm(torque_b);
      wheel_torque =
          limit_wheel_torque(scenario_.torque_saturation == WheelTorqueSaturation::keep_direction
                                 ? scale_to_torque_limit(command, scenario_.wheels.max_torque_n_m)
                                 : command,
                             attitude_.wheel_speed_rad_s, scenario_.wheels);
    } else {
      // Prescribed attitude: the body is the reference frame (its rate, ~Ḟ, is neglected).
      attitude_.sigma_bn = reference.sigma_rn;
      attitude_.omega_bn_b_rad_s.setZero();
    }

    // Power over the control step (Table 5; shadow of the 250-m sphere).
    small_body::PowerLoads loads = base_loads;
    loads.wheels_w = wheel_power_w(attitude_.wheel_speed_rad_s, wheel_torque, scenario_.wheels);
    power_.step_at_sun_distance(frame_.sun_distance_m, control_s, x_.head<3>(),
                                axis_in_hill(scenario_.panel_normal_b, in.hill_to_inertial), loads);
    if (power_.battery_empty()) tm.battery_empty = true;

    // Downlink (Sec. II.H item 5): an available window with a visible station, antenna at Earth.
    if (transmitter && (schedule_.stations_at(t_s) & visible) != 0 &&
        axis_in_hill(scenario_.antenna_b, in.hill_to_inertial).dot(earth_direction_hill_) >=
            cos_pointing_tolerance)
      link_s += control_s;

    // Dynamics: eq. 1 under the held control, and the hub with its wheels.
    for (int d = 0; d < substeps; ++d) {
      const double td_s = t_s + d * dynamics_s;
      const AsteroidOrbitState middle = frames.at(td_s + 0.5 * dynamics_s);
      const AsteroidOrbitState end = frames.at(td_s + dynamics_s);
      x_ = rk4_hill(dynamics_, frame_, middle, end, x_, control_m_s2, dynamics_s);
      if (use_estimate)
        fsw = rk4_hill(dynamics_, frame_, middle, end, fsw, control_m_s2, dynamics_s);
      frame_ = end;
      min_range = std::min(min_range, x_.head<3>().norm());
      if (rigid) rigid_body_.step(attitude_, wheel_torque, Eigen::Vector3d::Zero(), dynamics_s);
    }
    if (!use_estimate) fsw = x_;
    tm.time_ns = t0_ns + (c + 1) * control_step_ns_;
    if (use_estimate &&
        (++controls_since_transition == controls_per_science_ || c + 1 == controls)) {
      const small_body::HillJacobian jacobian_end = dynamics_.jacobian(frame_, fsw);
      transition = small_body::HillDynamics::transition_over(
                       jacobian_start, jacobian_end, controls_since_transition * control_s) *
                   transition;
      jacobian_start = jacobian_end;
      controls_since_transition = 0;
    }

    // Science step: data, map and image checks, downlink, visibility and Earth direction.
    ++controls_since_science;
    if (controls_since_science < controls_per_science_ && c + 1 < controls) continue;
    const double ts_s = ns_to_seconds(tm.time_ns);
    const double elapsed_s = controls_since_science * control_s;
    controls_since_science = 0;
    if (mapper_on || imaging) {
      const Eigen::Matrix3d hill_to_inertial_now = hill_to_inertial(frame_);
      const Eigen::Matrix3d body_to_hill_now = body_to_hill(ts_s, frame_);
      const Eigen::Vector3d r = x_.head<3>();
      if (mapper_on) {
        // Sec. II.L groundMap: only in a map's azimuth band (c), then elevation (a) and FOV (b).
        const std::optional<int> band = maps_.map_in_band(r);
        storage_.record_map_data(band, elapsed_s);
        if (band) {
          const small_body::ScienceMaps::Collection got = maps_.collect(
              r, axis_in_hill(scenario_.instrument_boresight_b, hill_to_inertial_now),
              body_to_hill_now, storage_.written_bits(small_body::map_partition(*band)));
          tm.new_map_points[*band] += got.new_points;
        }
      } else {
        // Table 3 imaging: elevation ≥ 60° and |σ_B/R| ≤ 0.1 for the step's target.
        const int target = *step_target_;
        storage_.record_image_data(target, elapsed_s);
        if (!targets_.imaged(target)) {
          const PointingInputs now{frame_, hill_to_inertial_now, body_to_hill_now, fsw.head<3>()};
          const Eigen::Vector3d sigma_br =
              attitude_tracking_error(attitude_.sigma_bn, attitude_.omega_bn_b_rad_s,
                                      reference_for(pointing, now))
                  .sigma_br;
          if (targets_.requirements_met(target, body_to_hill_now.transpose() * r, sigma_br) &&
              targets_.record_image(target,
                                    storage_.written_bits(small_body::image_partition(target))))
            ++tm.new_images;
        }
      }
      if (storage_.full()) tm.buffer_full = true;
    }
    if (link_s > 0.0) {
      const auto bits =
          static_cast<std::int64_t>(std::llround(scenario_.data.transmitter_rate_bps * link_s));
      tm.downlinked_bits += storage_.downlink_bits(bits);
      tm.link_time_s += link_s;
      link_s = 0.0;
    }
    if (transmitter && scenario_.dsn_station_visibility) visible = visible_stations(ts_s);
    if (needs_earth) earth_direction_hill_ = geometry_.earth_direction_hill(ts_s);
  }

  frame_ = frames.end();  // exact at the boundary

  // Products downlinked by this step (their data tags, data_storage.hpp): H(f_jk), H(d_j).
  const small_body::NewlyDownlinked newly = update_downlinked(storage_, maps_, targets_);
  tm.new_downlinked_map_points = newly.map_points;
  tm.new_downlinked_images = newly.images;
  tm.energy_generated_wh = power_.generated_wh() - generated0_wh;
  tm.energy_consumed_wh = power_.consumed_wh() - consumed0_wh;
  tm.min_range_m = min_range;
  tm.collision = min_range <= radius;
  tm.navigation_measurement = config.navigation_update;
  tm.flight_state = fsw;
  tm.flight_transition = transition;
  tm.step += 1;
  last_pointing_ = pointing;

  // The Table 2 measurement at the boundary: the Gauss–Markov walks advance by the step.
  measurement_ = nav_errors_.measure(x_, ns_to_seconds(tm.time_ns) - t0_s);
  const double t_end_s = ns_to_seconds(tm.time_ns);
  const PointingInputs end{frame_, hill_to_inertial(frame_), body_to_hill(t_end_s, frame_),
                           fsw.head<3>()};
  update_boundary(reference_for(pointing, end));
  hash_.add(std::int64_t{config.mode});
  hash_boundary();
}

void SmallBodySim::update_boundary(const AttitudeReference& reference) {
  SmallBodyTelemetry& tm = telemetry_;
  const double t_s = ns_to_seconds(tm.time_ns);
  const Eigen::Vector3d r = x_.head<3>();
  tm.hill_state = x_;
  tm.measurement = scenario_.observation == SmallBodyObservation::noisy ? measurement_ : x_;
  tm.attitude = attitude_;

  const Eigen::Matrix3d body_to_hill_now = body_to_hill(t_s, frame_);
  const std::optional<int> nearest = targets_.nearest_unimaged(body_to_hill_now.transpose() * r);
  tm.nearest_target = nearest ? *nearest : -1;
  tm.nearest_target_hill_m =
      nearest ? Eigen::Vector3d(body_to_hill_now * targets_.positions_body_m()[*nearest])
              : Eigen::Vector3d::Zero();
  tm.waypoint = waypoint_;
  tm.previous_waypoint = previous_waypoint_;
  tm.waypoint_hill_m = small_body::waypoint_hill_position_m(waypoint_, scenario_.waypoint_radius_m);
  tm.previous_waypoint_hill_m =
      small_body::waypoint_hill_position_m(previous_waypoint_, scenario_.waypoint_radius_m);

  tm.targets_imaged = targets_.imaged_count();
  tm.targets_downlinked = targets_.downlinked_count();
  for (int j = 0; j < small_body::map_count; ++j) {
    tm.map_points_collected[j] = maps_.collected_count(j);
    tm.map_points_downlinked[j] = maps_.downlinked_count(j);
    for (int g = 0; g < small_body::map_region_count; ++g)
      tm.map_region_fraction[j][g] = maps_.region_fraction(j, g);
  }

  tm.charge_wh = power_.battery().charge_wh();
  tm.charge_fraction = power_.charge_fraction();
  tm.eclipse_factor = power_.eclipse_factor(t_s, r);
  tm.in_eclipse = tm.eclipse_factor < 1.0;
  tm.stored_bits = storage_.stored_bits();
  tm.buffer_fraction = storage_.fill_fraction();
  tm.delta_v_used_m_s = controller_.delta_v_used_m_s();
  tm.ground_station_indicator = schedule_.ground_station_indicator(t_s);
  tm.attitude_error_norm =
      attitude_tracking_error(attitude_.sigma_bn, attitude_.omega_bn_b_rad_s, reference)
          .sigma_br.norm();
  // Eq. 19 at the boundary (the step's own flags were raised during it).
  tm.battery_empty = tm.battery_empty || power_.battery_empty();
  tm.buffer_full = tm.buffer_full || storage_.full();
  tm.collision = tm.collision || r.norm() <= scenario_.asteroid_body.radius_m;
  tm.delta_v_exhausted = controller_.budget_exhausted();
}

void SmallBodySim::hash_boundary() {
  const SmallBodyTelemetry& tm = telemetry_;
  hash_.add(tm.step);
  hash_.add(std::int64_t{tm.time_ns});
  hash_.add(tm.hill_state.data(), sizeof(double) * 6);
  hash_.add(tm.measurement.data(), sizeof(double) * 6);
  hash_.add(tm.attitude.sigma_bn);
  hash_.add(tm.attitude.omega_bn_b_rad_s);
  hash_.add(tm.attitude.wheel_speed_rad_s);
  hash_.add(tm.charge_wh);
  hash_.add(tm.stored_bits);
  hash_.add(tm.delta_v_used_m_s);
  hash_.add(std::int64_t{small_body::waypoint_flat_index(tm.waypoint)});
  hash_.add(std::int64_t{tm.targets_imaged});
  hash_.add(std::int64_t{tm.targets_downlinked});
  for (int j = 0; j < small_body::map_count; ++j) {
    hash_.add(std::int64_t{tm.map_points_collected[j]});
    hash_.add(std::int64_t{tm.map_points_downlinked[j]});
  }
}

}  // namespace corvus::sim
