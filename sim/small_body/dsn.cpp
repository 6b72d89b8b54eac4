// Earth ephemeris, DSN stations, downlink windows and the ground station indicator (paper Sec.
// II.G, II.H, IV.D); see the header for the model and the choices.
#include "sim/small_body/dsn.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/central_body.hpp"
#include "sim/time.hpp"

namespace corvus::sim::small_body {
namespace {

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

// Ecliptic → equatorial components: r_eq = ROT1(−ε) r_ecl.
Eigen::Vector3d ecliptic_to_equatorial(const Eigen::Vector3d& r) {
  const double c = std::cos(ecliptic_obliquity_j2000_rad);
  const double s = std::sin(ecliptic_obliquity_j2000_rad);
  return {r.x(), c * r.y() - s * r.z(), s * r.y() + c * r.z()};
}

}  // namespace

const DsnStation& dsn_station(DsnStationId id) {
  const int i = static_cast<int>(id);
  if (i < 0 || i >= dsn_station_count)
    throw std::out_of_range("dsn: station id " + std::to_string(i));
  return dsn_stations[i];
}

std::optional<DsnStationId> dsn_station_by_name(std::string_view name) {
  for (int i = 0; i < dsn_station_count; ++i)
    if (equal_ignoring_case(name, dsn_stations[i].name)) return static_cast<DsnStationId>(i);
  return std::nullopt;
}

std::optional<StationMask> dsn_stations_by_name(std::string_view name) {
  if (equal_ignoring_case(name, "all")) return all_dsn_stations;
  if (const auto id = dsn_station_by_name(name)) return station_bit(*id);
  return std::nullopt;
}

std::string dsn_station_names(StationMask stations) {
  std::string out;
  for (int i = 0; i < dsn_station_count; ++i) {
    if ((stations & station_bit(static_cast<DsnStationId>(i))) == 0) continue;
    if (!out.empty()) out += ',';
    out += dsn_stations[i].name;
  }
  return out;
}

AsteroidOrbitElements earth_orbit_elements() {
  AsteroidOrbitElements earth;  // Table 6's e, i, Ω, ω, f (the Earth's, see the header)
  earth.semi_major_axis_m = astronomical_unit_m;
  return earth;
}

namespace {

double elevation_from_site_rad(const Eigen::Vector3d& site_fixed_m,
                               const Eigen::Matrix3d& sez_from_fixed,
                               const Eigen::Vector3d& earth_to_sc_equatorial_m, double gmst_rad) {
  const Eigen::Vector3d sc_fixed = body_fixed_from_inertial(gmst_rad) * earth_to_sc_equatorial_m;
  const Eigen::Vector3d sez = sez_from_fixed * (sc_fixed - site_fixed_m);
  const double range = sez.norm();
  if (!(range > 0.0)) return std::numbers::pi / 2.0;
  return std::asin(std::clamp(sez.z() / range, -1.0, 1.0));
}

}  // namespace

double dsn_station_elevation_rad(const DsnStation& station,
                                 const Eigen::Vector3d& earth_to_sc_equatorial_m, double gmst_rad) {
  return elevation_from_site_rad(
      geodetic_to_body_fixed(station.location, earth_body()),
      sez_from_body_fixed(station.location.latitude_rad, station.location.longitude_rad),
      earth_to_sc_equatorial_m, gmst_rad);
}

// ------------------------------------------------------------------------------- DsnGeometry

DsnGeometry::DsnGeometry(const AsteroidOrbit& asteroid, const AsteroidOrbit& earth,
                         std::string_view epoch_utc)
    : asteroid_(asteroid), earth_(earth), epoch_jd_(julian_date(parse_utc(epoch_utc))) {
  const CentralBody earth_body_model = earth_body();  // WGS-84
  for (int i = 0; i < dsn_station_count; ++i) {
    const GeodeticLocation& site = dsn_stations[i].location;
    site_fixed_m_[i] = geodetic_to_body_fixed(site, earth_body_model);
    sez_from_fixed_[i] = sez_from_body_fixed(site.latitude_rad, site.longitude_rad);
  }
}

Eigen::Vector3d DsnGeometry::earth_position_hill_m(double t_s) const {
  const Eigen::Vector3d earth_from_asteroid_n =
      earth_.heliocentric_state(t_s).position_m - asteroid_.heliocentric_state(t_s).position_m;
  return asteroid_.hill_to_inertial(t_s).transpose() * earth_from_asteroid_n;  // [O N] r_N
}

Eigen::Vector3d DsnGeometry::earth_direction_hill(double t_s) const {
  return earth_position_hill_m(t_s).normalized();
}

Eigen::Vector3d DsnGeometry::earth_to_spacecraft_equatorial_m(
    double t_s, const Eigen::Vector3d& sc_position_hill_m) const {
  const Eigen::Vector3d sc_n = asteroid_.heliocentric_state(t_s).position_m +
                               asteroid_.hill_to_inertial(t_s) * sc_position_hill_m;
  return ecliptic_to_equatorial(sc_n - earth_.heliocentric_state(t_s).position_m);
}

double DsnGeometry::gmst_rad(double t_s) const {
  return sim::gmst_rad(epoch_jd_ + t_s / 86400.0);
}

double DsnGeometry::station_elevation_rad(DsnStationId id, double t_s,
                                          const Eigen::Vector3d& sc_position_hill_m) const {
  dsn_station(id);  // throws for an id outside the three stations
  const int i = static_cast<int>(id);
  return elevation_from_site_rad(site_fixed_m_[i], sez_from_fixed_[i],
                                 earth_to_spacecraft_equatorial_m(t_s, sc_position_hill_m),
                                 gmst_rad(t_s));
}

StationMask DsnGeometry::visible_stations(double t_s,
                                          const Eigen::Vector3d& sc_position_hill_m) const {
  const Eigen::Vector3d r_eq = earth_to_spacecraft_equatorial_m(t_s, sc_position_hill_m);
  const double gmst = gmst_rad(t_s);
  StationMask mask = 0;
  for (int i = 0; i < dsn_station_count; ++i)
    if (elevation_from_site_rad(site_fixed_m_[i], sez_from_fixed_[i], r_eq, gmst) >=
        dsn_stations[i].min_elevation_rad)
      mask |= station_bit(static_cast<DsnStationId>(i));
  return mask;
}

// ----------------------------------------------------------------------------- StationPasses

StationPasses::StationPasses(const DsnGeometry& geometry, std::span<const DownlinkWindow> windows,
                             double min_elevation_rad)
    : modelled_(true) {
  if (windows.size() > static_cast<std::size_t>(max_downlink_windows))
    throw std::invalid_argument("dsn passes: more than " + std::to_string(max_downlink_windows) +
                                " windows");
  const Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < dsn_station_count; ++i) {
    const auto id = static_cast<DsnStationId>(i);
    const auto sees = [&](double t) {
      return geometry.station_elevation_rad(id, t, centre) >= min_elevation_rad;
    };
    // The crossing between a and b (sees(a) != sees(b)), to 1 ms: the first time of the later
    // state.
    const auto crossing = [&](double a, double b) {
      const bool at_a = sees(a);
      while (b - a > 1e-3) {
        const double m = 0.5 * (a + b);
        (sees(m) == at_a ? a : b) = m;
      }
      return b;
    };
    int& n = count_[i];
    for (const DownlinkWindow& w : windows) {
      const double span = w.end_s - w.start_s;
      if (!(span > 0.0)) continue;
      const int samples = std::max(4, static_cast<int>(std::ceil(span / 300.0)));
      const double h = span / samples;
      double prev_t = w.start_s;
      bool prev = sees(prev_t);
      double open = prev ? w.start_s : 0.0;
      for (int k = 1; k <= samples; ++k) {
        const double t = k == samples ? w.end_s : w.start_s + k * h;
        const bool now = sees(t);
        if (now != prev) {
          const double c = crossing(prev_t, t);
          if (now) {
            open = c;
          } else if (n < max_passes) {
            passes_[i][n++] = Pass{open, c};
          }
        }
        prev = now;
        prev_t = t;
      }
      if (prev && n < max_passes) passes_[i][n++] = Pass{open, w.end_s};
    }
  }
}

