// `corvus bag export` (bag.hpp): export_bag_csv and the CSV and shape helpers it uses.
#include "nodes/tools/bag.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/message_value.hpp"
#include "nodes/tools/raw_endpoint.hpp"

namespace corvus::tools {

namespace fs = std::filesystem;

namespace {

// The shape of an export: the topic's schema (a default-constructed message) with every message
// merged in, so that a sequence holds, at each index, an element of that index from some message
// (its longest instance decides how many), with the sequences nested in those elements merged
// alike. Leaf texts are not used.
void merge_shape(Value& shape, const Value& v) {
  if (v.kind == Value::Kind::structure) {
    for (std::size_t i = 0; i < v.fields.size() && i < shape.fields.size(); ++i) {
      merge_shape(shape.fields[i].second, v.fields[i].second);
    }
  } else if (v.kind == Value::Kind::array || v.kind == Value::Kind::sequence) {
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      if (i < shape.items.size()) {
        merge_shape(shape.items[i], v.items[i]);
      } else {
        shape.items.push_back(v.items[i]);
      }
    }
  }
}

std::string child_path(const std::string& prefix, std::string_view name) {
  return prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
}

// One column name per leaf of the shape, in field order.
void shape_columns(const Value& shape, const std::string& prefix, std::vector<std::string>& out) {
  switch (shape.kind) {
    case Value::Kind::structure:
      for (const auto& [name, field] : shape.fields) {
        shape_columns(field, child_path(prefix, name), out);
      }
      return;
    case Value::Kind::array:
    case Value::Kind::sequence:
      for (std::size_t i = 0; i < shape.items.size(); ++i) {
        shape_columns(shape.items[i], child_path(prefix, std::to_string(i)), out);
      }
      return;
    case Value::Kind::number:
    case Value::Kind::string:
      out.push_back(prefix.empty() ? "value" : prefix);
      return;
  }
}

// The cells of one message, lined up with shape_columns(shape): `v` null (an element beyond this
// message's sequence) leaves every cell under `shape` empty.
void shape_cells(const Value& shape, const Value* v, std::vector<std::string>& out) {
  switch (shape.kind) {
    case Value::Kind::structure:
      for (std::size_t i = 0; i < shape.fields.size(); ++i) {
        const Value* f = v != nullptr && i < v->fields.size() ? &v->fields[i].second : nullptr;
        shape_cells(shape.fields[i].second, f, out);
      }
      return;
    case Value::Kind::array:
    case Value::Kind::sequence:
      for (std::size_t i = 0; i < shape.items.size(); ++i) {
        const Value* item = v != nullptr && i < v->items.size() ? &v->items[i] : nullptr;
        shape_cells(shape.items[i], item, out);
      }
      return;
    case Value::Kind::number:
    case Value::Kind::string:
      out.push_back(v != nullptr ? v->text : std::string());
      return;
  }
}

bool has_prefix(std::string_view column, std::string_view field) {
  return column == field ||
         (column.size() > field.size() && column.substr(0, field.size()) == field &&
          column[field.size()] == '.');
}

void append_csv_cell(std::string_view s, std::string& out) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

}  // namespace

