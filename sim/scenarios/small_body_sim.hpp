// The small_body spacecraft simulation (seed paper 001, Herrmann & Schaub, Sec. II.C-II.M): the
// spacecraft relative to the asteroid in the sun–asteroid Hill frame under waypoint feedback
// control (eqs. 1-8), its attitude on the core rigid-body/reaction-wheel and MRP-feedback models
// with the pointing of Table 4, the spectroscopy maps and imaging targets (Table 3), the data
// buffer, the power system with the asteroid's shadow, the DSN downlink windows with outages, and
// the Table 2 navigation measurement at each decision boundary. It applies one flight-software
// configuration (sim/small_body_configuration.hpp) and integrates one decision step at a time.
//
// Loops inside a step (nested, integer counts; the scenario's `episode` section), as the fine-step
// reference (`episode.integration: reference`) flies them; the default fast integration keeps the
// control and science steps but replaces the RK4s where that does not change the result
// (small_body_sim.cpp fly_fast: the held acceleration per control step, the attitude quasi-static
// once settled):
//  - dynamics step (1 s): RK4 of eq. 1 with the control held, and of the hub + wheels;
//  - control step (1 s): eq. 7 from the flight software's state (truth or its estimate), the
//    attitude reference, MRP feedback and wheel torques, power, link time — all zero-order hold;
//  - science step (10 s): map-instrument or imager data into the buffer, the map checks of
//    Sec. II.L (only when the spacecraft is in a map's azimuth band), the image check of the
//    step's target, the downlink of the link time accumulated, the stations' visibility and the
//    Earth direction.
// The Hill frame's F, Ḟ, F̈ and d inside a step are the quadratic interpolation of their exact
// values at the step's start, middle and end (error below 1e-13 rad in F: the orbit takes 1.2
// years), so a step solves Kepler's equation three times, not three times per second.
// Choices where the paper is silent are stated in small_body.yaml and below.
//  - The imaging target of an image step is the nearest not-yet-imaged target at the start of the
//    step (as the authors' environment, which picks it at the previous boundary); it is pointed at
//    for the whole step and imaged at the first science step that meets Table 3. With every target
//    imaged, the imager points at the asteroid and records nothing.
//  - Imager data (8 Mbps) fill the target's partition for the whole image step (Table 4: the
//    imager data model is on in the image mode); map-instrument data fill the partition of the
//    map whose azimuth band holds the spacecraft, or the unattributed partition (data_storage.hpp).
//  - Downlink: data flow while the transmitter is on, an available DSN window holds the time, a
//    station of that window sees the spacecraft above the mask (when `dsn.station_visibility`)
//    and the antenna is within `dsn.pointing_tolerance_deg` of the Earth. Products count as
//    downlinked at the boundary (their data tags, data_storage.hpp).
//  - Failure flags (eq. 19) are raised when the condition holds at any dynamics step of the step
//    (collision), any control step (battery empty) or any write (buffer full), so a failure inside
//    a step is not hidden by the state at its end; ΔV ≥ budget is monotone.
// No heap allocation in advance() after reset().
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "sim/attitude/mrp_feedback.hpp"
#include "sim/attitude/reaction_wheels.hpp"
#include "sim/attitude/rigid_body_wheels.hpp"
#include "sim/random.hpp"
#include "sim/scenarios/small_body_scenario.hpp"
#include "sim/small_body/asteroid_orbit.hpp"
#include "sim/small_body/data_storage.hpp"
#include "sim/small_body/dsn.hpp"
#include "sim/small_body/gauss_markov.hpp"
#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/mode_table.hpp"
#include "sim/small_body/science_maps.hpp"
#include "sim/small_body/small_body_power.hpp"
#include "sim/small_body/waypoint_control.hpp"
#include "sim/small_body/waypoints.hpp"
#include "sim/small_body_configuration.hpp"
#include "sim/time.hpp"

