#include "nodes/step/small_body_messages.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "nodes/step/message_checks.hpp"
#include "nodes/step/step_io.hpp"
#include "sim/small_body/waypoints.hpp"

namespace corvus::graph {
namespace {

using sim::small_body::HillState;
using sim::small_body::map_count;
using sim::small_body::map_region_count;
constexpr int kWaypoints = sim::small_body::waypoint_count;

std::uint8_t pointing_message(sim::small_body::PointingReference p) {
  switch (p) {
    case sim::small_body::PointingReference::sun:
      return msg::POINTING_SUN;
    case sim::small_body::PointingReference::earth:
      return msg::POINTING_GROUND_STATION;
    case sim::small_body::PointingReference::target:
      return msg::POINTING_TARGET;
    case sim::small_body::PointingReference::asteroid:
      return msg::POINTING_NADIR;  // the map instrument at the asteroid's centre
  }
  return msg::POINTING_SUN;
}

std::optional<sim::small_body::PointingReference> pointing_reference(std::uint8_t p) {
  switch (p) {
    case msg::POINTING_SUN:
      return sim::small_body::PointingReference::sun;
    case msg::POINTING_GROUND_STATION:
      return sim::small_body::PointingReference::earth;
    case msg::POINTING_TARGET:
      return sim::small_body::PointingReference::target;
    case msg::POINTING_NADIR:
      return sim::small_body::PointingReference::asteroid;
    default:
      return std::nullopt;
  }
}

std::uint8_t instrument_message(sim::SmallBodyInstrument i) {
  switch (i) {
    case sim::SmallBodyInstrument::off:
      return msg::INSTRUMENT_OFF;
    case sim::SmallBodyInstrument::imager:
      return msg::INSTRUMENT_IMAGER_A;
    case sim::SmallBodyInstrument::mapper:
      return msg::INSTRUMENT_MAPPER;
  }
  return msg::INSTRUMENT_OFF;
}

std::optional<sim::SmallBodyInstrument> instrument(std::uint8_t i) {
  switch (i) {
    case msg::INSTRUMENT_OFF:
      return sim::SmallBodyInstrument::off;
    case msg::INSTRUMENT_IMAGER_A:
      return sim::SmallBodyInstrument::imager;
    case msg::INSTRUMENT_MAPPER:
      return sim::SmallBodyInstrument::mapper;
    default:
      return std::nullopt;
  }
}

template <std::size_t N>
HillState hill_state(const std::array<double, N>& r, const std::array<double, N>& v) {
  HillState x;
  x << r[0], r[1], r[2], v[0], v[1], v[2];
  return x;
}

template <std::size_t N>
void copy_state(const HillState& x, std::array<double, N>& r, std::array<double, N>& v) {
  for (int i = 0; i < 3; ++i) {
    r[i] = x[i];
    v[i] = x[3 + i];
  }
}

// A 6 × 6 matrix as the messages carry it: 36 doubles, row-major.
using RowMajorStateMatrix = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
void copy_row_major(const nav::StateMatrix& matrix, double* out) {
  Eigen::Map<RowMajorStateMatrix> row_major(out);
  row_major = matrix;
}
nav::StateMatrix from_row_major(const double* in) {
  return Eigen::Map<const RowMajorStateMatrix>(in);
}

std::optional<std::string> check_record(const msg::ExecutiveRecord& r, int actions) {
  if (auto e = check_index("record.requested_mode", r.requested_mode(), actions)) return e;
  if (auto e = check_index("record.commanded_mode", r.commanded_mode(), actions)) return e;
  if (!finite(r.waypoint_change_time_s()) || r.waypoint_change_time_s() < 0.0)
    return std::string("record.waypoint_change_time_s is not a finite time >= 0");
  return std::nullopt;
}

}  // namespace

// ---- checks ------------------------------------------------------------------------------------

std::optional<std::string> check_small_body_measurement(const msg::Measurement& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.frame() != msg::FRAME_HILL) return std::string("frame is not FRAME_HILL");
  if ((m.valid() & (msg::MEASURED_POSITION | msg::MEASURED_VELOCITY)) !=
      (msg::MEASURED_POSITION | msg::MEASURED_VELOCITY))
    return std::string("no position and velocity measurement");
  if (!finite(m.position_m()) || !finite(m.velocity_m_s()) || !finite(m.propagated_position_m()) ||
      !finite(m.propagated_velocity_m_s()) || !finite(m.propagated_transition()))
    return std::string("non-finite measurement");
  return std::nullopt;
}

