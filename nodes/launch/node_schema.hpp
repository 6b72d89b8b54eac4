// The node kinds of a corvus graph and the parameters each takes: the one table both `corvus
// launch` (checking a launch file before anything starts) and the node executables (checking
// their own command line) validate against.
//
// The node command line (what the launcher passes to every executable but `process`):
//   corvus-<kind> --name NAME --domain-id N [--profile PATH] [--param key=value ...] [--check]
// With --check the executable builds its component (scenario, policy file, ...) and loads the DDS
// profile, then exits without joining DDS: 0, or one line naming what is wrong.
// One --param per scalar parameter; a list of strings (e.g. `set`) repeats its key; a list of
// mappings (`outages`) is one --param whose value is YAML flow text. The value is split from the
// key at the first '='. Paths given by the launcher are absolute.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "sim/config/yaml_config.hpp"

namespace corvus::launch {

enum class ParamType {
  kString,       ///< a non-empty string
  kChoice,       ///< one of ParamSpec::choices
  kUnsigned,     ///< an integer >= 0
  kPositive,     ///< a finite number > 0
  kBoolean,      ///< true or false
  kInputFile,    ///< path of an existing file (relative: to the base directory)
  kOutputFile,   ///< path of a file to write, in an existing directory
  kAssignments,  ///< list of "key.path=value" strings
  kOutages,      ///< list of {station, start_s in [0, 1e9], duration_s in (0, 1e9]}
  kCommand,      ///< non-empty list of strings (a `process` node's command line)
  kNodeNames,    ///< "name,name,...": node names separated by commas, none empty
  kTopicNames,   ///< list of corvus topic names (/ground/outage), each in nodes/dds/topics.hpp
};

struct ParamSpec {
  std::string_view name{};
  ParamType type = ParamType::kString;
  bool required = false;
  std::string_view default_value{};  ///< used when absent (not with `required`); "" = no default
  /// kPositive, kUnsigned: the largest value taken (0: no bound beyond finite, or 2^63 - 1), so
  /// that a conversion (seconds to nanoseconds, a rate into a wall-clock period) cannot overflow
  /// or a deadline never come.
  double max = 0.0;
  /// kPositive: the smallest value taken (0: any value > 0), so that a rate or deadline is not so
  /// small that its period overflows or rounds to zero nanoseconds; kUnsigned: the smallest.
  double min = 0.0;
  std::vector<std::string_view> choices{};
  /// When set, the parameter is allowed only if parameter `when_key` (earlier in the table) has
  /// the value `when_value`, and is then required.
  std::string_view when_key{};
  std::string_view when_value{};
  std::string_view help{};
};

struct NodeKind {
  std::string_view name{};
  std::string_view executable{};  ///< "corvus-sim"; empty for `process` (runs its `command`)
  /// A corvus tool run as a node (`bridge`: `corvus bridge --port P ...`, the parameters as its
  /// options): no --name/--param command line, no heartbeat; empty for the node executables.
  std::string_view corvus_verb{};
  std::string_view help{};
  std::vector<ParamSpec> parameters{};

  const ParamSpec* find(std::string_view parameter) const;
  /// "scenario, seed, mode, ..." for error messages.
  std::string parameter_names() const;
};

/// sim, nav, policy, shield, executive, ground, bridge, process.
const std::vector<NodeKind>& node_kinds();
/// nullptr for an unknown kind.
const NodeKind* find_node_kind(std::string_view name);
/// "sim, nav, policy, shield, executive, ground, bridge, process".
std::string node_kind_names();

/// Names the launcher accepts for nodes: a letter, then letters, digits, '_' or '-' (at most 64).
bool is_valid_node_name(std::string_view name);

struct Outage {
  std::string station;
  double start_s = 0.0;
  double duration_s = 0.0;
  bool operator==(const Outage&) const = default;
};

/// The checked parameters of one node, with the defaults of absent optional ones filled in.
/// Accessors throw std::logic_error for an absent parameter or one of another type.
class ParameterSet {
 public:
  using Value = std::variant<std::string, std::uint64_t, double, bool, std::vector<std::string>,
                             std::vector<Outage>>;

  bool has(std::string_view key) const { return values_.count(key) > 0; }
  /// kString, kChoice, kInputFile, kOutputFile (paths are absolute and normalised).
  const std::string& text(std::string_view key) const;
  std::uint64_t unsigned_integer(std::string_view key) const;
  double number(std::string_view key) const;
  bool boolean(std::string_view key) const;
  /// kAssignments, kCommand, kTopicNames.
  const std::vector<std::string>& strings(std::string_view key) const;
  const std::vector<Outage>& outages(std::string_view key) const;

  /// The "key=value" texts of the node command line, one per --param, in table order. A
  /// `process` node's command is not a parameter of this form and is left out.
  std::vector<std::string> to_param_arguments() const;

  /// Sets a value (used by the validator; the type must match the kind's table).
  void set(const ParamSpec& spec, Value value);

 private:
  const Value& get(std::string_view key) const;
  std::map<std::string, Value, std::less<>> values_;
  std::vector<const ParamSpec*> order_;
};

/// Validates the parameters of a node of `kind`. Each parameter is taken from `own` if it has the
/// key, else from `shared` (may be null: the launch file's `parameters`, which apply to every node
/// whose kind takes them). Relative paths resolve against `base_directory`. Throws
/// config::ConfigError naming the source and the key path; a key of `own` the kind does not take
/// is refused. `shared` keys that no kind takes are the caller's to refuse.
ParameterSet validate_parameters(const NodeKind& kind, const config::Section& own,
                                 const config::Section* shared,
                                 const std::filesystem::path& base_directory);

/// What a node executable was started with.
struct NodeArguments {
  std::string name;              ///< --name; the kind's name if absent
  std::optional<int> domain_id;  ///< --domain-id; absent: CORVUS_DOMAIN_ID, else 0
  std::string profile;           ///< empty: CORVUS_DDS_PROFILE or the embedded profile
  ParameterSet parameters;
  /// --check: build the node's component from its parameters and files, load the DDS profile,
  /// then exit (0, or one line and non-zero) without joining DDS (`corvus launch` runs it first).
  bool check_only = false;
};

/// Parses and validates a node executable's command line (arguments after argv[0]) against the
/// table entry of `kind`; relative paths resolve against the working directory. Throws
/// config::ConfigError with one line, e.g. "corvus-sim --param: seed: expected an integer, got
/// 'x'", or "corvus-sim: --domain-id 999: expected an integer in [0, 232]".
NodeArguments parse_node_arguments(std::string_view kind, const std::vector<std::string>& args);

/// The largest DDS domain id whose RTPS ports fit in 16 bits (as corvus::dds::kMaxDomainId).
inline constexpr int kMaxDomainId = 232;

/// Ground stations an outage may name (the DSN complexes of 001 Sec. II.G), or "all".
bool is_ground_station(std::string_view name);
/// "canberra, goldstone, madrid, all", for error messages.
std::string ground_station_names();

/// The names of a kNodeNames value ("executive,shield" -> {executive, shield}).
std::vector<std::string> split_node_names(std::string_view text);

}  // namespace corvus::launch
