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

void check_waypoint(const small_body::WaypointIndex& w) {
  if (w.polar_index < 0 || w.polar_index >= small_body::waypoint_polar_count ||
      w.azimuth_index < 0 || w.azimuth_index >= small_body::waypoint_azimuth_count)
    throw std::invalid_argument("small_body sim: waypoint index outside the 6 x 6 grid");
}

}  // namespace

// The Hill frame inside one decision step: the asteroid's orbit takes 1.2 years, so over a 4000-s
// step the quadratic interpolation error (a third derivative times T³) is below 1e-13 rad in F and
// 1e-14 of Ḟ and d — the rounding of Kepler's equation itself — and the step needs three Kepler
// solutions instead of three per second. At the end of the step the value is the exact one.
AsteroidOrbitState SmallBodySim::StepFrames::at(double t_s) const {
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
  const SimTimeNs t0_ns = telemetry_.time_ns;
  const double t0_s = ns_to_seconds(t0_ns);
  const double duration_s = ns_to_seconds(controls * control_step_ns_);
  Step step{.controls = controls,
            .t0_ns = t0_ns,
            .frames = StepFrames(frame_, dynamics_.frame(t0_s + 0.5 * duration_s),
                                 dynamics_.frame(t0_s + duration_s), t0_s, duration_s)};

  // The waypoint reference (Sec. II.H; the executive has applied the 8000-s rule).
  if (!(config.waypoint == waypoint_)) {
    previous_waypoint_ = waypoint_;
    waypoint_ = config.waypoint;
    const Eigen::Vector3d waypoint_m =
        small_body::waypoint_hill_position_m(waypoint_, scenario_.waypoint_radius_m);
    controller_.set_reference(waypoint_m);
    controller_dead_band_.set_reference(waypoint_m);
  }
  step.controller = config.control_dead_band ? &controller_dead_band_ : &controller_;
  step.use_estimate = config.control_on_estimate;
  if (step.use_estimate && !config.navigation_estimate.allFinite())
    throw std::invalid_argument("small_body sim: the navigation estimate must be finite");
  step.fsw = step.use_estimate ? config.navigation_estimate : x_;
  // Φ along the flight software's arc, one factor per science step (A at its two ends).
  if (step.use_estimate) step.jacobian_start = dynamics_.jacobian(frame_, step.fsw);

  // The step's imaging target: the nearest not-yet-imaged one, as the flight software sees it.
  const bool imager_on = config.instrument == SmallBodyInstrument::imager;
  step.mapper_on = config.instrument == SmallBodyInstrument::mapper;
  step_target_.reset();
  if (imager_on || config.pointing == PointingReference::target)
    step_target_ =
        targets_.nearest_unimaged(body_to_hill(t0_s, frame_).transpose() * step.fsw.head<3>());
  step.imaging = imager_on && step_target_.has_value();
  step.pointing = config.pointing == PointingReference::target && !step_target_
                      ? PointingReference::asteroid
                      : config.pointing;
  step.transmitter = config.transmitter_on;
  step.needs_earth = step.transmitter || step.pointing == PointingReference::earth;
  if (step.needs_earth) earth_direction_hill_ = geometry_.earth_direction_hill(t0_s);
  step.cos_pointing_tolerance = std::cos(scenario_.downlink_pointing_tolerance_rad);
  step.visible = small_body::all_dsn_stations;
  if (step.transmitter && scenario_.dsn_station_visibility) step.visible = visible_stations(t0_s);
  step.rigid = scenario_.attitude_model == SmallBodyAttitudeModel::rigid_body;
  step.base_loads =
      small_body::PowerLoads{config.instrument != SmallBodyInstrument::off, step.transmitter, 0.0};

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
  step.min_range = x_.head<3>().norm();

  if (scenario_.integration == SmallBodyIntegration::fast)
    fly_fast(step);
  else
    fly_reference(step);

  frame_ = step.frames.end();  // exact at the boundary

  // Products downlinked by this step (their data tags, data_storage.hpp): H(f_jk), H(d_j).
  const small_body::NewlyDownlinked newly = update_downlinked(storage_, maps_, targets_);
  tm.new_downlinked_map_points = newly.map_points;
  tm.new_downlinked_images = newly.images;
  tm.energy_generated_wh = power_.generated_wh() - generated0_wh;
  tm.energy_consumed_wh = power_.consumed_wh() - consumed0_wh;
  tm.min_range_m = step.min_range;
  tm.collision = step.min_range <= scenario_.asteroid_body.radius_m;
  tm.navigation_measurement = config.navigation_update;
  tm.flight_state = step.fsw;
  tm.flight_transition = step.transition;
  tm.step += 1;
  last_pointing_ = step.pointing;

  // The Table 2 measurement at the boundary: the Gauss–Markov walks advance by the step.
  measurement_ = nav_errors_.measure(x_, ns_to_seconds(tm.time_ns) - t0_s);
  const double t_end_s = ns_to_seconds(tm.time_ns);
  const PointingInputs end{frame_, hill_to_inertial(frame_), body_to_hill(t_end_s, frame_),
                           step.fsw.head<3>()};
  update_boundary(reference_for(step.pointing, end));
  hash_.add(std::int64_t{config.mode});
  hash_boundary();
}