namespace corvus::sim {

/// Per-episode initial conditions.
struct SmallBodyInitialState {
  small_body::WaypointIndex waypoint;  ///< the waypoint reference held at the start
  small_body::HillState hill_state = small_body::HillState::Zero();  ///< ᴼr (m), ᴼṙ (m/s)
  AttitudeState attitude;
  double charge_fraction = 1.0;
  small_body::ImagingTargets::Positions target_positions_body_m{};  ///< body-fixed, m
  std::uint64_t measurement_seed = 0;  ///< seeds the Table 2 measurement errors
};

/// An initial state on a waypoint, at rest, identity attitude, wheels stopped, full battery, the
/// lattice target layout and measurement seed 0 (deterministic, for tests and drills).
SmallBodyInitialState small_body_state_at_waypoint(const SmallBodyScenario& scenario,
                                                   const small_body::WaypointIndex& waypoint);

/// Per-episode initial state from an episode seed (the scenario's `randomization`, Sec. II.M):
/// waypoint, offsets, attitude, body rate, wheel speeds and charge from the initial-state stream;
/// the target layout from the imaging-target stream; the measurement seed from the navigation
/// measurement stream (sim/random.hpp derive_stream_seed, one stream each).
SmallBodyInitialState draw_small_body_initial_state(const SmallBodyScenario& scenario,
                                                    std::uint64_t seed);

/// The configuration an executive gives a mode (mode_table.hpp, Table 4 as flown): pointing,
/// instrument, transmitter and navigation flag of the mode, its Sec. II.H duration from the
/// scenario, and the waypoint reference after applying a waypoint move through `selector` at
/// `now_s` (the 8000-s rule; a refused move keeps the current waypoint).
SmallBodyConfiguration small_body_configuration(const SmallBodyScenario& scenario,
                                                small_body::SmallBodyAction action,
                                                small_body::WaypointSelector& selector,
                                                double now_s);

/// A ground-station outage: `stations` are unavailable over [start_s, end_s) (Sec. IV.D); every
/// downlink window it overlaps loses them (dsn.hpp apply_outage).
struct DsnOutage {
  small_body::StationMask stations = small_body::all_dsn_stations;
  double start_s = 0.0;
  double end_s = 0.0;
};
inline constexpr int max_dsn_outages = 64;

/// Everything the simulator reports at a decision boundary (the /sim/* topics carry these).
struct SmallBodyTelemetry {
  std::int64_t step = 0;  ///< decision step k
  SimTimeNs time_ns = 0;
  // State (eq. 16 geometry, Hill frame O).
  small_body::HillState hill_state = small_body::HillState::Zero();   ///< truth [ᴼr; ᴼṙ]
  small_body::HillState measurement = small_body::HillState::Zero();  ///< per `observation`
  bool navigation_measurement = false;  ///< the step that ended flew with navigation updates on
  /// After advance(): the state the flight software ended the step on (truth, or its estimate).
  small_body::HillState flight_state = small_body::HillState::Zero();
  /// After advance(): Φ(t_k, t_{k-1}) along the flight software's own arc when it flies on its
  /// estimate (Algorithm 1 lines 4-7: the STM integrated with x̂ under the commanded control,
  /// HillDynamics::transition_over per science step); the identity when it flies on the truth.
  small_body::HillJacobian flight_transition = small_body::HillJacobian::Identity();
  AttitudeState attitude;
  int nearest_target = -1;  ///< nearest not-yet-imaged target, −1 once all are imaged
  Eigen::Vector3d nearest_target_hill_m = Eigen::Vector3d::Zero();  ///< ᴼr_t_nearest
  small_body::WaypointIndex waypoint;
  small_body::WaypointIndex previous_waypoint;
  Eigen::Vector3d waypoint_hill_m = Eigen::Vector3d::Zero();           ///< ᴼr_w_ref
  Eigen::Vector3d previous_waypoint_hill_m = Eigen::Vector3d::Zero();  ///< ᴼr_w_prev
  // Science (eq. 16 counts and map regions, Sec. II.G).
  int targets_imaged = 0;
  int targets_downlinked = 0;
  std::array<int, small_body::map_count> map_points_collected{};
  std::array<int, small_body::map_count> map_points_downlinked{};
  /// [map][region]: collected points of the region / points of the region (Fig. 4).
  std::array<std::array<double, small_body::map_region_count>, small_body::map_count>
      map_region_fraction{};
  // Resources.
  double charge_wh = 0.0;
  double charge_fraction = 0.0;  ///< z of eq. 19
  double eclipse_factor = 1.0;   ///< solar disk fraction seen (1 sun, 0 umbra)
  bool in_eclipse = false;       ///< eclipse_factor < 1
  std::int64_t stored_bits = 0;
  double buffer_fraction = 0.0;  ///< b of eq. 19
  double delta_v_used_m_s = 0.0;
  double ground_station_indicator = 0.0;  ///< Sec. II.G (0 inside a removed window)
  double attitude_error_norm = 0.0;       ///< |σ_B/R| for the reference flown last
  // Over the step that ended (the H terms of eq. 18 and its bookkeeping).
  std::array<int, small_body::map_count> new_map_points{};             ///< H(m_jk) summed per map
  int new_images = 0;                                                  ///< H(c_j) summed
  std::array<int, small_body::map_count> new_downlinked_map_points{};  ///< H(f_jk) per map
  int new_downlinked_images = 0;                                       ///< H(d_j) summed
  std::int64_t downlinked_bits = 0;
  double link_time_s = 0.0;  ///< time the downlink link was up
  double energy_generated_wh = 0.0;
  double energy_consumed_wh = 0.0;
  double min_range_m = 0.0;  ///< smallest |ᴼr| over the step
  // Failures of eq. 19 during the step.
  bool battery_empty = false;      ///< z == 0
  bool buffer_full = false;        ///< b ≥ 1
  bool collision = false;          ///< |ᴼr| ≤ R_ast
  bool delta_v_exhausted = false;  ///< ΔV ≥ ΔV_budget
  bool failed() const { return battery_empty || buffer_full || collision || delta_v_exhausted; }
};

class SmallBodySim {
 public:
  /// Throws std::invalid_argument for inconsistent parameters (as the models do).
  explicit SmallBodySim(const SmallBodyScenario& scenario);

