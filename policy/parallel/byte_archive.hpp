// Records as bytes, for the exchange of per-episode results between the ranks of a run
// (communicator.hpp). A record type lists its fields once, in a `visit_fields(archive, record)`
// found by argument-dependent lookup; ByteWriter and ByteReader walk that one list, so a field
// cannot be written without being read. Arithmetic types and enums are copied as their bytes
// (the ranks of a run are one build on one architecture); strings, vectors, arrays and optionals
// are length-prefixed or flagged.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "policy/parallel/communicator.hpp"

namespace corvus::parallel {

template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_std_array : std::false_type {};
template <class T, std::size_t N>
struct is_std_array<std::array<T, N>> : std::true_type {};
template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

class ByteWriter {
 public:
  template <class T>
  void operator()(const T& value) {
    if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
      const auto* p = reinterpret_cast<const std::byte*>(&value);
      bytes_.insert(bytes_.end(), p, p + sizeof(T));
    } else if constexpr (std::is_same_v<T, std::string>) {
      (*this)(static_cast<std::uint64_t>(value.size()));
      const auto* p = reinterpret_cast<const std::byte*>(value.data());
      bytes_.insert(bytes_.end(), p, p + value.size());
    } else if constexpr (is_vector<T>::value) {
      (*this)(static_cast<std::uint64_t>(value.size()));
      for (const auto& element : value) (*this)(element);
    } else if constexpr (is_std_array<T>::value) {
      for (const auto& element : value) (*this)(element);
    } else if constexpr (is_optional<T>::value) {
      (*this)(value.has_value());
      if (value) (*this)(*value);
    } else {
      visit_fields(*this, value);
    }
  }
  std::span<const std::byte> bytes() const { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> bytes) : bytes_(bytes) {}

  template <class T>
  void operator()(T& value) {
    if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
      take(&value, sizeof(T));
    } else if constexpr (std::is_same_v<T, std::string>) {
      value.resize(length());
      take(value.data(), value.size());
    } else if constexpr (is_vector<T>::value) {
      value.clear();
      value.resize(length());
      for (auto& element : value) (*this)(element);
    } else if constexpr (is_std_array<T>::value) {
      for (auto& element : value) (*this)(element);
    } else if constexpr (is_optional<T>::value) {
      bool present = false;
      (*this)(present);
      value.reset();
      if (present) {
        value.emplace();
        (*this)(*value);
      }
    } else {
      visit_fields(*this, value);
    }
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  std::size_t length() {
    std::uint64_t n = 0;
    take(&n, sizeof n);
    if (n > bytes_.size() - offset_) throw std::runtime_error("byte record: length past its end");
    return static_cast<std::size_t>(n);
  }
  void take(void* out, std::size_t n) {
    if (n > bytes_.size() - offset_) throw std::runtime_error("byte record: truncated");
    if (n > 0) std::memcpy(out, bytes_.data() + offset_, n);
    offset_ += n;
  }
  std::span<const std::byte> bytes_;
  std::size_t offset_ = 0;
};

/// After each item a rank runs: (items done, items to do) of that rank's own share (n of n in one
/// process), for a progress display (`corvus eval`).
using ItemProgress = std::function<void(int done, int total)>;

/// Runs items 0 .. n-1 split over the ranks (rank r runs share_of(n, r, size), in order, with
/// `run(i)` returning a record with visit_fields) and returns every record in item order on
/// every rank. On several ranks, an item that throws ends the run (abort_run), naming the rank,
/// the item and `what` ("eval", ...). `on_item` (if set) is called on this rank after each of its
/// items with its count of its own share: the ranks do not exchange progress.
template <class Record, class Run>
std::vector<Record> run_shared(Communicator& comm, int n, std::string_view what, Run&& run,
                               const ItemProgress& on_item = {}) {
  const Share mine = share_of(n, comm.rank(), comm.size());
  std::vector<Record> records;
  records.reserve(static_cast<std::size_t>(comm.size() == 1 ? n : mine.count()));
  if (comm.size() == 1) {
    for (int i = 0; i < n; ++i) {
      records.push_back(run(i));
      if (on_item) on_item(i + 1, n);
    }
    return records;
  }
  for (int i = mine.begin; i < mine.end; ++i) {
    try {
      records.push_back(run(i));
    } catch (const std::exception& e) {
      comm.abort_run("corvus " + std::string(what) + ": rank " + std::to_string(comm.rank()) +
                         " of " + std::to_string(comm.size()) + " failed at item " +
                         std::to_string(i) + ": " + e.what(),
                     1);
    }
    if (on_item) on_item(i - mine.begin + 1, mine.count());
  }
  ByteWriter writer;
  for (const Record& r : records) writer(r);
  const std::vector<std::vector<std::byte>> all = comm.allgather(writer.bytes());
  std::vector<Record> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int r = 0; r < comm.size(); ++r) {
    ByteReader reader(all[static_cast<std::size_t>(r)]);
    const Share theirs = share_of(n, r, comm.size());
    for (int i = theirs.begin; i < theirs.end; ++i) {
      Record record{};
      reader(record);
      out.push_back(std::move(record));
    }
    if (!reader.at_end()) throw std::runtime_error("byte record: bytes left after the records");
  }
  return out;
}

}  // namespace corvus::parallel
