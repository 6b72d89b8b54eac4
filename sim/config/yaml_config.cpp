#include "sim/config/yaml_config.hpp"

#include <yaml-cpp/eventhandler.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace corvus::config {
namespace {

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
  if (node.IsScalar()) return quote(node.Scalar());
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

std::string cut(std::string_view text, std::size_t max, bool escape_backslash);

// A key path for a message: each dot-separated key cut as excerpt() cuts it, the whole at 200.
std::string display_path(std::string_view path) {
  std::string out;
  for (const std::string& part : split_path(path)) {
    if (!out.empty()) out += '.';
    out += excerpt(part);
  }
  return cut(out, 200, false);
}

// yaml-cpp's event stream, read before any tree is built: counts the nodes, tracks the nesting
// and refuses aliases, so a hostile text is refused in time linear in its size.
//
// Aliases are refused outright rather than only counted. None of the files corvus ships or writes
// uses one (its writers emit values, never a shared node), and yaml-cpp shares the aliased node
// instead of copying it: `b: *a` makes b the same node as a, so a `--set a.k=2` would silently
// change b.k too, and every walk of the tree (the duplicate-key check, conversions) visits the
// shared subtree once per reference — exponential in the nesting of aliases (a 431-byte "billion
// laughs" of 8 levels of 9 aliases cost 40 s of CPU, 10 times more per level). Refused at the
// first alias, such a text costs what reading it costs. The node limit bounds alias-free texts.
class BoundedEvents : public YAML::EventHandler {
 public:
  explicit BoundedEvents(const std::string& source) : source_(source) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    throw ConfigError(source_ + ": line " + std::to_string(mark.line + 1) +
                      ": a YAML alias (*name): corvus files take no anchors or aliases (an alias "
                      "shares its node, so it would expand on every walk and a --set of one key "
                      "would change the other)");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    open(mark);
  }
  void OnSequenceEnd() override { --depth_; }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    open(mark);
  }
  void OnMapEnd() override { --depth_; }

 private:
  void node(const YAML::Mark&) {
    if (++nodes_ > kMaxYamlNodes)
      throw ConfigError(source_ + ": YAML has more than " + std::to_string(kMaxYamlNodes) +
                        " nodes (the limit of a corvus file)");
  }
  void open(const YAML::Mark& mark) {
    node(mark);
    if (++depth_ > kMaxYamlDepth)
      throw ConfigError(source_ + ": line " + std::to_string(mark.line + 1) +
                        ": YAML nested deeper than " + std::to_string(kMaxYamlDepth) + " levels");
  }
  const std::string& source_;
  std::size_t nodes_ = 0;
  int depth_ = 0;
};

// The limits of parse_yaml; a malformed text throws yaml-cpp's exception for the caller to word.
YAML::Node parse_bounded(std::string_view text, const std::string& source) {
  if (text.size() > kMaxYamlBytes)
    throw ConfigError(source + ": the text is " + std::to_string(text.size()) +
                      " bytes; YAML is limited to " + std::to_string(kMaxYamlBytes) +
                      " bytes (16 MiB)");
  std::size_t indicators = 0;
  for (const char c : text)
    indicators += (c == '[' || c == ']' || c == '{' || c == '}' || c == ',' || c == ':') ? 1 : 0;
  if (indicators > kMaxYamlFlowIndicators)
    throw ConfigError(source + ": YAML has more than " + std::to_string(kMaxYamlFlowIndicators) +
                      " of the characters [ ] { } , : (the limit of a corvus file)");
  const std::string owned(text);
  {
    std::istringstream in(owned);
    YAML::Parser parser(in);
    BoundedEvents events(source);
    parser.HandleNextDocument(events);  // the first document: the one YAML::Load reads
  }
  return YAML::Load(owned);
}

// yaml-cpp keeps both entries of a key given twice in a mapping and a lookup finds the first, so
// the second would be ignored silently: refused, naming the line of each. A key that is a list, a
// mapping or empty is refused too (no corvus file has one, and the readers take keys as strings).
void refuse_duplicate_keys(const YAML::Node& node, const std::string& source,
                           const std::string& path) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      refuse_duplicate_keys(node[i], source, path + "." + std::to_string(i));
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> seen;  // key -> its first line
  for (const auto& kv : node) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar())
      throw ConfigError(source + ": " + (path.empty() ? "<root>" : display_path(path)) + ": line " +
                        std::to_string(line) +
                        ": a key that is not a plain string (a list, a mapping or empty)");
    const std::string& key = kv.first.Scalar();
    const std::string full = path.empty() ? key : path + "." + key;
    if (const auto it = seen.find(key); it != seen.end())
      throw ConfigError(source + ": " + display_path(full) + ": duplicate key " + quote(key) +
                        " (line " + std::to_string(line) + "; first on line " +
                        std::to_string(it->second) + ")");
    seen.emplace(key, line);
    refuse_duplicate_keys(kv.second, source, full);
  }
}

