// The checks every node applies to the messages it takes, whatever the scenario: finite values,
// header sanity, ranges. A check returns nullopt for a well-formed value, else the reason the
// node logs with the rejected sample (nodes survive bad messages).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "corvus/msg/common.h"

namespace corvus::graph {

inline bool finite(double v) {
  return std::isfinite(v);
}

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

inline bool finite(const std::vector<double>& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

inline std::optional<std::string> check_header(const msg::Header& h) {
  if (h.step() < 0) return "negative step";
  if (h.sim_time_ns() < 0) return "negative sim_time_ns";
  return std::nullopt;
}

/// A value in [0, max], finite.
inline std::optional<std::string> check_fraction(const char* field, double v, double max) {
  if (!finite(v)) return std::string(field) + " is not finite";
  if (v < 0.0 || v > max) return std::string(field) + " out of range";
  return std::nullopt;
}

/// An integer index in [0, count).
inline std::optional<std::string> check_index(const char* field, std::int64_t v,
                                              std::int64_t count) {
  if (v < 0 || v >= count)
    return std::string(field) + " " + std::to_string(v) + " is not in 0.." +
           std::to_string(count - 1);
  return std::nullopt;
}

template <std::size_t N>
void copy_vector3(const Eigen::Vector3d& from, std::array<double, N>& to) {
  static_assert(N >= 3);
  for (int i = 0; i < 3; ++i) to[i] = from[i];
}

template <std::size_t N>
Eigen::Vector3d vector3(const std::array<double, N>& a) {
  static_assert(N >= 3);
  return {a[0], a[1], a[2]};
}

}  // namespace corvus::graph
