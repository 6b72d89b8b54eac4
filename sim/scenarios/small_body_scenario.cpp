#include "sim/scenarios/small_body_scenario.hpp"

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "sim/scenarios/scenario_document.hpp"
#include "sim/small_body/waypoints.hpp"
#include "sim/sun.hpp"
#include "sim/time.hpp"

namespace corvus::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
// The Newtonian constant of gravitation (CODATA 2018), for the asteroid's bulk density.
constexpr double gravitational_constant = 6.67430e-11;
// Osmium, the densest element (22.59 g/cm³, CRC Handbook): no body of matter is denser in bulk.
constexpr double max_bulk_density_kg_m3 = 22590.0;

// True when `big` is a whole multiple (≥ 1) of `small`: the sim runs nested integer loops.
bool whole_multiple(double big, double small) {
  const double n = big / small;
  return n >= 1.0 - 1e-12 && std::abs(n - std::round(n)) < 1e-9;
}

// A list of grid angles (deg) turned into grid indices: angle = first + index · step.
std::vector<int> grid_indices(const config::Section& s, std::string_view key, double first_deg,
                              double step_deg) {
  const std::vector<std::string> items = s.strings(key);
  if (items.empty()) s.fail(key, "must list at least one angle");
  std::vector<int> indices;
  for (const std::string& item : items) {
    double angle = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), angle);
    if (ec != std::errc{} || end != item.data() + item.size() || !std::isfinite(angle))
      s.fail(key, config::quote(item) + " is not a number");
    const double index = (angle - first_deg) / step_deg;
    const long rounded = std::lround(index);
    if (std::abs(index - static_cast<double>(rounded)) > 1e-9 || rounded < 0 || rounded > 5)
      s.fail(key, config::quote(item) + " is not a waypoint grid angle (" +
                      std::to_string(first_deg) + " + k * " + std::to_string(step_deg) +
                      " deg, k = 0..5)");
    for (const int existing : indices)
      if (existing == rounded) s.fail(key, config::quote(item) + " is listed twice");
    indices.push_back(static_cast<int>(rounded));
  }
  return indices;
}

}  // namespace

config::Document small_body_default_document() {
  return embedded_scenario_document("small_body");
}

SmallBodyScenario load_small_body_scenario(const std::string& file,
                                           const std::vector<std::string>& overrides) {
  return parse_small_body_scenario(load_scenario_document("small_body", file, overrides));
}

