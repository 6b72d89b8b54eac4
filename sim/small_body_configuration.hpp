// Flight-software configuration of one small_body decision step (seed paper 001, Sec. II.B, II.H,
// Table 4): what the mode executive produces from a mode and /fsw/config carries to the simulator
// (DESIGN.md, "One decision step, as data", step 5: pointing reference, instrument and transmitter
// states, waypoint reference, navigation-update flag, duration).
#pragma once

#include <cstdint>

#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/mode_table.hpp"
#include "sim/small_body/waypoints.hpp"

namespace corvus::sim {

/// Which instrument is on (Table 4: the imager in the image mode, the map instrument in the map
/// mode; both draw Table 5's one 30-W instrument power and write 8 Mbps into the buffer).
enum class SmallBodyInstrument : std::uint8_t {
  off = 0,
  imager = 1,  ///< images the nearest not-yet-imaged target (Sec. II.H item 4)
  mapper = 2,  ///< collects the map of the azimuth band the spacecraft is in (Sec. II.H item 3)
};

struct SmallBodyConfiguration {
  int mode = 0;  ///< the action realised, 0..12 (small_body::SmallBodyAction); hashed with the step
  /// The attitude reference (Table 4's sun-, Earth-, location- and map-pointing tasks).
  small_body::PointingReference pointing = small_body::PointingReference::sun;
  SmallBodyInstrument instrument = SmallBodyInstrument::off;
  bool transmitter_on = false;  ///< 15 W; downlinks at 120 Mbps when the DSN link is up
  /// The waypoint to hold (Sec. II.H). The executive applies the 8000-s rule
  /// (small_body::WaypointSelector) before it changes this.
  small_body::WaypointIndex waypoint;
  /// The navigation measurements are on (the navigation-update mode, Sec. II.H item 6); the
  /// simulator reports the flag with the boundary's measurement for the navigation filter.
  bool navigation_update = false;
  /// false: the waypoint controller (eq. 7) and the pointing act on the true state. true: they act
  /// on the flight software's estimate, `navigation_estimate` at the start of the step, which the
  /// flight software propagates over the step with the same dynamics and its own commanded control
  /// (the EKF's propagation without measurements, Algorithm 1 lines 3-7).
  bool control_on_estimate = false;
  small_body::HillState navigation_estimate = small_body::HillState::Zero();
  /// Apply the scenario's control dead band (Sec. II.D; used when the estimate is a raw noisy
  /// measurement, Sec. IV.C).
  bool control_dead_band = false;
  double duration_s = small_body::nominal_mode_duration_s;
};

}  // namespace corvus::sim
