#include "nodes/tools/message_value.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace corvus::tools {

const Value* Value::field(std::string_view name) const {
  for (const auto& [n, v] : fields) {
    if (n == name) return &v;
  }
  return nullptr;
}

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  // Shortest round-trip digits, in scientific form: [-]d[.ddd]e(+|-)XX.
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  if (ec != std::errc()) return "nan";  // cannot happen with 64 characters
  const std::string_view s(buf, static_cast<std::size_t>(end - buf));
  const std::size_t e = s.find('e');
  std::string_view mantissa = s.substr(0, e);
  int exponent = 0;
  std::from_chars(s.data() + e + 1 + (s[e + 1] == '+' ? 1 : 0), s.data() + s.size(), exponent);
  std::string out;
  if (!mantissa.empty() && mantissa.front() == '-') {
    out += '-';
    mantissa.remove_prefix(1);
  }
  std::string digits;
  for (char c : mantissa) {
    if (c != '.') digits += c;
  }
  while (digits.size() > 1 && digits.back() == '0') digits.pop_back();

  if (exponent >= -4 && exponent < 16) {
    if (exponent >= 0) {
      const std::size_t int_len = static_cast<std::size_t>(exponent) + 1;
      if (digits.size() <= int_len) {
        out += digits;
        out.append(int_len - digits.size(), '0');
        out += ".0";
      } else {
        out.append(digits, 0, int_len);
        out += '.';
        out.append(digits, int_len);
      }
    } else {
      out += "0.";
      out.append(static_cast<std::size_t>(-exponent - 1), '0');
      out += digits;
    }
    return out;
  }
  out += digits.substr(0, 1);
  if (digits.size() > 1) {
    out += '.';
    out.append(digits, 1);
  }
  const int mag = std::abs(exponent);
  out += exponent < 0 ? "e-" : "e+";
  if (mag < 10) out += '0';
  out += std::to_string(mag);
  return out;
}

// ---- field selection ----------------------------------------------------------------------------

namespace {

bool parse_element_index(std::string_view s, std::size_t& index) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), index);
  return ec == std::errc() && p == s.data() + s.size();
}

std::string joined_names(const Value& structure) {
  std::string out;
  for (const auto& [name, unused] : structure.fields) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// What a walk knows of the sequences it meets.
enum class Sequences {
  unknown,         ///< a bare schema: empty, any index is accepted and the walk stops there
  of_message,      ///< one message's
  longest_in_bag,  ///< the longest of each in a bag (bag export's shape)
};

// The one walk of a dotted path: structs by field name, arrays and sequences by element index.
// Returns the node, or nullptr with why.
const Value* walk_path(const Value& root, std::string_view path, Sequences sequences,
                       std::string& problem) {
  if (path.empty()) {
    problem = "no field '' (an empty name)";
    return nullptr;
  }
  const Value* node = &root;
  std::string walked;
  bool more = true;
  while (more) {
    const std::size_t dot = path.find('.');
    more = dot != std::string_view::npos;
    const std::string_view part = path.substr(0, dot);
    path = more ? path.substr(dot + 1) : std::string_view{};
    const std::string here = walked.empty() ? std::string(part) : walked + "." + std::string(part);
    std::size_t index = 0;
    switch (node->kind) {
      case Value::Kind::structure: {
        const Value* next = node->field(part);
        if (next == nullptr) {
          problem = "no field '" + here + "' (" +
                    (walked.empty() ? "fields" : "'" + walked + "' has") + ": " +
                    joined_names(*node) + ")";
          return nullptr;
        }
        node = next;
        break;
      }
      case Value::Kind::array:
        if (!parse_element_index(part, index) || index >= node->items.size()) {
          problem = "no field '" + here + "' ('" + walked + "' is an array of " +
                    std::to_string(node->items.size()) + " elements)";
          return nullptr;
        }
        node = &node->items[index];
        break;
      case Value::Kind::sequence:
        if (!parse_element_index(part, index)) {
          problem = "no field '" + here + "' ('" + walked + "' is a sequence: expected an index)";
          return nullptr;
        }
        if (sequences == Sequences::unknown) return node;
        if (index >= node->items.size()) {
          const std::string n = std::to_string(node->items.size());
          problem = sequences == Sequences::of_message
                        ? "no field '" + here + "' ('" + walked + "' has " + n +
                              " elements in this message)"
                        : "no column '" + here + "' (the longest '" + walked + "' in the bag has " +
                              n + " elements)";
          return nullptr;
        }
        node = &node->items[index];
        break;
      case Value::Kind::number:
      case Value::Kind::string:
        problem = "no field '" + here + "' ('" + walked + "' is not a struct)";
        return nullptr;
    }
    walked = here;
  }
  return node;
}

}  // namespace

