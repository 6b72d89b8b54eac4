// Ground contact of the small_body scenario (Herrmann & Schaub 2024, Sec. II.G ground station
// indicator, II.H downlink mode, IV.D DSN outage experiment): the Earth seen from the asteroid,
// three Deep Space Network stations, the prescribed downlink window schedule and outages.
//
// Earth ephemeris. The Earth moves on its own Keplerian orbit with a = 1 AU and Table 6's e, i, Ω,
// ω, f at the epoch. Why those angles: Table 6's e = 0.016975, i = 0.0027666°, Ω + ω = 101.7° and
// f = 357.30° are the Earth's osculating elements at the authors' epoch, 2018-12-31 07:47:48.965
// UTC (the Earth's eccentricity and longitude of perihelion; perihelion is three days later), and
// the authors' environment gives exactly these elements, with a = 1 AU, to its Earth. A Keplerian
// orbit (not a circle) keeps the Earth–Sun distance and the Earth's angular rate right to ~1e-4
// over the week of an episode. Because the asteroid of Table 6 shares those angles (only a
// differs), at t = 0 the Earth lies exactly between the sun and the asteroid (Earth direction =
// sun direction, 0.124 AU away) and drifts ~0.16°/day in heliocentric longitude ahead of it.
// Both orbits are in the heliocentric ecliptic frame of asteroid_orbit.hpp; the Earth-fixed frame
// of the stations is obtained with the J2000 obliquity (IAU 1976, ε = 84381.448″) and GMST
// (sim/time.hpp) at the epoch + t.
//
// Stations: Canberra, Goldstone and Madrid, 10° elevation mask (the scenario definition and
// the authors' environment), at the geodetic coordinates of the 70-m antennas DSS-43, DSS-14 and
// DSS-63 (to ~0.01°).
//
// Downlink windows. The authors' environment prescribes the same access times to every station:
// one 10,000-s window per 24 h, ending at each full day of sim time, [k·86400 − 10000, k·86400)
// for k = 1..32 (about 10,000 s every 24 h, as the scenario definition says; the paper, Sec.
// II.H: "Data is downlinked once the spacecraft is within the elevation and range requirements of
// the DSN and the prescribed downlink time occurs"). A window is [start, end) in sim seconds and
// carries the set of stations that serve it; it is available while that set is not empty. A link
// needs an available window AND (when geometry is modelled) one of its stations seeing the
// spacecraft above its mask. With StationPasses set (the scenario's `dsn.station_visibility`), a
// window serves only the stations that rise during it — a window whose every serving station
// stays below its horizon, e.g. after an outage of the one station that sees it, is dropped — and
// stations_at(t) counts only those above their mask at t, so the indicator, the link time and
// /ground/schedule all see the sky. With the default epoch and orbits, at least one station sees
// a spacecraft at the waypoint radius at every minute of the 32 windows (and of the first week),
// so the schedule alone decides the link in the nominal scenario.
//
// Ground station indicator (Sec. II.G): 1 while a link is available; otherwise
// 1 − (time to the next available link) / 24 h, clamped to [0, 1] (the paper normalises every
// resource state to [0, 1]; the raw value would go negative when the next window is more than a
// day away, e.g. after an outage), and 0 when no window is left. Inside a window that an outage
// removed, the indicator is 0 (Sec. IV.D: "During the removed downlink window, the downlink state
// is replaced with zero, meaning that the downlink window is 24 h away").
//
// Outages (Sec. IV.D: "a DSN outage is simulated by simply removing the third downlink
// opportunity"): an outage of a set of stations over [t0, t1) removes those stations from every
// window it overlaps, whole — a pass the outage touches is cancelled, not shortened, as the paper
// removes a whole opportunity. A window left with no station is dropped. Windows the outage does
// not overlap are untouched. (A /ground/outage message — one station, [start, end) — is one
// apply_outage call.)
// No allocation after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "sim/ground_target.hpp"
#include "sim/small_body/asteroid_orbit.hpp"

