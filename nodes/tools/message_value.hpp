// A message as a tree of named values (built from reflection.hpp), and its renderings for
// `corvus topic echo`: YAML-style lines as `ros2 topic echo` prints them, one CSV line, and the
// selection of one field by a dotted path (--field header.step).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "nodes/tools/reflection.hpp"

namespace corvus::tools {

struct Value {
  enum class Kind : std::uint8_t {
    number,     ///< integer, floating point or boolean, already rendered in `text`
    string,     ///< `text` holds the raw characters
    structure,  ///< `fields`
    array,      ///< fixed length (`items`), e.g. double[3]
    sequence,   ///< bounded, variable length (`items`)
  };
  Kind kind = Kind::number;
  std::string text;
  std::vector<std::pair<std::string, Value>> fields;
  std::vector<Value> items;

  const Value* field(std::string_view name) const;
};

/// Python-repr style rendering of a double, as ros2 tools print floats: shortest round trip,
/// fixed notation with at least one decimal for 1e-4 <= |x| < 1e16, else d.ddde+XX.
std::string format_double(double x);

template <class T>
Value to_value(const T& x);

namespace detail {
struct ValueBuilder {
  Value* out;
  template <class T>
  void operator()(const char* name, const T& x) const {
    out->fields.emplace_back(name, to_value(x));
  }
};
}  // namespace detail

template <class T>
Value to_value(const T& x) {
  Value v;
  if constexpr (Reflected<T>) {
    v.kind = Value::Kind::structure;
    reflect(x, detail::ValueBuilder{&v});
  } else if constexpr (is_std_array_v<T> || is_std_vector_v<T>) {
    v.kind = is_std_array_v<T> ? Value::Kind::array : Value::Kind::sequence;
    v.items.reserve(x.size());
    for (const auto& e : x) v.items.push_back(to_value(e));
  } else if constexpr (is_fixed_string_v<T>) {
    v.kind = Value::Kind::string;
    v.text = x.to_string();
  } else if constexpr (std::is_same_v<T, bool>) {
    v.text = x ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    // uint8 fields (enumerations, flags) print as numbers, as ROS 2 prints them.
    if constexpr (std::is_signed_v<T>) {
      v.text = std::to_string(static_cast<long long>(x));
    } else {
      v.text = std::to_string(static_cast<unsigned long long>(x));
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    v.text = format_double(static_cast<double>(x));
  } else {
    static_assert(sizeof(T) == 0, "to_value: a field type the message set does not use");
  }
  return v;
}

/// The node at a dotted path ("header.step", "position_m.1", "probabilities.3": indices select
/// array and sequence elements), or nullptr. `error` (if given) receives why the path does not
/// resolve (an index beyond this message's sequence, for one).
const Value* select_field(const Value& root, std::string_view path, std::string* error = nullptr);

/// Why `path` names no field of `shape` ("" if it names one), walking as select_field does.
/// Without `longest_sequences_known` the shape is a bare schema (empty sequences): any index of a
/// sequence is accepted and what follows it is not checked. With it, the shape's sequences are the
/// longest of a bag's messages (bag export) and an index beyond one is a problem.
std::string field_path_problem(const Value& shape, std::string_view path,
                               bool longest_sequences_known);

/// YAML block lines, ending in '\n', as ros2 topic echo prints a message (without the "---").
/// A scalar root prints as its value alone.
std::string to_yaml(const Value& v);

/// A YAML scalar for a string: plain when unambiguous, else single-quoted.
std::string yaml_string(std::string_view s);

/// Comma-separated rendering: structs and fixed arrays are flattened to one column per leaf
/// (header.step, position_m.0, ...); a sequence is one column holding its flow-style YAML
/// ([1.0, 2.0]); cells are quoted as RFC 4180 requires. The column names come from the same
/// flattening, so csv_header(schema) lines up with csv_row(message) for every message of a type.
std::string csv_header(const Value& v, std::string_view prefix = {});
std::string csv_row(const Value& v);

/// Flow-style YAML ([1.0, 2.0], {a: 1, b: [x]}), for sequences in CSV cells.
std::string to_flow_yaml(const Value& v);

}  // namespace corvus::tools