const Value* select_field(const Value& root, std::string_view path, std::string* error) {
  std::string problem;
  const Value* node = walk_path(root, path, Sequences::of_message, problem);
  if (node == nullptr && error != nullptr) *error = problem;
  return node;
}

std::string field_path_problem(const Value& shape, std::string_view path,
                               bool longest_sequences_known) {
  std::string problem;
  const Sequences sequences =
      longest_sequences_known ? Sequences::longest_in_bag : Sequences::unknown;
  return walk_path(shape, path, sequences, problem) == nullptr ? problem : std::string();
}

// ---- YAML ---------------------------------------------------------------------------------------

namespace {

bool looks_like_number(std::string_view s) {
  if (s.empty()) return false;
  std::size_t i = 0;
  if (s[i] == '+' || s[i] == '-') ++i;
  if (i == s.size()) return false;
  const std::string_view rest = s.substr(i);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF" || rest == "inf") return true;
  bool digit = false;
  bool dot = false;
  bool exp = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      digit = true;
    } else if (c == '.' && !dot && !exp) {
      dot = true;
    } else if ((c == 'e' || c == 'E') && digit && !exp) {
      exp = true;
      if (i + 1 < s.size() && (s[i + 1] == '+' || s[i + 1] == '-')) ++i;
    } else if (c == '_' || c == 'x' || c == 'o') {
      // 0x1f, 0o17, 1_000: YAML 1.1 integers
    } else {
      return false;
    }
  }
  return digit;
}

bool yaml_reserved(std::string_view s) {
  static constexpr std::string_view kWords[] = {"true", "false", "yes", "no", "on",   "off",
                                                "null", "~",     "y",   "n",  ".nan", "nan"};
  std::string lower(s);
  for (char& c : lower) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  for (std::string_view w : kWords) {
    if (lower == w) return true;
  }
  return false;
}

void append_yaml(const Value& v, int indent, std::string& out);

void append_scalar(const Value& v, std::string& out) {
  out += v.kind == Value::Kind::string ? yaml_string(v.text) : v.text;
}

bool is_container(const Value& v) {
  return v.kind == Value::Kind::structure || v.kind == Value::Kind::array ||
         v.kind == Value::Kind::sequence;
}

bool is_empty_container(const Value& v) {
  return (v.kind == Value::Kind::structure && v.fields.empty()) ||
         ((v.kind == Value::Kind::array || v.kind == Value::Kind::sequence) && v.items.empty());
}

std::string empty_container_text(const Value& v) {
  return v.kind == Value::Kind::structure ? "{}" : "[]";
}

// A list item: "- " then the element; a struct element continues its fields two columns in.
void append_item(const Value& item, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (!is_container(item) || is_empty_container(item)) {
    out += pad + "- ";
    if (is_empty_container(item)) {
      out += empty_container_text(item);
    } else {
      append_scalar(item, out);
    }
    out += '\n';
    return;
  }
  std::string nested;
  append_yaml(item, indent + 2, nested);
  // Replace the first line's indentation with the dash.
  out += pad + "- " + nested.substr(static_cast<std::size_t>(indent) + 2);
}

