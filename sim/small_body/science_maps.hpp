// The two science objectives of the small_body scenario (Herrmann & Schaub 2024, "the paper"):
// spectroscopy maps (Sec. II.B, Figs. 3–4, Table 3, Sec. II.G map regions, Sec. II.L groundMap)
// and surface imaging targets (Sec. II.B, II.H, Table 3).
//
// Frames: body-fixed E of the spherical asteroid (ê3 = rotation pole = orbit normal ô3, Table 6)
// and the sun–asteroid Hill frame O (asteroid_orbit.hpp). AsteroidRotation::body_to_hill(t) gives
// [O E]; every function here takes that DCM (or body-fixed vectors) so one step computes it once.
//
// Spectroscopy maps. j = 3 maps, one per local solar time λ = {6 PM, 2 PM, 10 AM}, each of
// k = 500 points on a Fibonacci lattice on the 250-m sphere (Sec. II.B; all three maps use the
// same points, as the authors' environment does). A point k of map j is collected (Table 3 and the
// three checks of Sec. II.L's groundMap) when, at one instant,
//  a) the spacecraft is at least 45° above the point's horizon (elevation ≥ 45°),
//  b) the point lies within the instrument's 22.5° half field of view about its boresight, and
//  c) the SPACECRAFT's Hill-frame azimuth is within 1° of the azimuth of map j's local solar time.
// The 1° of Table 3 is a tolerance on the spacecraft's azimuth θ in O, not on each point's own
// local solar time (Sec. II.B: "Mapping may occur at any of these polar angles if the spacecraft is
// at an azimuth within one degree of the azimuth associated with the local solar time for a
// particular map"; Sec. II.L c: "the spacecraft is within the required azimuth angle band"), so
// the points collected are those under a spacecraft that sees the surface at that local solar time.
// It is applied as |θ − θ_j| ≤ 1°, as the text says. (The paper's remark that this is "roughly
// 6.5 m ... on either side" at 750 m is half of 750 m × 1° = 13.1 m; the authors' environment
// uses a ±1° tolerance, so ±1° is kept; the tolerance is a parameter.)
// θ is measured from ô1 (the anti-sun direction, local midnight) toward ô2, so θ = 15°/h × LST
// (waypoints.hpp): 6 PM → 270°, 2 PM → 210°, 10 AM → 150°, each on the waypoint grid.
//
// Map regions (Sec. II.G, Fig. 4): each map's points are split into three groups of (nearly) equal
// size by the body-fixed z of the points (500 = 167 + 167 + 166, lowest z first: region 0 is the
// southern third). The region state is the fraction of the region's points collected.
//
// Imaging targets (Sec. II.B: |T| = 10; Table 3: elevation ≥ 60°, attitude error norm ≤ 0.1).
// The paper gives no coordinates. They are placed uniformly at random on the sphere from the
// episode's seed (its own random stream), because the authors' environment draws new targets
// every episode (a policy must generalise over target layouts; the observation carries the nearest
// target's position) — with a uniform draw on the sphere here (the authors normalise points of a
// cube, which crowds the cube's corner directions). A fixed 10-point Fibonacci lattice is offered
// for deterministic evaluations. Every latitude is imageable: the body spins under the spacecraft,
// and the waypoint polar angles (15°, 45°, ..., 165°) are within 15° of any target's.
// The attitude error norm is |σ_B/R|, the norm of the MRP attitude error of the guidance message
// (Sec. II.L), as Basilisk's simpleInstrumentController compares it (attErrTolerance is an MRP
// norm); the paper's "0.1 rad" is that norm. |σ| ≤ 0.1 is a principal rotation angle
// ≤ 4 atan(0.1) = 0.399 rad. `attitude_error_is_principal_angle` switches to the angle ≤ 0.1 rad.
// The target to image is the nearest one not imaged yet (Sec. II.H item 4; the authors'
// environment skips imaged targets).
//
// Collected and downlinked products: each collected point or image carries a data tag, the
// cumulative number of bits its data partition had received when it was collected
// (data_storage.hpp); it counts as downlinked once that partition's cumulative downlink reaches
// the tag. No allocation after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <bitset>
#include <cstdint>
#include <optional>
#include <span>

#include "sim/random.hpp"
#include "sim/small_body/hill_dynamics.hpp"