BagCsv export_bag_csv(const std::string& bag_dir, const std::string& topic,
                      const std::vector<std::string>& fields) {
  const BagSummary bag = read_bag(bag_dir);
  const auto in_bag = std::find_if(bag.topics.begin(), bag.topics.end(),
                                   [&](const BagTopic& t) { return t.name == topic; });
  if (in_bag == bag.topics.end()) {
    std::string names;
    for (const BagTopic& t : bag.topics) names += (names.empty() ? "" : ", ") + t.name;
    throw ArgumentError("--topic " + topic + ": not in bag '" + bag_dir + "' (" +
                        (names.empty() ? "it has no topics" : "its topics: " + names) + ")");
  }
  const MessageType* type = find_message_type(topic);
  if (type == nullptr) {
    throw ArgumentError("bag '" + bag_dir + "': topic " + topic + " (" + in_bag->type +
                        ") is not a corvus topic");
  }
  const std::string type_name = ros_type_name(type->topic->type_name);
  if (type_name != in_bag->type) {
    throw ArgumentError("bag '" + bag_dir + "': topic " + topic + " has type " + in_bag->type +
                        ", corvus's " + topic + " is " + type_name);
  }
  if (in_bag->serialization_format != "cdr") {
    throw ArgumentError("bag '" + bag_dir + "': topic " + topic + " is serialized as " +
                        in_bag->serialization_format + ", not cdr");
  }

  // A field the type does not have is refused before any message is read.
  const Value schema = type->schema();
  for (const std::string& field : fields) {
    const std::string problem = field_path_problem(schema, field, false);
    if (!problem.empty()) {
      throw ArgumentError("--fields " + field + ": " + topic + " (" + type_name + ") has " +
                          problem);
    }
  }

  // Two passes over the messages (the shape, then the rows), so that memory holds one decoded
  // message at a time and the CSV, not every decoded message. The second pass reads the messages
  // the first one saw, even from a bag that is still being recorded (ids only grow).
  std::vector<std::int64_t> max_ids(bag.files.size(), std::numeric_limits<std::int64_t>::max());
  bool first_pass = true;
  const auto for_each_message = [&](const auto& f) {
    for (std::size_t i = 0; i < bag.files.size(); ++i) {
      const std::string& file = bag.files[i];
      const std::string path = (fs::path(bag_dir) / file).string();
      std::int64_t seen = 0;
      try {
        detail::for_each_stored_message(
            path, topic, max_ids[i],
            [&](std::int64_t id, const std::string&, std::int64_t timestamp,
                const std::vector<std::uint8_t>& bytes) {
              seen = std::max(seen, id);
              Value message;
              try {
                message = type->decode(bytes);
              } catch (const ToolError& e) {
                throw ToolError("bag '" + bag_dir + "': " + file + " message " +
                                std::to_string(id) + " (" + topic + "): " + e.what());
              }
              f(timestamp, message);
              return true;
            });
      } catch (const detail::StorageError& e) {
        throw ToolError(std::string("bag '") + bag_dir + "': " + e.what());
      }
      if (first_pass) max_ids[i] = seen;
    }
    first_pass = false;
  };

  Value shape = schema;
  for_each_message([&](std::int64_t, const Value& message) { merge_shape(shape, message); });
  std::vector<std::string> all_columns;
  shape_columns(shape, "", all_columns);

  std::vector<std::size_t> selected;  // indices into all_columns
  if (fields.empty()) {
    for (std::size_t i = 0; i < all_columns.size(); ++i) selected.push_back(i);
  } else {
    std::vector<bool> taken(all_columns.size(), false);
    for (const std::string& field : fields) {
      const std::string problem = field_path_problem(shape, field, true);
      if (!problem.empty()) {
        throw ArgumentError("--fields " + field + ": " + topic + " (" + type_name + ") has " +
                            problem);
      }
      for (std::size_t i = 0; i < all_columns.size(); ++i) {
        if (!taken[i] && has_prefix(all_columns[i], field)) {
          taken[i] = true;
          selected.push_back(i);
        }
      }
    }
  }

  BagCsv csv;
  csv.columns = selected.size() + 1;
  csv.text = "recv_time_ns";
  for (std::size_t i : selected) {
    csv.text += ',';
    append_csv_cell(all_columns[i], csv.text);
  }
  csv.text += '\n';
  std::vector<std::string> cells;
  for_each_message([&](std::int64_t timestamp, const Value& message) {
    cells.clear();
    shape_cells(shape, &message, cells);
    csv.text += std::to_string(timestamp);
    for (std::size_t i : selected) {
      csv.text += ',';
      append_csv_cell(cells[i], csv.text);
    }
    csv.text += '\n';
    ++csv.rows;
  });
  return csv;
}

}  // namespace corvus::tools
