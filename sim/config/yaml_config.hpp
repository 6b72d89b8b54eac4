// Strict reading of YAML configuration: every value is checked, every key must be known, and every
// error names the file and the key path in one line. `--set key.path=value` overrides apply to an
// existing key only, so a typo is refused rather than silently ignored.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace corvus::config {

/// A configuration error; what() is one line: "<source>: <key.path>: <problem>".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Limits on every YAML text corvus reads (issue 18: huge or hostile YAML). Every file goes through
// `load_yaml_file`, every text through `parse_yaml`; nothing else calls YAML::Load.
//
// Size: the largest shipped file is a policy file of 557 KB (policy/trained/small_body.yaml; its
// weights are one block scalar each). 16 MiB is 30 times that (room for a network four times as
// wide) and is refused before the file is read whole, so a 50 MB file no longer dies in
// std::bad_alloc.
inline constexpr std::uintmax_t kMaxYamlBytes = std::uintmax_t{16} << 20;
// Nodes: yaml-cpp holds about 470 bytes per node (a 2 MB flow list of 1e6 numbers takes 470 MB and
// 4 s to load), so the size limit alone does not bound memory. The shipped files have at most 500
// nodes (nodes/shield/specs/small_body.yaml); 100,000 is 200 times that and bounds a load at about
// 50 MB and 0.5 s. The nodes are counted on yaml-cpp's event stream before any tree is built.
inline constexpr std::size_t kMaxYamlNodes = 100'000;
// Flow indicators: yaml-cpp's scanner queues every token of a flow collection while an implicit
// key may still start before it, before it hands the parser (and the node count) anything:
// `a: [[0,0,0,…` holds the whole inner list (8 MB of it took 1.1 GB), `[[[[…` every level. The
// characters [ ] { } , : are counted on the raw text first (anywhere, comments and strings
// included): a text within the node limit has at most about 3 per node, the shipped files at most
// 651, and 300,000 bounds that queue at about 150 MB (300,000 quoted strings in 16 MB: 150 MB
// and 0.6 s to refuse).
inline constexpr std::size_t kMaxYamlFlowIndicators = 3 * kMaxYamlNodes;
// Nesting: the shipped files nest at most 6 levels; deeper than 64 is refused (yaml-cpp 0.7's own
// guard stops at 500 levels with the message "bad file", and a tree walk recurses once per level).
inline constexpr int kMaxYamlDepth = 64;
// Aliases (`*name`) are refused outright; BoundedEvents in yaml_config.cpp says why.

/// User text (a key, a value, a key path) for an error message: control characters escaped so
/// the message stays one line, and cut at `max` characters with "…" and the total length.
std::string excerpt(std::string_view text, std::size_t max = 80);
/// `excerpt(text)` in single quotes.
std::string quote(std::string_view text);

/// Parses YAML text (its first document) within the limits above; `source` names it in errors.
/// Errors are one-line ConfigErrors "<source>: ...".
YAML::Node parse_yaml(std::string_view text, const std::string& source);
/// Reads `path` (refused naming it and its size when over kMaxYamlBytes, before it is read whole)
/// and parses it with parse_yaml.
YAML::Node load_yaml_file(const std::string& path);

/// The parsed document plus where each value came from (the file or a `--set`).
class Document {
 public:
  /// Parses YAML text; `source` names it in errors (usually the file name).
  static Document parse(std::string_view text, std::string source);
  /// Reads and parses a file; a missing or unreadable file is a ConfigError naming it.
  static Document load_file(const std::string& path);

  /// Applies "a.b.c=value". The key must already exist; the value is parsed as YAML.
  void apply_set(std::string_view assignment);

  const std::string& source() const { return source_; }
  YAML::Node root() const { return root_; }
  /// Text that names where `path` was defined, for error messages.
  std::string origin_of(const std::string& path) const;
  /// The document serialised back to YAML (overrides included), for records of a run.
  std::string dump() const;

 private:
  Document(YAML::Node root, std::string source)
      : root_(std::move(root)), source_(std::move(source)) {}
  YAML::Node root_;
  std::string source_;
  std::map<std::string, std::string> overrides_;  // key path -> "--set a.b=v"
};

/// A checked view of one YAML mapping. Reads record the keys they used; `finish()` refuses any key
/// that was never read, so unknown keys are errors.
class Section {
 public:
  Section(const Document& doc, YAML::Node node, std::string path);

  bool has(std::string_view key) const;
  double number(std::string_view key) const;
  double number(std::string_view key, double min, double max) const;
  double positive(std::string_view key) const;
  long long integer(std::string_view key, long long min, long long max) const;
  bool boolean(std::string_view key) const;
  std::string string(std::string_view key) const;
  std::string choice(std::string_view key, const std::vector<std::string>& allowed) const;
  std::vector<double> numbers(std::string_view key, std::size_t size) const;
  std::vector<std::string> strings(std::string_view key) const;
  Section section(std::string_view key) const;
  /// The keys of this mapping in document order (for maps of named entries).
  std::vector<std::string> keys() const;
  /// For sequences of mappings: the element sections.
  std::vector<Section> sections(std::string_view key) const;

  /// Refuses keys that were never read.
  void finish() const;
  /// Throws a ConfigError for `key` of this section.
  [[noreturn]] void fail(std::string_view key, const std::string& problem) const;

  const std::string& path() const { return path_; }

 private:
  YAML::Node get(std::string_view key) const;
  std::string full(std::string_view key) const;

  const Document* doc_;
  YAML::Node node_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
};

}  // namespace corvus::config
