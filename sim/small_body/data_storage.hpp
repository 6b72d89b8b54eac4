// The on-board data system of the small_body scenario (Herrmann & Schaub 2024, Table 5, Sec. II.B,
// II.H item 5, II.L; in the paper Basilisk's partitionedStorageUnit, simpleInstrument and
// spaceToGroundTransmitter modules).
//
// Table 5: buffer 125 GB, instrument and map-instrument rates 8 Mbps, transmitter 120 Mbps.
// 125 GB = 1e12 bit (decimal gigabytes, 8 bit per byte; the authors' environment sets the storage
// capacity to 1e12 bit). A full decision step therefore produces 32 Gbit (map, 4000 s) or 16 Gbit
// (image, 2000 s) and a 2000-s downlink moves up to 240 Gbit.
//
// Data are counted in whole bits (int64), so stored + downlinked = written holds exactly for
// every partition; a request that does not fit is accepted up to the free space and the rest is
// counted as refused (the buffer is then full: b ≥ 1, a failure of eq. 19).
//
// Partitions (one per product, as the paper's partitionedStorageUnit keeps one per data source):
//  - map_partition(j), j = 0..2: map-instrument data taken while the spacecraft is in map j's
//    azimuth band (science_maps.hpp);
//  - unattributed_map_partition: map-instrument data taken outside every band. The paper: "The map
//    data is stored within the data buffer but is only counted as collected if the data meets the
//    specified requirements" — it fills the buffer and must be downlinked like the rest, but holds
//    no map point;
//  - image_partition(i), i = 0..9: image data of target i.
//
// Downlink (paper Sec. II.H: "downlinking the data in the buffer to the DSN ... if the temporal
// and physical access constraints of the DSN are met"): nothing moves unless the caller says a
// link is possible; then up to 120 Mbps × duration leaves the buffer, never more than is stored.
// The paper does not say which data go first. Here every partition drains by the same fraction of
// its content (largest-remainder rounding to whole bits), because the authors' environment credits
// a downlink to maps and images alike by the fraction of the buffer it emptied; within a
// partition the oldest data go first, so a product counts as downlinked once its partition's
// cumulative downlink reaches the tag it was collected with (update_downlinked below).
// No allocation after construction.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "sim/small_body/science_maps.hpp"

namespace corvus::sim::small_body {

inline constexpr int unattributed_map_partition = map_count;                               // 3
inline constexpr int first_image_partition = map_count + 1;                                // 4
inline constexpr int data_partition_count = first_image_partition + imaging_target_count;  // 14
constexpr int map_partition(int map) {
  return map;
}
constexpr int image_partition(int target) {
  return first_image_partition + target;
}

struct DataStorageParameters {
  double capacity_bits = 125e9 * 8.0;    // Table 5: data buffer storage capacity 125 GB
  double instrument_rate_bps = 8e6;      // Table 5: instrument baud rate 8 Mbps
  double map_instrument_rate_bps = 8e6;  // Table 5: map instrument baud rate 8 Mbps
  double transmitter_rate_bps = 120e6;   // Table 5: transmitter baud rate 120 Mbps
};

class DataStorage {
 public:
  /// Throws std::invalid_argument unless capacity and rates are finite and > 0.
  explicit DataStorage(const DataStorageParameters& parameters = {});

  const DataStorageParameters& parameters() const { return parameters_; }
  std::int64_t capacity_bits() const { return capacity_bits_; }

  /// Writes `bits` into a partition; returns the bits accepted (≤ the free space). Throws
  /// std::out_of_range for a bad partition and std::invalid_argument for negative bits.
  std::int64_t record_bits(int partition, std::int64_t bits);
  /// The imaging instrument at 8 Mbps for duration_s (rounded to whole bits).
  std::int64_t record_image_data(int target, double duration_s);
  /// The map instrument at 8 Mbps for duration_s into a map's partition (nullopt: unattributed).
  std::int64_t record_map_data(std::optional<int> map, double duration_s);

  /// Downlinks for duration_s at the transmitter rate when `link_available`; returns the bits
  /// removed (0 without a link). Throws std::invalid_argument for a negative duration.
  std::int64_t downlink(double duration_s, bool link_available);
  /// Downlinks up to `bits` (the same rule; the caller has checked the link).
  std::int64_t downlink_bits(std::int64_t bits);

  std::int64_t stored_bits(int partition) const;
  std::int64_t written_bits(int partition) const;     ///< cumulative accepted
  std::int64_t downlinked_bits(int partition) const;  ///< cumulative removed by downlink
  std::int64_t refused_bits(int partition) const;     ///< cumulative refused (buffer full)
  std::int64_t stored_bits() const { return stored_total_; }
  std::int64_t free_bits() const { return capacity_bits_ - stored_total_; }
  /// b of eq. 19: stored / capacity.
  double fill_fraction() const;
  /// Eq. 19's buffer failure, b ≥ 1.
  bool full() const { return stored_total_ >= capacity_bits_; }

  void reset();

 private:
  DataStorageParameters parameters_;
  std::int64_t capacity_bits_;
  std::int64_t stored_total_ = 0;
  std::array<std::int64_t, data_partition_count> stored_{};
  std::array<std::int64_t, data_partition_count> written_{};
  std::array<std::int64_t, data_partition_count> downlinked_{};
  std::array<std::int64_t, data_partition_count> refused_{};
};

/// Updates the downlinked flags of every map point and image from the partitions' cumulative
/// downlinks; returns the number of map points and images downlinked for the first time.
struct NewlyDownlinked {
  std::array<int, map_count> map_points{};
  int images = 0;
};
NewlyDownlinked update_downlinked(const DataStorage& storage, ScienceMaps& maps,
                                  ImagingTargets& targets);

}  // namespace corvus::sim::small_body