// Reads at most kMaxYamlBytes of `path`: a regular file over the limit is refused by its size
// before it is read; anything else (a FIFO, a device) is refused once more than the limit came.
std::string read_bounded(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxYamlBytes)
    throw ConfigError(path + ": the file is " + std::to_string(size) +
                      " bytes; YAML files are limited to " + std::to_string(kMaxYamlBytes) +
                      " bytes (16 MiB)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the file");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxYamlBytes)
      throw ConfigError(path + ": more than " + std::to_string(kMaxYamlBytes) +
                        " bytes; YAML files are limited to " + std::to_string(kMaxYamlBytes) +
                        " bytes (16 MiB)");
  }
  if (in.bad()) throw ConfigError(path + ": cannot read the file");
  return text;
}

}  // namespace

namespace {
// excerpt(), with backslashes escaped too or not (text already escaped by quote()).
std::string cut(std::string_view text, std::size_t max, bool escape_backslash) {
  // Characters are UTF-8 code points (a continuation byte 10xxxxxx does not start one).
  const auto starts_char = [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; };
  std::size_t total = 0;
  for (const char c : text) total += starts_char(c) ? 1 : 0;
  std::string out;
  std::size_t shown = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (starts_char(c) && shown++ == max) break;
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\\' && escape_backslash) {
      out += "\\\\";
    } else if (u < 0x20 || u == 0x7F) {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xF];
    } else {
      out += c;
    }
  }
  if (total > max) out += "\u2026 (" + std::to_string(total) + " characters)";
  return out;
}
}  // namespace

std::string excerpt(std::string_view text, std::size_t max) {
  return cut(text, max, true);
}

std::string quote(std::string_view text) {
  std::string out = "'";
  out += excerpt(text);
  out += '\'';
  return out;
}

YAML::Node parse_yaml(std::string_view text, const std::string& source) {
  try {
    YAML::Node root = parse_bounded(text, source);
    refuse_duplicate_keys(root, source, "");
    return root;
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": line " + std::to_string(e.mark.line + 1) +
                      ": malformed YAML: " + excerpt(e.msg, 200));
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  return parse_yaml(read_bounded(path), path);
}

Document Document::parse(std::string_view text, std::string source) {
  YAML::Node root = parse_yaml(text, source);
  if (!root.IsMap()) throw ConfigError(source + ": the document is not a YAML mapping");
  return Document(root, std::move(source));
}

Document Document::load_file(const std::string& path) {
  return parse(read_bounded(path), path);
}

void Document::apply_set(std::string_view assignment) {
  const std::string label = "--set " + excerpt(assignment, 120);
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw ConfigError(label + ": expected key.path=value");
  const std::string path(assignment.substr(0, eq));
  const std::string value_text(assignment.substr(eq + 1));
  const std::vector<std::string> parts = split_path(path);
  YAML::Node node = root_;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    if (parts[i].empty() || !node.IsMap() || !node[parts[i]])
      throw ConfigError(label + ": unknown key '" + display_path(walked) + "' in " + source_);
    node.reset(node[parts[i]]);
  }
  YAML::Node value;
  try {
    value = parse_bounded(value_text, label);
    refuse_duplicate_keys(value, label, path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(label + ": malformed value: " + excerpt(e.msg, 200));
  }
  if (node.IsMap() && !value.IsMap())
    throw ConfigError(label + ": '" + display_path(path) + "' is a section; set one of its keys");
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
    throw ConfigError(doc.origin_of(path_) + ": " +
                      (path_.empty() ? "<root>" : display_path(path_)) +
                      ": expected a mapping, got " + scalar_text(node_));
  }
}

std::string Section::full(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void Section::fail(std::string_view key, const std::string& problem) const {
  const std::string p = full(key);
  // The problem's own user text is cut where it is built (quote(), excerpt()); the cap here
  // keeps any message one bounded line even where that was missed.
  throw ConfigError(doc_->origin_of(p) + ": " + display_path(p) + ": " + cut(problem, 400, false));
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
  fail(key, quote(v) + " is not one of: " + list);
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
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

std::vector<Section> Section::sections(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, "expected a list, got " + scalar_text(n));
  std::vector<Section> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = full(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap())
      throw ConfigError(doc_->origin_of(full(key)) + ": " + display_path(p) +
                        ": expected a mapping");
    out.emplace_back(*doc_, n[i], p);
  }
  return out;
}

void Section::finish() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_->count(k)) fail(k, "unknown key");
  }
}

}  // namespace corvus::config
