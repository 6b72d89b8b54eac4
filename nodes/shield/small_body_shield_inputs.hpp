// The telemetry the small_body safety spec (specs/small_body.yaml) reads, looked up by name once
// and filled by index per step, for the in-process environment and a shield node alike.
#pragma once

#include "nodes/shield/shield.hpp"

namespace corvus::shield {

/// One decision boundary as the small_body spec sees it.
struct SmallBodyShieldState {
  double charge_fraction = 0.0;          ///< z of eq. 19
  double buffer_fraction = 0.0;          ///< b of eq. 19
  double delta_v_fraction = 0.0;         ///< ΔV used / ΔV budget (eq. 19: failure at 1)
  double range_radii = 0.0;              ///< |ᴼr| / R_ast of the flight software's state
  double waypoint_polar_deg = 0.0;       ///< ψ of the current waypoint reference
  bool waypoint_change_allowed = false;  ///< the 8000-s rule lets a move act now (Sec. II.H)
};

class SmallBodyShieldInputs {
 public:
  /// Throws std::invalid_argument if the spec lacks one of the variables.
  explicit SmallBodyShieldInputs(const Shield& shield)
      : shield_(&shield),
        charge_(shield.telemetry_index("charge_fraction")),
        buffer_(shield.telemetry_index("buffer_fraction")),
        delta_v_(shield.telemetry_index("delta_v_fraction")),
        range_(shield.telemetry_index("range_radii")),
        polar_(shield.telemetry_index("waypoint_polar_deg")),
        change_allowed_(shield.telemetry_index("waypoint_change_allowed")) {}

  Telemetry make(const SmallBodyShieldState& s) const {
    Telemetry t = shield_->make_telemetry();
    t.values[charge_] = s.charge_fraction;
    t.values[buffer_] = s.buffer_fraction;
    t.values[delta_v_] = s.delta_v_fraction;
    t.values[range_] = s.range_radii;
    t.values[polar_] = s.waypoint_polar_deg;
    t.values[change_allowed_] = s.waypoint_change_allowed ? 1.0 : 0.0;
    return t;
  }

 private:
  const Shield* shield_;
  int charge_, buffer_, delta_v_, range_, polar_, change_allowed_;
};

}  // namespace corvus::shield