  void reset(const SmallBodyInitialState& initial);
  /// Integrates one decision step under `config` (duration rounded to whole control steps, ≥ 1).
  /// Throws std::invalid_argument for a waypoint index outside the grid or a duration below one
  /// control step.
  void advance(const SmallBodyConfiguration& config);

  /// Replaces the outage list: the DSN schedule is restored to the prescribed windows and every
  /// outage applied. Takes effect at once (also mid-episode) and survives reset(). Throws
  /// std::invalid_argument for more than max_dsn_outages or an outage with end ≤ start.
  void set_outages(std::span<const DsnOutage> outages);
  /// Replaces the DSN schedule by `windows` (what the ground published, outages applied; the node
  /// graph's sim flies that). Takes effect at once and survives reset(); set_outages() restores
  /// the prescribed schedule. Throws as DsnSchedule::set_windows.
  void set_downlink_windows(std::span<const small_body::DownlinkWindow> windows);

  const SmallBodyTelemetry& telemetry() const { return telemetry_; }
  const SmallBodyScenario& scenario() const { return scenario_; }
  const small_body::DsnSchedule& schedule() const { return schedule_; }
  const small_body::DataStorage& storage() const { return storage_; }
  const small_body::ScienceMaps& maps() const { return maps_; }
  const small_body::ImagingTargets& targets() const { return targets_; }
  const small_body::HillDynamics& dynamics() const { return dynamics_; }
  const small_body::AsteroidRotation& rotation() const { return rotation_; }
  double time_s() const { return ns_to_seconds(telemetry_.time_ns); }
  /// FNV-1a hash over every decision boundary's state and the mode flown since reset.
  std::uint64_t trajectory_hash() const { return hash_.value(); }

 private:
  // F, Ḟ, F̈ and d of the Hill frame inside one decision step: the quadratic (Lagrange)
  // interpolation of their exact values (Kepler's equation) at the start, middle and end of the
  // step (small_body_sim.cpp).
  class StepFrames {
   public:
    StepFrames(const small_body::AsteroidOrbitState& start,
               const small_body::AsteroidOrbitState& middle,
               const small_body::AsteroidOrbitState& end, double t0_s, double duration_s)
        : start_(start), middle_(middle), end_(end), t0_s_(t0_s), duration_s_(duration_s) {}
    small_body::AsteroidOrbitState at(double t_s) const;
    const small_body::AsteroidOrbitState& end() const { return end_; }

   private:
    small_body::AsteroidOrbitState start_, middle_, end_;
    double t0_s_, duration_s_;
  };
  // One decision step as advance() set it up, and what its loops carry along.
  struct Step {
    long controls = 0;
    SimTimeNs t0_ns = 0;
    StepFrames frames;
    const small_body::WaypointController* controller = nullptr;
    bool use_estimate = false;
    bool mapper_on = false;
    bool imaging = false;
    bool transmitter = false;
    bool needs_earth = false;
    bool rigid = true;
    small_body::PointingReference pointing = small_body::PointingReference::sun;
    double cos_pointing_tolerance = 1.0;
    small_body::StationMask visible = 0;
    small_body::PowerLoads base_loads;
    small_body::HillState fsw = small_body::HillState::Zero();
    small_body::HillJacobian transition = small_body::HillJacobian::Identity();
    small_body::HillJacobian jacobian_start = small_body::HillJacobian::Zero();
    double min_range = 0.0;
    double link_s = 0.0;  // link time not yet downlinked
  };
  // The attitude that tracks a slowly turning reference once the slew has died out (fast
  // integration; small_body_sim.cpp): the lag σ_BR = −([I_RW] ω̇ + P ω + ω × H)/K of MRP feedback
  // with zero reference rates, ω the reference's own rate, the wheels from the conserved H_N.
  struct QuasiStatic {
    AttitudeState attitude;
    Eigen::Vector3d wheel_torque = Eigen::Vector3d::Zero();
    double lag = 0.0;  // |σ_BR|
  };
  // The reference's angular velocity and its rate from its last attitudes (fast integration).
  class ReferenceRate {
   public:
    void reset() { count_ = 0; }
    void add(double t_s, const Eigen::Vector3d& sigma_rn);
    // ω_R/N and its derivative at the last time added, R components (zero until known).
    Eigen::Vector3d rate() const { return rate_; }
    Eigen::Vector3d acceleration() const { return acceleration_; }
    bool known() const { return count_ >= 2; }

