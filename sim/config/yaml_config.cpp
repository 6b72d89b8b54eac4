#include "sim/config/yaml_config.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace corvus::config {
namespace {

// A ConfigError is one line (yaml_config.hpp), but the text it quotes from the input (a value, a
// name, a key, a --set) may hold line breaks and other control characters: written as escapes
// (\n, \t, \xNN), so the refusal stays one line whatever the file holds.
std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xf];
    }
  }
  return out;
}

[[noreturn]] void refuse(const std::string& message) {
  throw ConfigError(one_line(message));
}

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::size_t end = dot == std::string_view::npos ? path.size() : dot;
    parts.emplace_back(path.substr(start, end - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::string scalar_text(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

}  // namespace

namespace {
// A mapping key as text. yaml-cpp's as<std::string>() throws its BadConversion for a complex key
// (`? [a, b]`), which would escape every loader unnamed: refused, naming the section and the line.
std::string key_of(const YAML::Node& key, const Document& doc, const std::string& path) {
  if (!key.IsScalar() && !key.IsNull()) {
    refuse(doc.origin_of(path) + ": " + (path.empty() ? "<root>" : path) + ": line " +
           std::to_string(key.Mark().line + 1) + ": a key is not a plain string");
  }
  return key.as<std::string>();
}

// yaml-cpp keeps both entries of a key given twice in a mapping and a lookup finds the first, so
// the second would be ignored silently: refused, naming the line of each. An alias inside the
// node it names (`a: &x [*x]`) makes yaml-cpp build a node that contains itself, which every walk
// of the tree (this one, dump(), a loader's) would follow until the stack overflows: refused,
// naming the path. `ancestors` are the nodes from the root down to `node`'s parent.
void refuse_duplicate_keys(const YAML::Node& node, const std::string& source,
                           const std::string& path, std::vector<YAML::Node>& ancestors) {
  if (!node.IsSequence() && !node.IsMap()) return;
  for (const YAML::Node& a : ancestors) {
    if (a.is(node))
      refuse(source + ": " + (path.empty() ? "<root>" : path.substr(0, 200)) +
             ": an alias refers to a node that contains it (line " +
             std::to_string(node.Mark().line + 1) + ")");
  }
  ancestors.push_back(node);
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      refuse_duplicate_keys(node[i], source, path + "." + std::to_string(i), ancestors);
    ancestors.pop_back();
    return;
  }
  std::map<std::string, int> seen;  // key -> its first line
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<complex key>");
    const int line = kv.first.Mark().line + 1;
    const std::string full = path.empty() ? key : path + "." + key;
    if (const auto it = seen.find(key); it != seen.end())
      refuse(source + ": " + full.substr(0, 200) + ": duplicate key '" +
                        key.substr(0, 80) + "' (line " + std::to_string(line) +
                        "; first on line " + std::to_string(it->second) + ")");
    seen.emplace(key, line);
    refuse_duplicate_keys(kv.first, source, full, ancestors);
    refuse_duplicate_keys(kv.second, source, full, ancestors);
  }
  ancestors.pop_back();
}
}  // namespace

Document Document::parse(std::string_view text, std::string source) {
  try {
    YAML::Node root = YAML::Load(std::string(text));
    if (!root.IsMap()) refuse(source + ": the document is not a YAML mapping");
    std::vector<YAML::Node> ancestors;
    refuse_duplicate_keys(root, source, "", ancestors);
    return Document(root, std::move(source));
  } catch (const YAML::Exception& e) {
    refuse(source + ": line " + std::to_string(e.mark.line + 1) +
                      ": malformed YAML: " + e.msg);
  }
}

Document Document::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) refuse(path + ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) refuse(path + ": cannot read the file");
  return parse(buffer.str(), path);
}

void Document::apply_set(std::string_view assignment) {
  const std::string label = "--set " + std::string(assignment);
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    refuse(label + ": expected key.path=value");
  const std::string path(assignment.substr(0, eq));
  const std::string value_text(assignment.substr(eq + 1));
  const std::vector<std::string> parts = split_path(path);
  YAML::Node node = root_;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    if (parts[i].empty() || !node.IsMap() || !node[parts[i]])
      refuse(label + ": unknown key '" + walked + "' in " + source_);
    node.reset(node[parts[i]]);
  }
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    refuse(label + ": malformed value: " + e.msg);
  }
  std::vector<YAML::Node> ancestors;  // the value alone: its own duplicates and cycles
  refuse_duplicate_keys(value, label, path, ancestors);
  if (node.IsMap() && !value.IsMap())
    refuse(label + ": '" + path + "' is a section; set one of its keys");
  // Re-walk to assign in place (YAML::Node assignment through a reset handle rebinds).
  YAML::Node parent = root_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) parent.reset(parent[parts[i]]);
  parent[parts.back()] = value;
  overrides_[path] = label;
}