StationMask StationPasses::visible(double t_s) const {
  if (!modelled_) return all_dsn_stations;
  StationMask mask = 0;
  for (int i = 0; i < dsn_station_count; ++i)
    for (int k = 0; k < count_[i]; ++k) {
      const Pass& p = passes_[i][k];
      if (p.start_s > t_s) break;
      if (t_s < p.end_s) {
        mask |= station_bit(static_cast<DsnStationId>(i));
        break;
      }
    }
  return mask;
}

double StationPasses::visible_time_s(StationMask stations, double t0_s, double t1_s) const {
  if (!(t1_s > t0_s) || stations == 0) return 0.0;
  if (!modelled_) return t1_s - t0_s;
  // The measure of the union of the stations' passes clipped to [t0, t1): a merge of up to three
  // time-ordered lists.
  std::array<int, dsn_station_count> next{};
  double total = 0.0;
  double run_start = 0.0, run_end = -1.0;  // the merged interval being built (empty at first)
  for (;;) {
    int best = -1;
    double best_start = 0.0;
    for (int i = 0; i < dsn_station_count; ++i) {
      if ((stations & station_bit(static_cast<DsnStationId>(i))) == 0) continue;
      while (next[i] < count_[i] && passes_[i][next[i]].end_s <= t0_s) ++next[i];
      if (next[i] >= count_[i]) continue;
      const double start = passes_[i][next[i]].start_s;
      if (best < 0 || start < best_start) {
        best = i;
        best_start = start;
      }
    }
    if (best < 0 || best_start >= t1_s) break;
    const Pass& p = passes_[best][next[best]++];
    const double a = std::max(p.start_s, t0_s);
    const double b = std::min(p.end_s, t1_s);
    if (a > run_end) {  // disjoint: close the run
      if (run_end > run_start) total += run_end - run_start;
      run_start = a;
      run_end = b;
    } else {
      run_end = std::max(run_end, b);
    }
  }
  if (run_end > run_start) total += run_end - run_start;
  return total;
}