namespace corvus::sim::small_body {

enum class DsnStationId : int { canberra = 0, goldstone = 1, madrid = 2 };
inline constexpr int dsn_station_count = 3;
using StationMask = std::uint8_t;
constexpr StationMask station_bit(DsnStationId id) {
  return static_cast<StationMask>(1u << static_cast<int>(id));
}
inline constexpr StationMask all_dsn_stations = 0b111;

struct DsnStation {
  std::string_view name;
  GeodeticLocation location;  // geodetic, WGS-84
  double min_elevation_rad;
};

/// Canberra (−35.401389°, 148.981667°, 550 m), Goldstone (35.426667°, −116.89°, 900 m), Madrid
/// (40.431389°, −4.248056°, 720 m), each with a 10° mask (authors' environment).
inline constexpr std::array<DsnStation, dsn_station_count> dsn_stations = {{
    {"Canberra", {-35.401389 * kDegToRad, 148.981667 * kDegToRad, 550.0}, 10.0 * kDegToRad},
    {"Goldstone", {35.426667 * kDegToRad, -116.89 * kDegToRad, 900.0}, 10.0 * kDegToRad},
    {"Madrid", {40.431389 * kDegToRad, -4.248056 * kDegToRad, 720.0}, 10.0 * kDegToRad},
}};

const DsnStation& dsn_station(DsnStationId id);
/// "Canberra", "Goldstone", "Madrid" (case-insensitive), or nullopt.
std::optional<DsnStationId> dsn_station_by_name(std::string_view name);
/// "all" or a station name (case-insensitive) as a station mask, or nullopt.
std::optional<StationMask> dsn_stations_by_name(std::string_view name);
/// The stations of a mask by name in id order, "Canberra,Goldstone,Madrid"; "" for none.
std::string dsn_station_names(StationMask stations);

/// Mean obliquity of the ecliptic at J2000, IAU 1976: 84381.448″ = 23.4392911°.
inline constexpr double ecliptic_obliquity_j2000_rad = 84381.448 / 3600.0 * kDegToRad;
/// The authors' scenario epoch (their environment's utc_init), at which Table 6 holds.
inline constexpr std::string_view default_epoch_utc = "2018-12-31T07:47:48.965Z";

/// The Earth's elements: a = 1 AU with Table 6's e, i, Ω, ω, f (see above).
AsteroidOrbitElements earth_orbit_elements();

/// Elevation of a spacecraft above a station's horizon, given the Earth-centre → spacecraft
/// vector in equatorial inertial components and the Greenwich sidereal angle: the vector is
/// turned into Earth-fixed axes (ROT3(GMST)), the station's site vector subtracted and the result
/// expressed in the station's SEZ frame (sim/ground_target.hpp), elevation = asin(Z / range).
double dsn_station_elevation_rad(const DsnStation& station,
                                 const Eigen::Vector3d& earth_to_sc_equatorial_m, double gmst_rad);

/// Earth direction and station visibility seen from the asteroid.
class DsnGeometry {
 public:
  /// Throws std::invalid_argument for a malformed epoch.
  explicit DsnGeometry(const AsteroidOrbit& asteroid = AsteroidOrbit{},
                       const AsteroidOrbit& earth = AsteroidOrbit{earth_orbit_elements()},
                       std::string_view epoch_utc = default_epoch_utc);

  /// Earth's centre relative to the asteroid, Hill components, m.
  Eigen::Vector3d earth_position_hill_m(double t_s) const;
  /// Unit vector from the asteroid to the Earth, Hill components (the Earth-pointing reference).
  Eigen::Vector3d earth_direction_hill(double t_s) const;
  /// Earth centre → spacecraft, equatorial inertial components (ecliptic rotated by ε), m.
  Eigen::Vector3d earth_to_spacecraft_equatorial_m(double t_s,
                                                   const Eigen::Vector3d& sc_position_hill_m) const;
  /// Greenwich mean sidereal angle at the epoch + t.
  double gmst_rad(double t_s) const;

  double station_elevation_rad(DsnStationId id, double t_s,
                               const Eigen::Vector3d& sc_position_hill_m) const;
  /// Stations that see the spacecraft at or above their mask.
  StationMask visible_stations(double t_s, const Eigen::Vector3d& sc_position_hill_m) const;