namespace corvus::sim::small_body {

inline constexpr int map_count = 3;          // Sec. II.B: j = 3 maps
inline constexpr int map_point_count = 500;  // Sec. II.B: k = 500 points per map
inline constexpr int map_region_count = 3;   // Sec. II.G, Fig. 4: three regions by body-fixed z
/// Sec. II.B: λ = {6:00 PM, 2:00 PM, 10:00 AM}, in this order (map 0, 1, 2), hours.
inline constexpr std::array<double, map_count> map_local_solar_time_h = {18.0, 14.0, 10.0};
inline constexpr int imaging_target_count = 10;  // Sec. II.B: |T| = 10
/// Stream number of the imaging-target layout for derive_stream_seed (sim/random.hpp).
inline constexpr std::uint64_t imaging_target_stream = 0x102;

/// Table 3, mapping.
struct MappingRequirements {
  double min_elevation_rad = 45.0 * kDegToRad;       // Table 3: minimum elevation 45°
  double half_field_of_view_rad = 22.5 * kDegToRad;  // Table 3: instrument half-FOV 22.5°
  double azimuth_tolerance_rad = 1.0 * kDegToRad;    // Table 3: azimuth tolerance 1°
};

/// Table 3, imaging.
struct ImagingRequirements {
  double min_elevation_rad = 60.0 * kDegToRad;  // Table 3: minimum elevation 60°
  double max_attitude_error = 0.1;              // Table 3: attitude error norm 0.1 (|σ_B/R|)
  bool attitude_error_is_principal_angle = false;
};

/// Azimuth θ in O of a local solar time: θ = 15°/h × LST, in [0, 2π) (θ = 0 local midnight).
double local_solar_time_azimuth_rad(double local_solar_time_h);
/// θ = atan2(y, x) of a Hill-frame vector, in [0, 2π).
double hill_azimuth_rad(const Eigen::Vector3d& hill_vector);
/// Local solar time (h, [0, 24)) of the surface below a Hill-frame position: θ / 15°.
double local_solar_time_h(const Eigen::Vector3d& hill_position);

/// N points of the (offset) Fibonacci lattice on the sphere of the given radius (González 2010,
/// "Measurement of areas on a sphere using Fibonacci and latitude–longitude lattices", Math.
/// Geosci. 42): z_i = 1 − (2i + 1)/N, φ_i = i · π(3 − √5) (the golden angle), i = 0..N−1, so
/// every point stands for an equal area 4πR²/N and no point sits on a pole. z is the body pole ê3.
void fibonacci_sphere(std::span<Eigen::Vector3d> points, double radius_m);

/// Elevation of `observer` above the horizon of a surface point of a sphere centred at the origin
/// (the local vertical is the point's radius): asin(p̂ · (s − p) / |s − p|).
double elevation_above_point_rad(const Eigen::Vector3d& point, const Eigen::Vector3d& observer);

/// Boresight in O of a body axis: b_O = [O N][B N]ᵀ b_B, with [B N] = mrp_to_dcm(σ_BN) and
/// [N O] = AsteroidOrbit::hill_to_inertial(t).
Eigen::Vector3d boresight_in_hill(const Eigen::Vector3d& sigma_bn, const Eigen::Vector3d& axis_b,
                                  const Eigen::Matrix3d& hill_to_inertial);

/// The three spectroscopy maps and what has been collected and downlinked of them.
class ScienceMaps {
 public:
  struct Collection {
    int map = -1;        ///< the map whose azimuth band held the spacecraft, −1 for none
    int new_points = 0;  ///< points of that map collected for the first time (H(m_jk), eq. 20)
  };

  explicit ScienceMaps(const MappingRequirements& requirements = {},
                       double radius_m = asteroid_radius_m);

  const MappingRequirements& requirements() const { return requirements_; }
  const std::array<Eigen::Vector3d, map_point_count>& points_body_m() const { return points_; }
  /// θ_j of map j's local solar time.
  double map_azimuth_rad(int map) const;

  /// The map whose band |θ − θ_j| ≤ tolerance holds the spacecraft (at most one: the bands are
  /// 60° apart), or nullopt.
  std::optional<int> map_in_band(const Eigen::Vector3d& sc_position_hill_m) const;

  /// Checks a) and b): the spacecraft (body-fixed position) sees point k at ≥ 45° elevation and
  /// the point is within the half-FOV of the (unit) boresight, body-fixed components.
  bool point_in_view(int point, const Eigen::Vector3d& sc_position_body_m,
                     const Eigen::Vector3d& boresight_body) const;