Eigen::Vector3d SmallBodySim::attitude_control_torque(const AttitudeReference& reference) const {
  const AttitudeTrackingError error =
      attitude_tracking_error(attitude_.sigma_bn, attitude_.omega_bn_b_rad_s, reference);
  const Eigen::Vector3d torque_b = mrp_feedback_control_torque(
      error, attitude_.omega_bn_b_rad_s, rigid_body_.inertia(),
      rigid_body_.wheel_momentum_b(attitude_), Eigen::Vector3d::Zero(), scenario_.attitude_gains);
  const Eigen::Vector3d command = wheel_motor_torque_min_norm(torque_b);
  return limit_wheel_torque(scenario_.torque_saturation == WheelTorqueSaturation::keep_direction
                                ? scale_to_torque_limit(command, scenario_.wheels.max_torque_n_m)
                                : command,
                            attitude_.wheel_speed_rad_s, scenario_.wheels);
}

void SmallBodySim::science_step(Step& step, double ts_s, double elapsed_s,
                                const AttitudeReference* reference_now) {
  SmallBodyTelemetry& tm = telemetry_;
  if (step.mapper_on || step.imaging) {
    const Eigen::Matrix3d hill_to_inertial_now = hill_to_inertial(frame_);
    const Eigen::Matrix3d body_to_hill_now = body_to_hill(ts_s, frame_);
    const Eigen::Vector3d r = x_.head<3>();
    if (step.mapper_on) {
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
        const PointingInputs now{frame_, hill_to_inertial_now, body_to_hill_now,
                                 step.fsw.head<3>()};
        const Eigen::Vector3d sigma_br =
            attitude_tracking_error(
                attitude_.sigma_bn, attitude_.omega_bn_b_rad_s,
                reference_now ? *reference_now : reference_for(step.pointing, now))
                .sigma_br;
        if (targets_.requirements_met(target, body_to_hill_now.transpose() * r, sigma_br) &&
            targets_.record_image(target,
                                  storage_.written_bits(small_body::image_partition(target))))
          ++tm.new_images;
      }
    }
    if (storage_.full()) tm.buffer_full = true;
  }
  if (step.link_s > 0.0) {
    const auto bits =
        static_cast<std::int64_t>(std::llround(scenario_.data.transmitter_rate_bps * step.link_s));
    tm.downlinked_bits += storage_.downlink_bits(bits);
    tm.link_time_s += step.link_s;
    step.link_s = 0.0;
  }
  if (step.transmitter && scenario_.dsn_station_visibility) step.visible = visible_stations(ts_s);
  if (step.needs_earth) earth_direction_hill_ = geometry_.earth_direction_hill(ts_s);
}