 private:
  AsteroidOrbit asteroid_;
  AsteroidOrbit earth_;
  double epoch_jd_;
  std::array<Eigen::Vector3d, dsn_station_count> site_fixed_m_;    // Earth-fixed site vectors
  std::array<Eigen::Matrix3d, dsn_station_count> sez_from_fixed_;  // C_SF of each station
};

struct DownlinkWindow {
  double start_s = 0.0;  ///< inclusive
  double end_s = 0.0;    ///< exclusive
  StationMask stations = 0;
  bool available() const { return stations != 0; }
  bool contains(double t_s) const { return t_s >= start_s && t_s < end_s; }
};

/// The prescribed schedule: window k (k = 0..count−1) is [end_k − duration, end_k) with
/// end_k = first_window_end + k · period.
struct DsnScheduleParameters {
  double period_s = 86400.0;            // one window every 24 h
  double window_duration_s = 10000.0;   // 10,000 s
  double first_window_end_s = 86400.0;  // windows end at each full day
  int window_count = 32;                // the authors' environment: 32 days (≥ any episode)
  StationMask stations = all_dsn_stations;
};

inline constexpr int max_downlink_windows = 366;
/// Sec. II.G: the indicator's horizon, 24 h.
inline constexpr double ground_station_indicator_horizon_s = 86400.0;

/// When each station sees the asteroid at or above the elevation mask, inside a set of windows
/// (Sec. II.H: a link needs the spacecraft "within the elevation and range requirements of the
/// DSN" during "the prescribed downlink time"). The spacecraft flies within tens of km of an
/// asteroid ~0.12 AU (1.9e10 m) from the Earth: its elevation differs from the asteroid centre's by
/// under 1e-5 rad, a rise or set by under 0.1 s, so one set of passes serves the whole episode
/// (the sim still checks the spacecraft's own elevation at every science step). Passes are found
/// by sampling each window at most every 300 s (a station's elevation changes by ~1.25° in that
/// time; a pass lasts hours) and bisecting each crossing to 1 ms. No allocation after
/// construction.
class StationPasses {
 public:
  /// No geometry modelled: every station sees the spacecraft at every time.
  StationPasses() = default;
  /// Throws std::invalid_argument for more than max_downlink_windows windows.
  StationPasses(const DsnGeometry& geometry, std::span<const DownlinkWindow> windows,
                double min_elevation_rad);

  bool modelled() const { return modelled_; }
  /// Stations that see the asteroid at t (all when not modelled).
  StationMask visible(double t_s) const;
  /// Time within [t0, t1) during which at least one of `stations` sees it, s.
  double visible_time_s(StationMask stations, double t0_s, double t1_s) const;
  /// The first time in [t0, t1) at which one of `stations` sees it, or nullopt.
  std::optional<double> first_visible_s(StationMask stations, double t0_s, double t1_s) const;

 private:
  struct Pass {
    double start_s = 0.0;  ///< inclusive
    double end_s = 0.0;    ///< exclusive
  };
  // A window no longer than a period (24 h) holds at most two passes of one station.
  static constexpr int max_passes = 2 * max_downlink_windows;
  bool modelled_ = false;
  std::array<int, dsn_station_count> count_{};
  std::array<std::array<Pass, max_passes>, dsn_station_count> passes_{};
};

class DsnSchedule {
 public:
  /// Throws std::invalid_argument unless 0 < duration ≤ period, first end ≥ duration and
  /// 0 ≤ count ≤ max_downlink_windows.
  explicit DsnSchedule(const DsnScheduleParameters& parameters = {});

  const DsnScheduleParameters& parameters() const { return parameters_; }
  std::span<const DownlinkWindow> windows() const { return {windows_.data(), count_}; }

  /// The window (available or dropped) containing t, or nullopt.
  std::optional<int> window_index_at(double t_s) const;
  /// Stations serving t that see the spacecraft (0 outside windows and in dropped windows).
  StationMask stations_at(double t_s) const;
  bool link_available(double t_s) const { return stations_at(t_s) != 0; }
  /// The first time at or after t at which a link is available, or nullopt.
  std::optional<double> next_link_s(double t_s) const;
  /// Sec. II.G, see above.
  double ground_station_indicator(double t_s) const;
  /// Time within [t0, t1) covered by available windows, s (the link time of a downlink step).
  double link_time_s(double t0_s, double t1_s) const;

  /// Removes `stations` from every window overlapping [t0, t1); returns how many windows became
  /// unavailable. Throws std::invalid_argument unless t0 < t1.
  int apply_outage(StationMask stations, double t0_s, double t1_s);
  /// Puts every window back as prescribed (less the stations that never see the spacecraft in
  /// it, when passes are set).
  void restore();
  /// From now on a window serves only the stations that see the spacecraft during it (a window
  /// none of whose stations rises is dropped), and a link at t needs one of them to see it at t.
  void set_passes(const StationPasses& passes);
  const StationPasses& passes() const { return passes_; }
  /// Replaces the windows by `windows` (a schedule received from the ground, e.g. /ground/
  /// schedule: dropped windows have no station). restore() puts the prescribed ones back. Throws
  /// std::invalid_argument for more than max_downlink_windows, a window with end <= start, or
  /// windows out of time order (each must start at or after the previous one's end).
  void set_windows(std::span<const DownlinkWindow> windows);

 private:
  void drop_invisible_stations();

  DsnScheduleParameters parameters_;
  StationPasses passes_;
  std::size_t count_ = 0;
  std::array<DownlinkWindow, max_downlink_windows> windows_{};
};

}  // namespace corvus::sim::small_body