std::optional<double> StationPasses::first_visible_s(StationMask stations, double t0_s,
                                                     double t1_s) const {
  if (!(t1_s > t0_s) || stations == 0) return std::nullopt;
  if (!modelled_) return t0_s;
  std::optional<double> first;
  for (int i = 0; i < dsn_station_count; ++i) {
    if ((stations & station_bit(static_cast<DsnStationId>(i))) == 0) continue;
    for (int k = 0; k < count_[i]; ++k) {
      const Pass& p = passes_[i][k];
      if (p.end_s <= t0_s) continue;
      if (p.start_s >= t1_s) break;
      const double t = std::max(p.start_s, t0_s);
      if (!first || t < *first) first = t;
      break;
    }
  }
  return first;
}

// ------------------------------------------------------------------------------- DsnSchedule

DsnSchedule::DsnSchedule(const DsnScheduleParameters& parameters) : parameters_(parameters) {
  const auto& p = parameters;
  if (!(p.window_duration_s > 0.0 && p.window_duration_s <= p.period_s))
    throw std::invalid_argument("dsn schedule: need 0 < window_duration_s <= period_s");
  if (!(p.first_window_end_s >= p.window_duration_s))
    throw std::invalid_argument("dsn schedule: first_window_end_s must be >= window_duration_s");
  if (p.window_count < 0 || p.window_count > max_downlink_windows)
    throw std::invalid_argument("dsn schedule: window_count must be in 0.." +
                                std::to_string(max_downlink_windows));
  count_ = static_cast<std::size_t>(p.window_count);
  restore();
}

void DsnSchedule::restore() {
  const auto& p = parameters_;
  count_ = static_cast<std::size_t>(p.window_count);
  for (std::size_t k = 0; k < count_; ++k) {
    const double end = p.first_window_end_s + static_cast<double>(k) * p.period_s;
    windows_[k] = DownlinkWindow{end - p.window_duration_s, end, p.stations};
  }
  drop_invisible_stations();
}

