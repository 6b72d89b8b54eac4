#include "nodes/step/earth_imaging_messages.hpp"

#include <cmath>
#include <cstdint>

#include "nodes/step/message_checks.hpp"
#include "nodes/step/step_io.hpp"

namespace corvus::graph {
namespace {

std::optional<std::string> check_mode(const char* field, std::int32_t mode) {
  return check_index(field, mode, kEarthImagingModes);
}

std::optional<std::string> check_view(const msg::TargetView& v) {
  if (!finite(v.sez_position_m()) || !finite(v.sez_velocity_m_s()) || !finite(v.elevation_rad()) ||
      !finite(v.range_m()))
    return std::string("non-finite target view");
  return std::nullopt;
}

template <std::size_t N>
void copy(const Eigen::Vector3d& from, std::array<double, N>& to) {
  copy_vector3(from, to);
}

}  // namespace

std::optional<std::string> check_clock(const msg::Clock& m) {
  if (auto r = check_header(m.header())) return r;
  if (m.last_step() < -1) return std::string("last_step below -1");
  return std::nullopt;
}

std::optional<std::string> check_measurement(const msg::Measurement& m) {
  if (auto r = check_header(m.header())) return r;
  if (!finite(m.position_m()) || !finite(m.velocity_m_s()) || !finite(m.sigma_bn()) ||
      !finite(m.omega_bn_b_rad_s()) || !finite(m.wheel_speed_rad_s()))
    return std::string("non-finite measurement");
  return std::nullopt;
}

std::optional<std::string> check_resources(const msg::Resources& m) {
  if (auto r = check_header(m.header())) return r;
  if (auto r = check_fraction("charge_fraction", m.charge_fraction(), 1.0)) return r;
  // Wheel fractions may exceed 1 at the step that ends in overspeed; they stay finite.
  if (auto r = check_fraction("max_wheel_speed_fraction", m.max_wheel_speed_fraction(), 1e6))
    return r;
  if (auto r = check_fraction("wheel_speed_norm_fraction", m.wheel_speed_norm_fraction(), 1e6))
    return r;
  return std::nullopt;
}

std::optional<std::string> check_science(const msg::Science& m) {
  if (auto r = check_header(m.header())) return r;
  if (auto r = check_view(m.target())) return r;
  if (m.time_since_capture_s().size() != kEarthImagingCounters)
    return "time_since_capture_s has " + std::to_string(m.time_since_capture_s().size()) +
           " entries, expected 2";
  if (!finite(m.time_since_capture_s())) return std::string("non-finite time_since_capture_s");
  if (m.previous_mode() < -1 || m.previous_mode() >= executive::imaging_mode_count)
    return "previous_mode " + std::to_string(m.previous_mode()) + " is not -1 or a mode 0..3";
  if (m.header().step() > 0 && m.previous_mode() < 0)
    return std::string("previous_mode is -1 after step 0");
  return std::nullopt;
}

std::optional<std::string> check_truth(const msg::Truth& m) {
  if (auto r = check_header(m.header())) return r;
  if (!finite(m.attitude_error_norm()) || !finite(m.body_rate_norm_rad_s()))
    return std::string("non-finite attitude error or body rate");
  return std::nullopt;
}

std::optional<std::string> check_estimate(const msg::Estimate& m) {
  if (auto r = check_header(m.header())) return r;
  if (auto r = check_view(m.target())) return r;
  if (!finite(m.attitude_error_norm()) || !finite(m.body_rate_norm_rad_s()) ||
      !finite(m.max_wheel_speed_fraction()) || !finite(m.wheel_speed_norm_fraction()) ||
      !finite(m.charge_fraction()))
    return std::string("non-finite estimate");
  if (m.time_since_capture_s().size() != kEarthImagingCounters)
    return std::string("time_since_capture_s: expected 2 entries");
  if (!finite(m.time_since_capture_s())) return std::string("non-finite time_since_capture_s");
  return std::nullopt;
}

std::optional<std::string> check_request(const msg::Request& m) {
  return check_mode_request(m, kEarthImagingModes);
}

std::optional<std::string> check_command(const msg::Command& m) {
  return check_mode_command(m, kEarthImagingModes);
}

std::optional<std::string> check_config(const msg::FswConfig& m) {
  if (auto r = check_header(m.header())) return r;
  if (auto r = check_mode("mode", m.mode())) return r;
  if (m.pointing() > msg::POINTING_ANTI_SUN) return std::string("pointing out of range");
  if (m.instrument() > msg::INSTRUMENT_IMAGER_B) return std::string("instrument out of range");
  if (m.duration_ns() <= 0) return std::string("duration_ns not positive");
  const msg::ExecutiveRecord& r = m.record();
  if (auto e = check_mode("record.requested_mode", r.requested_mode())) return e;
  if (auto e = check_mode("record.commanded_mode", r.commanded_mode())) return e;
  if (auto e = check_mode("record.executed_mode", r.executed_mode())) return e;
  if (r.executed_mode() != m.mode()) return std::string("record.executed_mode differs from mode");
  if (r.time_since_capture_s().size() != kEarthImagingCounters)
    return std::string("record.time_since_capture_s: expected 2 entries");
  if (!finite(r.time_since_capture_s())) return std::string("non-finite record counters");
  return std::nullopt;
}

void fill_measurement(const sim::EarthImagingTelemetry& tm, msg::Measurement& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  m.valid(msg::MEASURED_POSITION | msg::MEASURED_VELOCITY | msg::MEASURED_ATTITUDE |
          msg::MEASURED_BODY_RATE | msg::MEASURED_WHEEL_SPEED);
  copy(tm.orbit.position_m, m.position_m());
  copy(tm.orbit.velocity_m_s, m.velocity_m_s());
  copy(tm.attitude.sigma_bn, m.sigma_bn());
  copy(tm.attitude.omega_bn_b_rad_s, m.omega_bn_b_rad_s());
  m.wheel_speed_rad_s().resize(3);
  for (int i = 0; i < 3; ++i) m.wheel_speed_rad_s()[i] = tm.attitude.wheel_speed_rad_s[i];
  // Truth pass-through: no sensor noise in the earth_imaging scenario.
  m.position_sigma_m(0.0);
  m.velocity_sigma_m_s(0.0);
  m.attitude_sigma(0.0);
  m.body_rate_sigma_rad_s(0.0);
}

void fill_resources(const sim::EarthImagingTelemetry& tm, msg::Resources& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  m.charge_wh(tm.charge_wh);
  m.charge_fraction(tm.charge_fraction);
  m.eclipse_factor(tm.eclipse_factor);
  m.energy_generated_wh(tm.energy_generated_wh);
  m.energy_consumed_wh(tm.energy_consumed_wh);
  m.min_charge_fraction_step(tm.min_charge_fraction_step);
  copy(tm.wheel_momentum_b, m.wheel_momentum_b_nms());
  m.max_wheel_speed_fraction(tm.max_wheel_speed_fraction);
  m.wheel_speed_norm_fraction(tm.wheel_speed_norm_fraction);
  m.max_wheel_speed_fraction_step(tm.max_wheel_speed_fraction_step);
  m.dump_impulse_n_m_s(tm.dump_impulse_n_m_s);
  m.wheel_overspeed(tm.wheel_overspeed);
  m.battery_empty(tm.battery_empty);
}

void fill_science(const sim::EarthImagingTelemetry& tm, const sim::EarthImagingScenario& s,
                  double t_a, double t_b, int previous_mode, double reward, msg::Science& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  msg::TargetView& v = m.target();
  v.target() = s.site.name.c_str();
  v.in_access(tm.target_view.in_access);
  v.elevation_rad(tm.target_view.elevation_rad);
  v.range_m(tm.target_view.range_m);
  copy(tm.target_view.sez_position_m, v.sez_position_m());
  copy(tm.target_view.sez_velocity_m_s, v.sez_velocity_m_s());
  m.time_since_capture_s().resize(kEarthImagingCounters);
  m.time_since_capture_s()[0] = t_a;
  m.time_since_capture_s()[1] = t_b;
  executive::ImagingFsm fsm({s.image_a_interval_s, s.image_b_interval_s});
  fsm.reset(t_a, t_b);
  m.preferred_mode_mask(fsm.preferred().mask);
  m.previous_mode(static_cast<std::int16_t>(previous_mode));
  m.reward(reward);
}

void fill_truth(const sim::EarthImagingTelemetry& tm, std::uint64_t trajectory_hash,
                msg::Truth& m) {
  m.header().step(tm.step);
  m.header().sim_time_ns(tm.time_ns);
  copy(tm.orbit.position_m, m.position_m());
  copy(tm.orbit.velocity_m_s, m.velocity_m_s());
  copy(tm.attitude.sigma_bn, m.sigma_bn());
  copy(tm.attitude.omega_bn_b_rad_s, m.omega_bn_b_rad_s());
  m.wheel_speed_rad_s().resize(3);
  for (int i = 0; i < 3; ++i) m.wheel_speed_rad_s()[i] = tm.attitude.wheel_speed_rad_s[i];
  m.attitude_error_norm(tm.attitude_error_norm);
  m.mean_attitude_error_norm(tm.mean_attitude_error_norm);
  m.body_rate_norm_rad_s(tm.body_rate_norm_rad_s);
  m.max_body_rate_rad_s_step(tm.max_body_rate_rad_s_step);
  m.trajectory_hash(trajectory_hash);
}

void fill_truth_estimate(const msg::Measurement& meas, const msg::Resources& res,
                         const msg::Science& sci, const msg::Truth& truth, msg::Estimate& e) {
  e.header().step(meas.header().step());
  e.header().sim_time_ns(meas.header().sim_time_ns());
  e.kind(msg::ESTIMATE_TRUTH);
  e.measurement_step(meas.header().step());
  e.position_m(meas.position_m());
  e.velocity_m_s(meas.velocity_m_s());
  e.sigma_bn(meas.sigma_bn());
  e.omega_bn_b_rad_s(meas.omega_bn_b_rad_s());
  e.attitude_error_norm(truth.attitude_error_norm());
  e.body_rate_norm_rad_s(truth.body_rate_norm_rad_s());
  e.max_wheel_speed_fraction(res.max_wheel_speed_fraction());
  e.wheel_speed_norm_fraction(res.wheel_speed_norm_fraction());
  e.charge_fraction(res.charge_fraction());
  e.target(sci.target());
  e.time_since_capture_s().resize(sci.time_since_capture_s().size());
  for (std::size_t i = 0; i < sci.time_since_capture_s().size(); ++i)
    e.time_since_capture_s()[i] = sci.time_since_capture_s()[i];
}

void fill_config_fields(const sim::FswConfiguration& c, msg::FswConfig& m) {
  m.mode(c.mode);
  m.pointing(static_cast<std::uint8_t>(c.pointing));
  m.instrument(static_cast<std::uint8_t>(c.instrument));
  m.momentum_dump(c.momentum_dump);
  m.transmitter_on(false);
  m.nav_update(false);
  m.waypoint(-1);
  m.duration_ns(std::llround(c.duration_s * 1e9));
}

void fill_config(const executive::ExecutiveStep& ex, const executive::ImagingFsm& fsm_after,
                 bool in_access, int requested_mode, bool overridden, int shield_state,
                 msg::FswConfig& m) {
  fill_config_fields(ex.config, m);
  msg::ExecutiveRecord& r = m.record();
  r.requested_mode(requested_mode);
  r.commanded_mode(ex.commanded_mode);
  r.executed_mode(ex.executed_mode);
  r.overridden(overridden);
  r.shield_state(shield_state);
  r.mode_switch(ex.mode_switch);
  r.mode_switch_failed(ex.mode_switch_failed);
  r.preferred_mode_mask(ex.preferred.mask);
  r.in_access(in_access);
  r.image_a(ex.image_a);
  r.image_b(ex.image_b);
  r.matched_preference(ex.matched_preference);
  r.time_since_capture_s().resize(kEarthImagingCounters);
  r.time_since_capture_s()[0] = fsm_after.time_since_image_a_s();
  r.time_since_capture_s()[1] = fsm_after.time_since_image_b_s();
}

sim::FswConfiguration to_configuration(const msg::FswConfig& m, double step_s) {
  sim::FswConfiguration c;
  c.mode = m.mode();
  c.pointing = static_cast<sim::PointingMode>(m.pointing());
  c.instrument = static_cast<sim::Instrument>(m.instrument());
  c.momentum_dump = m.momentum_dump();
  c.duration_s = m.duration_ns() == std::llround(step_s * 1e9)
                     ? step_s
                     : static_cast<double>(m.duration_ns()) * 1e-9;
  return c;
}

policy::EarthImagingObservationInputs earth_imaging_observation_inputs(const msg::Estimate& e) {
  policy::EarthImagingObservationInputs obs;
  for (int i = 0; i < 3; ++i) {
    obs.sez_position_m[i] = e.target().sez_position_m()[i];
    obs.sez_velocity_m_s[i] = e.target().sez_velocity_m_s()[i];
  }
  obs.attitude_error_norm = e.attitude_error_norm();
  obs.body_rate_norm_rad_s = e.body_rate_norm_rad_s();
  obs.max_wheel_speed_fraction = e.max_wheel_speed_fraction();
  obs.charge_fraction = e.charge_fraction();
  obs.time_since_image_a_s = e.time_since_capture_s()[0];
  obs.time_since_image_b_s = e.time_since_capture_s()[1];
  return obs;
}

}  // namespace corvus::graph
