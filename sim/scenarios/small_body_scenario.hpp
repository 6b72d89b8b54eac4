// The small_body scenario's parameters (seed paper 001, Herrmann & Schaub: Tables 2-6, Sec. II),
// loaded from small_body.yaml. The model parameter structs of sim/small_body/ are filled directly,
// so the simulator hands them to its models unchanged.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/attitude/mrp_feedback.hpp"
#include "sim/attitude/reaction_wheels.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/small_body/asteroid_orbit.hpp"
#include "sim/small_body/data_storage.hpp"
#include "sim/small_body/dsn.hpp"
#include "sim/small_body/gauss_markov.hpp"
#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/science_maps.hpp"
#include "sim/small_body/small_body_power.hpp"
#include "sim/small_body/waypoint_control.hpp"

namespace corvus::sim {

/// How the attitude is simulated (`attitude.model`).
enum class SmallBodyAttitudeModel {
  rigid_body,  ///< hub + three reaction wheels under MRP feedback (Sec. II.L)
  prescribed,  ///< the body follows the reference exactly (no slew, no wheel torque)
};

/// How a motor-torque command beyond the wheels' limit is saturated (`attitude.torque_saturation`).
enum class WheelTorqueSaturation {
  keep_direction,  ///< the command scaled so its largest component is at the limit (default)
  per_wheel,       ///< each wheel clipped on its own (Basilisk's rwStateEffector alone)
};

/// How a decision step is integrated (`episode.integration`, small_body_sim.hpp).
enum class SmallBodyIntegration {
  fast,  ///< exact zero-order-hold recursion of eq. 7's loop, attitude quasi-static when settled
  reference,  ///< RK4 of everything at dynamics_step_s (the fine-step reference)
};

/// What the measurement at each decision boundary carries (`observation`).
enum class SmallBodyObservation {
  truth,  ///< the true Hill state (the paper's nominal observation, Table 7)
  noisy,  ///< truth + the Table 2 Gauss–Markov error (the SimpleNav column of Table 7)
};

struct SmallBodyScenario {
  std::string source;  ///< where it was loaded from (for records and errors)
  std::string epoch_utc;

  // Episode timing.
  double horizon_s = 0.0;
  double dynamics_step_s = 0.0;
  double control_step_s = 0.0;
  double science_step_s = 0.0;
  SmallBodyIntegration integration = SmallBodyIntegration::fast;
  double settle_attitude_error = 0.0;    ///< |σ| from the quasi-static attitude to call it settled
  double settle_rate_error_rad_s = 0.0;  ///< |ω − ω_qs| to call it settled, rad/s

  // Asteroid (Table 6) and environment (Sec. II.C). dynamics holds μ_ast, ρ, P0, A_sc and M_sc.
  small_body::AsteroidOrbitElements asteroid_orbit;
  small_body::AsteroidBodyParameters asteroid_body;
  double sun_mu_m3_s2 = 0.0;
  small_body::HillDynamicsParameters dynamics;

  // Spacecraft (Table 5) and its body axes.
  Eigen::Vector3d dimensions_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d panel_normal_b = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d instrument_boresight_b = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d antenna_b = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d secondary_axis_b = Eigen::Vector3d::UnitX();

  // Subsystems.
  small_body::SmallBodyPowerParameters power;
  small_body::DataStorageParameters data;
  ReactionWheelParams wheels{};
  SmallBodyAttitudeModel attitude_model = SmallBodyAttitudeModel::rigid_body;
  MrpFeedbackGains attitude_gains{};
  WheelTorqueSaturation torque_saturation = WheelTorqueSaturation::keep_direction;

  // Waypoints and their control (Sec. II.B, II.D, II.H; eqs. 7-8). control holds K1, K2, the
  // dead bands (used when a configuration asks for them) and the ΔV budget of Table 5.
  double waypoint_radius_m = 0.0;
  double waypoint_change_interval_s = 0.0;
  small_body::WaypointControlParameters control;

  // Science (Table 3).
  small_body::MappingRequirements mapping;
  small_body::ImagingRequirements imaging;
  bool random_target_layout = true;

  // Ground contact (Sec. II.G-II.H, IV.D).
  small_body::DsnScheduleParameters dsn_schedule;
  double dsn_min_elevation_rad = 0.0;
  bool dsn_station_visibility = true;
  double downlink_pointing_tolerance_rad = 0.0;

  // Mode durations (Sec. II.H).
  double nominal_mode_duration_s = 0.0;
  double map_mode_duration_s = 0.0;
  double navigation_mode_duration_s = 0.0;

  // Measurements (Table 2) and the observation choice.
  small_body::NavErrorParameters navigation;
  SmallBodyObservation observation = SmallBodyObservation::truth;

  // Randomisation of the initial state (Sec. II.M).
  std::vector<int> init_polar_indices;    ///< waypoint polar indices 0..5 to draw from
  std::vector<int> init_azimuth_indices;  ///< waypoint azimuth indices 0..5 to draw from
  double init_position_offset_m = 0.0;
  double init_velocity_offset_m_s = 0.0;
  double init_charge_fraction_min = 0.0;
  double init_charge_fraction_max = 0.0;
  bool init_attitude_uniform = true;
  double init_body_rate_max_rad_s = 0.0;
  double init_wheel_speed_max_rad_s = 0.0;
};

/// Parses and checks the scenario; throws config::ConfigError naming file and key.
SmallBodyScenario parse_small_body_scenario(const config::Document& doc);

/// The scenario's prescribed DSN schedule. With `dsn.station_visibility` its stations' passes over
/// its windows are set (sim/small_body/dsn.hpp: a window serves only stations that rise during
/// it, a link needs one above `dsn.min_elevation_deg`); without, every station always sees the
/// spacecraft. The sim, the ground and the policy all fly on this one.
small_body::DsnSchedule dsn_schedule_of(const SmallBodyScenario& scenario);

/// The built-in scenario text (sim/scenarios/small_body.yaml compiled into the binary).
config::Document small_body_default_document();

/// Loads the scenario: the embedded defaults or `file` when non-empty, then the `--set`
/// overrides in order, then parses. Errors name the file or the --set and the key.
SmallBodyScenario load_small_body_scenario(const std::string& file,
                                           const std::vector<std::string>& overrides);

}  // namespace corvus::sim