std::optional<std::string> check_small_body_resources(const msg::Resources& m) {
  if (auto r = check_header(m.header())) return r;
  if (auto r = check_fraction("charge_fraction", m.charge_fraction(), 1.0)) return r;
  if (auto r = check_fraction("eclipse_factor", m.eclipse_factor(), 1.0)) return r;
  if (!finite(m.stored_data_bits()) || m.stored_data_bits() < 0.0)
    return std::string("stored_data_bits is not a finite value >= 0");
  return std::nullopt;
}

std::optional<std::string> check_small_body_science(const msg::Science& m) {
  if (auto r = check_header(m.header())) return r;
  const msg::SmallBodyScience& s = m.small_body();
  if (auto r = check_index("small_body.waypoint", s.waypoint(), kWaypoints)) return r;
  if (auto r = check_index("small_body.previous_waypoint", s.previous_waypoint(), kWaypoints))
    return r;
  if (s.nearest_target() < -1 || s.nearest_target() >= sim::small_body::imaging_target_count)
    return std::string("small_body.nearest_target out of range");
  if (!finite(s.waypoint_hill_m()) || !finite(s.previous_waypoint_hill_m()) ||
      !finite(s.nearest_target_hill_m()) || !finite(s.map_region_fraction()) ||
      !finite(s.waypoint_change_time_s()) || !finite(s.delta_v_used_m_s()) ||
      !finite(s.ground_station_indicator()) || !finite(s.link_time_s()))
    return std::string("non-finite small_body science");
  if (auto r = check_fraction("small_body.buffer_fraction", s.buffer_fraction(), 1.0)) return r;
  for (double f : s.map_region_fraction())
    if (f < 0.0 || f > 1.0) return std::string("small_body.map_region_fraction out of range");
  if (s.targets_imaged() < 0 || s.targets_imaged() > sim::small_body::imaging_target_count ||
      s.targets_downlinked() < 0 || s.targets_downlinked() > s.targets_imaged())
    return std::string("small_body target counts out of range");
  if (!finite(m.reward())) return std::string("non-finite reward");
  return std::nullopt;
}

std::optional<std::string> check_small_body_truth(const msg::Truth& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.frame() != msg::FRAME_HILL) return std::string("frame is not FRAME_HILL");
  if (!finite(m.position_m()) || !finite(m.velocity_m_s())) return std::string("non-finite truth");
  return std::nullopt;
}

std::optional<std::string> check_small_body_estimate(const msg::Estimate& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.kind() > msg::ESTIMATE_PROPAGATED) return std::string("kind out of range");
  if (m.state().size() != 6) return std::string("state: expected 6 entries");
  if (m.covariance().size() != 36) return std::string("covariance: expected 36 entries");
  if (!finite(m.state()) || !finite(m.covariance()) || !finite(m.position_m()) ||
      !finite(m.velocity_m_s()))
    return std::string("non-finite estimate");
  for (int i = 0; i < 6; ++i)
    if (!(m.covariance()[static_cast<std::size_t>(7 * i)] > 0.0))
      return std::string("covariance diagonal not positive");
  return std::nullopt;
}

std::optional<std::string> check_small_body_request(const msg::Request& m, int actions) {
  return check_mode_request(m, actions);
}

std::optional<std::string> check_small_body_command(const msg::Command& m, int actions) {
  return check_mode_command(m, actions);
}

std::optional<std::string> check_small_body_config(const msg::FswConfig& m, int actions) {
  if (auto r = check_header(m.header())) return r;
  if (auto r = check_index("mode", m.mode(), actions)) return r;
  if (!pointing_reference(m.pointing())) return std::string("pointing out of range");
  if (!instrument(m.instrument())) return std::string("instrument out of range");
  if (auto r = check_index("waypoint", m.waypoint(), kWaypoints)) return r;
  if (m.duration_ns() <= 0) return std::string("duration_ns not positive");
  if (!finite(m.estimate_position_m()) || !finite(m.estimate_velocity_m_s()))
    return std::string("non-finite estimate");
  return check_record(m.record(), actions);
}