void DsnSchedule::set_passes(const StationPasses& passes) {
  passes_ = passes;
  drop_invisible_stations();
}

void DsnSchedule::drop_invisible_stations() {
  if (!passes_.modelled()) return;
  for (std::size_t k = 0; k < count_; ++k) {
    DownlinkWindow& w = windows_[k];
    for (int i = 0; i < dsn_station_count; ++i) {
      const StationMask bit = station_bit(static_cast<DsnStationId>(i));
      if ((w.stations & bit) != 0 && !(passes_.visible_time_s(bit, w.start_s, w.end_s) > 0.0))
        w.stations = static_cast<StationMask>(w.stations & ~bit);
    }
  }
}

void DsnSchedule::set_windows(std::span<const DownlinkWindow> windows) {
  if (windows.size() > static_cast<std::size_t>(max_downlink_windows))
    throw std::invalid_argument("dsn schedule: more than " + std::to_string(max_downlink_windows) +
                                " windows");
  for (std::size_t k = 0; k < windows.size(); ++k) {
    if (!(windows[k].start_s < windows[k].end_s))
      throw std::invalid_argument("dsn schedule: window " + std::to_string(k) +
                                  " needs start_s < end_s");
    if (k > 0 && windows[k].start_s < windows[k - 1].end_s)
      throw std::invalid_argument("dsn schedule: window " + std::to_string(k) +
                                  " starts before the previous one ends");
  }
  std::copy(windows.begin(), windows.end(), windows_.begin());
  count_ = windows.size();
  drop_invisible_stations();
}

std::optional<int> DsnSchedule::window_index_at(double t_s) const {
  for (std::size_t k = 0; k < count_; ++k)
    if (windows_[k].contains(t_s)) return static_cast<int>(k);
  return std::nullopt;
}

StationMask DsnSchedule::stations_at(double t_s) const {
  const std::optional<int> k = window_index_at(t_s);
  if (!k || !windows_[*k].available()) return 0;
  return static_cast<StationMask>(windows_[*k].stations & passes_.visible(t_s));
}

std::optional<double> DsnSchedule::next_link_s(double t_s) const {
  for (std::size_t k = 0; k < count_; ++k) {  // windows are in time order
    const DownlinkWindow& w = windows_[k];
    if (!w.available() || w.end_s <= t_s) continue;
    if (auto t = passes_.first_visible_s(w.stations, std::max(t_s, w.start_s), w.end_s)) return t;
  }
  return std::nullopt;
}

double DsnSchedule::ground_station_indicator(double t_s) const {
  const std::optional<int> k = window_index_at(t_s);
  if (k && !windows_[*k].available()) return 0.0;  // 0 in a removed window (Sec. IV.D)
  const std::optional<double> next = next_link_s(t_s);
  if (!next) return 0.0;
  return std::clamp(1.0 - (*next - t_s) / ground_station_indicator_horizon_s, 0.0, 1.0);
}

double DsnSchedule::link_time_s(double t0_s, double t1_s) const {
  double total = 0.0;
  for (std::size_t k = 0; k < count_; ++k) {
    const DownlinkWindow& w = windows_[k];
    if (!w.available()) continue;
    total += passes_.visible_time_s(w.stations, std::max(t0_s, w.start_s), std::min(t1_s, w.end_s));
  }
  return total;
}

int DsnSchedule::apply_outage(StationMask stations, double t0_s, double t1_s) {
  if (!(t0_s < t1_s)) throw std::invalid_argument("dsn schedule: an outage needs t0 < t1");
  int dropped = 0;
  for (std::size_t k = 0; k < count_; ++k) {
    DownlinkWindow& w = windows_[k];
    if (!(w.start_s < t1_s && w.end_s > t0_s)) continue;  // no overlap
    const bool was_available = w.available();
    w.stations = static_cast<StationMask>(w.stations & ~stations);
    if (was_available && !w.available()) ++dropped;
  }
  return dropped;
}

}  // namespace corvus::sim::small_body