// The fine-step reference (`episode.integration: reference`): every control step holds eq. 7 and
// the wheel torques, RK4 of the Hill state, of the flight software's state when it flies on its
// estimate, and of the hub with its wheels at dynamics_step_s.
void SmallBodySim::fly_reference(Step& step) {
  const double control_s = scenario_.control_step_s;
  const int substeps = dynamics_per_control_;
  const double dynamics_s = scenario_.dynamics_step_s;
  SmallBodyTelemetry& tm = telemetry_;
  const small_body::WaypointController& controller = *step.controller;
  int controls_since_transition = 0;
  int controls_since_science = 0;

  for (long c = 0; c < step.controls; ++c) {
    const double t_s = ns_to_seconds(step.t0_ns + c * control_step_ns_);
    const PointingInputs in{frame_, hill_to_inertial(frame_), body_to_hill(t_s, frame_),
                            step.fsw.head<3>()};

    // Flight software at the control step (zero-order hold): eq. 7 from its state, the pointing
    // reference of the mode, MRP feedback and the wheel torques (Sec. II.L).
    const Eigen::Vector3d control_m_s2 = controller.command(frame_, step.fsw);
    controller_.record(control_m_s2, control_s);  // ΔV += |u| dt
    const AttitudeReference reference = reference_for(step.pointing, in);
    Eigen::Vector3d wheel_torque = Eigen::Vector3d::Zero();
    if (step.rigid) {
      wheel_torque = attitude_control_torque(reference);
    } else {
      // Prescribed attitude: the body is the reference frame (its rate, ~Ḟ, is neglected).
      attitude_.sigma_bn = reference.sigma_rn;
      attitude_.omega_bn_b_rad_s.setZero();
    }

    // Power over the control step (Table 5; shadow of the 250-m sphere).
    small_body::PowerLoads loads = step.base_loads;
    loads.wheels_w = wheel_power_w(attitude_.wheel_speed_rad_s, wheel_torque, scenario_.wheels);
    power_.step_at_sun_distance(frame_.sun_distance_m, control_s, x_.head<3>(),
                                axis_in_hill(scenario_.panel_normal_b, in.hill_to_inertial), loads);
    if (power_.battery_empty()) tm.battery_empty = true;

    // Downlink (Sec. II.H item 5): an available window with a visible station, antenna at Earth.
    if (step.transmitter && (schedule_.stations_at(t_s) & step.visible) != 0 &&
        axis_in_hill(scenario_.antenna_b, in.hill_to_inertial).dot(earth_direction_hill_) >=
            step.cos_pointing_tolerance)
      step.link_s += control_s;

    // Dynamics: eq. 1 under the held control, and the hub with its wheels.
    for (int d = 0; d < substeps; ++d) {
      const double td_s = t_s + d * dynamics_s;
      const AsteroidOrbitState middle = step.frames.at(td_s + 0.5 * dynamics_s);
      const AsteroidOrbitState end = step.frames.at(td_s + dynamics_s);
      x_ = rk4_hill(dynamics_, frame_, middle, end, x_, control_m_s2, dynamics_s);
      if (step.use_estimate)
        step.fsw = rk4_hill(dynamics_, frame_, middle, end, step.fsw, control_m_s2, dynamics_s);
      frame_ = end;
      step.min_range = std::min(step.min_range, x_.head<3>().norm());
      if (step.rigid)
        rigid_body_.step(attitude_, wheel_torque, Eigen::Vector3d::Zero(), dynamics_s);
    }
    if (!step.use_estimate) step.fsw = x_;
    tm.time_ns = step.t0_ns + (c + 1) * control_step_ns_;
    if (step.use_estimate &&
        (++controls_since_transition == controls_per_science_ || c + 1 == step.controls)) {
      const small_body::HillJacobian jacobian_end = dynamics_.jacobian(frame_, step.fsw);
      step.transition =
          small_body::HillDynamics::transition_over(step.jacobian_start, jacobian_end,
                                                    controls_since_transition * control_s) *
          step.transition;
      step.jacobian_start = jacobian_end;
      controls_since_transition = 0;
    }

    // Science step: data, map and image checks, downlink, visibility and Earth direction.
    ++controls_since_science;
    if (controls_since_science < controls_per_science_ && c + 1 < step.controls) continue;
    const double elapsed_s = controls_since_science * control_s;
    controls_since_science = 0;
    science_step(step, ns_to_seconds(tm.time_ns), elapsed_s, nullptr);
  }
}

// ------------------------------------------------------------------- the fast integration

void SmallBodySim::ReferenceRate::add(double t_s, const Eigen::Vector3d& sigma_rn) {
  if (count_ > 0 && !(t_s > t_prev_s_)) return;  // the same instant again
  const Eigen::Matrix3d rn = mrp_to_dcm(sigma_rn);
  if (count_ > 0) {
    // [RN](t) [RN](t_prev)ᵀ = I − [ω̃] Δt + O(Δt²), ω = ω_R/N in R components at mid-interval.
    const double dt = t_s - t_prev_s_;
    const Eigen::Matrix3d c = rn * rn_prev_.transpose();
    const Eigen::Vector3d mid_rate =
        Eigen::Vector3d(c(1, 2) - c(2, 1), c(2, 0) - c(0, 2), c(0, 1) - c(1, 0)) / (2.0 * dt);
    const double t_mid = t_prev_s_ + 0.5 * dt;
    acceleration_ = count_ >= 2
                        ? Eigen::Vector3d((mid_rate - mid_rate_prev_) / (t_mid - t_mid_prev_s_))
                        : Eigen::Vector3d::Zero();
    rate_ = mid_rate + acceleration_ * (t_s - t_mid);
    mid_rate_prev_ = mid_rate;
    t_mid_prev_s_ = t_mid;
  }
  rn_prev_ = rn;
  t_prev_s_ = t_s;
  count_ = std::min(count_ + 1, 3);
}