  /// One mapping instant: checks a)–c) for every point and marks the new ones collected with
  /// `data_tag_bits` (the cumulative bits written to the map's data partition, this instant's data
  /// included). `boresight_hill` need not be unit. `body_to_hill` is [O E] at the instant.
  Collection collect(const Eigen::Vector3d& sc_position_hill_m,
                     const Eigen::Vector3d& boresight_hill, const Eigen::Matrix3d& body_to_hill,
                     std::int64_t data_tag_bits);

  /// Marks downlinked every collected point of the map whose tag ≤ the partition's cumulative
  /// downlinked bits; returns how many were downlinked for the first time (H(f_jk), eq. 20).
  int update_downlinked(int map, std::int64_t downlinked_bits);

  bool collected(int map, int point) const;
  bool downlinked(int map, int point) const;
  int collected_count(int map) const;
  int downlinked_count(int map) const;

  /// Region 0..2 of a point (by rank of body-fixed z, lowest first) and the region's size.
  int region_of(int point) const;
  int region_size(int region) const;
  /// Map state of Sec. II.G: collected points of the region / points in the region.
  double region_fraction(int map, int region) const;

  /// Forgets everything collected and downlinked (a new episode).
  void reset();

 private:
  MappingRequirements requirements_;
  std::array<Eigen::Vector3d, map_point_count> points_;
  std::array<Eigen::Vector3d, map_point_count> unit_points_;
  std::array<double, map_count> map_azimuth_rad_{};
  std::array<int, map_point_count> region_{};
  std::array<int, map_region_count> region_size_{};
  double sin_min_elevation_;
  double cos_half_fov_;
  std::array<std::bitset<map_point_count>, map_count> collected_{};
  std::array<std::bitset<map_point_count>, map_count> downlinked_{};
  std::array<std::array<std::int64_t, map_point_count>, map_count> tag_bits_{};
  std::array<std::array<int, map_region_count>, map_count> region_collected_{};
};

/// The surface imaging targets and their imaged / downlinked status.
class ImagingTargets {
 public:
  using Positions = std::array<Eigen::Vector3d, imaging_target_count>;

  /// Body-fixed positions, m. Throws std::invalid_argument for a non-finite position.
  explicit ImagingTargets(const Positions& positions_body_m,
                          const ImagingRequirements& requirements = {});

  /// Uniform on the sphere (Marsaglia), drawn from `rng` (seed it from imaging_target_stream).
  static Positions random_layout(Random& rng, double radius_m = asteroid_radius_m);
  /// The 10-point Fibonacci lattice (fixed layout).
  static Positions lattice_layout(double radius_m = asteroid_radius_m);

  const Positions& positions_body_m() const { return positions_; }
  const ImagingRequirements& requirements() const { return requirements_; }

  /// The nearest target not yet imaged (distance from the spacecraft, body-fixed), or nullopt
  /// once all are imaged.
  std::optional<int> nearest_unimaged(const Eigen::Vector3d& sc_position_body_m) const;

  /// Elevation of the spacecraft above target i's horizon.
  double elevation_rad(int target, const Eigen::Vector3d& sc_position_body_m) const;
  /// Table 3: elevation ≥ 60° and attitude error within the tolerance (σ_B/R of the pointing).
  bool requirements_met(int target, const Eigen::Vector3d& sc_position_body_m,
                        const Eigen::Vector3d& sigma_br) const;

  /// Marks target i imaged with its data tag; true the first time (H(c_j), eq. 20).
  bool record_image(int target, std::int64_t data_tag_bits);
  /// Marks the target downlinked once its partition's cumulative downlink reaches its tag; true
  /// the first time (H(d_j), eq. 20).
  bool update_downlinked(int target, std::int64_t downlinked_bits);

  bool imaged(int target) const;
  bool downlinked(int target) const;
  int imaged_count() const { return static_cast<int>(imaged_.count()); }
  int downlinked_count() const { return static_cast<int>(downlinked_.count()); }

  void reset();

 private:
  Positions positions_;
  ImagingRequirements requirements_;
  double sin_min_elevation_;
  std::bitset<imaging_target_count> imaged_{};
  std::bitset<imaging_target_count> downlinked_{};
  std::array<std::int64_t, imaging_target_count> tag_bits_{};
};

}  // namespace corvus::sim::small_body