std::string Document::origin_of(const std::string& path) const {
  // The longest overridden prefix of the path wins.
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (path == it->first || path.rfind(it->first + ".", 0) == 0) return it->second;
  }
  return source_;
}

std::string Document::dump() const {
  YAML::Emitter out;
  out << root_;
  return out.c_str();
}

Section::Section(const Document& doc, YAML::Node node, std::string path)
    : doc_(&doc),
      node_(std::move(node)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()) {
  if (!node_.IsMap()) {
    refuse(doc.origin_of(path_) + ": " + (path_.empty() ? "<root>" : path_) +
                      ": expected a mapping, got " + scalar_text(node_));
  }
}

std::string Section::full(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void Section::fail(std::string_view key, const std::string& problem) const {
  const std::string p = full(key);
  refuse(doc_->origin_of(p) + ": " + p + ": " + problem);
}

bool Section::has(std::string_view key) const {
  used_->insert(std::string(key));
  return static_cast<bool>(node_[std::string(key)]);
}

YAML::Node Section::get(std::string_view key) const {
  used_->insert(std::string(key));
  YAML::Node n = node_[std::string(key)];
  if (!n) fail(key, "missing required key");
  return n;
}

double Section::number(std::string_view key) const {
  const YAML::Node n = get(key);
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
    fail(key, "expected a finite number, got " + scalar_text(n));
  return v;
}

double Section::number(std::string_view key, double min, double max) const {
  const double v = number(key);
  if (v < min || v > max) {
    std::ostringstream msg;
    msg << "value " << v << " is outside [" << min << ", " << max << "]";
    fail(key, msg.str());
  }
  return v;
}

double Section::positive(std::string_view key) const {
  const double v = number(key);
  if (!(v > 0.0)) {
    std::ostringstream msg;
    msg << "value " << v << " must be positive";
    fail(key, msg.str());
  }
  return v;
}

long long Section::integer(std::string_view key, long long min, long long max) const {
  const YAML::Node n = get(key);
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v))
    fail(key, "expected an integer, got " + scalar_text(n));
  if (v < min || v > max) {
    fail(key, "value " + std::to_string(v) + " is outside [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  }
  return v;
}

bool Section::boolean(std::string_view key) const {
  const YAML::Node n = get(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(key, "expected true or false, got " + scalar_text(n));
  return v;
}

std::string Section::string(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsScalar()) fail(key, "expected a string, got " + scalar_text(n));
  return n.Scalar();
}

std::string Section::choice(std::string_view key, const std::vector<std::string>& allowed) const {
  const std::string v = string(key);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + v + "' is not one of: " + list);
}

std::vector<double> Section::numbers(std::string_view key, std::size_t size) const {
  const YAML::Node n = get(key);
  if (!n.IsSequence() || n.size() != size)
    fail(key, "expected a list of " + std::to_string(size) + " numbers, got " + scalar_text(n));
  std::vector<double> out;
  out.reserve(size);
  for (std::size_t i = 0; i < size; ++i) {
    double v = 0.0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v))
      fail(key, "element " + std::to_string(i) + " is not a finite number: " + scalar_text(n[i]));
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> Section::strings(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list of strings, got " + scalar_text(n));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) fail(key, "element " + std::to_string(i) + " is not a string");
    out.push_back(n[i].Scalar());
  }
  return out;
}

Section Section::section(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsMap()) fail(key, "expected a mapping, got " + scalar_text(n));
  return Section(*doc_, n, full(key));
}

std::vector<std::string> Section::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(key_of(kv.first, *doc_, path_));
  return out;
}

std::vector<Section> Section::sections(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list, got " + scalar_text(n));
  std::vector<Section> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = full(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap())
      refuse(doc_->origin_of(full(key)) + ": " + p + ": expected a mapping");
    out.emplace_back(*doc_, n[i], p);
  }
  return out;
}

void Section::finish() const {
  for (const auto& kv : node_) {
    const std::string k = key_of(kv.first, *doc_, path_);
    if (!used_->count(k)) fail(k, "unknown key");
  }
}

}  // namespace corvus::config