   private:
    int count_ = 0;
    double t_prev_s_ = 0.0, t_mid_prev_s_ = 0.0;
    Eigen::Matrix3d rn_prev_ = Eigen::Matrix3d::Identity();
    Eigen::Vector3d mid_rate_prev_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d rate_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d acceleration_ = Eigen::Vector3d::Zero();
  };
  void fly_reference(Step& step);
  void fly_fast(Step& step);
  // The science step ending at ts_s (elapsed_s long): data, map and image checks, downlink,
  // station visibility and the Earth direction. `reference_now` is the pointing reference at ts_s
  // if the caller has it.
  void science_step(Step& step, double ts_s, double elapsed_s,
                    const AttitudeReference* reference_now);
  // MRP feedback (Sec. II.L) to the reference, as wheel motor torques after their limits.
  Eigen::Vector3d attitude_control_torque(const AttitudeReference& reference) const;
  QuasiStatic quasi_static(const AttitudeReference& reference, const ReferenceRate& rate,
                           const Eigen::Vector3d& momentum_n) const;
  bool quasi_static_valid(const QuasiStatic& q) const;

  // What an attitude reference needs at one instant.
  struct PointingInputs {
    small_body::AsteroidOrbitState frame;
    Eigen::Matrix3d hill_to_inertial;     // [N O]
    Eigen::Matrix3d body_to_hill;         // [O E]
    Eigen::Vector3d fsw_position_hill_m;  // where the flight software thinks it is
  };
  Eigen::Matrix3d hill_to_inertial(const small_body::AsteroidOrbitState& frame) const;
  Eigen::Matrix3d body_to_hill(double t_s, const small_body::AsteroidOrbitState& frame) const;
  AttitudeReference reference_for(small_body::PointingReference pointing,
                                  const PointingInputs& in) const;
  Eigen::Vector3d axis_in_hill(const Eigen::Vector3d& axis_b,
                               const Eigen::Matrix3d& hill_to_inertial) const;
  small_body::StationMask visible_stations(double t_s) const;
  void update_boundary(const AttitudeReference& reference);
  void hash_boundary();

  SmallBodyScenario scenario_;
  small_body::AsteroidOrbit orbit_;
  small_body::HillDynamics dynamics_;
  small_body::AsteroidRotation rotation_;
  small_body::WaypointController controller_;            // eq. 7 without dead band
  small_body::WaypointController controller_dead_band_;  // eq. 7 with the Sec. II.D dead band
  small_body::ScienceMaps maps_;
  small_body::ImagingTargets targets_;
  small_body::DataStorage storage_;
  small_body::SmallBodyPower power_;
  small_body::DsnGeometry geometry_;
  small_body::DsnSchedule schedule_;
  small_body::NavMeasurementErrorModel nav_errors_;
  RigidBodyWithWheels rigid_body_;
  Eigen::Matrix3d hill_to_inertial_at_epoch_ = Eigen::Matrix3d::Identity();
  double true_anomaly_at_epoch_rad_ = 0.0;
  SimTimeNs control_step_ns_ = 0;
  int dynamics_per_control_ = 1;
  int controls_per_science_ = 1;
  std::array<DsnOutage, max_dsn_outages> outages_{};
  int outage_count_ = 0;

  // State.
  small_body::HillState x_ = small_body::HillState::Zero();
  AttitudeState attitude_;
  small_body::WaypointIndex waypoint_;
  small_body::WaypointIndex previous_waypoint_;
  small_body::PointingReference last_pointing_ = small_body::PointingReference::sun;
  small_body::AsteroidOrbitState frame_;  // F, Ḟ, F̈, d at the current time
  Eigen::Vector3d earth_direction_hill_ = Eigen::Vector3d::UnitX();    // updated per science step
  std::optional<int> step_target_;                                     // the image step's target
  small_body::HillState measurement_ = small_body::HillState::Zero();  // truth + Table 2 error
  SmallBodyTelemetry telemetry_;
  TrajectoryHash hash_;
};

}  // namespace corvus::sim
