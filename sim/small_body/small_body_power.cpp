// Power system about the asteroid (paper Table 5, Sec. II.L); see the header.
#include "sim/small_body/small_body_power.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/sun.hpp"

namespace corvus::sim::small_body {
namespace {

constexpr double kSecondsPerHour = 3600.0;

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("small_body power: ") + what);
}

}  // namespace

SmallBodyPower::SmallBodyPower(const AsteroidOrbit& orbit,
                               const SmallBodyPowerParameters& parameters, double initial_charge_wh)
    : orbit_(orbit),
      parameters_(parameters),
      battery_(parameters.battery_capacity_wh, initial_charge_wh) {
  check(parameters.panel_area_m2 > 0.0, "panel_area_m2 must be > 0");
  check(parameters.panel_efficiency > 0.0 && parameters.panel_efficiency <= 1.0,
        "panel_efficiency must be in (0, 1]");
  check(parameters.battery_capacity_wh > 0.0, "battery_capacity_wh must be > 0");
  check(parameters.instrument_power_w >= 0.0 && parameters.transmitter_power_w >= 0.0 &&
            parameters.bus_power_w >= 0.0,
        "loads must be >= 0");
  check(parameters.body_radius_m > 0.0, "body_radius_m must be > 0");
  check(initial_charge_wh >= 0.0 && initial_charge_wh <= parameters.battery_capacity_wh,
        "initial charge must be in [0, capacity]");
}

Eigen::Vector3d SmallBodyPower::sun_position_hill_m(double t_s) const {
  // Hill frame (Fig. 2): ô1 points from the sun to the asteroid, so the sun is at −d ô1.
  return -orbit_.state(t_s).sun_distance_m * Eigen::Vector3d::UnitX();
}

double SmallBodyPower::eclipse_factor(double t_s, const Eigen::Vector3d& sc_position_hill_m) const {
  return sim::eclipse_factor(sc_position_hill_m, sun_position_hill_m(t_s),
                             parameters_.body_radius_m);
}

double SmallBodyPower::solar_power_w(double t_s, const Eigen::Vector3d& sc_position_hill_m,
                                     const Eigen::Vector3d& panel_normal_hill) const {
  return solar_power_at_sun_distance_w(orbit_.state(t_s).sun_distance_m, sc_position_hill_m,
                                       panel_normal_hill);
}

double SmallBodyPower::solar_power_at_sun_distance_w(
    double sun_distance_m, const Eigen::Vector3d& sc_position_hill_m,
    const Eigen::Vector3d& panel_normal_hill) const {
  const Eigen::Vector3d sun_m = -sun_distance_m * Eigen::Vector3d::UnitX();  // −d ô1
  const Eigen::Vector3d sc_to_sun = sun_m - sc_position_hill_m;
  const double shadow = sim::eclipse_factor(sc_position_hill_m, sun_m, parameters_.body_radius_m);
  // sim/power.hpp's panel model, evaluated with both vectors in O.
  const SolarPanelParams panel{parameters_.panel_area_m2, parameters_.panel_efficiency,
                               panel_normal_hill.normalized()};
  return solar_panel_power_w(panel, sc_to_sun.normalized(), solar_flux_w_m2(sun_m.norm()), shadow);
}

double SmallBodyPower::load_power_w(const PowerLoads& loads) const {
  return parameters_.bus_power_w + (loads.instrument ? parameters_.instrument_power_w : 0.0) +
         (loads.transmitter ? parameters_.transmitter_power_w : 0.0) + loads.wheels_w;
}

double SmallBodyPower::step(double t_s, double dt_s, const Eigen::Vector3d& sc_position_hill_m,
                            const Eigen::Vector3d& panel_normal_hill, const PowerLoads& loads) {
  return step_at_sun_distance(orbit_.state(t_s).sun_distance_m, dt_s, sc_position_hill_m,
                              panel_normal_hill, loads);
}

double SmallBodyPower::step_at_sun_distance(double sun_distance_m, double dt_s,
                                            const Eigen::Vector3d& sc_position_hill_m,
                                            const Eigen::Vector3d& panel_normal_hill,
                                            const PowerLoads& loads) {
  check(dt_s >= 0.0, "dt must be >= 0");
  check(loads.wheels_w >= 0.0, "wheel power must be >= 0");
  const double generated_w =
      solar_power_at_sun_distance_w(sun_distance_m, sc_position_hill_m, panel_normal_hill);
  const double consumed_w = load_power_w(loads);
  generated_wh_ += generated_w * dt_s / kSecondsPerHour;
  consumed_wh_ += consumed_w * dt_s / kSecondsPerHour;
  const double net_w = generated_w - consumed_w;
  battery_.apply_net_power(net_w, dt_s);
  return net_w;
}

void SmallBodyPower::apply(double generated_w, double consumed_w, double dt_s) {
  check(dt_s >= 0.0, "dt must be >= 0");
  check(generated_w >= 0.0 && consumed_w >= 0.0, "powers must be >= 0");
  generated_wh_ += generated_w * dt_s / kSecondsPerHour;
  consumed_wh_ += consumed_w * dt_s / kSecondsPerHour;
  battery_.apply_net_power(generated_w - consumed_w, dt_s);
}

bool SmallBodyPower::certainly_sunlit(const Eigen::Vector3d& r, double reach_m) const {
  // The sun is at −d ô1: the shadow lies at x > 0. On the sunlit side of the terminator plane
  // (x < 0 by more than the reach) the Sun's disk is at more than 90° from the body's centre, while
  // the body's apparent radius is below 90° outside it.
  const double radius = parameters_.body_radius_m;
  if (r.x() < -reach_m && r.norm() > radius + reach_m + 1.0) return true;
  // Elsewhere the disks are apart (c ≥ a + b) when sin c ≥ sin b + a, i.e. when the distance ρ from
  // the sun line is at least R + a |r| (sin c = ρ/|r|, sin b = R/|r|); a ≤ 0.01 bounds the Sun's
  // apparent radius, 1 m covers the Sun's parallax (|r|/d ≈ 4e-9).
  const double lateral = std::hypot(r.y(), r.z());
  return lateral - reach_m > radius + 0.01 * (r.norm() + reach_m) + 1.0;
}

void SmallBodyPower::reset(double charge_wh) {
  check(charge_wh >= 0.0 && charge_wh <= parameters_.battery_capacity_wh,
        "charge must be in [0, capacity]");
  battery_ = Battery(parameters_.battery_capacity_wh, charge_wh);
  generated_wh_ = 0.0;
  consumed_wh_ = 0.0;
}

}  // namespace corvus::sim::small_body