std::optional<std::string> check_small_body_schedule(const msg::Schedule& m) {
  if (auto r = check_header(m.header())) return r;
  std::int64_t previous_end = -1;
  for (std::size_t k = 0; k < m.windows().size(); ++k) {
    const msg::ContactWindow& w = m.windows()[k];
    if (w.start_ns() < 0 || w.end_ns() <= w.start_ns())
      return "window " + std::to_string(k) + ": end not after start";
    if (w.start_ns() < previous_end)
      return "window " + std::to_string(k) + " starts before the previous one ends";
    if (w.station_mask() > sim::small_body::all_dsn_stations)
      return "window " + std::to_string(k) + ": station_mask out of range";
    previous_end = w.end_ns();
  }
  if (m.outages_applied() != m.outages().size())
    return "outages_applied " + std::to_string(m.outages_applied()) + " but " +
           std::to_string(m.outages().size()) + " outages listed";
  for (std::size_t k = 0; k < m.outages().size(); ++k) {
    const msg::OutageInForce& o = m.outages()[k];
    if (o.station_mask() == 0 || o.station_mask() > sim::small_body::all_dsn_stations)
      return "outage " + std::to_string(k) + ": station_mask out of range";
    if (o.start_ns() < 0 || (o.end_ns() != -1 && o.end_ns() <= o.start_ns()))
      return "outage " + std::to_string(k) + ": end not after start";
  }
  return std::nullopt;
}

// ---- sim ---------------------------------------------------------------------------------------

void fill_small_body_measurement(const sim::SmallBodyTelemetry& tm,
                                 const sim::SmallBodyScenario& scenario, msg::Measurement& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  m.frame(msg::FRAME_HILL);
  m.valid(msg::MEASURED_POSITION | msg::MEASURED_VELOCITY);
  copy_state(tm.measurement, m.position_m(), m.velocity_m_s());
  copy_state(tm.flight_state, m.propagated_position_m(), m.propagated_velocity_m_s());
  copy_row_major(tm.flight_transition, m.propagated_transition().data());
  m.navigation_mode(tm.navigation_measurement);
  // Table 2's white-noise sigmas (0 when the scenario's observation is the truth).
  const bool noisy = scenario.observation == sim::SmallBodyObservation::noisy;
  m.position_sigma_m(noisy ? scenario.navigation.position_sigma_m : 0.0);
  m.velocity_sigma_m_s(noisy ? scenario.navigation.velocity_sigma_m_s : 0.0);
}

void fill_small_body_resources(const sim::SmallBodyTelemetry& tm,
                               const sim::SmallBodyScenario& scenario, msg::Resources& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  m.charge_wh(tm.charge_wh);
  m.charge_fraction(tm.charge_fraction);
  m.eclipse_factor(tm.eclipse_factor);
  m.energy_generated_wh(tm.energy_generated_wh);
  m.energy_consumed_wh(tm.energy_consumed_wh);
  m.stored_data_bits(static_cast<double>(tm.stored_bits));
  m.data_capacity_bits(scenario.data.capacity_bits);
  m.battery_empty(tm.battery_empty);
  m.buffer_overflow(tm.buffer_full);
}

void fill_small_body_science(const sim::SmallBodyTelemetry& tm, double waypoint_change_time_s,
                             double reward, msg::Science& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  m.previous_mode(-1);  // earth_imaging's
  msg::SmallBodyScience& s = m.small_body();
  s.waypoint(sim::small_body::waypoint_flat_index(tm.waypoint));
  s.previous_waypoint(sim::small_body::waypoint_flat_index(tm.previous_waypoint));
  copy_vector3(tm.waypoint_hill_m, s.waypoint_hill_m());
  copy_vector3(tm.previous_waypoint_hill_m, s.previous_waypoint_hill_m());
  s.waypoint_change_time_s(waypoint_change_time_s);
  s.nearest_target(tm.nearest_target);
  copy_vector3(tm.nearest_target_hill_m, s.nearest_target_hill_m());
  s.targets_imaged(tm.targets_imaged);
  s.targets_downlinked(tm.targets_downlinked);
  int collected = 0;
  for (int j = 0; j < map_count; ++j) {
    s.map_points_collected()[j] = tm.map_points_collected[j];
    s.map_points_downlinked()[j] = tm.map_points_downlinked[j];
    s.new_map_points()[j] = tm.new_map_points[j];
    s.new_downlinked_map_points()[j] = tm.new_downlinked_map_points[j];
    collected += tm.map_points_collected[j];
    for (int r = 0; r < map_region_count; ++r)
      s.map_region_fraction()[static_cast<std::size_t>(j * map_region_count + r)] =
          tm.map_region_fraction[j][r];
  }
  s.in_eclipse(tm.in_eclipse);
  s.buffer_fraction(tm.buffer_fraction);
  s.delta_v_used_m_s(tm.delta_v_used_m_s);
  s.ground_station_indicator(tm.ground_station_indicator);
  s.new_images(tm.new_images);
  s.new_downlinked_images(tm.new_downlinked_images);
  s.link_time_s(tm.link_time_s);
  s.failed(tm.failed());
  m.map_coverage_fraction(static_cast<double>(collected) /
                          (map_count * sim::small_body::map_point_count));
  m.downlinked_bits(static_cast<double>(tm.downlinked_bits));
  m.in_downlink_window(tm.ground_station_indicator == 1.0);
  m.reward(reward);
}

