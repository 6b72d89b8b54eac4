// Tests for the small_body science, resource and ground-contact logic: the spectroscopy maps on a
// Fibonacci lattice and the imaging targets (science_maps), the data buffer (data_storage), the
// power system (small_body_power), the Earth, DSN stations and downlink windows (dsn), and the
// modes of Sec. II.H / Table 4 (mode_table). Every expectation is checked against an independent
// reference — a geometric construction done here by hand, an analytic integral, a statistic of the
// uniform sphere, or the paper's numbers restated — never against a stored output of the code.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"
#include "sim/random.hpp"
#include "sim/small_body/data_storage.hpp"
#include "sim/small_body/dsn.hpp"
#include "sim/small_body/hill_dynamics.hpp"
#include "sim/small_body/mode_table.hpp"
#include "sim/small_body/science_maps.hpp"
#include "sim/small_body/small_body_power.hpp"
#include "sim/small_body/waypoints.hpp"

namespace corvus::sim::small_body {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// Reference values restated from the paper, not read from the code.
constexpr double kRadius = 250.0;                // Table 6: mean radius 250 m
constexpr int kPoints = 500;                     // Sec. II.B: k = 500
constexpr double kWaypointRadius = 750.0;        // Sec. II.B: r_w = 3 R_ast
constexpr double kAu = 149597870700.0;           // IAU 2012
constexpr double kSemiMajorAxisAu = 1.1259;      // Table 6
constexpr double kEccentricity = 0.016975;       // Table 6
constexpr double kTrueAnomaly0 = 357.30 * kDeg;  // Table 6
constexpr double kSolarConstant = 1361.0;        // W/m² at 1 AU (IAU 2015 B3)
constexpr double kDay = 86400.0;
constexpr double kWindow = 10000.0;  // the prescribed window (DESIGN.md)

// Active rotation by `angle` about ẑ.
Eigen::Matrix3d rot_z(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

double azimuth_of(const Eigen::Vector3d& v) {
  return std::atan2(v.y(), v.x());
}

// [O E] that turns the body-fixed direction of `p` to Hill azimuth `azimuth` (a spin about ê3).
Eigen::Matrix3d body_to_hill_placing(const Eigen::Vector3d& p, double azimuth) {
  return rot_z(azimuth - azimuth_of(p));
}

// ======================================================================== Fibonacci lattice

TEST(FibonacciLattice, FiveHundredDistinctPointsOnTheAsteroidSurface) {
  const ScienceMaps maps;
  const auto& points = maps.points_body_m();
  ASSERT_EQ(static_cast<int>(points.size()), kPoints);
  for (const auto& p : points) EXPECT_NEAR(p.norm(), kRadius, 1e-9);
  for (int i = 0; i < kPoints; ++i)
    for (int j = i + 1; j < kPoints; ++j) ASSERT_GT((points[i] - points[j]).norm(), 1.0);
}

TEST(FibonacciLattice, NearestNeighbourDistanceIsTheAnalyticSpacing) {
  // Equal-area points: each stands for 4πR²/N, so neighbours are about √(4π/N) R apart
  // (≈ 39.6 m for N = 500 on the 250-m sphere).
  const ScienceMaps maps;
  const auto& points = maps.points_body_m();
  const double spacing = std::sqrt(4.0 * kPi / kPoints) * kRadius;
  double sum = 0.0;
  for (int i = 0; i < kPoints; ++i) {
    double nearest = 1e300;
    for (int j = 0; j < kPoints; ++j)
      if (j != i) nearest = std::min(nearest, (points[i] - points[j]).norm());
    EXPECT_GT(nearest, 0.8 * spacing) << "point " << i;
    EXPECT_LT(nearest, 1.1 * spacing) << "point " << i;
    sum += nearest;
  }
  EXPECT_NEAR(sum / kPoints / spacing, 0.95, 0.05);
}

TEST(FibonacciLattice, HemispheresHoldHalfThePointsAndTheCentroidIsTheCentre) {
  const ScienceMaps maps;
  const auto& points = maps.points_body_m();
  // A uniform set puts N/2 = 250 in every hemisphere; the lattice is exact in z by construction
  // and close in x and y.
  for (int axis = 0; axis < 3; ++axis) {
    int positive = 0;
    for (const auto& p : points) positive += p[axis] > 0.0 ? 1 : 0;
    EXPECT_NEAR(positive, 250, axis == 2 ? 0 : 10) << "axis " << axis;
  }
  // Tilted hemispheres too (normal (1, 1, 1)/√3).
  int tilted = 0;
  for (const auto& p : points) tilted += p.sum() > 0.0 ? 1 : 0;
  EXPECT_NEAR(tilted, 250, 10);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= kPoints;
  EXPECT_LT(mean.norm(), 0.01 * kRadius);
}

TEST(FibonacciLattice, RegionsAreEqualThirdsByBodyFixedZ) {
  // Sec. II.G: "three equally sized groups based on the value of the z-component". For points
  // uniform on a sphere z is uniform on [−R, R] (Archimedes' hat-box theorem), so the thirds meet
  // at z = ±R/3.
  const ScienceMaps maps;
  const auto& points = maps.points_body_m();
  EXPECT_EQ(maps.region_size(0) + maps.region_size(1) + maps.region_size(2), kPoints);
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(maps.region_size(r), kPoints / 3.0, 1.0);
  std::array<double, 3> z_min{1e300, 1e300, 1e300}, z_max{-1e300, -1e300, -1e300};
  for (int k = 0; k < kPoints; ++k) {
    const int r = maps.region_of(k);
    z_min[r] = std::min(z_min[r], points[k].z());
    z_max[r] = std::max(z_max[r], points[k].z());
  }
  EXPECT_LT(z_max[0], z_min[1]);
  EXPECT_LT(z_max[1], z_min[2]);
  const double z_step = 2.0 * kRadius / kPoints;  // the lattice's z spacing
  EXPECT_NEAR(0.5 * (z_max[0] + z_min[1]), -kRadius / 3.0, 2.0 * z_step);
  EXPECT_NEAR(0.5 * (z_max[1] + z_min[2]), kRadius / 3.0, 2.0 * z_step);
}

// ======================================================================== mapping geometry

TEST(MapGeometry, LocalSolarTimesAreTheWaypointAzimuthsOfFig3) {
  // θ = 0 is local midnight (ô1 points away from the sun), 15° per hour: 6 PM → 270°,
  // 2 PM → 210°, 10 AM → 150°, each a column of the waypoint grid (30° + 60° i).
  const ScienceMaps maps;
  EXPECT_NEAR(maps.map_azimuth_rad(0), 270.0 * kDeg, 1e-12);
  EXPECT_NEAR(maps.map_azimuth_rad(1), 210.0 * kDeg, 1e-12);
  EXPECT_NEAR(maps.map_azimuth_rad(2), 150.0 * kDeg, 1e-12);
  EXPECT_NEAR(waypoint_azimuth_rad({0, 4}), 270.0 * kDeg, 1e-12);
  EXPECT_NEAR(waypoint_azimuth_rad({0, 3}), 210.0 * kDeg, 1e-12);
  EXPECT_NEAR(waypoint_azimuth_rad({0, 2}), 150.0 * kDeg, 1e-12);
  // The sub-solar point (toward the sun, −ô1) is at noon.
  EXPECT_NEAR(local_solar_time_h(-Eigen::Vector3d::UnitX()), 12.0, 1e-12);
  EXPECT_NEAR(local_solar_time_h(Eigen::Vector3d(0.0, -1.0, 0.3)), 18.0, 1e-12);
}

TEST(MapCollection, ThePointBelowTheSpacecraftAtTheMapsLocalSolarTimeIsCollected) {
  constexpr int k = 250;  // a point near the equator
  for (int j = 0; j < map_count; ++j) {
    ScienceMaps maps;
    const Eigen::Vector3d p = maps.points_body_m()[k];
    const double map_azimuth = map_local_solar_time_h[j] * 15.0 * kDeg;
    const Eigen::Matrix3d c_oe = body_to_hill_placing(p, map_azimuth);
    const Eigen::Vector3d sc_hill = (kWaypointRadius / kRadius) * (c_oe * p);
    const ScienceMaps::Collection got = maps.collect(sc_hill, -sc_hill, c_oe, 1000);
    EXPECT_EQ(got.map, j);
    EXPECT_TRUE(maps.collected(j, k));
    for (int other = 0; other < map_count; ++other) {
      if (other != j) {
        EXPECT_EQ(maps.collected_count(other), 0);
      }
    }
    // Seen from 750 m the whole visible disk (19.5° half-angle) is inside the 22.5° half-FOV, so
    // the 45° elevation bounds the footprint: the central angle γ with cos(γ + 45°) = cos 45° / 3.
    const double gamma_max = std::acos(std::cos(45.0 * kDeg) / 3.0) - 45.0 * kDeg;
    int expected = 0;
    for (int q = 0; q < kPoints; ++q) {
      const double gamma = std::acos(
          std::clamp(maps.points_body_m()[q].normalized().dot(p.normalized()), -1.0, 1.0));
      if (std::abs(gamma - gamma_max) < 1e-6) continue;  // no point sits on the boundary
      const bool inside = gamma < gamma_max;
      expected += inside ? 1 : 0;
      EXPECT_EQ(maps.collected(j, q), inside) << "point " << q;
    }
    EXPECT_EQ(got.new_points, expected);
    EXPECT_EQ(maps.collected_count(j), expected);
    EXPECT_NEAR(expected, kPoints * (1.0 - std::cos(gamma_max)) / 2.0, 6.0);  // cap area share
    // A second pass over the same footprint adds nothing (H(m) counts first collections only).
    EXPECT_EQ(maps.collect(sc_hill, -sc_hill, c_oe, 2000).new_points, 0);
  }
}

TEST(MapCollection, APointJustOutsideTheFieldOfViewIsNotCollected) {
  constexpr int k = 180;
  for (const double tilt_deg : {22.4, 22.6}) {
    ScienceMaps maps;
    const Eigen::Vector3d p = maps.points_body_m()[k];
    const Eigen::Matrix3d c_oe = body_to_hill_placing(p, 270.0 * kDeg);
    const Eigen::Vector3d sc_hill = (kWaypointRadius / kRadius) * (c_oe * p);
    const Eigen::Vector3d nadir = -sc_hill.normalized();
    // Tilt the boresight away from nadir about an axis perpendicular to it.
    const Eigen::Vector3d axis = nadir.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d boresight = Eigen::AngleAxisd(tilt_deg * kDeg, axis) * nadir;
    maps.collect(sc_hill, boresight, c_oe, 1);
    EXPECT_EQ(maps.collected(0, k), tilt_deg < 22.5) << "tilt " << tilt_deg;
  }
}

TEST(MapCollection, APointJustBelowTheElevationMaskIsNotCollected) {
  constexpr int k = 300;
  for (const double elevation_deg : {44.9, 45.1}) {
    ScienceMaps maps;
    const Eigen::Vector3d p = maps.points_body_m()[k];
    const Eigen::Vector3d up = p.normalized();
    const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(up).normalized();
    // The spacecraft 400 m from the point at the given elevation, body-fixed.
    const double e = elevation_deg * kDeg;
    const Eigen::Vector3d sc_body = p + 400.0 * (std::cos(e) * east + std::sin(e) * up);
    ASSERT_GT(sc_body.norm(), kRadius);
    // Turn the body so the spacecraft is at the 6 PM azimuth, and aim the boresight at the point.
    const Eigen::Matrix3d c_oe = body_to_hill_placing(sc_body, 270.0 * kDeg);
    const Eigen::Vector3d sc_hill = c_oe * sc_body;
    const Eigen::Vector3d boresight = c_oe * (p - sc_body);
    EXPECT_NEAR(elevation_above_point_rad(p, sc_body), e, 1e-12);
    maps.collect(sc_hill, boresight, c_oe, 1);
    EXPECT_EQ(maps.collected(0, k), elevation_deg > 45.0) << "elevation " << elevation_deg;
  }
}

TEST(MapCollection, TheOneDegreeToleranceIsOnTheSpacecraftsAzimuth) {
  constexpr int k = 260;
  for (int j = 0; j < map_count; ++j) {
    for (const double offset_deg : {-1.1, -0.9, 0.9, 1.1}) {
      ScienceMaps maps;
      const Eigen::Vector3d p = maps.points_body_m()[k];
      const double azimuth = (map_local_solar_time_h[j] * 15.0 + offset_deg) * kDeg;
      const Eigen::Matrix3d c_oe = body_to_hill_placing(p, azimuth);
      const Eigen::Vector3d sc_hill = (kWaypointRadius / kRadius) * (c_oe * p);
      const bool in_band = std::abs(offset_deg) < 1.0;
      EXPECT_EQ(maps.map_in_band(sc_hill).has_value(), in_band);
      const ScienceMaps::Collection got = maps.collect(sc_hill, -sc_hill, c_oe, 1);
      EXPECT_EQ(got.map, in_band ? j : -1);
      EXPECT_EQ(maps.collected(j, k), in_band) << "map " << j << " offset " << offset_deg;
    }
  }
  // Between the bands (noon, midnight, the waypoint columns at 30°, 90°, 330°) nothing maps.
  const ScienceMaps maps;
  for (const double azimuth_deg : {0.0, 30.0, 90.0, 180.0, 330.0})
    EXPECT_FALSE(maps.map_in_band(rot_z(azimuth_deg * kDeg) * Eigen::Vector3d(750, 0, 0)));
}

TEST(MapCollection, RegionFractionsAndDownlinkTags) {
  ScienceMaps maps;
  const Eigen::Vector3d p = maps.points_body_m()[400];  // southern third... by index: z < 0
  const Eigen::Matrix3d c_oe = body_to_hill_placing(p, 150.0 * kDeg);  // 10 AM: map 2
  const Eigen::Vector3d sc_hill = 3.0 * (c_oe * p);
  const int n = maps.collect(sc_hill, -sc_hill, c_oe, 5000).new_points;
  ASSERT_GT(n, 0);
  std::array<int, 3> per_region{};
  for (int q = 0; q < kPoints; ++q)
    if (maps.collected(2, q)) ++per_region[maps.region_of(q)];
  double total = 0.0;
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(maps.region_fraction(2, r), per_region[r] / double(maps.region_size(r)), 1e-12);
    total += maps.region_fraction(2, r) * maps.region_size(r);
    EXPECT_EQ(maps.region_fraction(0, r), 0.0);
  }
  EXPECT_NEAR(total, n, 1e-9);
  // Downlinked only once the partition's cumulative downlink reaches the tag.
  EXPECT_EQ(maps.update_downlinked(2, 4999), 0);
  EXPECT_EQ(maps.downlinked_count(2), 0);
  EXPECT_EQ(maps.update_downlinked(2, 5000), n);
  EXPECT_EQ(maps.downlinked_count(2), n);
  EXPECT_EQ(maps.update_downlinked(2, 1 << 30), 0);  // never twice
  maps.reset();
  EXPECT_EQ(maps.collected_count(2), 0);
  EXPECT_EQ(maps.downlinked_count(2), 0);
}

TEST(MapCollection, BoresightFromTheAttitude) {
  // B turned +90° about n̂3 from N: the body x axis is the inertial y axis. σ = tan(Φ/4) ê.
  const Eigen::Vector3d sigma(0.0, 0.0, std::tan(kPi / 8.0));
  const Eigen::Vector3d b =
      boresight_in_hill(sigma, Eigen::Vector3d::UnitX(), Eigen::Matrix3d::Identity());
  EXPECT_NEAR((b - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  // With [N O] a −90° turn about ẑ, the inertial y axis is the Hill x axis.
  const Eigen::Vector3d b_o = boresight_in_hill(sigma, Eigen::Vector3d::UnitX(), rot_z(kPi / 2));
  EXPECT_NEAR((b_o - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
}

TEST(MapCollection, ACollectionStepDoesNotAllocate) {
  ScienceMaps maps;
  const AsteroidRotation rotation;
  const Eigen::Vector3d sc_hill = waypoint_hill_position_m({2, 4});
  maps.collect(sc_hill, -sc_hill, rotation.body_to_hill(0.0), 1);
  const std::uint64_t before = heap_allocation_count();
  for (int i = 0; i < 100; ++i) maps.collect(sc_hill, -sc_hill, rotation.body_to_hill(60.0 * i), i);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
}

// ======================================================================== imaging targets

TEST(ImagingTargets, ElevationAndAttitudeRequirementsOfTable3) {
  const ImagingTargets targets(ImagingTargets::lattice_layout());
  constexpr int i = 3;
  const Eigen::Vector3d p = targets.positions_body_m()[i];
  const Eigen::Vector3d up = p.normalized();
  const Eigen::Vector3d east = Eigen::Vector3d::UnitZ().cross(up).normalized();
  EXPECT_NEAR(targets.elevation_rad(i, 3.0 * p), kPi / 2.0, 1e-7);  // asin near 1
  for (const double elevation_deg : {59.9, 60.1}) {
    const double e = elevation_deg * kDeg;
    const Eigen::Vector3d sc = p + 500.0 * (std::cos(e) * east + std::sin(e) * up);
    EXPECT_EQ(targets.requirements_met(i, sc, Eigen::Vector3d::Zero()), elevation_deg > 60.0);
  }
  // Attitude error norm |σ_B/R| ≤ 0.1 (Table 3; Basilisk's simpleInstrumentController).
  const Eigen::Vector3d above = 3.0 * p;
  EXPECT_TRUE(targets.requirements_met(i, above, Eigen::Vector3d(0.0, 0.099, 0.0)));
  EXPECT_FALSE(targets.requirements_met(i, above, Eigen::Vector3d(0.0, 0.101, 0.0)));
  // As a principal angle Φ = 4 atan|σ| ≤ 0.1 rad instead.
  ImagingRequirements angle;
  angle.attitude_error_is_principal_angle = true;
  const ImagingTargets strict(ImagingTargets::lattice_layout(), angle);
  EXPECT_TRUE(strict.requirements_met(i, above, Eigen::Vector3d(std::tan(0.099 / 4.0), 0, 0)));
  EXPECT_FALSE(strict.requirements_met(i, above, Eigen::Vector3d(std::tan(0.101 / 4.0), 0, 0)));
}

TEST(ImagingTargets, NearestUnimagedAndFirstImages) {
  ImagingTargets targets(ImagingTargets::lattice_layout());
  const auto& positions = targets.positions_body_m();
  const Eigen::Vector3d sc = 2.9 * positions[6] + Eigen::Vector3d(10.0, -20.0, 5.0);
  // The test's own ranking of the targets by distance.
  std::array<int, imaging_target_count> order{};
  for (int i = 0; i < imaging_target_count; ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return (sc - positions[a]).norm() < (sc - positions[b]).norm(); });
  ASSERT_EQ(order[0], 6);
  EXPECT_EQ(targets.nearest_unimaged(sc), 6);
  EXPECT_TRUE(targets.record_image(6, 100));
  EXPECT_FALSE(targets.record_image(6, 200));  // H(c_j): the first image only
  EXPECT_EQ(targets.nearest_unimaged(sc), order[1]);
  for (int i = 0; i < imaging_target_count; ++i) targets.record_image(i, 300);
  EXPECT_EQ(targets.imaged_count(), imaging_target_count);
  EXPECT_FALSE(targets.nearest_unimaged(sc).has_value());
  EXPECT_FALSE(targets.update_downlinked(6, 99));
  EXPECT_TRUE(targets.update_downlinked(6, 100));
  EXPECT_FALSE(targets.update_downlinked(6, 100));
  EXPECT_EQ(targets.downlinked_count(), 1);
}

TEST(ImagingTargets, RandomLayoutIsOnTheSphereAndSeeded) {
  Random a(derive_stream_seed(7, imaging_target_stream));
  Random b(derive_stream_seed(7, imaging_target_stream));
  Random c(derive_stream_seed(8, imaging_target_stream));
  const auto pa = ImagingTargets::random_layout(a);
  const auto pb = ImagingTargets::random_layout(b);
  const auto pc = ImagingTargets::random_layout(c);
  for (int i = 0; i < imaging_target_count; ++i) {
    EXPECT_NEAR(pa[i].norm(), kRadius, 1e-9);
    EXPECT_EQ(pa[i], pb[i]);
  }
  EXPECT_NE(pa[0], pc[0]);
  // Uniform on the sphere: over many layouts the mean z is 0 and the mean z² is R²/3.
  Random r(11);
  double z = 0.0, z2 = 0.0;
  constexpr int kLayouts = 2000;
  for (int n = 0; n < kLayouts; ++n)
    for (const auto& p : ImagingTargets::random_layout(r)) {
      z += p.z() / kRadius;
      z2 += p.z() * p.z() / (kRadius * kRadius);
    }
  const double count = kLayouts * imaging_target_count;
  EXPECT_NEAR(z / count, 0.0, 4.0 * std::sqrt(1.0 / 3.0 / count));
  EXPECT_NEAR(z2 / count, 1.0 / 3.0, 0.01);
}

// ======================================================================== data storage

TEST(DataStorage, Table5Figures) {
  DataStorage storage;
  EXPECT_EQ(storage.capacity_bits(), 1'000'000'000'000);  // 125 GB × 8 bit
  // One 4000-s map mode at 8 Mbps, one 2000-s image mode at 8 Mbps.
  EXPECT_EQ(storage.record_map_data(0, 4000.0), 32'000'000'000);
  EXPECT_EQ(storage.record_image_data(5, 2000.0), 16'000'000'000);
  EXPECT_EQ(storage.record_map_data(std::nullopt, 1000.0), 8'000'000'000);
  EXPECT_EQ(storage.stored_bits(unattributed_map_partition), 8'000'000'000);
  // A 2000-s downlink at 120 Mbps could move 240 Gbit: it empties this buffer.
  EXPECT_EQ(storage.downlink(2000.0, true), 56'000'000'000);
  EXPECT_EQ(storage.stored_bits(), 0);
  EXPECT_DOUBLE_EQ(storage.fill_fraction(), 0.0);
}

TEST(DataStorage, DownlinkNeedsALinkAndNeverTakesMoreThanStored) {
  DataStorage storage;
  storage.record_bits(map_partition(1), 1000);
  EXPECT_EQ(storage.downlink(2000.0, false), 0);
  EXPECT_EQ(storage.stored_bits(), 1000);
  EXPECT_EQ(storage.downlink(2000.0, true), 1000);
  EXPECT_EQ(storage.stored_bits(), 0);
  EXPECT_EQ(storage.downlink(2000.0, true), 0);
  EXPECT_EQ(storage.downlinked_bits(map_partition(1)), 1000);
}

TEST(DataStorage, EveryPartitionDrainsByTheSameFraction) {
  DataStorage storage;
  storage.record_bits(map_partition(0), 300);
  storage.record_bits(image_partition(0), 100);
  EXPECT_EQ(storage.downlink_bits(200), 200);  // half of 400
  EXPECT_EQ(storage.stored_bits(map_partition(0)), 150);
  EXPECT_EQ(storage.stored_bits(image_partition(0)), 50);
  // Whole bits: 1 + 1 + 1 stored, 2 to send — the two lowest partitions give one bit each.
  DataStorage small;
  for (int p = 0; p < 3; ++p) small.record_bits(p, 1);
  EXPECT_EQ(small.downlink_bits(2), 2);
  EXPECT_EQ(small.stored_bits(0), 0);
  EXPECT_EQ(small.stored_bits(1), 0);
  EXPECT_EQ(small.stored_bits(2), 1);
}

TEST(DataStorage, AFullBufferIsReported) {
  DataStorageParameters p;
  p.capacity_bits = 1000.0;
  DataStorage storage(p);
  EXPECT_EQ(storage.record_bits(map_partition(0), 800), 800);
  EXPECT_FALSE(storage.full());
  EXPECT_EQ(storage.record_bits(image_partition(2), 300), 200);
  EXPECT_EQ(storage.refused_bits(image_partition(2)), 100);
  EXPECT_TRUE(storage.full());  // eq. 19: b ≥ 1
  EXPECT_DOUBLE_EQ(storage.fill_fraction(), 1.0);
  EXPECT_EQ(storage.record_bits(map_partition(0), 5), 0);
  EXPECT_EQ(storage.downlink_bits(100), 100);
  EXPECT_FALSE(storage.full());
}

TEST(DataStorage, NothingIsLostOrCountedTwiceOverARandomMission) {
  // A random sequence of map, image, downlink and idle modes over ten days, with map points
  // collected from the waypoint of each map's local solar time while the asteroid turns.
  DataStorage storage;
  ScienceMaps maps;
  ImagingTargets targets(ImagingTargets::lattice_layout());
  const AsteroidRotation rotation;
  const DsnSchedule schedule;
  Random rng(2024);
  std::array<std::int64_t, data_partition_count> produced{};  // the test's own ledger
  std::int64_t downlinked_total = 0;
  double t = 0.0;
  int downlink_steps_in_windows = 0;
  while (t < 10.0 * kDay) {
    const int kind = static_cast<int>(rng.uniform() * 4.0);
    if (kind == 0) {  // map, 4000 s in 100-s sub-steps, from a random map's waypoint
      const int map = static_cast<int>(rng.uniform() * 3.0);
      const Eigen::Vector3d sc_hill =
          waypoint_hill_position_m({1 + static_cast<int>(rng.uniform() * 4.0), 4 - map});
      for (int s = 0; s < 40; ++s, t += 100.0) {
        const std::optional<int> band = maps.map_in_band(sc_hill);
        ASSERT_EQ(band, map);
        produced[band ? map_partition(*band) : unattributed_map_partition] +=
            storage.record_map_data(band, 100.0);
        maps.collect(sc_hill, -sc_hill, rotation.body_to_hill(t),
                     storage.written_bits(map_partition(map)));
      }
    } else if (kind == 1) {  // image, 2000 s
      const int target = static_cast<int>(rng.uniform() * imaging_target_count);
      produced[image_partition(target)] += storage.record_image_data(target, 2000.0);
      targets.record_image(target, storage.written_bits(image_partition(target)));
      t += 2000.0;
    } else if (kind == 2) {  // downlink, 2000 s: only the time inside a window counts
      const double link_s = schedule.link_time_s(t, t + 2000.0);
      const std::int64_t before = storage.stored_bits();
      const std::int64_t removed = storage.downlink(link_s, link_s > 0.0);
      EXPECT_LE(removed, before);
      EXPECT_LE(removed, std::llround(120e6 * link_s));
      if (link_s == 0.0) {
        EXPECT_EQ(removed, 0) << "downlink outside every window at t = " << t;
      } else {
        ++downlink_steps_in_windows;
      }
      downlinked_total += removed;
      t += 2000.0;
    } else {  // charge or a waypoint move: no data
      t += 2000.0;
    }
    // Conservation, per partition and in total.
    std::int64_t stored = 0;
    for (int p = 0; p < data_partition_count; ++p) {
      ASSERT_EQ(storage.written_bits(p), produced[p]);
      ASSERT_EQ(storage.stored_bits(p) + storage.downlinked_bits(p), produced[p]);
      ASSERT_GE(storage.stored_bits(p), 0);
      stored += storage.stored_bits(p);
    }
    ASSERT_EQ(stored, storage.stored_bits());
    const NewlyDownlinked newly = update_downlinked(storage, maps, targets);
    (void)newly;
    for (int j = 0; j < map_count; ++j)
      ASSERT_LE(maps.downlinked_count(j), maps.collected_count(j));
    ASSERT_LE(targets.downlinked_count(), targets.imaged_count());
  }
  EXPECT_GT(downlink_steps_in_windows, 0);
  std::int64_t produced_total = 0;
  for (const std::int64_t bits : produced) produced_total += bits;
  EXPECT_EQ(produced_total, storage.stored_bits() + downlinked_total);
  int collected = 0;
  for (int j = 0; j < map_count; ++j) collected += maps.collected_count(j);
  EXPECT_GT(collected, 0);
  // Empty the buffer: then every collected product is downlinked, exactly once.
  storage.downlink_bits(storage.stored_bits());
  update_downlinked(storage, maps, targets);
  for (int j = 0; j < map_count; ++j) EXPECT_EQ(maps.downlinked_count(j), maps.collected_count(j));
  EXPECT_EQ(targets.downlinked_count(), targets.imaged_count());
  const NewlyDownlinked again = update_downlinked(storage, maps, targets);
  for (int j = 0; j < map_count; ++j) EXPECT_EQ(again.map_points[j], 0);
  EXPECT_EQ(again.images, 0);
}

// ======================================================================== power

// The sun distance at the epoch from the conic equation and Table 6 (it changes by < 1e-5 over
// the short arcs below, far inside the tolerances).
double sun_distance_m() {
  return kSemiMajorAxisAu * kAu * (1.0 - kEccentricity * kEccentricity) /
         (1.0 + kEccentricity * std::cos(kTrueAnomaly0));
}

// Panel power facing the sun, W: flux at d × 1.0 m² × 0.20 (Table 5).
double full_sun_panel_power_w() {
  const double d_au = sun_distance_m() / kAu;
  return kSolarConstant / (d_au * d_au) * 1.0 * 0.20;
}

// Flies a circular path of radius 750 m in the plane spanned by u and v (Hill frame) once, the
// panel normal at the sun (−ô1), and returns the power model after it.
SmallBodyPower fly_circle(const Eigen::Vector3d& u, const Eigen::Vector3d& v, double period_s,
                          const SmallBodyPowerParameters& parameters, double initial_wh,
                          const PowerLoads& loads) {
  SmallBodyPower power(AsteroidOrbit{}, parameters, initial_wh);
  constexpr double dt = 1.0;
  for (double t = 0.0; t < period_s; t += dt) {
    const double angle = 2.0 * kPi * (t + 0.5 * dt) / period_s;  // midpoint of the step
    const Eigen::Vector3d r = kWaypointRadius * (std::cos(angle) * u + std::sin(angle) * v);
    power.step(t, dt, r, -Eigen::Vector3d::UnitX(), loads);
  }
  return power;
}

TEST(SmallBodyPower, Table5Defaults) {
  const SmallBodyPowerParameters p;
  EXPECT_EQ(p.panel_area_m2, 1.0);
  EXPECT_EQ(p.panel_efficiency, 0.20);
  EXPECT_EQ(p.instrument_power_w, 30.0);
  EXPECT_EQ(p.transmitter_power_w, 15.0);
  EXPECT_EQ(p.battery_capacity_wh, 100.0);
  const SmallBodyPower power(AsteroidOrbit{}, p, 50.0);
  EXPECT_EQ(power.load_power_w({true, false, 0.0}), 30.0);
  EXPECT_EQ(power.load_power_w({false, true, 0.0}), 15.0);
  EXPECT_DOUBLE_EQ(power.load_power_w({true, true, 1.2}), 46.2);
}

TEST(SmallBodyPower, PanelAndShadowGeometry) {
  const SmallBodyPower power(AsteroidOrbit{}, {}, 50.0);
  const Eigen::Vector3d to_sun = -Eigen::Vector3d::UnitX();
  const double p_full = full_sun_panel_power_w();  // ≈ 222 W at 1.107 AU
  EXPECT_NEAR(power.solar_power_w(0.0, Eigen::Vector3d(-750, 0, 0), to_sun), p_full, 1e-6 * p_full);
  // Incidence: cos 60° = 1/2, and nothing from a panel edge-on or facing away.
  const Eigen::Vector3d tilted(-std::cos(60 * kDeg), std::sin(60 * kDeg), 0.0);
  EXPECT_NEAR(power.solar_power_w(0.0, Eigen::Vector3d(-750, 0, 0), tilted), 0.5 * p_full,
              1e-6 * p_full);
  EXPECT_EQ(power.solar_power_w(0.0, Eigen::Vector3d(-750, 0, 0), Eigen::Vector3d::UnitY()), 0.0);
  // Shadow: the cylinder of radius 250 m behind the asteroid (the penumbra is ±3 m wide here).
  EXPECT_EQ(power.eclipse_factor(0.0, Eigen::Vector3d(750, 0, 0)), 0.0);
  EXPECT_EQ(power.eclipse_factor(0.0, Eigen::Vector3d(750, 0, 240)), 0.0);
  EXPECT_EQ(power.eclipse_factor(0.0, Eigen::Vector3d(750, 0, 260)), 1.0);
  EXPECT_EQ(power.eclipse_factor(0.0, Eigen::Vector3d(-750, 0, 0)), 1.0);
  EXPECT_EQ(power.eclipse_factor(0.0, Eigen::Vector3d(0, 750, 0)), 1.0);
  EXPECT_EQ(power.solar_power_w(0.0, Eigen::Vector3d(750, 0, 0), to_sun), 0.0);
}

TEST(SmallBodyPower, EnergyOverAnOrbitWithoutEclipse) {
  // A circle in the terminator plane (ô2, ô3) never enters the shadow: E = P T.
  constexpr double period = 20000.0;
  SmallBodyPowerParameters p;
  p.battery_capacity_wh = 1e5;  // large enough never to clamp
  const SmallBodyPower power = fly_circle(Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                          period, p, 5e4, {true, false, 0.0});
  const double generated = full_sun_panel_power_w() * period / 3600.0;
  const double consumed = 30.0 * period / 3600.0;
  EXPECT_NEAR(power.generated_wh(), generated, 2e-4 * generated);
  EXPECT_NEAR(power.consumed_wh(), consumed, 1e-9);
  EXPECT_NEAR(power.battery().charge_wh() - 5e4, generated - consumed, 2e-4 * generated);
}

TEST(SmallBodyPower, EnergyOverAnOrbitThroughTheShadow) {
  // A circle in the plane of the sun line (ô1, ô2) spends the arc |y| < R on the night side in
  // the shadow: a fraction 2 asin(R/r) / 2π = asin(1/3)/π ≈ 10.8 % of the orbit.
  constexpr double period = 20000.0;
  SmallBodyPowerParameters p;
  p.battery_capacity_wh = 1e5;
  const SmallBodyPower power = fly_circle(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                          period, p, 5e4, {false, true, 1.2});
  const double lit_fraction = 1.0 - std::asin(kRadius / kWaypointRadius) / kPi;
  const double generated = full_sun_panel_power_w() * lit_fraction * period / 3600.0;
  const double consumed = (15.0 + 1.2) * period / 3600.0;
  EXPECT_NEAR(power.generated_wh(), generated, 1e-3 * generated);
  EXPECT_NEAR(power.consumed_wh(), consumed, 1e-9);
  EXPECT_NEAR(power.battery().charge_wh() - 5e4, generated - consumed, 1e-3 * generated);
}

TEST(SmallBodyPower, TheBatteryFillsToItsCapacityAndEmptiesToZero) {
  SmallBodyPower power(AsteroidOrbit{}, {}, 99.0);
  power.step(0.0, 2000.0, Eigen::Vector3d(-750, 0, 0), -Eigen::Vector3d::UnitX(), {});
  EXPECT_EQ(power.battery().charge_wh(), 100.0);  // Table 5: 100 W·h
  EXPECT_EQ(power.charge_fraction(), 1.0);
  // In the shadow with instrument and transmitter on, 45 W empties 100 W·h in 8000 s.
  power.step(0.0, 7990.0, Eigen::Vector3d(750, 0, 0), -Eigen::Vector3d::UnitX(), {true, true, 0});
  EXPECT_NEAR(power.battery().charge_wh(), 100.0 - 45.0 * 7990.0 / 3600.0, 1e-9);
  EXPECT_FALSE(power.battery_empty());
  power.step(0.0, 20.0, Eigen::Vector3d(750, 0, 0), -Eigen::Vector3d::UnitX(), {true, true, 0});
  EXPECT_TRUE(power.battery_empty());  // eq. 19: z == 0
}

TEST(SmallBodyPower, AStepDoesNotAllocate) {
  SmallBodyPower power(AsteroidOrbit{}, {}, 50.0);
  const std::uint64_t before = heap_allocation_count();
  for (int i = 0; i < 100; ++i)
    power.step(10.0 * i, 10.0, Eigen::Vector3d(0, 750, 0), -Eigen::Vector3d::UnitX(), {});
  EXPECT_EQ(heap_allocation_count() - before, 0u);
}

// ======================================================================== DSN

TEST(DsnSchedule, OneTenThousandSecondWindowPerDay) {
  const DsnSchedule schedule;
  const auto windows = schedule.windows();
  ASSERT_EQ(windows.size(), 32u);
  for (int day = 1; day <= 32; ++day) {
    int in_day = 0;
    for (const DownlinkWindow& w : windows)
      if (w.start_s >= (day - 1) * kDay && w.end_s <= day * kDay) ++in_day;
    EXPECT_EQ(in_day, 1) << "day " << day;
    const DownlinkWindow& w = windows[day - 1];
    EXPECT_EQ(w.end_s, day * kDay);
    EXPECT_EQ(w.end_s - w.start_s, kWindow);
    EXPECT_EQ(w.stations, all_dsn_stations);
  }
  // Seven days (the evaluation horizon of Table 8) hold seven windows, 70,000 s of link.
  EXPECT_DOUBLE_EQ(schedule.link_time_s(0.0, 7.0 * kDay), 7.0 * kWindow);
  EXPECT_DOUBLE_EQ(schedule.link_time_s(76000.0, 78000.0), 1600.0);
  EXPECT_FALSE(schedule.link_available(kDay - kWindow - 1e-6));
  EXPECT_TRUE(schedule.link_available(kDay - kWindow));  // [start, end)
  EXPECT_FALSE(schedule.link_available(kDay));
}

TEST(DsnSchedule, GroundStationIndicatorAtHandPickedTimes) {
  // Sec. II.G: 1 in a window, otherwise 1 − (time to the next window) / 24 h.
  const DsnSchedule schedule;
  const double first_start = kDay - kWindow;  // 76,400 s
  EXPECT_NEAR(schedule.ground_station_indicator(0.0), 1.0 - first_start / kDay, 1e-12);
  EXPECT_NEAR(schedule.ground_station_indicator(first_start - 43200.0), 0.5, 1e-12);
  EXPECT_EQ(schedule.ground_station_indicator(first_start), 1.0);
  EXPECT_EQ(schedule.ground_station_indicator(kDay - 0.5), 1.0);
  // Right after a window the next one is 76,400 s away.
  EXPECT_NEAR(schedule.ground_station_indicator(kDay), 1.0 - first_start / kDay, 1e-12);
  EXPECT_NEAR(schedule.ground_station_indicator(120000.0),
              1.0 - (2.0 * kDay - kWindow - 120000.0) / kDay, 1e-12);
  // After the last window there is none left.
  EXPECT_EQ(schedule.ground_station_indicator(32.0 * kDay + 1.0), 0.0);
}

TEST(DsnSchedule, AnOutageRemovesExactlyTheWindowsItCovers) {
  DsnSchedule schedule;
  // Sec. IV.D: remove the third downlink opportunity, [3 d − 10,000 s, 3 d).
  const double s3 = 3.0 * kDay - kWindow, e3 = 3.0 * kDay;
  EXPECT_EQ(schedule.apply_outage(all_dsn_stations, s3, e3), 1);
  for (int k = 0; k < 32; ++k) EXPECT_EQ(schedule.windows()[k].available(), k != 2) << k;
  EXPECT_FALSE(schedule.link_available(s3 + 10.0));
  EXPECT_EQ(schedule.ground_station_indicator(s3), 0.0);  // "replaced with zero"
  EXPECT_EQ(schedule.ground_station_indicator(e3 - 1.0), 0.0);
  EXPECT_EQ(schedule.ground_station_indicator(2.0 * kDay), 0.0);  // next window 1.9 days away
  EXPECT_NEAR(schedule.ground_station_indicator(4.0 * kDay - kWindow - 43200.0), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(schedule.link_time_s(0.0, 7.0 * kDay), 6.0 * kWindow);
  // One station down leaves the window to the other two.
  EXPECT_EQ(
      schedule.apply_outage(station_bit(DsnStationId::madrid), 4.0 * kDay - kWindow, 4.0 * kDay),
      0);
  EXPECT_EQ(schedule.stations_at(4.0 * kDay - 1.0),
            station_bit(DsnStationId::canberra) | station_bit(DsnStationId::goldstone));
  EXPECT_EQ(schedule.ground_station_indicator(4.0 * kDay - 1.0), 1.0);
  // An outage that only touches a window cancels that pass whole; one between windows nothing.
  EXPECT_EQ(schedule.apply_outage(all_dsn_stations, 5.0 * kDay - 100.0, 5.0 * kDay + 100.0), 1);
  EXPECT_FALSE(schedule.windows()[4].available());
  EXPECT_TRUE(schedule.windows()[5].available());
  EXPECT_EQ(schedule.apply_outage(all_dsn_stations, 6.0 * kDay, 7.0 * kDay - kWindow), 0);
  // Two windows under one outage.
  EXPECT_EQ(schedule.apply_outage(all_dsn_stations, 9.0 * kDay - kWindow, 10.0 * kDay), 2);
  int available = 0;
  for (const DownlinkWindow& w : schedule.windows()) available += w.available() ? 1 : 0;
  EXPECT_EQ(available, 32 - 4);
  schedule.restore();
  for (const DownlinkWindow& w : schedule.windows()) EXPECT_EQ(w.stations, all_dsn_stations);
}

TEST(DsnSchedule, IndicatorDoesNotAllocate) {
  const DsnSchedule schedule;
  double sum = 0.0;
  const std::uint64_t before = heap_allocation_count();
  for (int i = 0; i < 1000; ++i) sum += schedule.ground_station_indicator(600.0 * i);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
  EXPECT_GT(sum, 0.0);
}

TEST(DsnStations, ElevationByHandGeometry) {
  constexpr double far = 1e11;  // m: the spacecraft is ~0.13 AU away; parallax is ~1e-5 rad
  for (const DsnStation& station : dsn_stations) {
    const double lat = station.location.latitude_rad, lon = station.location.longitude_rad;
    EXPECT_EQ(station.min_elevation_rad, 10.0 * kDeg);
    // Along the station's geodetic vertical: the zenith.
    const Eigen::Vector3d zenith(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                                 std::sin(lat));
    EXPECT_NEAR(dsn_station_elevation_rad(station, far * zenith, 0.0), kPi / 2.0, 1e-4)
        << station.name;
    // In the equatorial plane on the station's meridian: 90° − φ; with GMST g the inertial
    // direction of that meridian is at longitude λ + g.
    for (const double g : {0.0, 1.3}) {
      const Eigen::Vector3d equator(std::cos(lon + g), std::sin(lon + g), 0.0);
      EXPECT_NEAR(dsn_station_elevation_rad(station, far * equator, g), kPi / 2.0 - std::abs(lat),
                  1e-4)
          << station.name;
    }
    // The antipodal direction is below the horizon.
    EXPECT_LT(dsn_station_elevation_rad(station, -far * zenith, 0.0), -kPi / 2.0 + 1e-3);
  }
  EXPECT_EQ(dsn_station_by_name("madrid"), DsnStationId::madrid);
  EXPECT_FALSE(dsn_station_by_name("Boulder").has_value());
}

TEST(DsnGeometry, EarthSeenFromTheAsteroid) {
  const DsnGeometry geometry;
  // Table 6 gives the asteroid the Earth's e, i, Ω, ω, f with a = 1.1259 AU: at t = 0 both lie on
  // one line from the sun, the Earth 0.1259 AU × (1 − e²)/(1 + e cos f) sunward.
  const double shape =
      (1.0 - kEccentricity * kEccentricity) / (1.0 + kEccentricity * std::cos(kTrueAnomaly0));
  const Eigen::Vector3d e0 = geometry.earth_position_hill_m(0.0);
  EXPECT_NEAR(e0.norm(), (kSemiMajorAxisAu - 1.0) * kAu * shape, 1e-7 * kAu);
  EXPECT_NEAR((geometry.earth_direction_hill(0.0) + Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-9);
  // After a week the Earth has run ahead in heliocentric longitude by (n_E − n_A) t times the
  // true-anomaly rate factor (1 + e cos f)² / (1 − e²)^{3/2} (same e, f for both).
  constexpr double mu_sun = 1.32712440018e20;
  const double t = 7.0 * kDay;
  const double n_e = std::sqrt(mu_sun / std::pow(kAu, 3));
  const double n_a = std::sqrt(mu_sun / std::pow(kSemiMajorAxisAu * kAu, 3));
  const double rate_factor = std::pow(1.0 + kEccentricity * std::cos(kTrueAnomaly0), 2) /
                             std::pow(1.0 - kEccentricity * kEccentricity, 1.5);
  const double dlambda = (n_e - n_a) * rate_factor * t;
  const double r_e = kAu * shape, r_a = kSemiMajorAxisAu * kAu * shape;
  const double expected_angle = std::atan2(r_e * std::sin(dlambda), r_a - r_e * std::cos(dlambda));
  const Eigen::Vector3d d7 = geometry.earth_direction_hill(t);
  EXPECT_NEAR(std::acos(-d7.x()), expected_angle, 0.03 * expected_angle);
  EXPECT_GT(d7.y(), 0.0);             // ahead: toward +ô2, the direction of motion
  EXPECT_LT(std::abs(d7.z()), 1e-3);  // i ≈ 0.003°: in the orbit plane
}

TEST(DsnGeometry, StationElevationsFollowTheHourAngleOfTheOppositionAsteroid) {
  // At the epoch (2018-12-31 07:47:49 UTC) the asteroid is opposite the sun (previous test): at
  // the Earth's heliocentric ecliptic longitude Ω + ω + f = 98.98° (Table 6), i.e. declination
  // δ = asin(sin ε sin 98.98°) = 23.13°, and overhead where it is local midnight, longitude
  // (12 h − 7.797 h) × 15°/h − 180° = −116.95° (Goldstone's, −116.89°). A station at latitude φ
  // and longitude λ then sees it at sin el = sin φ sin δ + cos φ cos δ cos H with the hour angle
  // H = λ + 116.95° + 360.9856° t / day (the sidereal turn; the asteroid's own geocentric drift,
  // ~0.45°/day, and the equation of time, ~0.75°, stay inside the tolerance).
  const DsnGeometry geometry;
  const Eigen::Vector3d sc = waypoint_hill_position_m({2, 4});
  const double delta = std::asin(std::sin(ecliptic_obliquity_j2000_rad) * std::sin(98.98 * kDeg));
  const auto hand_elevation = [&](DsnStationId id, double t) {
    const GeodeticLocation& site = dsn_station(id).location;
    const double hour_angle = site.longitude_rad + 116.95 * kDeg + 360.9856 * kDeg * t / kDay;
    return std::asin(std::sin(site.latitude_rad) * std::sin(delta) +
                     std::cos(site.latitude_rad) * std::cos(delta) * std::cos(hour_angle));
  };
  for (const double t : {0.0, 0.3 * kDay, 0.5 * kDay}) {
    StationMask expected = 0;
    for (const DsnStationId id :
         {DsnStationId::canberra, DsnStationId::goldstone, DsnStationId::madrid}) {
      const double hand = hand_elevation(id, t);
      EXPECT_NEAR(geometry.station_elevation_rad(id, t, sc), hand, 1.5 * kDeg)
          << dsn_station(id).name << " at t = " << t;
      ASSERT_GT(std::abs(hand - 10.0 * kDeg), 2.0 * kDeg);  // clear of the mask
      if (hand >= 10.0 * kDeg) expected |= station_bit(id);
    }
    EXPECT_EQ(geometry.visible_stations(t, sc), expected) << "t = " << t;
  }
  // At the epoch only Goldstone, near its zenith (90° − (35.43° − 23.13°) ≈ 77.7°).
  EXPECT_NEAR(geometry.station_elevation_rad(DsnStationId::goldstone, 0.0, sc), 77.7 * kDeg,
              0.5 * kDeg);
  EXPECT_EQ(geometry.visible_stations(0.0, sc), station_bit(DsnStationId::goldstone));
}

// The schedule seeing the sky: each station's passes over the windows (dsn.hpp StationPasses).
DsnSchedule schedule_with_passes(const DsnGeometry& geometry) {
  DsnSchedule schedule;
  schedule.set_passes(StationPasses(geometry, schedule.windows(), 10.0 * kDeg));
  return schedule;
}

TEST(StationPasses, AgreeWithTheStationsElevationsAtEveryMinuteOfTheFirstWeek) {
  const DsnGeometry geometry;
  const DsnSchedule schedule;
  const StationPasses passes(geometry, schedule.windows(), 10.0 * kDeg);
  const Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int minutes = 0;
  for (int k = 0; k < 7; ++k) {
    const DownlinkWindow& w = schedule.windows()[k];
    std::array<double, dsn_station_count> seen_s{};
    double union_s = 0.0;
    for (double t = w.start_s + 30.0; t < w.end_s; t += 60.0, ++minutes) {
      StationMask direct = 0;
      for (int i = 0; i < dsn_station_count; ++i) {
        const auto id = static_cast<DsnStationId>(i);
        const double el = geometry.station_elevation_rad(id, t, centre);
        if (el >= 10.0 * kDeg) {
          direct |= station_bit(id);
          seen_s[i] += 60.0;
        }
        if (std::abs(el - 10.0 * kDeg) > 1e-5)  // not within a millisecond of a crossing
          EXPECT_EQ((passes.visible(t) & station_bit(id)) != 0, el >= 10.0 * kDeg)
              << dsn_station(id).name << " at t = " << t;
      }
      if (direct != 0) union_s += 60.0;
    }
    // Time in view, by minute counts (each minute sample stands for its minute: ±1 minute a
    // crossing).
    for (int i = 0; i < dsn_station_count; ++i)
      EXPECT_NEAR(passes.visible_time_s(station_bit(static_cast<DsnStationId>(i)), w.start_s,
                                        w.end_s),
                  seen_s[i], 120.0)
          << "window " << k + 1 << ", " << dsn_stations[i].name;
    EXPECT_NEAR(passes.visible_time_s(all_dsn_stations, w.start_s, w.end_s), union_s, 120.0);
  }
  EXPECT_EQ(minutes, 7 * 167);  // 30 s, 90 s, … 9990 s into each window
  // Not modelled: every station always.
  const StationPasses none;
  EXPECT_EQ(none.visible(123.0), all_dsn_stations);
  EXPECT_DOUBLE_EQ(none.visible_time_s(station_bit(DsnStationId::madrid), 10.0, 70.0), 60.0);
}

TEST(StationPasses, FollowTheHandHourAngleModelWhereItIsClearOfTheMask) {
  // The hour-angle model of DsnGeometry.StationElevations… (declination 23.13°, overhead at
  // −116.95° at the epoch): over the week the asteroid's geocentric drift (~0.45°/day) moves it by
  // up to ~3° of hour angle, so only times 5° clear of the mask are compared.
  const DsnGeometry geometry;
  const DsnSchedule schedule;
  const StationPasses passes(geometry, schedule.windows(), 10.0 * kDeg);
  const double delta = std::asin(std::sin(ecliptic_obliquity_j2000_rad) * std::sin(98.98 * kDeg));
  int compared = 0;
  for (int k = 0; k < 7; ++k) {
    const DownlinkWindow& w = schedule.windows()[k];
    for (double t = w.start_s; t < w.end_s; t += 300.0)
      for (int i = 0; i < dsn_station_count; ++i) {
        const auto id = static_cast<DsnStationId>(i);
        const GeodeticLocation& site = dsn_station(id).location;
        const double hour_angle = site.longitude_rad + 116.95 * kDeg + 360.9856 * kDeg * t / kDay;
        const double hand = std::asin(std::sin(site.latitude_rad) * std::sin(delta) +
                                      std::cos(site.latitude_rad) * std::cos(delta) *
                                          std::cos(hour_angle));
        if (std::abs(hand - 10.0 * kDeg) < 5.0 * kDeg) continue;
        ++compared;
        EXPECT_EQ((passes.visible(t) & station_bit(id)) != 0, hand > 10.0 * kDeg)
            << dsn_station(id).name << " at t = " << t;
      }
  }
  EXPECT_GT(compared, 7 * 3 * 20);
}

TEST(DsnSchedule, AWindowWhoseStationsAllStayBelowTheirHorizonIsDropped) {
  // In the first week Canberra never rises during a window (the asteroid, 23° north, transits
  // near Goldstone's midnight): an outage of Goldstone and Madrid over window 5 leaves it only
  // Canberra, which cannot hear the spacecraft. The window must not count as available.
  const DsnGeometry geometry;
  const double s5 = 5.0 * kDay - kWindow, e5 = 5.0 * kDay;
  const StationMask goldstone_madrid =
      station_bit(DsnStationId::goldstone) | station_bit(DsnStationId::madrid);
  for (double t = s5; t < e5; t += 60.0)
    ASSERT_LT(geometry.station_elevation_rad(DsnStationId::canberra, t, Eigen::Vector3d::Zero()),
              10.0 * kDeg)
        << t;

  // Before: the schedule alone kept the window through Canberra, and the policy downlinked into
  // nothing.
  DsnSchedule blind;
  EXPECT_EQ(blind.apply_outage(goldstone_madrid, s5, e5), 0);
  EXPECT_EQ(blind.ground_station_indicator(s5 + 100.0), 1.0);

  DsnSchedule schedule = schedule_with_passes(geometry);
  EXPECT_EQ(schedule.windows()[4].stations, goldstone_madrid);  // Canberra never rises in it
  EXPECT_EQ(schedule.apply_outage(goldstone_madrid, s5, e5), 1);
  EXPECT_FALSE(schedule.windows()[4].available());
  EXPECT_EQ(schedule.stations_at(s5 + 100.0), 0);
  EXPECT_EQ(schedule.ground_station_indicator(s5 + 100.0), 0.0);  // a removed window (Sec. IV.D)
  EXPECT_EQ(schedule.link_time_s(s5, e5), 0.0);
  // Before window 5 the next link is window 6's, more than a day away: 0; after it, the indicator
  // counts down to window 6.
  EXPECT_EQ(schedule.ground_station_indicator(s5 - 1000.0), 0.0);
  EXPECT_GT(blind.ground_station_indicator(s5 - 1000.0), 0.98);
  const double t = e5 + 1000.0;
  EXPECT_NEAR(schedule.ground_station_indicator(t), 1.0 - (6.0 * kDay - kWindow - t) / kDay,
              1e-12);
  // restore() puts window 5 back with the stations that see it.
  schedule.restore();
  EXPECT_EQ(schedule.windows()[4].stations, goldstone_madrid);
}

TEST(DsnSchedule, WithGoldstoneOutMadridServesTheWindowUntilItSets) {
  const DsnGeometry geometry;
  const double s5 = 5.0 * kDay - kWindow, e5 = 5.0 * kDay;
  // Madrid's set in window 5, by direct evaluation second by second.
  double madrid_sets = e5;
  for (double t = s5; t < e5; t += 1.0)
    if (geometry.station_elevation_rad(DsnStationId::madrid, t, Eigen::Vector3d::Zero()) <
        10.0 * kDeg) {
      madrid_sets = t;
      break;
    }
  ASSERT_GT(madrid_sets, s5 + 600.0);
  ASSERT_LT(madrid_sets, e5 - 600.0);

  DsnSchedule schedule = schedule_with_passes(geometry);
  EXPECT_EQ(schedule.apply_outage(station_bit(DsnStationId::goldstone), s5, e5), 0);
  EXPECT_EQ(schedule.windows()[4].stations, station_bit(DsnStationId::madrid));
  EXPECT_NEAR(schedule.link_time_s(s5, e5), madrid_sets - s5, 1.0);
  EXPECT_EQ(schedule.stations_at(madrid_sets - 2.0), station_bit(DsnStationId::madrid));
  EXPECT_EQ(schedule.ground_station_indicator(madrid_sets - 2.0), 1.0);
  // Once Madrid sets no station of the window sees the spacecraft: no link, and the indicator
  // counts down to the next link, window 6's start (Goldstone sees it then).
  const double t = madrid_sets + 100.0;
  EXPECT_FALSE(schedule.link_available(t));
  EXPECT_NEAR(schedule.ground_station_indicator(t), 1.0 - (6.0 * kDay - kWindow - t) / kDay, 1e-9);
  ASSERT_TRUE(schedule.next_link_s(t).has_value());
  EXPECT_DOUBLE_EQ(*schedule.next_link_s(t), 6.0 * kDay - kWindow);
}

TEST(DsnSchedule, TheIndicatorWithPassesDoesNotAllocate) {
  const DsnSchedule schedule = schedule_with_passes(DsnGeometry{});
  double sum = 0.0;
  const std::uint64_t before = heap_allocation_count();
  for (int i = 0; i < 1000; ++i)
    sum += schedule.ground_station_indicator(600.0 * i) + schedule.link_time_s(600.0 * i, 600.0 * i + 600.0);
  EXPECT_EQ(heap_allocation_count() - before, 0u);
  EXPECT_GT(sum, 0.0);
}

// ======================================================================== modes and Table 4

TEST(ModeTable, Table4AsThePaperPrintsIt) {
  // The paper's Table 4, restated row by row (E = Enabled/On, D = Disabled/Off), in the column
  // order Charge, Waypoint change, Map, Image, Downlink.
  const std::array<std::pair<std::string, std::string>, 13> paper = {{
      {"Sun-pointing task", "EEDDD"},
      {"Earth-pointing task", "DDDDE"},
      {"Location-pointing task", "DDDED"},
      {"Map-pointing task", "DDEDD"},
      {"MRP control task", "EEEEE"},
      {"Waypoint control task", "EEEEE"},
      {"Mapping task", "DDEDD"},
      {"Imager power model", "DDDED"},
      {"Imager data model", "DDEED"},
      {"Mapping power model", "DEDDD"},
      {"Mapping data model", "DEDDD"},
      {"Transmitter power model", "DDDDE"},
      {"Transmitter data model", "DDDDE"},
  }};
  for (int r = 0; r < table4_row_count; ++r) {
    EXPECT_EQ(table4_as_printed[r].name, paper[r].first);
    for (int c = 0; c < table4_mode_count; ++c)
      EXPECT_EQ(table4_as_printed[r].on[c], paper[r].second[c] == 'E')
          << paper[r].first << " / " << table4_mode_names[c];
  }
}

TEST(ModeTable, TheFlownTableDiffersOnlyInTheShiftedMappingRows) {
  std::set<std::pair<int, int>> differences;
  for (int r = 0; r < table4_row_count; ++r) {
    EXPECT_EQ(table4_as_flown[r].name, table4_as_printed[r].name);
    for (int c = 0; c < table4_mode_count; ++c)
      if (table4_as_flown[r].on[c] != table4_as_printed[r].on[c]) differences.insert({r, c});
  }
  const int power = static_cast<int>(Table4Entry::mapping_power_model);
  const int data = static_cast<int>(Table4Entry::mapping_data_model);
  const int waypoint = static_cast<int>(Table4Mode::waypoint_change);
  const int map = static_cast<int>(Table4Mode::map);
  EXPECT_EQ(differences, (std::set<std::pair<int, int>>{
                             {power, waypoint}, {power, map}, {data, waypoint}, {data, map}}));
}

TEST(ModeTable, ActionsAndDurationsOfSecIIH) {
  EXPECT_EQ(small_body_action_count, 13);
  EXPECT_EQ(mode_configuration(0).name, "charge");
  EXPECT_EQ(mode_configuration(9).name, "map");
  EXPECT_EQ(mode_configuration(10).name, "downlink");  // Fig. 12: action 10 is the downlink
  EXPECT_EQ(mode_configuration(11).name, "image");
  EXPECT_EQ(mode_configuration(12).name, "navigation_update");
  for (int a = 0; a < small_body_action_count; ++a) {
    const double expected = a == 9 ? 4000.0 : a == 12 ? 1000.0 : 2000.0;
    EXPECT_EQ(mode_configuration(a).duration_s, expected) << "action " << a;
  }
  // Actions 1–8 are the moves a)–h): (Δψ, Δθ) in steps of 30° and 60°.
  const std::array<std::array<int, 2>, 8> moves = {
      {{+1, 0}, {+1, +1}, {0, +1}, {-1, +1}, {-1, 0}, {-1, -1}, {0, -1}, {+1, -1}}};
  for (int a = 1; a <= 8; ++a) {
    const ModeConfiguration c = mode_configuration(a);
    ASSERT_TRUE(c.waypoint_move.has_value());
    EXPECT_EQ(waypoint_move_steps(*c.waypoint_move), moves[a - 1]) << "action " << a;
  }
  for (const int a : {0, 9, 10, 11, 12}) EXPECT_FALSE(mode_configuration(a).waypoint_move);
  EXPECT_THROW(mode_configuration(13), std::out_of_range);
  EXPECT_THROW(mode_configuration(-1), std::out_of_range);
}

TEST(ModeTable, ModesDoWhatTheTextSays) {
  for (int a = 0; a < small_body_action_count; ++a) {
    const ModeConfiguration c = mode_configuration(a);
    EXPECT_TRUE(c.mrp_control) << a;       // Table 4: MRP control in every mode
    EXPECT_TRUE(c.waypoint_control) << a;  // Table 4: waypoint control in every mode
    EXPECT_EQ(c.navigation_measurements, a == 12) << a;
    EXPECT_EQ(c.mapping_task, a == 9) << a;  // Sec. II.L: the mapping pass only in the map mode
    EXPECT_EQ(c.transmitter_power || c.transmitter_data, a == 10) << a;
    EXPECT_EQ(c.instrument_power(), a == 9 || a == 11) << a;
  }
  // Charge and the waypoint moves: panels at the sun, all instruments and the transmitter off.
  for (int a = 0; a <= 8; ++a) {
    const ModeConfiguration c = mode_configuration(a);
    EXPECT_EQ(c.pointing, PointingReference::sun);
    EXPECT_FALSE(c.imager_data || c.mapping_data || c.mapping_power || c.imager_power) << a;
  }
  const ModeConfiguration map = mode_configuration(SmallBodyAction::map);
  EXPECT_EQ(map.pointing, PointingReference::asteroid);
  EXPECT_TRUE(map.mapping_power && map.mapping_data);
  const ModeConfiguration image = mode_configuration(SmallBodyAction::image);
  EXPECT_EQ(image.pointing, PointingReference::target);
  EXPECT_TRUE(image.imager_power && image.imager_data && !image.mapping_data);
  const ModeConfiguration downlink = mode_configuration(SmallBodyAction::downlink);
  EXPECT_EQ(downlink.pointing, PointingReference::earth);
  EXPECT_TRUE(downlink.transmitter_power && downlink.transmitter_data);
  const ModeConfiguration nav = mode_configuration(SmallBodyAction::navigation_update);
  EXPECT_EQ(nav.pointing, PointingReference::asteroid);  // "points its imager at the body"
  EXPECT_FALSE(nav.table4_column().has_value());
}

}  // namespace
}  // namespace corvus::sim::small_body