SmallBodySim::QuasiStatic SmallBodySim::quasi_static(const AttitudeReference& reference,
                                                     const ReferenceRate& rate,
                                                     const Eigen::Vector3d& momentum_n) const {
  // Settled MRP feedback on a reference turning at ω (its own rate; the reference carries zero
  // rates, so the feedback damps ω itself): [I_RW] ω̇ = −K σ_BR − P ω − ω × H_B holds the lag
  // σ_BR = −([I_RW] ω̇ + P ω + ω × H_B)/K. H_N is conserved (no external torque), so the wheel
  // speeds follow from H_B = [BN] H_N = [I] ω + Js Ω, and the motor torque the feedback commands is
  // K σ_BR + P ω (wheel_motor_torque_min_norm of the feedback torque −K σ_BR − P ω).
  // The lag itself turns with H_B in R (Ḣ = −ω × H there): σ̇_BR = −(P ω̇ + ω̇ × H − ω × (ω × H))/K
  // (ω̈ neglected), so the body turns at ω + 4 σ̇_BR (small σ_BR), which a second pass of the lag
  // takes into account (|4 σ̇_BR| reaches 2e-6 rad/s with 20 N·m·s in the wheels at 4e-4 rad/s).
  const MrpFeedbackGains& g = scenario_.attitude_gains;
  const Eigen::Matrix3d& inertia_rw = rigid_body_.inertia_without_wheel_spin();
  const Eigen::Matrix3d rn = mrp_to_dcm(reference.sigma_rn);
  const Eigen::Vector3d w = rate.rate();
  const Eigen::Vector3d w_dot = rate.acceleration();
  const Eigen::Vector3d h_r = rn * momentum_n;
  const Eigen::Vector3d sigma_first =
      -(inertia_rw * w_dot + g.p_n_m_s * w + w.cross(h_r)) / g.k_n_m;
  const Eigen::Vector3d h_b = mrp_to_dcm(sigma_first) * h_r;
  const Eigen::Vector3d sigma_dot =
      -(g.p_n_m_s * w_dot + w_dot.cross(h_b) - w.cross(w.cross(h_b))) / g.k_n_m;
  const Eigen::Vector3d w_b = w + 4.0 * sigma_dot;
  const Eigen::Vector3d sigma_br =
      -(inertia_rw * w_dot + g.p_n_m_s * w_b + w_b.cross(h_b)) / g.k_n_m;
  const Eigen::Matrix3d br = mrp_to_dcm(sigma_br);
  QuasiStatic q;
  q.attitude.sigma_bn = mrp_add(reference.sigma_rn, sigma_br);
  q.attitude.omega_bn_b_rad_s = br * w + 4.0 * sigma_dot;
  q.attitude.wheel_speed_rad_s = (br * h_r - rigid_body_.inertia() * q.attitude.omega_bn_b_rad_s) /
                                 scenario_.wheels.spin_inertia_kg_m2;
  q.wheel_torque = g.k_n_m * sigma_br + g.p_n_m_s * q.attitude.omega_bn_b_rad_s;
  q.lag = sigma_br.norm();
  return q;
}

bool SmallBodySim::quasi_static_valid(const QuasiStatic& q) const {
  // A small lag (the linearisation behind it), and wheels far from their torque and speed limits
  // (which would change the torque the feedback gets).
  return q.lag <= 0.05 &&
         q.wheel_torque.cwiseAbs().maxCoeff() <= 0.5 * scenario_.wheels.max_torque_n_m &&
         q.attitude.wheel_speed_rad_s.cwiseAbs().maxCoeff() <=
             0.95 * scenario_.wheels.max_speed_rad_s;
}