void fill_small_body_truth(const sim::SmallBodyTelemetry& tm, std::uint64_t trajectory_hash,
                           msg::Truth& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  m.frame(msg::FRAME_HILL);
  copy_state(tm.hill_state, m.position_m(), m.velocity_m_s());
  copy_vector3(tm.attitude.sigma_bn, m.sigma_bn());
  copy_vector3(tm.attitude.omega_bn_b_rad_s, m.omega_bn_b_rad_s());
  m.wheel_speed_rad_s().resize(3);
  for (int i = 0; i < 3; ++i) m.wheel_speed_rad_s()[i] = tm.attitude.wheel_speed_rad_s[i];
  m.attitude_error_norm(tm.attitude_error_norm);
  m.body_rate_norm_rad_s(tm.attitude.omega_bn_b_rad_s.norm());
  m.trajectory_hash(trajectory_hash);
}

HillState measured_hill_state(const msg::Measurement& m) {
  return hill_state(m.position_m(), m.velocity_m_s());
}
HillState propagated_hill_state(const msg::Measurement& m) {
  return hill_state(m.propagated_position_m(), m.propagated_velocity_m_s());
}
nav::StateMatrix propagated_transition(const msg::Measurement& m) {
  return from_row_major(m.propagated_transition().data());
}
HillState truth_hill_state(const msg::Truth& m) {
  return hill_state(m.position_m(), m.velocity_m_s());
}
HillState estimate_hill_state(const msg::Estimate& m) {
  HillState x;
  for (int i = 0; i < 6; ++i) x[i] = m.state()[static_cast<std::size_t>(i)];
  return x;
}
HillState estimate_covariance_diagonal(const msg::Estimate& m) {
  HillState d;
  for (int i = 0; i < 6; ++i) d[i] = m.covariance()[static_cast<std::size_t>(7 * i)];
  return d;
}

// ---- nav ---------------------------------------------------------------------------------------

void fill_small_body_estimate(const msg::Header& boundary, std::uint8_t kind,
                              std::int64_t measurement_step, const HillState& state,
                              const nav::StateMatrix& covariance, msg::Estimate& e) {
  e.header().step(boundary.step());
  e.header().sim_time_ns(boundary.sim_time_ns());
  e.kind(kind);
  e.measurement_step(measurement_step);
  copy_state(state, e.position_m(), e.velocity_m_s());
  e.state().resize(6);
  for (int i = 0; i < 6; ++i) e.state()[static_cast<std::size_t>(i)] = state[i];
  e.covariance().resize(36);
  copy_row_major(covariance, e.covariance().data());
}

// ---- policy ------------------------------------------------------------------------------------

policy::SmallBodyObservationInputs small_body_observation_inputs(const msg::Estimate& estimate,
                                                                 const msg::Science& science,
                                                                 const msg::Resources& resources,
                                                                 double ground_station_indicator) {
  const msg::SmallBodyScience& s = science.small_body();
  policy::SmallBodyObservationInputs in;
  in.state = estimate_hill_state(estimate);
  in.nearest_target_hill_m = vector3(s.nearest_target_hill_m());
  in.waypoint_hill_m = vector3(s.waypoint_hill_m());
  in.previous_waypoint_hill_m = vector3(s.previous_waypoint_hill_m());
  in.targets_imaged = s.targets_imaged();
  in.targets_downlinked = s.targets_downlinked();
  for (int j = 0; j < map_count; ++j)
    for (int r = 0; r < map_region_count; ++r)
      in.map_region_fraction[j][r] =
          s.map_region_fraction()[static_cast<std::size_t>(j * map_region_count + r)];
  in.charge_fraction = resources.charge_fraction();
  in.in_eclipse = s.in_eclipse();
  in.buffer_fraction = s.buffer_fraction();
  in.delta_v_used_m_s = s.delta_v_used_m_s();
  in.ground_station_indicator = ground_station_indicator;
  in.covariance_diagonal = estimate_covariance_diagonal(estimate);
  return in;
}

// ---- ground ------------------------------------------------------------------------------------

