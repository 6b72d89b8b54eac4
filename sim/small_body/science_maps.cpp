// Spectroscopy maps and imaging targets (paper Sec. II.B, II.G, II.H, II.L, Table 3); see the
// header for the model and the choices where the paper is silent.
#include "sim/small_body/science_maps.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/attitude/mrp.hpp"

namespace corvus::sim::small_body {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kAzimuthPerHour = kTwoPi / 24.0;  // 15°/h

double wrap_two_pi(double angle_rad) {
  double a = std::fmod(angle_rad, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a;
}

// Smallest signed difference a − b, in (−π, π].
double angle_difference_rad(double a, double b) {
  double d = std::remainder(a - b, kTwoPi);
  if (d <= -std::numbers::pi) d += kTwoPi;
  return d;
}

void check_map(int map) {
  if (map < 0 || map >= map_count)
    throw std::out_of_range("science maps: map index " + std::to_string(map) + " not in 0.." +
                            std::to_string(map_count - 1));
}

void check_point(int point) {
  if (point < 0 || point >= map_point_count)
    throw std::out_of_range("science maps: point index " + std::to_string(point) + " not in 0.." +
                            std::to_string(map_point_count - 1));
}

void check_target(int target) {
  if (target < 0 || target >= imaging_target_count)
    throw std::out_of_range("imaging targets: target index " + std::to_string(target) +
                            " not in 0.." + std::to_string(imaging_target_count - 1));
}

}  // namespace

double local_solar_time_azimuth_rad(double local_solar_time_h) {
  return wrap_two_pi(local_solar_time_h * kAzimuthPerHour);
}

double hill_azimuth_rad(const Eigen::Vector3d& hill_vector) {
  return wrap_two_pi(std::atan2(hill_vector.y(), hill_vector.x()));
}

double local_solar_time_h(const Eigen::Vector3d& hill_position) {
  return hill_azimuth_rad(hill_position) / kAzimuthPerHour;
}

void fibonacci_sphere(std::span<Eigen::Vector3d> points, double radius_m) {
  // González (2010): offset lattice z_i = 1 − (2i + 1)/N, longitude i × golden angle.
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double n = static_cast<double>(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double longitude = golden_angle * static_cast<double>(i);
    points[i] = radius_m * Eigen::Vector3d(rho * std::cos(longitude), rho * std::sin(longitude), z);
  }
}

double elevation_above_point_rad(const Eigen::Vector3d& point, const Eigen::Vector3d& observer) {
  const Eigen::Vector3d line_of_sight = observer - point;
  const double range = line_of_sight.norm();
  if (range <= 0.0) return std::numbers::pi / 2.0;
  return std::asin(std::clamp(point.normalized().dot(line_of_sight) / range, -1.0, 1.0));
}

Eigen::Vector3d boresight_in_hill(const Eigen::Vector3d& sigma_bn, const Eigen::Vector3d& axis_b,
                                  const Eigen::Matrix3d& hill_to_inertial) {
  // b_N = [B N]ᵀ b_B, b_O = [N O]ᵀ b_N.
  return hill_to_inertial.transpose() * (mrp_to_dcm(sigma_bn).transpose() * axis_b);
}

// ------------------------------------------------------------------------------- ScienceMaps

ScienceMaps::ScienceMaps(const MappingRequirements& requirements, double radius_m)
    : requirements_(requirements),
      sin_min_elevation_(std::sin(requirements.min_elevation_rad)),
      cos_half_fov_(std::cos(requirements.half_field_of_view_rad)) {
  if (!(radius_m > 0.0)) throw std::invalid_argument("science maps: radius must be > 0");
  if (!(requirements.azimuth_tolerance_rad >= 0.0 &&
        requirements.azimuth_tolerance_rad < 30.0 * kDegToRad))
    throw std::invalid_argument(
        "science maps: azimuth tolerance must be in [0°, 30°) so the bands 60° apart stay apart");
  fibonacci_sphere(points_, radius_m);
  for (int k = 0; k < map_point_count; ++k) unit_points_[k] = points_[k].normalized();
  for (int j = 0; j < map_count; ++j)
    map_azimuth_rad_[j] = local_solar_time_azimuth_rad(map_local_solar_time_h[j]);

  // Fig. 4: regions of equal size by the rank of body-fixed z (lowest first). Ties by index.
  std::array<int, map_point_count> order{};
  for (int k = 0; k < map_point_count; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [this](int a, int b) {
    return points_[a].z() < points_[b].z() || (points_[a].z() == points_[b].z() && a < b);
  });
  for (int rank = 0; rank < map_point_count; ++rank) {
    // Sizes ⌈N/3⌉, ⌈(N−1)/3⌉, ⌊N/3⌋: 167, 167, 166.
    const int region = rank * map_region_count / map_point_count;
    region_[order[rank]] = region;
    ++region_size_[region];
  }
}

double ScienceMaps::map_azimuth_rad(int map) const {
  check_map(map);
  return map_azimuth_rad_[map];
}

std::optional<int> ScienceMaps::map_in_band(const Eigen::Vector3d& sc_position_hill_m) const {
  const double azimuth = hill_azimuth_rad(sc_position_hill_m);
  for (int j = 0; j < map_count; ++j)
    if (std::abs(angle_difference_rad(azimuth, map_azimuth_rad_[j])) <=
        requirements_.azimuth_tolerance_rad)
      return j;
  return std::nullopt;
}

bool ScienceMaps::point_in_view(int point, const Eigen::Vector3d& sc_position_body_m,
                                const Eigen::Vector3d& boresight_body) const {
  check_point(point);
  const Eigen::Vector3d line_of_sight = sc_position_body_m - points_[point];  // point → s/c
  const double range = line_of_sight.norm();
  if (!(range > 0.0)) return false;
  // a) elevation: sin el = p̂ · (s − p) / |s − p| ≥ sin 45°.
  if (unit_points_[point].dot(line_of_sight) < sin_min_elevation_ * range) return false;
  // b) FOV (Basilisk groundMapping: the point ahead of the boresight and within the cone):
  // angle between the boresight and the s/c → point line ≤ half-FOV.
  return -boresight_body.dot(line_of_sight) >= cos_half_fov_ * range;
}

ScienceMaps::Collection ScienceMaps::collect(const Eigen::Vector3d& sc_position_hill_m,
                                             const Eigen::Vector3d& boresight_hill,
                                             const Eigen::Matrix3d& body_to_hill,
                                             std::int64_t data_tag_bits) {
  Collection result;
  const std::optional<int> map = map_in_band(sc_position_hill_m);  // c) azimuth band
  if (!map) return result;
  result.map = *map;
  const double boresight_norm = boresight_hill.norm();
  if (!(boresight_norm > 0.0)) return result;
  // [E O] = [O E]ᵀ: compare in body-fixed components with the stored points.
  const Eigen::Vector3d sc_body = body_to_hill.transpose() * sc_position_hill_m;
  const Eigen::Vector3d boresight_body = body_to_hill.transpose() * boresight_hill / boresight_norm;
  auto& collected = collected_[*map];
  for (int k = 0; k < map_point_count; ++k) {
    if (collected.test(k) || !point_in_view(k, sc_body, boresight_body)) continue;
    collected.set(k);
    tag_bits_[*map][k] = data_tag_bits;
    ++region_collected_[*map][region_[k]];
    ++result.new_points;
  }
  return result;
}

int ScienceMaps::update_downlinked(int map, std::int64_t downlinked_bits) {
  check_map(map);
  int newly = 0;
  for (int k = 0; k < map_point_count; ++k) {
    if (!collected_[map].test(k) || downlinked_[map].test(k)) continue;
    if (tag_bits_[map][k] <= downlinked_bits) {
      downlinked_[map].set(k);
      ++newly;
    }
  }
  return newly;
}

bool ScienceMaps::collected(int map, int point) const {
  check_map(map);
  check_point(point);
  return collected_[map].test(point);
}

bool ScienceMaps::downlinked(int map, int point) const {
  check_map(map);
  check_point(point);
  return downlinked_[map].test(point);
}

int ScienceMaps::collected_count(int map) const {
  check_map(map);
  return static_cast<int>(collected_[map].count());
}

int ScienceMaps::downlinked_count(int map) const {
  check_map(map);
  return static_cast<int>(downlinked_[map].count());
}

int ScienceMaps::region_of(int point) const {
  check_point(point);
  return region_[point];
}

int ScienceMaps::region_size(int region) const {
  if (region < 0 || region >= map_region_count)
    throw std::out_of_range("science maps: region index " + std::to_string(region));
  return region_size_[region];
}

double ScienceMaps::region_fraction(int map, int region) const {
  check_map(map);
  return static_cast<double>(region_collected_[map][region]) / region_size(region);
}

void ScienceMaps::reset() {
  for (int j = 0; j < map_count; ++j) {
    collected_[j].reset();
    downlinked_[j].reset();
    tag_bits_[j].fill(0);
    region_collected_[j].fill(0);
  }
}

// ---------------------------------------------------------------------------- ImagingTargets

ImagingTargets::ImagingTargets(const Positions& positions_body_m,
                               const ImagingRequirements& requirements)
    : positions_(positions_body_m),
      requirements_(requirements),
      sin_min_elevation_(std::sin(requirements.min_elevation_rad)) {
  for (const auto& p : positions_)
    if (!p.allFinite() || !(p.norm() > 0.0))
      throw std::invalid_argument("imaging targets: positions must be finite and non-zero");
}

ImagingTargets::Positions ImagingTargets::random_layout(Random& rng, double radius_m) {
  Positions positions;
  for (auto& p : positions) p = radius_m * rng.unit_vector();
  return positions;
}

ImagingTargets::Positions ImagingTargets::lattice_layout(double radius_m) {
  Positions positions;
  fibonacci_sphere(positions, radius_m);
  return positions;
}

std::optional<int> ImagingTargets::nearest_unimaged(
    const Eigen::Vector3d& sc_position_body_m) const {
  std::optional<int> nearest;
  double best = 0.0;
  for (int i = 0; i < imaging_target_count; ++i) {
    if (imaged_.test(i)) continue;
    const double d2 = (sc_position_body_m - positions_[i]).squaredNorm();
    if (!nearest || d2 < best) {
      nearest = i;
      best = d2;
    }
  }
  return nearest;
}

double ImagingTargets::elevation_rad(int target, const Eigen::Vector3d& sc_position_body_m) const {
  check_target(target);
  return elevation_above_point_rad(positions_[target], sc_position_body_m);
}

bool ImagingTargets::requirements_met(int target, const Eigen::Vector3d& sc_position_body_m,
                                      const Eigen::Vector3d& sigma_br) const {
  check_target(target);
  const Eigen::Vector3d line_of_sight = sc_position_body_m - positions_[target];
  const double range = line_of_sight.norm();
  if (!(range > 0.0)) return false;
  if (positions_[target].normalized().dot(line_of_sight) < sin_min_elevation_ * range) return false;
  // |σ| = tan(Φ/4) for the short rotation; the principal angle Φ = 4 atan |σ|.
  const double sigma_norm = sigma_br.norm();
  const double error =
      requirements_.attitude_error_is_principal_angle ? 4.0 * std::atan(sigma_norm) : sigma_norm;
  return error <= requirements_.max_attitude_error;
}

bool ImagingTargets::record_image(int target, std::int64_t data_tag_bits) {
  check_target(target);
  if (imaged_.test(target)) return false;
  imaged_.set(target);
  tag_bits_[target] = data_tag_bits;
  return true;
}

bool ImagingTargets::update_downlinked(int target, std::int64_t downlinked_bits) {
  check_target(target);
  if (!imaged_.test(target) || downlinked_.test(target)) return false;
  if (tag_bits_[target] > downlinked_bits) return false;
  downlinked_.set(target);
  return true;
}

bool ImagingTargets::imaged(int target) const {
  check_target(target);
  return imaged_.test(target);
}

bool ImagingTargets::downlinked(int target) const {
  check_target(target);
  return downlinked_.test(target);
}

void ImagingTargets::reset() {
  imaged_.reset();
  downlinked_.reset();
  tag_bits_.fill(0);
}

}  // namespace corvus::sim::small_body
