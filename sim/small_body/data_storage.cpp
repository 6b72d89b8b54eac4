// On-board data buffer (paper Table 5, Sec. II.H, II.L, eq. 19); see the header for the model.
#include "sim/small_body/data_storage.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace corvus::sim::small_body {
namespace {

// 128-bit products for the exact proportional shares (GCC and Clang; __extension__ keeps
// -Wpedantic quiet about the non-ISO type).
__extension__ using Uint128 = unsigned __int128;

void check_partition(int partition) {
  if (partition < 0 || partition >= data_partition_count)
    throw std::out_of_range("data storage: partition " + std::to_string(partition) + " not in 0.." +
                            std::to_string(data_partition_count - 1));
}

std::int64_t bits_for(double rate_bps, double duration_s) {
  if (!(duration_s >= 0.0) || !std::isfinite(duration_s))
    throw std::invalid_argument("data storage: duration must be finite and >= 0");
  return std::llround(rate_bps * duration_s);
}

void check_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string("data storage: ") + name + " must be finite and > 0");
}

}  // namespace

DataStorage::DataStorage(const DataStorageParameters& parameters) : parameters_(parameters) {
  check_positive(parameters.capacity_bits, "capacity_bits");
  check_positive(parameters.instrument_rate_bps, "instrument_rate_bps");
  check_positive(parameters.map_instrument_rate_bps, "map_instrument_rate_bps");
  check_positive(parameters.transmitter_rate_bps, "transmitter_rate_bps");
  capacity_bits_ = std::llround(parameters.capacity_bits);
}

std::int64_t DataStorage::record_bits(int partition, std::int64_t bits) {
  check_partition(partition);
  if (bits < 0) throw std::invalid_argument("data storage: cannot record negative bits");
  const std::int64_t accepted = std::min(bits, free_bits());
  stored_[partition] += accepted;
  written_[partition] += accepted;
  refused_[partition] += bits - accepted;
  stored_total_ += accepted;
  return accepted;
}

std::int64_t DataStorage::record_image_data(int target, double duration_s) {
  if (target < 0 || target >= imaging_target_count)
    throw std::out_of_range("data storage: image target " + std::to_string(target));
  return record_bits(image_partition(target),
                     bits_for(parameters_.instrument_rate_bps, duration_s));
}

std::int64_t DataStorage::record_map_data(std::optional<int> map, double duration_s) {
  if (map && (*map < 0 || *map >= map_count))
    throw std::out_of_range("data storage: map " + std::to_string(*map));
  return record_bits(map ? map_partition(*map) : unattributed_map_partition,
                     bits_for(parameters_.map_instrument_rate_bps, duration_s));
}

std::int64_t DataStorage::downlink(double duration_s, bool link_available) {
  const std::int64_t budget = bits_for(parameters_.transmitter_rate_bps, duration_s);
  if (!link_available) return 0;
  return downlink_bits(budget);
}

std::int64_t DataStorage::downlink_bits(std::int64_t bits) {
  if (bits < 0) throw std::invalid_argument("data storage: cannot downlink negative bits");
  if (stored_total_ == 0 || bits == 0) return 0;
  std::array<std::int64_t, data_partition_count> removed{};
  if (bits >= stored_total_) {
    removed = stored_;
  } else {
    // Every partition gives the same fraction bits / stored_total: floor(stored_p · bits / total)
    // exactly, then the few leftover bits to the largest remainders (ties: lowest index).
    const Uint128 budget = static_cast<Uint128>(bits);
    const Uint128 total = static_cast<Uint128>(stored_total_);
    std::array<std::int64_t, data_partition_count> remainder{};
    std::int64_t assigned = 0;
    for (int p = 0; p < data_partition_count; ++p) {
      const Uint128 product = static_cast<Uint128>(stored_[p]) * budget;
      removed[p] = static_cast<std::int64_t>(product / total);
      remainder[p] = static_cast<std::int64_t>(product % total);
      assigned += removed[p];
    }
    for (std::int64_t left = bits - assigned; left > 0; --left) {  // < data_partition_count
      int best = -1;
      for (int p = 0; p < data_partition_count; ++p)
        if (removed[p] < stored_[p] && (best < 0 || remainder[p] > remainder[best])) best = p;
      if (best < 0) break;
      ++removed[best];
      remainder[best] = -1;
    }
  }
  std::int64_t total_removed = 0;
  for (int p = 0; p < data_partition_count; ++p) {
    stored_[p] -= removed[p];
    downlinked_[p] += removed[p];
    total_removed += removed[p];
  }
  stored_total_ -= total_removed;
  return total_removed;
}

std::int64_t DataStorage::stored_bits(int partition) const {
  check_partition(partition);
  return stored_[partition];
}

std::int64_t DataStorage::written_bits(int partition) const {
  check_partition(partition);
  return written_[partition];
}

std::int64_t DataStorage::downlinked_bits(int partition) const {
  check_partition(partition);
  return downlinked_[partition];
}

std::int64_t DataStorage::refused_bits(int partition) const {
  check_partition(partition);
  return refused_[partition];
}

double DataStorage::fill_fraction() const {
  return static_cast<double>(stored_total_) / static_cast<double>(capacity_bits_);
}

void DataStorage::reset() {
  stored_total_ = 0;
  stored_.fill(0);
  written_.fill(0);
  downlinked_.fill(0);
  refused_.fill(0);
}

NewlyDownlinked update_downlinked(const DataStorage& storage, ScienceMaps& maps,
                                  ImagingTargets& targets) {
  NewlyDownlinked newly;
  for (int j = 0; j < map_count; ++j)
    newly.map_points[j] = maps.update_downlinked(j, storage.downlinked_bits(map_partition(j)));
  for (int i = 0; i < imaging_target_count; ++i)
    if (targets.update_downlinked(i, storage.downlinked_bits(image_partition(i)))) ++newly.images;
  return newly;
}

}  // namespace corvus::sim::small_body