void fill_small_body_schedule(std::span<const sim::small_body::DownlinkWindow> windows,
                              std::uint32_t revision, std::span<const ScheduledOutage> outages,
                              double data_rate_bps, double min_elevation_rad, msg::Schedule& m) {
  m.revision(revision);
  m.outages_applied(static_cast<std::uint32_t>(outages.size()));
  m.outages().resize(outages.size());
  for (std::size_t k = 0; k < outages.size(); ++k) {
    msg::OutageInForce& o = m.outages()[k];
    o.outage_id(outages[k].id);
    o.station_mask(outages[k].outage.stations);
    o.start_ns(std::llround(outages[k].outage.start_s * 1e9));
    o.end_ns(std::isfinite(outages[k].outage.end_s) ? std::llround(outages[k].outage.end_s * 1e9)
                                                    : -1);
  }
  m.windows().resize(windows.size());
  for (std::size_t k = 0; k < windows.size(); ++k) {
    msg::ContactWindow& w = m.windows()[k];
    w.station() = sim::small_body::dsn_station_names(windows[k].stations).c_str();
    w.start_ns(std::llround(windows[k].start_s * 1e9));
    w.end_ns(std::llround(windows[k].end_s * 1e9));
    w.min_elevation_rad(min_elevation_rad);
    w.data_rate_bps(data_rate_bps);
    w.station_mask(windows[k].stations);
  }
}

std::vector<sim::DsnOutage> schedule_outages(const msg::Schedule& m) {
  std::vector<sim::DsnOutage> out(m.outages().size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const msg::OutageInForce& o = m.outages()[k];
    out[k].stations = static_cast<sim::small_body::StationMask>(o.station_mask());
    out[k].start_s = static_cast<double>(o.start_ns()) / 1e9;
    out[k].end_s = o.end_ns() < 0 ? std::numeric_limits<double>::infinity()
                                  : static_cast<double>(o.end_ns()) / 1e9;
  }
  return out;
}

std::vector<sim::small_body::DownlinkWindow> schedule_windows(const msg::Schedule& m) {
  std::vector<sim::small_body::DownlinkWindow> out(m.windows().size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const msg::ContactWindow& w = m.windows()[k];
    out[k].start_s = static_cast<double>(w.start_ns()) / 1e9;
    out[k].end_s = static_cast<double>(w.end_ns()) / 1e9;
    out[k].stations = static_cast<sim::small_body::StationMask>(w.station_mask());
  }
  return out;
}

// ---- executive ---------------------------------------------------------------------------------

void fill_small_body_config(const sim::SmallBodyConfiguration& c, const SmallBodyRecord& record,
                            double waypoint_radius_m, msg::FswConfig& m) {
  m.mode(c.mode);
  m.pointing(pointing_message(c.pointing));
  m.instrument(instrument_message(c.instrument));
  m.transmitter_on(c.transmitter_on);
  m.momentum_dump(false);
  m.nav_update(c.navigation_update);
  m.waypoint(sim::small_body::waypoint_flat_index(c.waypoint));
  copy_vector3(sim::small_body::waypoint_hill_position_m(c.waypoint, waypoint_radius_m),
               m.waypoint_position_m());
  m.duration_ns(std::llround(c.duration_s * 1e9));
  m.control_on_estimate(c.control_on_estimate);
  m.control_dead_band(c.control_dead_band);
  copy_state(c.navigation_estimate, m.estimate_position_m(), m.estimate_velocity_m_s());
  msg::ExecutiveRecord& r = m.record();
  r.requested_mode(record.requested_mode);
  r.commanded_mode(record.commanded_mode);
  r.executed_mode(c.mode);
  r.overridden(record.overridden);
  r.shield_state(record.shield_state);
  r.waypoint_move(record.waypoint_move);
  r.waypoint_changed(record.waypoint_changed);
  r.waypoint_change_time_s(record.waypoint_change_time_s);
}

sim::SmallBodyConfiguration to_small_body_configuration(const msg::FswConfig& m) {
  sim::SmallBodyConfiguration c;
  c.mode = m.mode();
  c.pointing = pointing_reference(m.pointing()).value_or(sim::small_body::PointingReference::sun);
  c.instrument = instrument(m.instrument()).value_or(sim::SmallBodyInstrument::off);
  c.transmitter_on = m.transmitter_on();
  c.waypoint = sim::small_body::waypoint_from_flat_index(m.waypoint());
  c.navigation_update = m.nav_update();
  c.control_on_estimate = m.control_on_estimate();
  c.navigation_estimate = hill_state(m.estimate_position_m(), m.estimate_velocity_m_s());
  c.control_dead_band = m.control_dead_band();
  // ns / 1e9: exact for whole milliseconds (the mode durations and the horizon cut are whole s).
  c.duration_s = static_cast<double>(m.duration_ns()) / 1e9;
  return c;
}

int small_body_action_count(const policy::SmallBodySetup& setup) {
  return static_cast<int>(policy::small_body_action_names(setup.mdp.navigation_action).size());
}

}  // namespace corvus::graph
