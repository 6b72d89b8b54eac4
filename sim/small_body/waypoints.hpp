// The waypoint grid about the asteroid and the moves between neighbouring waypoints
// (Herrmann & Schaub 2024, Sec. II.B, Figs. 3 and 5, Sec. II.H item 2).
//
// 36 waypoints w = (r_w, θ, ψ) in the Hill frame O at r_w = 3 R_ast = 750 m, "evenly distributed
// across six azimuth and polar angles" (Fig. 3):
//  - polar angles ψ from ô3: 15°, 45°, 75°, 105°, 135°, 165° (30° apart as the moves require,
//    symmetric about the orbit plane, poles excluded so that all 36 points are distinct);
//  - azimuths θ from ô1 (the anti-sun direction) toward ô2: 30°, 90°, 150°, 210°, 270°, 330°
//    (60° apart). θ is local solar time × 15°/h (θ = 0 is midnight, 180° noon: the body spins
//    prograde about ô3, so the surface under the spacecraft at θ sees the sun at hour θ / 15°),
//    so the three mapping local solar times 10:00, 14:00 and 18:00 (Fig. 3a) are the azimuths
//    150°, 210° and 270°, all on the grid. The same grid (latitudes ±15°, ±45°, ±75°, longitudes
//    ±30°, ±90°, ±150°) is in the authors' public environment (bsk_rl SmallBodyScience).
// Position: ᴼr = r_w (sin ψ cos θ, sin ψ sin θ, cos ψ).
//
// Moves a)–h) of Sec. II.H change ψ by ±30° and/or θ by ±60°; the result is wrapped into
// θ ∈ [0°, 360°) and ψ ∈ [0°, 180°) (Fig. 5's wrapped transitions): the grid is a torus, so moving
// past ψ = 165° lands on ψ = 15° and vice versa, as in the authors' environment.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

#include "sim/small_body/hill_dynamics.hpp"

namespace corvus::sim::small_body {

inline constexpr int waypoint_polar_count = 6;                                        // Fig. 3b
inline constexpr int waypoint_azimuth_count = 6;                                      // Fig. 3a
inline constexpr int waypoint_count = waypoint_polar_count * waypoint_azimuth_count;  // 36
inline constexpr double waypoint_polar_step_rad = 30.0 * kDegToRad;    // Sec. II.H: Δψ = 30°
inline constexpr double waypoint_azimuth_step_rad = 60.0 * kDegToRad;  // Sec. II.H: Δθ = 60°
inline constexpr double waypoint_first_polar_rad = 15.0 * kDegToRad;
inline constexpr double waypoint_first_azimuth_rad = 30.0 * kDegToRad;
/// r_w = 3 R_ast (Sec. II.B).
inline constexpr double waypoint_radius_m = 3.0 * asteroid_radius_m;
/// A waypoint change is allowed only this long after the previous one (Sec. II.H).
inline constexpr double waypoint_change_interval_s = 8000.0;

/// A grid point: ψ = 15° + 30° polar_index, θ = 30° + 60° azimuth_index.
struct WaypointIndex {
  int polar_index = 0;    // 0..5
  int azimuth_index = 0;  // 0..5
  friend bool operator==(const WaypointIndex&, const WaypointIndex&) = default;
};

/// The eight neighbour moves in the order a)–h) of Sec. II.H.
enum class WaypointMove {
  polar_plus,                 // a) ψ + 30°
  polar_plus_azimuth_plus,    // b) ψ + 30°, θ + 60°
  azimuth_plus,               // c) θ + 60°
  polar_minus_azimuth_plus,   // d) ψ − 30°, θ + 60°
  polar_minus,                // e) ψ − 30°
  polar_minus_azimuth_minus,  // f) ψ − 30°, θ − 60°
  azimuth_minus,              // g) θ − 60°
  polar_plus_azimuth_minus,   // h) ψ + 30°, θ − 60°
};
inline constexpr std::array<WaypointMove, 8> all_waypoint_moves = {
    WaypointMove::polar_plus,    WaypointMove::polar_plus_azimuth_plus,
    WaypointMove::azimuth_plus,  WaypointMove::polar_minus_azimuth_plus,
    WaypointMove::polar_minus,   WaypointMove::polar_minus_azimuth_minus,
    WaypointMove::azimuth_minus, WaypointMove::polar_plus_azimuth_minus};

std::string_view waypoint_move_name(WaypointMove move);

/// (Δ polar index, Δ azimuth index) of a move, each in {−1, 0, +1}.
std::array<int, 2> waypoint_move_steps(WaypointMove move);

/// Row-major flat index 0..35 (polar_index · 6 + azimuth_index) and back. The flat form throws
/// std::out_of_range outside 0..35.
int waypoint_flat_index(const WaypointIndex& index);
WaypointIndex waypoint_from_flat_index(int flat_index);

/// ψ and θ of a grid point, rad (indices taken modulo 6).
double waypoint_polar_angle_rad(const WaypointIndex& index);
double waypoint_azimuth_rad(const WaypointIndex& index);

/// ᴼr_w = r_w (sin ψ cos θ, sin ψ sin θ, cos ψ), m.
Eigen::Vector3d waypoint_hill_position_m(const WaypointIndex& index,
                                         double radius_m = waypoint_radius_m);

/// The neighbour reached by a move, wrapped onto the grid (θ ∈ [0, 360°), ψ ∈ [0, 180°)).
WaypointIndex apply_waypoint_move(const WaypointIndex& from, WaypointMove move);

/// The current and previous waypoint references and the 8000-s rule (Sec. II.H: "The current
/// waypoint does not change unless 8000 s have passed since the last switch").
class WaypointSelector {
 public:
  /// `start_time_s` counts as the last switch: as in the authors' environment, the first change
  /// is allowed 8000 s after the episode starts.
  explicit WaypointSelector(const WaypointIndex& initial = {}, double start_time_s = 0.0,
                            double change_interval_s = waypoint_change_interval_s);

  const WaypointIndex& current() const { return current_; }
  const WaypointIndex& previous() const { return previous_; }
  double last_change_time_s() const { return last_change_time_s_; }

  /// True when now − last change ≥ the interval.
  bool can_change(double now_s) const;

  /// Applies the move if allowed and returns the new waypoint; otherwise keeps the current one
  /// and returns nullopt (the request is ignored, as in the paper).
  std::optional<WaypointIndex> request(WaypointMove move, double now_s);

 private:
  WaypointIndex current_;
  WaypointIndex previous_;
  double last_change_time_s_;
  double change_interval_s_;
};

}  // namespace corvus::sim::small_body