// The fast integration (`episode.integration: fast`), one science step (block) at a time.
//  - Translation: per control step the state eq. 7 acts on (truth, or the estimate) advances by
//    the acceleration held over the step, a_k = f(x_k) + u_k: r += v h + a h²/2, v += a h. That is
//    the zero-order hold exactly but for the change of f inside the step (the RK4 reference sees
//    it): Coriolis 2Ḟ Δv and the gravity gradient on the step's displacement, below 1e-7 m/s² in
//    the first second of a move and 1e-10 m/s² after, which eq. 7 cancels at the next step.
//    Flying on an estimate, the truth is x̂ + e with ė = [e_v; f(x̂ + e) − f(x̂)] (the same
//    control acts on both): slow (gravity gradient and Coriolis on the estimate error), RK4 once
//    per block from x̂ at its start, middle and end. Φ per block as the reference.
//  - Attitude: integrated at dynamics_step_s under MRP feedback while it slews, as the reference;
//    at the end of a block in which it is within settle_attitude_error / settle_rate_error_rad_s
//    of the quasi-static attitude (QuasiStatic) it takes that one and keeps it, re-evaluated at
//    each block end (the reference's rate from its attitudes at the block ends), until the decision
//    step ends (the next one starts slewing again, and settles at once if nothing moved) or the
//    quasi-static attitude would need a large lag or torque.
//  - Quasi-static blocks: power with the panel, wheels and loads at the block's two ends (the
//    1-s left sums of a linear change: weights 1 − (n−1)/2n and (n−1)/2n), per control step where
//    the shadow can be reached within the block (SmallBodyPower::certainly_sunlit); link time per
//    control step of the window with the antenna's pointing at the block's start.
void SmallBodySim::fly_fast(Step& step) {
  const double h = scenario_.control_step_s;
  const int substeps = dynamics_per_control_;
  const double dynamics_s = scenario_.dynamics_step_s;
  SmallBodyTelemetry& tm = telemetry_;
  const small_body::WaypointController& controller = *step.controller;
  const HillState x_ref = controller.reference();
  ReferenceRate rate;
  bool settled = false;
  Eigen::Vector3d momentum_n = Eigen::Vector3d::Zero();
  // The quasi-static power terms at the start of the next block.
  double qs_generated_w = 0.0, qs_consumed_w = 0.0;
  Eigen::Vector3d qs_panel_hill = Eigen::Vector3d::UnitZ();
  bool qs_antenna_on_earth = false;
  small_body::PowerLoads qs_loads = step.base_loads;
  const auto quasi_static_power = [&](const Eigen::Matrix3d& hill_to_inertial_now,
                                      const Eigen::Vector3d& wheel_torque) {
    qs_panel_hill = axis_in_hill(scenario_.panel_normal_b, hill_to_inertial_now);
    qs_loads.wheels_w = wheel_power_w(attitude_.wheel_speed_rad_s, wheel_torque, scenario_.wheels);
    qs_generated_w =
        power_.solar_power_at_sun_distance_w(frame_.sun_distance_m, x_.head<3>(), qs_panel_hill);
    qs_consumed_w = power_.load_power_w(qs_loads);
    qs_antenna_on_earth =
        step.transmitter &&
        axis_in_hill(scenario_.antenna_b, hill_to_inertial_now).dot(earth_direction_hill_) >=
            step.cos_pointing_tolerance;
  };
  if (!step.rigid) {  // prescribed: the body is the step's reference from its start
    const double t0_s = ns_to_seconds(step.t0_ns);
    const Eigen::Matrix3d hn = hill_to_inertial(frame_);
    attitude_.sigma_bn =
        reference_for(step.pointing, {frame_, hn, body_to_hill(t0_s, frame_), step.fsw.head<3>()})
            .sigma_rn;
    attitude_.omega_bn_b_rad_s.setZero();
    quasi_static_power(hn, Eigen::Vector3d::Zero());
  }
  double min_range2 = step.min_range * step.min_range;

  long c = 0;
  while (c < step.controls) {
    const int n = static_cast<int>(std::min<long>(controls_per_science_, step.controls - c));
    const double block_s = n * h;
    const double tb_s = ns_to_seconds(step.t0_ns + c * control_step_ns_);
    const bool fine = step.rigid && !settled;
    const HillState fsw0 = step.fsw;
    const AsteroidOrbitState frame0 = frame_;
    const HillState e0 = step.use_estimate ? HillState(x_ - step.fsw) : HillState::Zero();
    HillState fsw_mid = step.fsw;
    // Speeds stay below 1 m/s (K1 × the largest chord, 0.75 m/s): 2 m/s bounds the block's reach.
    const bool power_per_control =
        fine ||
        !power_.certainly_sunlit(x_.head<3>(),
                                 (step.fsw.tail<3>().norm() + e0.tail<3>().norm() + 2.0) * block_s);
    const double generated_start_w = qs_generated_w, consumed_start_w = qs_consumed_w;

    for (int j = 0; j < n; ++j) {
      const double t_s = ns_to_seconds(step.t0_ns + (c + j) * control_step_ns_);
      const AsteroidOrbitState frame_k = j == 0 ? frame_ : step.frames.at(t_s);
      // Eq. 7 at the control step from the flight software's state, and the acceleration it holds.
      const Eigen::Vector3d f_x = dynamics_.natural_acceleration(frame_k, step.fsw);
      const Eigen::Vector3d control_m_s2 =
          controller.command_from(step.fsw, f_x, dynamics_.natural_acceleration(frame_k, x_ref));
      controller_.record(control_m_s2, h);  // ΔV += |u| dt
      const Eigen::Vector3d accel = f_x + control_m_s2;
      const double tj = j * h;
      const Eigen::Vector3d r_true =
          step.use_estimate ? Eigen::Vector3d(step.fsw.head<3>() + e0.head<3>() + tj * e0.tail<3>())
                            : Eigen::Vector3d(step.fsw.head<3>());

      if (fine) {
        // Slewing: the reference loop's control step (reference, MRP feedback, power, link).
        const Eigen::Matrix3d hn = hill_to_inertial(frame_k);
        const PointingInputs in{frame_k, hn, body_to_hill(t_s, frame_k), step.fsw.head<3>()};
        const AttitudeReference reference = reference_for(step.pointing, in);
        if (j + 2 >= n) rate.add(t_s, reference.sigma_rn);  // the block end's check needs these
        const Eigen::Vector3d wheel_torque = attitude_control_torque(reference);
        small_body::PowerLoads loads = step.base_loads;
        loads.wheels_w = wheel_power_w(attitude_.wheel_speed_rad_s, wheel_torque, scenario_.wheels);
        const Eigen::Matrix3d body_to_hill_axes =
            hn.transpose() * mrp_to_dcm(attitude_.sigma_bn).transpose();
        power_.step_at_sun_distance(frame_k.sun_distance_m, h, r_true,
                                    body_to_hill_axes * scenario_.panel_normal_b, loads);
        if (power_.battery_empty()) tm.battery_empty = true;
        if (step.transmitter && (schedule_.stations_at(t_s) & step.visible) != 0 &&
            (body_to_hill_axes * scenario_.antenna_b).dot(earth_direction_hill_) >=
                step.cos_pointing_tolerance)
          step.link_s += h;
        for (int d = 0; d < substeps; ++d)
          rigid_body_.step(attitude_, wheel_torque, Eigen::Vector3d::Zero(), dynamics_s);
      } else {
        if (power_per_control) {
          power_.step_at_sun_distance(frame_k.sun_distance_m, h, r_true, qs_panel_hill, qs_loads);
          if (power_.battery_empty()) tm.battery_empty = true;
        }
        if (qs_antenna_on_earth && (schedule_.stations_at(t_s) & step.visible) != 0)
          step.link_s += h;
      }

      // The held acceleration over the control step.
      if (2 * j + 1 == n) {  // odd block: its middle is half-way through this control step
        fsw_mid.head<3>() =
            step.fsw.head<3>() + (0.5 * h) * step.fsw.tail<3>() + (0.125 * h * h) * accel;
        fsw_mid.tail<3>() = step.fsw.tail<3>() + (0.5 * h) * accel;
      }
      step.fsw.head<3>() += h * step.fsw.tail<3>() + (0.5 * h * h) * accel;
      step.fsw.tail<3>() += h * accel;
      if (2 * (j + 1) == n) fsw_mid = step.fsw;
      min_range2 =
          std::min(min_range2,
                   step.use_estimate
                       ? (step.fsw.head<3>() + e0.head<3>() + (tj + h) * e0.tail<3>()).squaredNorm()
                       : step.fsw.head<3>().squaredNorm());
    }
    c += n;
    tm.time_ns = step.t0_ns + c * control_step_ns_;
    const double te_s = ns_to_seconds(tm.time_ns);
    frame_ = step.frames.at(te_s);

    if (step.use_estimate) {
      // The truth: x̂ + e, e by one RK4 step over the block.
      const AsteroidOrbitState frame_mid = step.frames.at(tb_s + 0.5 * block_s);
      const Eigen::Vector3d f0 = dynamics_.natural_acceleration(frame0, fsw0);
      const Eigen::Vector3d fm = dynamics_.natural_acceleration(frame_mid, fsw_mid);
      const Eigen::Vector3d f1 = dynamics_.natural_acceleration(frame_, step.fsw);
      const auto de = [this](const AsteroidOrbitState& frame, const HillState& xh,
                             const Eigen::Vector3d& f_xh, const HillState& e) {
        HillState d;
        d.head<3>() = e.tail<3>();
        d.tail<3>() = dynamics_.natural_acceleration(frame, HillState(xh + e)) - f_xh;
        return d;
      };
      const HillState k1 = de(frame0, fsw0, f0, e0);
      const HillState k2 = de(frame_mid, fsw_mid, fm, e0 + (0.5 * block_s) * k1);
      const HillState k3 = de(frame_mid, fsw_mid, fm, e0 + (0.5 * block_s) * k2);
      const HillState k4 = de(frame_, step.fsw, f1, e0 + block_s * k3);
      x_ = step.fsw + e0 + (block_s / 6.0) * (k1 + 2.0 * (k2 + k3) + k4);
      const small_body::HillJacobian jacobian_end = dynamics_.jacobian(frame_, step.fsw);
      step.transition =
          small_body::HillDynamics::transition_over(step.jacobian_start, jacobian_end, block_s) *
          step.transition;
      step.jacobian_start = jacobian_end;
    } else {
      x_ = step.fsw;
    }

    // The attitude at the block's end: settled yet, or still quasi-static?
    const Eigen::Matrix3d hn_end = hill_to_inertial(frame_);
    const PointingInputs in_end{frame_, hn_end, body_to_hill(te_s, frame_), step.fsw.head<3>()};
    const AttitudeReference reference_end = reference_for(step.pointing, in_end);
    Eigen::Vector3d qs_torque = Eigen::Vector3d::Zero();
    bool quasi_static_end = false;
    if (!step.rigid) {
      attitude_.sigma_bn = reference_end.sigma_rn;
      attitude_.omega_bn_b_rad_s.setZero();
      quasi_static_end = true;
    } else {
      rate.add(te_s, reference_end.sigma_rn);
      if (fine) {
        if (rate.known()) {
          const Eigen::Vector3d h_n = rigid_body_.total_angular_momentum_n(attitude_);
          const QuasiStatic q = quasi_static(reference_end, rate, h_n);
          if (quasi_static_valid(q) &&
              mrp_subtract(attitude_.sigma_bn, q.attitude.sigma_bn).norm() <=
                  scenario_.settle_attitude_error &&
              (attitude_.omega_bn_b_rad_s - q.attitude.omega_bn_b_rad_s).norm() <=
                  scenario_.settle_rate_error_rad_s) {
            settled = true;
            momentum_n = h_n;
            attitude_ = q.attitude;
            qs_torque = q.wheel_torque;
            quasi_static_end = true;
          }
        }
      } else {
        const QuasiStatic q = quasi_static(reference_end, rate, momentum_n);
        if (quasi_static_valid(q)) {
          attitude_ = q.attitude;
          qs_torque = q.wheel_torque;
          quasi_static_end = true;
        } else {
          settled = false;  // flown from the block's start attitude on (a reference that jumped)
        }
      }
    }
    if (!fine) {
      if (quasi_static_end) quasi_static_power(hn_end, qs_torque);
      if (!power_per_control) {
        const double w1 = quasi_static_end ? (n - 1) / (2.0 * n) : 0.0;
        power_.apply((1.0 - w1) * generated_start_w + w1 * qs_generated_w,
                     (1.0 - w1) * consumed_start_w + w1 * qs_consumed_w, block_s);
        if (power_.battery_empty()) tm.battery_empty = true;
      }
    } else if (quasi_static_end) {
      quasi_static_power(hn_end, qs_torque);
    }

    science_step(step, te_s, block_s, &reference_end);
  }
  step.min_range = std::min(step.min_range, std::sqrt(min_range2));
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
