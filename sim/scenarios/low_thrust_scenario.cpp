#include "sim/scenarios/low_thrust_scenario.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>
#include <tuple>

#include "sim/scenarios/scenario_document.hpp"
#include "sim/sun.hpp"

namespace corvus::sim {
namespace {

constexpr std::array<std::string_view, 6> kEnvironments = {
    "unperturbed", "state", "observation", "control", "missed_thrust", "missed_thrusts"};
constexpr double kSecondsPerDay = 86400.0;

}  // namespace

std::string_view low_thrust_environment_name(LowThrustEnvironment e) {
  return kEnvironments[static_cast<std::size_t>(e)];
}

LowThrustScenario load_low_thrust_scenario(const std::string& file,
                                           const std::vector<std::string>& overrides) {
  return parse_low_thrust_scenario(load_scenario_document("low_thrust", file, overrides));
}

LowThrustScenario parse_low_thrust_scenario(const config::Document& doc) {
  const config::Section root(doc, doc.root(), "");
  if (root.string("scenario") != "low_thrust") root.fail("scenario", "expected 'low_thrust'");
  root.integer("version", 1, 1);
  LowThrustScenario s;
  s.source = doc.source();
  const std::string environment = root.choice(
      "environment", std::vector<std::string>(kEnvironments.begin(), kEnvironments.end()));
  for (std::size_t i = 0; i < kEnvironments.size(); ++i)
    if (kEnvironments[i] == environment) s.environment = static_cast<LowThrustEnvironment>(i);

  const config::Section units = root.section("units");
  s.units.length_km = units.positive("length_km");
  units.finish();

  const config::Section t = root.section("transfer");
  s.segments = static_cast<int>(t.integer("segments", 1, 10000));
  const double transfer_days = t.positive("transfer_time_days");
  const double max_thrust_n = t.positive("max_thrust_n");
  const double exhaust_km_s = t.positive("exhaust_velocity_km_s");
  s.units.mass_kg = t.positive("initial_mass_kg");
  const double mu_km3_s2 = t.positive("sun_mu_km3_s2");
  // The reference velocity and time of the paper's units: μ☉ = 1 in them.
  s.units.velocity_km_s = std::sqrt(mu_km3_s2 / s.units.length_km);
  s.units.time_s = s.units.length_km / s.units.velocity_km_s;
  const double acceleration_km_s2 = s.units.velocity_km_s / s.units.time_s;
  s.transfer_time = transfer_days * kSecondsPerDay / s.units.time_s;
  // T_max / m̄ in N/kg = m/s², then km/s², then units of v̄ / t̄.
  s.max_thrust = max_thrust_n / s.units.mass_kg * 1e-3 / acceleration_km_s2;
  s.exhaust_velocity = exhaust_km_s / s.units.velocity_km_s;
  s.earth_position = vector3(t, "earth_position_km") / s.units.length_km;
  s.earth_velocity = vector3(t, "earth_velocity_km_s") / s.units.velocity_km_s;
  s.mars_position = vector3(t, "mars_position_km") / s.units.length_km;
  s.mars_velocity = vector3(t, "mars_velocity_km_s") / s.units.velocity_km_s;
  for (const auto& [key, v] : {std::pair{"earth_position_km", s.earth_position},
                               std::pair{"earth_velocity_km_s", s.earth_velocity},
                               std::pair{"mars_position_km", s.mars_position},
                               std::pair{"mars_velocity_km_s", s.mars_velocity}})
    if (!v.allFinite()) t.fail(key, "must be finite");
  // The start and the target are planets: each state must lie outside the Sun and on a closed
  // heliocentric orbit (specific energy v^2/2 - mu/r < 0) whose perihelion clears the Sun.
  const double sun_radius_km = sun_radius_m / 1e3;
  for (const auto& [planet, position_key, velocity_key] :
       {std::tuple{"the Earth", "earth_position_km", "earth_velocity_km_s"},
        std::tuple{"Mars", "mars_position_km", "mars_velocity_km_s"}}) {
    const Eigen::Vector3d r = vector3(t, position_key);
    const Eigen::Vector3d v = vector3(t, velocity_key);
    if (r.norm() <= sun_radius_km)
      t.fail(position_key, "|r| = " + quantity(r.norm()) + " km is not above the Sun's radius " +
                               quantity(sun_radius_km) + " km: " + planet + " would be inside it");
    const double escape_km_s = std::sqrt(2.0 * mu_km3_s2 / r.norm());
    if (v.norm() >= escape_km_s)
      t.fail(velocity_key, "speed " + quantity(v.norm()) +
                               " km/s is not below the Sun's escape speed " +
                               quantity(escape_km_s) + " km/s at |r| = " + quantity(r.norm()) +
                               " km: the orbit of " + planet + " would be open (e >= 1)");
    // Perihelion q = h^2 / (mu (1 + e)) from the angular momentum h and the eccentricity vector.
    const Eigen::Vector3d h = r.cross(v);
    const Eigen::Vector3d e = v.cross(h) / mu_km3_s2 - r.normalized();
    const double perihelion_km = h.squaredNorm() / (mu_km3_s2 * (1.0 + e.norm()));
    if (perihelion_km <= sun_radius_km)
      t.fail(velocity_key, "the orbit through this state has its perihelion at " +
                               quantity(perihelion_km) + " km, not above the Sun's radius " +
                               quantity(sun_radius_km) + " km: " + planet +
                               " would fall into the Sun");
  }
  t.finish();

  const config::Section u = root.section("uncertainty");
  s.position_sigma = u.number("position_sigma_km", 0.0, 1e9) / s.units.length_km;
  s.velocity_sigma = u.number("velocity_sigma_km_s", 0.0, 1e3) / s.units.velocity_km_s;
  s.euler_sigma_rad = u.number("euler_sigma_deg", 0.0, 45.0) * std::numbers::pi / 180.0;
  s.magnitude_sigma = u.number("magnitude_sigma", 0.0, 1.0);
  s.mte_probability = u.number("mte_probability", 0.0, 1.0);
  s.mte_max_steps = static_cast<int>(u.integer("mte_max_steps", 1, s.segments));
  u.finish();

  const config::Section r = root.section("reward");
  s.impulse_penalty = r.number("impulse_penalty", 0.0, 1e9);
  s.terminal_penalty = r.number("terminal_penalty", 0.0, 1e9);
  s.terminal_tolerance = r.number("terminal_tolerance", 0.0, 1.0);
  r.finish();
  s.success_tolerance = root.number("success_tolerance", 0.0, 1.0);
  root.finish();
  return s;
}

}  // namespace corvus::sim
