#include "sim/scenarios/earth_imaging_scenario.hpp"

#include <numbers>
#include <optional>
#include <stdexcept>

#include "sim/central_body.hpp"
#include "sim/scenarios/scenario_document.hpp"
#include "sim/time.hpp"

namespace corvus::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

}  // namespace

config::Document earth_imaging_default_document() {
  return embedded_scenario_document("earth_imaging");
}

EarthImagingScenario load_earth_imaging_scenario(const std::string& file,
                                                 const std::vector<std::string>& overrides) {
  return parse_earth_imaging_scenario(load_scenario_document("earth_imaging", file, overrides));
}

EarthImagingScenario parse_earth_imaging_scenario(const config::Document& doc) {
  const config::Section root(doc, doc.root(), "");
  EarthImagingScenario s;
  s.source = doc.source();
  s.epoch_utc = scenario_header_epoch(root, "earth_imaging");

  // Sites: every entry is checked, not only the selected one, so a typo anywhere is caught.
  const config::Section sites = root.section("sites");
  const std::string chosen = root.string("site");
  bool found = false;
  std::vector<EarthImagingSite> all_sites;
  for (const std::string& name : sites.keys()) {
    const config::Section e = sites.section(name);
    EarthImagingSite site;
    site.name = name;
    site.central_body = e.choice("central_body", {"earth", "moon"});
    site.target_latitude_rad = e.number("target_latitude_deg", -90.0, 90.0) * deg;
    site.target_longitude_rad = e.number("target_longitude_deg", -180.0, 360.0) * deg;
    site.target_altitude_m = e.number("target_altitude_m", -1.0e4, 1.0e5);
    site.semi_major_axis_m = e.positive("semi_major_axis_km") * 1e3;
    e.finish();
    all_sites.push_back(site);
    if (name == chosen) {
      s.site = site;
      found = true;
    }
  }
  sites.finish();
  if (!found) root.fail("site", config::quote(chosen) + " is not one of the keys of sites");

  const config::Section orbit = root.section("orbit");
  s.eccentricity = orbit.number("eccentricity", 0.0, 0.99);
  s.inclination_rad = orbit.number("inclination_deg", 0.0, 180.0) * deg;
  s.raan_rad = orbit.number("raan_deg", -360.0, 360.0) * deg;
  s.arg_periapsis_rad = orbit.number("arg_periapsis_deg", -360.0, 360.0) * deg;
  s.true_anomaly_rad = orbit.number("true_anomaly_deg", -360.0, 360.0) * deg;
  orbit.finish();
  // Every site's orbit (any can be chosen with --set site=) must clear its body: a periapsis
  // a(1 - e) at or below the equatorial radius passes through the body.
  for (const EarthImagingSite& site : all_sites) {
    const CentralBody body = central_body_by_name(site.central_body);
    const double periapsis_m = site.semi_major_axis_m * (1.0 - s.eccentricity);
    if (periapsis_m <= body.equatorial_radius_m) {
      const std::string who = site.central_body == "earth" ? "the Earth" : "the Moon";
      sites.fail(
          site.name + ".semi_major_axis_km",
          "periapsis " + quantity(periapsis_m / 1e3) + " km (a(1 - e) with orbit.eccentricity " +
              quantity(s.eccentricity) + ") is not above " + who + "'s radius " +
              quantity(body.equatorial_radius_m / 1e3) + " km: the orbit passes through " + who);
    }
  }

  const config::Section ep = root.section("episode");
  s.decision_step_s = ep.number("decision_step_s", 1.0, 86400.0);
  s.episode_steps = static_cast<int>(ep.integer("steps", 1, 100000));
  s.dynamics_step_s = ep.number("dynamics_step_s", 1e-3, 10.0);
  s.control_period_s = ep.number("control_period_s", 1e-3, 60.0);
  // The control period must be a whole number of dynamics steps, the decision step a whole
  // number of control periods: the sim runs them as nested integer loops.
  const auto whole = [](double big, double small) {
    const double n = big / small;
    return n >= 1.0 && std::abs(n - std::round(n)) < 1e-9;
  };
  if (!whole(s.control_period_s, s.dynamics_step_s))
    ep.fail("control_period_s", "must be a whole multiple of dynamics_step_s");
  if (!whole(s.decision_step_s, s.control_period_s))
    ep.fail("decision_step_s", "must be a whole multiple of control_period_s");
  ep.finish();

  const config::Section target = root.section("target");
  s.min_elevation_rad = target.number("min_elevation_deg", -10.0, 89.0) * deg;
  target.finish();

  const config::Section sc = root.section("spacecraft");
  s.mass_kg = sc.positive("mass_kg");
  s.hub_dimensions_m = vector3(sc, "hub_dimensions_m");
  if ((s.hub_dimensions_m.array() <= 0.0).any())
    sc.fail("hub_dimensions_m", "every dimension must be positive");
  s.camera_boresight_b = unit_vector3(sc, "camera_boresight_b");
  s.nominal_power_w = sc.number("nominal_power_w", 0.0, 1e4);
  s.imaging_power_w = sc.number("imaging_power_w", 0.0, 1e4);
  s.battery_capacity_wh = sc.positive("battery_capacity_wh");
  const config::Section panel = sc.section("solar_panel");
  s.panel_area_m2 = panel.number("area_m2", 0.0, 1e3);
  s.panel_efficiency = panel.number("efficiency", 0.0, 1.0);
  s.panel_normal_b = unit_vector3(panel, "normal_b");
  panel.finish();
  s.disturbance_torque_n_m = sc.number("disturbance_torque_n_m", 0.0, 10.0);
  sc.finish();

  const config::Section rw = root.section("reaction_wheels");
  s.wheel_spin_inertia_kg_m2 = rw.positive("spin_inertia_kg_m2");
  s.wheel_max_torque_n_m = rw.positive("max_torque_n_m");
  s.wheel_max_speed_rad_s = rw.positive("max_speed_rpm") * 2.0 * std::numbers::pi / 60.0;
  s.wheel_base_power_w = rw.number("base_power_w", 0.0, 1e3);
  s.wheel_elec_to_mech_efficiency = rw.number("elec_to_mech_efficiency", 1e-3, 1.0);
  rw.finish();

  const config::Section thr = root.section("thrusters");
  s.thruster_torque_per_axis_n_m = thr.positive("torque_per_axis_n_m");
  s.thruster_max_on_time_per_period_s = thr.positive("max_on_time_per_period_s");
  if (s.thruster_max_on_time_per_period_s > s.control_period_s)
    thr.fail("max_on_time_per_period_s", "exceeds episode.control_period_s");
  s.dump_minimum_momentum_n_m_s = thr.number("minimum_momentum_n_m_s", 0.0, 1e3);
  thr.finish();

  const config::Section ctl = root.section("control");
  s.k_n_m = ctl.positive("k_n_m");
  s.p_n_m_s = ctl.positive("p_n_m_s");
  ctl.finish();

  const config::Section img = root.section("imaging");
  s.image_a_interval_s = img.number("image_a_interval_s", 0.0, 1e7);
  s.image_b_interval_s = img.number("image_b_interval_s", 0.0, 1e7);
  if (s.image_a_interval_s > s.image_b_interval_s)
    img.fail("image_a_interval_s", "T_A must not exceed T_B (eq. 4: image A is preferred)");
  s.mode_switch_failure_probability = img.number("mode_switch_failure_probability", 0.0, 1.0);
  img.finish();

  const config::Section rnd = root.section("randomization");
  s.init_wheel_speed_fraction_max = rnd.number("wheel_speed_fraction_max", 0.0, 1.0);
  s.init_body_rate_max_rad_s = rnd.number("body_rate_max_rad_s", 0.0, 1.0);
  s.init_attitude_uniform = rnd.choice("attitude", {"uniform", "identity"}) == "uniform";
  s.init_charge_fraction_min = rnd.number("charge_fraction_min", 0.0, 1.0);
  s.init_charge_fraction_max = rnd.number("charge_fraction_max", 0.0, 1.0);
  if (s.init_charge_fraction_min > s.init_charge_fraction_max)
    rnd.fail("charge_fraction_min", "exceeds charge_fraction_max");
  s.init_target_under_track = rnd.boolean("target_under_track");
  s.init_target_offset_rad = rnd.number("target_offset_deg", 0.0, 90.0) * deg;
  rnd.finish();

  const config::Section obs = root.section("observation");
  s.obs_body_rate_scale_rad_s = obs.positive("body_rate_scale_rad_s");
  s.obs_time_scale_s = obs.positive("time_scale_s");
  s.obs_time_cap_s = obs.positive("time_cap_s");
  obs.finish();

  const config::Section rew = root.section("reward");
  s.reward_preferred_factor = rew.number("preferred_factor", 0.0, 1e3);
  s.reward_other_factor = rew.number("other_factor", 0.0, 1e3);
  s.reward_failure_penalty = rew.number("failure_penalty", -1e3, 0.0);
  rew.finish();

  root.finish();
  return s;
}

}  // namespace corvus::sim