SmallBodyScenario parse_small_body_scenario(const config::Document& doc) {
  const config::Section root(doc, doc.root(), "");
  SmallBodyScenario s;
  s.source = doc.source();
  s.epoch_utc = scenario_header_epoch(root, "small_body");

  // Episode timing: dynamics ≤ control ≤ science steps, each a whole multiple of the one below.
  const config::Section ep = root.section("episode");
  s.horizon_s = ep.number("horizon_s", 1.0, 1.0e8);
  s.dynamics_step_s = ep.number("dynamics_step_s", 1e-3, 10.0);
  s.control_step_s = ep.number("control_step_s", 1e-3, 10.0);
  s.science_step_s = ep.number("science_step_s", 1e-3, 3600.0);
  if (!whole_multiple(s.control_step_s, s.dynamics_step_s))
    ep.fail("control_step_s", "must be a whole multiple of dynamics_step_s");
  if (!whole_multiple(s.science_step_s, s.control_step_s))
    ep.fail("science_step_s", "must be a whole multiple of control_step_s");
  s.integration = ep.choice("integration", {"fast", "reference"}) == "fast"
                      ? SmallBodyIntegration::fast
                      : SmallBodyIntegration::reference;
  s.settle_attitude_error = ep.number("settle_attitude_error", 1e-9, 0.1);
  s.settle_rate_error_rad_s = ep.number("settle_rate_error_rad_s", 1e-12, 1e-2);
  ep.finish();

  // Asteroid, Table 6.
  const config::Section ast = root.section("asteroid");
  s.asteroid_orbit.semi_major_axis_m = ast.positive("semi_major_axis_au") * astronomical_unit_m;
  s.asteroid_orbit.eccentricity = ast.number("eccentricity", 0.0, 0.99);
  s.asteroid_orbit.inclination_rad = ast.number("inclination_deg", 0.0, 180.0) * deg;
  s.asteroid_orbit.raan_rad = ast.number("raan_deg", -360.0, 360.0) * deg;
  s.asteroid_orbit.arg_periapsis_rad = ast.number("arg_periapsis_deg", -360.0, 360.0) * deg;
  s.asteroid_orbit.true_anomaly_at_epoch_rad = ast.number("true_anomaly_deg", -360.0, 360.0) * deg;
  s.asteroid_body.radius_m = ast.positive("radius_m");
  s.dynamics.asteroid_mu_m3_s2 = ast.positive("gravitational_parameter_m3_s2");
  s.asteroid_body.rotation_period_s = ast.positive("rotation_period_h") * 3600.0;
  s.asteroid_body.rotation_angle_at_epoch_rad =
      ast.number("rotation_angle_at_epoch_deg", -360.0, 360.0) * deg;
  {
    const double perihelion_m =
        s.asteroid_orbit.semi_major_axis_m * (1.0 - s.asteroid_orbit.eccentricity);
    if (perihelion_m <= sun_radius_m)
      ast.fail("semi_major_axis_au", "perihelion " + quantity(perihelion_m / astronomical_unit_m) +
                                         " AU (a(1 - e)) is not above the Sun's radius " +
                                         quantity(sun_radius_m / astronomical_unit_m) +
                                         " AU: the orbit passes through the Sun");
    const double r = s.asteroid_body.radius_m;
    const double density = s.dynamics.asteroid_mu_m3_s2 / gravitational_constant /
                           (4.0 / 3.0 * std::numbers::pi * r * r * r);
    if (density > max_bulk_density_kg_m3)
      ast.fail("gravitational_parameter_m3_s2",
               "bulk density " + quantity(density) + " kg/m^3 (mu / G in a sphere of radius_m " +
                   quantity(r) + " m) is above osmium's " + quantity(max_bulk_density_kg_m3) +
                   " kg/m^3, the densest element");
  }
  ast.finish();

  // Environment, Sec. II.C.
  const config::Section env = root.section("environment");
  s.sun_mu_m3_s2 = env.positive("sun_gravitational_parameter_m3_s2");
  s.dynamics.reflectivity = env.number("reflectivity", 0.0, 1.0);
  s.dynamics.solar_pressure_1au_n_m2 = env.number("solar_pressure_1au_n_m2", 0.0, 1e-3);
  s.dynamics.sun_gravity = env.boolean("sun_gravity");
  s.dynamics.solar_radiation_pressure = env.boolean("solar_radiation_pressure");
  env.finish();

  // Spacecraft, Table 5.
  const config::Section sc = root.section("spacecraft");
  s.dynamics.spacecraft_mass_kg = sc.positive("mass_kg");
  {
    const std::vector<double> d = sc.numbers("dimensions_m", 3);
    s.dimensions_m = {d[0], d[1], d[2]};
    if ((s.dimensions_m.array() <= 0.0).any())
      sc.fail("dimensions_m", "every dimension must be positive");
  }
  s.dynamics.spacecraft_area_m2 = sc.number("srp_area_m2", 0.0, 1e3);
  s.control.delta_v_budget_m_s = sc.positive("delta_v_budget_m_s");
  s.panel_normal_b = unit_vector3(sc, "panel_normal_b");
  s.instrument_boresight_b = unit_vector3(sc, "instrument_boresight_b");
  s.antenna_b = unit_vector3(sc, "antenna_b");
  s.secondary_axis_b = unit_vector3(sc, "secondary_axis_b");
  for (const Eigen::Vector3d& axis : {s.panel_normal_b, s.instrument_boresight_b, s.antenna_b})
    if (axis.cross(s.secondary_axis_b).norm() < 1e-6)
      sc.fail("secondary_axis_b", "must not be parallel to a pointed axis");
  sc.finish();

  // Power, Table 5.
  const config::Section pw = root.section("power");
  s.power.panel_area_m2 = pw.positive("panel_area_m2");
  s.power.panel_efficiency = pw.number("panel_efficiency", 1e-6, 1.0);
  s.power.instrument_power_w = pw.number("instrument_power_w", 0.0, 1e4);
  s.power.transmitter_power_w = pw.number("transmitter_power_w", 0.0, 1e4);
  s.power.battery_capacity_wh = pw.positive("battery_capacity_wh");
  s.power.bus_power_w = pw.number("bus_power_w", 0.0, 1e4);
  s.power.body_radius_m = s.asteroid_body.radius_m;
  pw.finish();

  // Data, Table 5 (decimal gigabytes, 8 bit per byte; megabits per second).
  const config::Section data = root.section("data");
  s.data.capacity_bits = data.number("buffer_capacity_gb", 1e-6, 1e6) * 1e9 * 8.0;
  s.data.instrument_rate_bps = data.number("instrument_rate_mbps", 1e-6, 1e6) * 1e6;
  s.data.map_instrument_rate_bps = data.number("map_instrument_rate_mbps", 1e-6, 1e6) * 1e6;
  s.data.transmitter_rate_bps = data.number("transmitter_rate_mbps", 1e-6, 1e6) * 1e6;
  data.finish();

  const config::Section rw = root.section("reaction_wheels");
  s.wheels.spin_inertia_kg_m2 = rw.positive("spin_inertia_kg_m2");
  s.wheels.max_torque_n_m = rw.positive("max_torque_n_m");
  s.wheels.max_speed_rad_s = rw.positive("max_speed_rpm") * 2.0 * std::numbers::pi / 60.0;
  s.wheels.base_power_w = rw.number("base_power_w", 0.0, 1e3);
  s.wheels.elec_to_mech_efficiency = rw.number("elec_to_mech_efficiency", 1e-3, 1.0);
  rw.finish();

  const config::Section att = root.section("attitude");
  s.attitude_model = att.choice("model", {"rigid_body", "prescribed"}) == "rigid_body"
                         ? SmallBodyAttitudeModel::rigid_body
                         : SmallBodyAttitudeModel::prescribed;
  s.attitude_gains.k_n_m = att.positive("k_n_m");
  s.attitude_gains.p_n_m_s = att.positive("p_n_m_s");
  s.torque_saturation =
      att.choice("torque_saturation", {"keep_direction", "per_wheel"}) == "keep_direction"
          ? WheelTorqueSaturation::keep_direction
          : WheelTorqueSaturation::per_wheel;
  att.finish();

  const config::Section wp = root.section("waypoints");
  s.waypoint_radius_m = wp.positive("radius_m");
  if (s.waypoint_radius_m <= s.asteroid_body.radius_m)
    wp.fail("radius_m", "must be outside the asteroid: " + quantity(s.waypoint_radius_m) +
                            " m is not above asteroid.radius_m " +
                            quantity(s.asteroid_body.radius_m) + " m");
  s.waypoint_change_interval_s = wp.number("change_interval_s", 0.0, 1e7);
  wp.finish();

  // Eqs. 7-8. A zero-order hold of the velocity feedback K2 is stable only for steps < 2/K2.
  const config::Section ctl = root.section("control");
  const double k1 = ctl.positive("position_gain_s2");
  const double k2 = ctl.positive("velocity_gain_s");
  s.control.position_gain_s2 = k1 * Eigen::Matrix3d::Identity();
  s.control.velocity_gain_s = k2 * Eigen::Matrix3d::Identity();
  if (k2 * s.control_step_s >= 1.5)
    ctl.fail("velocity_gain_s",
             "K2 * episode.control_step_s must stay below 1.5 (the zero-order hold of eq. 7 is "
             "unstable at 2)");
  s.control.position_dead_band_m = ctl.number("position_dead_band_m", 0.0, 1e4);
  s.control.velocity_dead_band_m_s = ctl.number("velocity_dead_band_m_s", 0.0, 1e2);
  ctl.finish();

  const config::Section map = root.section("mapping");
  s.mapping.min_elevation_rad = map.number("min_elevation_deg", 0.0, 89.0) * deg;
  s.mapping.half_field_of_view_rad = map.number("half_field_of_view_deg", 0.01, 90.0) * deg;
  s.mapping.azimuth_tolerance_rad = map.number("azimuth_tolerance_deg", 0.0, 29.0) * deg;
  map.finish();

  const config::Section img = root.section("imaging");
  s.imaging.min_elevation_rad = img.number("min_elevation_deg", 0.0, 89.0) * deg;
  s.imaging.max_attitude_error = img.positive("max_attitude_error");
  s.imaging.attitude_error_is_principal_angle = img.boolean("attitude_error_is_principal_angle");
  s.random_target_layout = img.choice("target_layout", {"random", "lattice"}) == "random";
  img.finish();

  const config::Section dsn = root.section("dsn");
  s.dsn_schedule.window_duration_s = dsn.positive("window_duration_s");
  s.dsn_schedule.period_s = dsn.positive("period_s");
  if (s.dsn_schedule.window_duration_s > s.dsn_schedule.period_s)
    dsn.fail("window_duration_s", "exceeds period_s");
  s.dsn_schedule.first_window_end_s = dsn.number("first_window_end_s", 0.0, 1e8);
  if (s.dsn_schedule.first_window_end_s < s.dsn_schedule.window_duration_s)
    dsn.fail("first_window_end_s", "must be at least window_duration_s");
  s.dsn_schedule.window_count =
      static_cast<int>(dsn.integer("window_count", 0, small_body::max_downlink_windows));
  s.dsn_schedule.stations = 0;
  {
    const std::vector<std::string> names = dsn.strings("stations");
    if (names.empty()) dsn.fail("stations", "must list at least one station");
    for (const std::string& name : names) {
      const auto id = small_body::dsn_station_by_name(name);
      if (!id)
        dsn.fail("stations", config::quote(name) + " is not one of: canberra, goldstone, madrid");
      if (s.dsn_schedule.stations & small_body::station_bit(*id))
        dsn.fail("stations", config::quote(name) + " is listed twice");
      s.dsn_schedule.stations |= small_body::station_bit(*id);
    }
  }
  s.dsn_min_elevation_rad = dsn.number("min_elevation_deg", -5.0, 89.0) * deg;
  s.dsn_station_visibility = dsn.boolean("station_visibility");
  s.downlink_pointing_tolerance_rad = dsn.number("pointing_tolerance_deg", 0.01, 180.0) * deg;
  dsn.finish();

  const config::Section modes = root.section("modes");
  s.nominal_mode_duration_s = modes.positive("nominal_duration_s");
  s.map_mode_duration_s = modes.positive("map_duration_s");
  s.navigation_mode_duration_s = modes.positive("navigation_duration_s");
  for (const auto& [key, value] :
       {std::pair{"nominal_duration_s", s.nominal_mode_duration_s},
        std::pair{"map_duration_s", s.map_mode_duration_s},
        std::pair{"navigation_duration_s", s.navigation_mode_duration_s}})
    if (!whole_multiple(value, s.control_step_s))
      modes.fail(key, "must be a whole multiple of episode.control_step_s");
  modes.finish();

  const config::Section nav = root.section("navigation");
  s.navigation.position_sigma_m = nav.number("position_sigma_m", 0.0, 1e6);
  s.navigation.velocity_sigma_m_s = nav.number("velocity_sigma_m_s", 0.0, 1e3);
  s.navigation.position_walk_bound_m = nav.number("position_walk_bound_m", 0.0, 1e6);
  s.navigation.velocity_walk_bound_m_s = nav.number("velocity_walk_bound_m_s", 0.0, 1e3);
  s.navigation.walk_bound_sigmas = nav.positive("walk_bound_sigmas");
  s.navigation.walk_natural_frequency_rad_s = nav.positive("walk_natural_frequency_rad_s");
  nav.finish();

  s.observation = root.choice("observation", {"truth", "noisy"}) == "truth"
                      ? SmallBodyObservation::truth
                      : SmallBodyObservation::noisy;

  const config::Section rnd = root.section("randomization");
  s.init_polar_indices = grid_indices(rnd, "initial_polar_deg", 15.0, 30.0);
  s.init_azimuth_indices = grid_indices(rnd, "initial_azimuth_deg", 30.0, 60.0);
  s.init_position_offset_m = rnd.number("position_offset_m", 0.0, 1e3);
  // A start is its waypoint plus up to the offset on each axis: up to √3 times it away.
  if (s.waypoint_radius_m - std::sqrt(3.0) * s.init_position_offset_m <= s.asteroid_body.radius_m)
    rnd.fail("position_offset_m", "a start up to " +
                                      quantity(std::sqrt(3.0) * s.init_position_offset_m) +
                                      " m (sqrt(3) x the offset) from its waypoint (waypoints."
                                      "radius_m " +
                                      quantity(s.waypoint_radius_m) +
                                      " m) can be inside the asteroid (asteroid.radius_m " +
                                      quantity(s.asteroid_body.radius_m) + " m)");
  s.init_velocity_offset_m_s = rnd.number("velocity_offset_m_s", 0.0, 10.0);
  s.init_charge_fraction_min = rnd.number("charge_fraction_min", 0.0, 1.0);
  s.init_charge_fraction_max = rnd.number("charge_fraction_max", 0.0, 1.0);
  if (s.init_charge_fraction_min > s.init_charge_fraction_max)
    rnd.fail("charge_fraction_min", "exceeds charge_fraction_max");
  s.init_attitude_uniform = rnd.choice("attitude", {"uniform", "identity"}) == "uniform";
  s.init_body_rate_max_rad_s = rnd.number("body_rate_max_rad_s", 0.0, 1.0);
  s.init_wheel_speed_max_rad_s =
      rnd.number("wheel_speed_max_rpm", 0.0, 1e5) * 2.0 * std::numbers::pi / 60.0;
  if (s.init_wheel_speed_max_rad_s > s.wheels.max_speed_rad_s)
    rnd.fail("wheel_speed_max_rpm", "exceeds reaction_wheels.max_speed_rpm");
  rnd.finish();

  root.finish();
  return s;
}

small_body::DsnSchedule dsn_schedule_of(const SmallBodyScenario& scenario) {
  small_body::DsnSchedule schedule(scenario.dsn_schedule);
  if (!scenario.dsn_station_visibility) return schedule;
  const small_body::DsnGeometry geometry(
      small_body::AsteroidOrbit(scenario.asteroid_orbit, scenario.sun_mu_m3_s2),
      small_body::AsteroidOrbit{small_body::earth_orbit_elements()}, scenario.epoch_utc);
  schedule.set_passes(
      small_body::StationPasses(geometry, schedule.windows(), scenario.dsn_min_elevation_rad));
  return schedule;
}

}  // namespace corvus::sim