void append_yaml(const Value& v, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  switch (v.kind) {
    case Value::Kind::number:
    case Value::Kind::string:
      out += pad;
      append_scalar(v, out);
      out += '\n';
      return;
    case Value::Kind::array:
    case Value::Kind::sequence:
      if (v.items.empty()) {
        out += pad + "[]\n";
        return;
      }
      for (const Value& item : v.items) append_item(item, indent, out);
      return;
    case Value::Kind::structure:
      if (v.fields.empty()) {
        out += pad + "{}\n";
        return;
      }
      for (const auto& [name, field] : v.fields) {
        out += pad + name + ":";
        if (is_empty_container(field)) {
          out += ' ';
          out += empty_container_text(field);
          out += '\n';
        } else if (field.kind == Value::Kind::structure) {
          out += '\n';
          append_yaml(field, indent + 2, out);
        } else if (field.kind == Value::Kind::array || field.kind == Value::Kind::sequence) {
          // ros2 topic echo puts list items at the key's indentation.
          out += '\n';
          append_yaml(field, indent, out);
        } else {
          out += ' ';
          append_scalar(field, out);
          out += '\n';
        }
      }
      return;
  }
}

}  // namespace

std::string yaml_string(std::string_view s) {
  bool plain = !s.empty() && s.front() != ' ' && s.back() != ' ' && !looks_like_number(s) &&
               !yaml_reserved(s) &&
               std::string_view("-?:,[]{}#&*!|>'\"%@`").find(s.front()) == std::string_view::npos &&
               s.find(": ") == std::string_view::npos && s.find(" #") == std::string_view::npos &&
               s.back() != ':';
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) plain = false;
  }
  if (plain) return std::string(s);
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n') {
      out += "\\n";  // keep one message field on one line
    } else {
      out += c;
    }
  }
  out += '\'';
  return out;
}

std::string to_yaml(const Value& v) {
  std::string out;
  if (is_empty_container(v)) return empty_container_text(v) + "\n";
  append_yaml(v, 0, out);
  return out;
}

std::string to_flow_yaml(const Value& v) {
  switch (v.kind) {
    case Value::Kind::number:
      return v.text;
    case Value::Kind::string:
      return yaml_string(v.text);
    case Value::Kind::array:
    case Value::Kind::sequence: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.items.size(); ++i) {
        if (i > 0) out += ", ";
        out += to_flow_yaml(v.items[i]);
      }
      return out + "]";
    }
    case Value::Kind::structure: {
      std::string out = "{";
      for (std::size_t i = 0; i < v.fields.size(); ++i) {
        if (i > 0) out += ", ";
        out += v.fields[i].first + ": " + to_flow_yaml(v.fields[i].second);
      }
      return out + "}";
    }
  }
  return {};
}

// ---- CSV ----------------------------------------------------------------------------------------

namespace {

std::string csv_cell(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void append_columns(const Value& v, const std::string& prefix, std::vector<std::string>& out) {
  if (v.kind == Value::Kind::structure) {
    for (const auto& [name, field] : v.fields) {
      append_columns(field, prefix.empty() ? name : prefix + "." + name, out);
    }
  } else if (v.kind == Value::Kind::array) {
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      append_columns(v.items[i],
                     prefix.empty() ? std::to_string(i) : prefix + "." + std::to_string(i), out);
    }
  } else {
    out.push_back(prefix.empty() ? "value" : prefix);
  }
}

void append_cells(const Value& v, std::vector<std::string>& out) {
  switch (v.kind) {
    case Value::Kind::structure:
      for (const auto& [unused, field] : v.fields) append_cells(field, out);
      return;
    case Value::Kind::array:
      for (const Value& item : v.items) append_cells(item, out);
      return;
    case Value::Kind::sequence:
      out.push_back(to_flow_yaml(v));
      return;
    case Value::Kind::number:
    case Value::Kind::string:
      out.push_back(v.text);
      return;
  }
}

std::string join_cells(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) out += ',';
    out += csv_cell(cells[i]);
  }
  return out;
}

}  // namespace

std::string csv_header(const Value& v, std::string_view prefix) {
  std::vector<std::string> columns;
  append_columns(v, std::string(prefix), columns);
  return join_cells(columns);
}

std::string csv_row(const Value& v) {
  std::vector<std::string> cells;
  append_cells(v, cells);
  return join_cells(cells);
}

}  // namespace corvus::tools
