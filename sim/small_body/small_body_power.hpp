// The power system of the small_body scenario (Herrmann & Schaub 2024, Table 5 and Sec. II.L; in
// the paper Basilisk's simpleSolarPanel, simplePowerSink ×2, rwPower ×3, simpleBattery and eclipse
// modules). It reuses sim/power.hpp (panel: P = flux · A · η · max(0, n̂ · ŝ) · shadow factor;
// battery integrated for piecewise-constant power and clamped to [0, capacity]) and sim/sun.hpp
// (inverse-square flux, conical shadow of a spherical body); this file adds the asteroid geometry
// and the Table 5 loads.
//
// Geometry (all in the Hill frame O): the sun is at −d ô1 from the asteroid (d = the asteroid's
// orbit radius from asteroid_orbit.hpp at t), so the spacecraft-to-sun direction is
// (−d ô1 − r)/|−d ô1 − r|; the shadow is cast by the 250-m sphere (Table 6, "spherical"), with the
// Sun's finite disk (umbra + penumbra, sim::eclipse_factor). At 1.1 AU the penumbra is ±3 m wide
// at the 750-m waypoint radius, so the shadow is nearly the cylinder of radius R_ast behind the
// body.
//
// Loads (Table 5): instrument 30 W (one sink for the imager and the map instrument: Table 5 gives
// a single "instrument power draw", and the authors' environment switches one 30-W sink on in the
// map and the image modes), transmitter 15 W. The paper gives no housekeeping (bus) load: its power
// system (Fig. 6) has no other sink than the two simplePowerSinks and the three rwPower modules,
// so bus_power_w defaults to 0 and the wheels' draw is passed in per step (PowerLoads::wheels_w,
// from sim/attitude/reaction_wheels.hpp wheel_power_w; the authors' environment uses 0.4 W base
// power per wheel and a 0.5 electrical-to-mechanical efficiency). Set bus_power_w for a scenario
// that wants a constant nominal load.
// No allocation.
#pragma once

#include <Eigen/Core>

#include "sim/power.hpp"
#include "sim/small_body/asteroid_orbit.hpp"
#include "sim/small_body/hill_dynamics.hpp"

namespace corvus::sim::small_body {

struct SmallBodyPowerParameters {
  double panel_area_m2 = 1.0;                // Table 5: solar panel area 1.0 m²
  double panel_efficiency = 0.20;            // Table 5: solar panel efficiency 0.20
  double instrument_power_w = 30.0;          // Table 5: instrument power draw 30 W
  double transmitter_power_w = 15.0;         // Table 5: transmitter power draw 15 W
  double battery_capacity_wh = 100.0;        // Table 5: battery capacity 100 W·h
  double bus_power_w = 0.0;                  // not in the paper (see above)
  double body_radius_m = asteroid_radius_m;  // Table 6: the shadowing sphere, 250 m
};

/// What draws power during a step (from the mode's configuration, mode_table.hpp).
struct PowerLoads {
  bool instrument = false;
  bool transmitter = false;
  double wheels_w = 0.0;  ///< reaction-wheel electrical power, W (≥ 0)
};

class SmallBodyPower {
 public:
  /// Throws std::invalid_argument for non-positive area, efficiency or capacity, negative loads,
  /// or an initial charge outside [0, capacity].
  SmallBodyPower(const AsteroidOrbit& orbit, const SmallBodyPowerParameters& parameters,
                 double initial_charge_wh);

  const SmallBodyPowerParameters& parameters() const { return parameters_; }

  /// Sun position relative to the asteroid, Hill components: −d ô1.
  Eigen::Vector3d sun_position_hill_m(double t_s) const;
  /// Fraction of the solar disk seen by the spacecraft (1 sun, 0 umbra).
  double eclipse_factor(double t_s, const Eigen::Vector3d& sc_position_hill_m) const;
  /// Panel output, W: flux(d) · A · η · max(0, n̂ · ŝ) · shadow factor, with ŝ the spacecraft-to-
  /// sun direction and n̂ the (unit) panel normal, both in O.
  double solar_power_w(double t_s, const Eigen::Vector3d& sc_position_hill_m,
                       const Eigen::Vector3d& panel_normal_hill) const;
  /// Consumption, W: bus + 30 W if the instrument is on + 15 W if the transmitter is on + wheels.
  double load_power_w(const PowerLoads& loads) const;

  /// Holds the panel output and the loads of time t for dt_s (the caller steps finely; Basilisk
  /// also holds each module's power over a task step) and updates the battery. Returns the net
  /// power applied, W. Throws std::invalid_argument for a negative dt or wheel power.
  double step(double t_s, double dt_s, const Eigen::Vector3d& sc_position_hill_m,
              const Eigen::Vector3d& panel_normal_hill, const PowerLoads& loads);
  /// The same step for a caller that already has the asteroid's sun distance d at t
  /// (AsteroidOrbitState::sun_distance_m), so the orbit is not evaluated again.
  double step_at_sun_distance(double sun_distance_m, double dt_s,
                              const Eigen::Vector3d& sc_position_hill_m,
                              const Eigen::Vector3d& panel_normal_hill, const PowerLoads& loads);

  /// Applies a generated and a consumed power (W) held for dt_s, as step() does once it has them
  /// (the fast integration averages them over a science step, small_body_sim.hpp). Throws
  /// std::invalid_argument for a negative dt or power.
  void apply(double generated_w, double consumed_w, double dt_s);
  /// Panel output at a sun distance d (step_at_sun_distance's), W.
  double solar_power_at_sun_distance_w(double sun_distance_m,
                                       const Eigen::Vector3d& sc_position_hill_m,
                                       const Eigen::Vector3d& panel_normal_hill) const;
  /// True only where eclipse_factor is exactly 1 for every position within `reach_m` of the given
  /// one (a cheap test that lets a caller skip the shadow near the sunlit side): the ball is on the
  /// sun's side of the terminator plane, or farther from the sun line than R + 0.01 |r| + 1 m
  /// (0.01 bounds the Sun's apparent radius, 0.0042 rad at the asteroid).
  bool certainly_sunlit(const Eigen::Vector3d& sc_position_hill_m, double reach_m) const;

  const Battery& battery() const { return battery_; }
  /// z of eq. 19 (normalised charge) and its failure z == 0.
  double charge_fraction() const { return battery_.charge_fraction(); }
  bool battery_empty() const { return battery_.empty(); }
  /// Energy the panel produced and the loads drew since construction, W·h (before the battery's
  /// clamping: what the battery could not absorb when full is included in the generated energy).
  double generated_wh() const { return generated_wh_; }
  double consumed_wh() const { return consumed_wh_; }

  void reset(double charge_wh);

 private:
  AsteroidOrbit orbit_;
  SmallBodyPowerParameters parameters_;
  Battery battery_;
  double generated_wh_ = 0.0;
  double consumed_wh_ = 0.0;
};

}  // namespace corvus::sim::small_body
