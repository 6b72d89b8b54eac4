#include "nodes/launch/node_schema.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>

#include <charconv>
#include <climits>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include "nodes/dds/topics.hpp"
#include "sim/small_body/dsn.hpp"

namespace corvus::launch {
namespace {

using config::ConfigError;
using config::Section;

const std::vector<std::string_view> kScenarios = {"earth_imaging", "small_body", "low_thrust"};

ParamSpec scenario_param() {
  return ParamSpec{.name = "scenario",
                   .type = ParamType::kChoice,
                   .required = true,
                   .choices = kScenarios,
                   .help = "scenario flown by the graph"};
}

// Readers beyond the graph's own that a node's writers wait for before the mission starts.
ParamSpec observers_param() {
  return ParamSpec{.name = "observers",
                   .type = ParamType::kUnsigned,
                   .default_value = "0",
                   .max = 1000,
                   .help = "extra readers of each topic to wait for (the recorder of --record)"};
}

// The launch's node of each kind ("kind:name,..."): a node accepts the samples of a topic only
// from the participant named after the topic's writer (nodes/graph/source_gate.hpp).
ParamSpec writers_param() {
  return ParamSpec{.name = "writers",
                   .type = ParamType::kString,
                   .help =
                       "the launch's node of each kind, kind:name,... (set by corvus launch); "
                       "a topic's samples are accepted only from its writer's node"};
}

// Every node that reads the scenario takes the same overrides, so a launch-wide
// `parameters: {set: [...]}` reaches them all and they fly one scenario.
ParamSpec scenario_set_param() {
  return ParamSpec{.name = "set",
                   .type = ParamType::kAssignments,
                   .help = "scenario overrides, key.path=value each"};
}

std::vector<NodeKind> build_table() {
  using T = ParamType;
  std::vector<NodeKind> kinds;
  kinds.push_back(NodeKind{
      .name = "sim",
      .executable = "corvus-sim",
      .help = "dynamics simulator; writes the mission summary and exits when the episode ends",
      .parameters = {
          scenario_param(),
          {.name = "seed", .type = T::kUnsigned, .required = true, .help = "episode seed"},
          {.name = "mode",
           .type = T::kChoice,
           .default_value = "lockstep",
           .choices = {"lockstep", "paced"},
           .help = "lockstep: wait for /fsw/config each step; paced: rate x wall clock"},
          {.name = "rate",
           .type = T::kPositive,
           .max = 1e12,
           .min = 1e-9,  // as --pace
           .when_key = "mode",
           .when_value = "paced",
           .help = "sim seconds per wall second (paced mode)"},
          {.name = "config_deadline_s",
           .type = T::kPositive,
           .default_value = "5",
           .max = 86400,
           .min = 1e-3,
           .help = "wall seconds to wait for /fsw/config of a step (lockstep)"},
          {.name = "watchdog_missed_configs",
           .type = T::kUnsigned,
           .default_value = "3",
           .max = 1000000,
           .help = "the hardware watchdog: after this many /fsw/config missed in a row the sim "
                   "flies the scenario's safe configuration until one arrives (0: no watchdog)"},
          {.name = "summary",
           .type = T::kOutputFile,
           .help = "mission summary JSON written at the end (set by --summary)"},
          scenario_set_param(),
          observers_param(),
          writers_param(),
          {.name = "peers",
           .type = T::kNodeNames,
           .help = "nodes whose heartbeat must report running before step 0, name,name,... "
                   "(set by corvus launch to the launch's other nodes)"},
          {.name = "clock_hz",
           .type = T::kPositive,
           .default_value = "10",
           .max = 10000,
           .min = 1e-3,
           .when_key = "mode",
           .when_value = "paced",
           .help = "wall-clock ticks of /sim/clock per second between decision steps (paced)"},
      }});
  kinds.push_back(NodeKind{.name = "nav",
                           .executable = "corvus-nav",
                           .help = "navigation: EKF (small_body) or declared truth pass-through",
                           .parameters = {scenario_param(),
                                          scenario_set_param(),
                                          observers_param(),
                                          writers_param(),
                                          {.name = "mode",
                                           .type = T::kChoice,
                                           .default_value = "auto",
                                           .choices = {"auto", "truth", "measurement", "ekf"},
                                           .help = "truth: publish what the sim knows, declared "
                                                   "as such; measurement: the Table 2 "
                                                   "measurement (small_body noisy); ekf: "
                                                   "Algorithm 1 of 001; auto: the one the "
                                                   "scenario's observation needs"}}});
  kinds.push_back(NodeKind{
      .name = "policy",
      .executable = "corvus-policy",
      .help = "policy inference",
      .parameters = {
          scenario_param(),
          scenario_set_param(),
          observers_param(),
          writers_param(),
          {.name = "policy", .type = T::kInputFile, .required = true, .help = "policy file"},
          {.name = "deterministic", .type = T::kBoolean, .default_value = "true"}}});
  kinds.push_back(NodeKind{
      .name = "shield",
      .executable = "corvus-shield",
      .help = "safety-spec shield",
      .parameters = {
          scenario_param(),
          scenario_set_param(),
          observers_param(),
          writers_param(),
          {.name = "spec", .type = T::kInputFile, .help = "safety spec replacing the built-in one"},
          {.name = "enabled", .type = T::kBoolean, .default_value = "true"}}});
  kinds.push_back(
      NodeKind{.name = "executive",
               .executable = "corvus-executive",
               .help = "mode executive",
               .parameters = {scenario_param(),
                              scenario_set_param(),
                              observers_param(),
                              writers_param(),
                              {.name = "safe_mode",
                               .type = T::kString,
                               .default_value = "charge",
                               .help = "mode flown when commands stop arriving"},
                              {.name = "command_deadline_s",
                               .type = T::kPositive,
                               .default_value = "2",
                               .max = 86400,
                               .min = 1e-3,
                               .help = "wall seconds without a command before the safe mode"}}});
  kinds.push_back(NodeKind{.name = "ground",
                           .executable = "corvus-ground",
                           .help = "ground contact schedule, outages and scripted faults",
                           .parameters = {scenario_param(),
                                          scenario_set_param(),
                                          writers_param(),
                                          {.name = "outages",
                                           .type = T::kOutages,
                                           .help = "list of {station, start_s, duration_s}"},
                                          {.name = "missed_thrust_start_step",
                                           .type = T::kUnsigned,
                                           .max = 999'999'999,  // as corvus fault inject
                                           .help = "low_thrust: the first segment of a scripted "
                                                   "missed-thrust event (/fault/thruster)"},
                                          {.name = "missed_thrust_steps",
                                           .type = T::kUnsigned,
                                           .max = 10'000,
                                           .min = 1,
                                           .help = "low_thrust: its length in segments (1)"}}});
  kinds.push_back(NodeKind{
      .name = "bridge",
      .corvus_verb = "bridge",
      .help = "the Foxglove WebSocket bridge (`corvus bridge`): every topic, live",
      .parameters = {{.name = "port",
                      .type = T::kUnsigned,
                      .default_value = "8765",
                      .max = 65535,
                      .help = "TCP port (0: any free port, printed when it listens)"},
                     {.name = "address",
                      .type = T::kString,
                      .default_value = "127.0.0.1",
                      .help = "address to bind (loopback only by default)"},
                     {.name = "publish",
                      .type = T::kTopicNames,
                      .help = "topics Foxglove clients may publish to, e.g. [/ground/outage]"}}});
  kinds.push_back(
      NodeKind{.name = "process",
               .executable = "",
               .help = "any program (drills, test doubles, recorders); gets no node arguments",
               .parameters = {{.name = "command",
                               .type = T::kCommand,
                               .required = true,
                               .help = "program and arguments; a program with a '/' is a path"}}});
  return kinds;
}

std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::filesystem::path resolve_path(const std::string& text, const std::filesystem::path& base) {
  std::filesystem::path p(text);
  if (p.is_relative()) p = base / p;
  if (p.is_relative()) p = std::filesystem::current_path() / p;
  return p.lexically_normal();
}

ParameterSet::Value default_value(const ParamSpec& p) {
  const std::string text(p.default_value);
  switch (p.type) {
    case ParamType::kPositive:
      return std::strtod(text.c_str(), nullptr);
    case ParamType::kBoolean:
      return text == "true";
    case ParamType::kUnsigned:
      return static_cast<std::uint64_t>(std::strtoull(text.c_str(), nullptr, 10));
    default:
      return text;
  }
}

ParameterSet::Value read_value(const Section& s, const ParamSpec& p,
                               const std::filesystem::path& base) {
  const std::string key(p.name);
  switch (p.type) {
    case ParamType::kString: {
      std::string v = s.string(key);
      if (v.empty()) s.fail(key, "expected a non-empty string");
      return v;
    }
    case ParamType::kChoice:
      return s.choice(key, std::vector<std::string>(p.choices.begin(), p.choices.end()));
    case ParamType::kUnsigned: {
      // Digits only, the whole 64-bit range (a seed of `corvus eval` flies in the graph too).
      const std::string text = s.string(key);
      const std::uint64_t lo = static_cast<std::uint64_t>(p.min);
      const std::uint64_t hi = p.max > 0.0 ? static_cast<std::uint64_t>(p.max) : UINT64_MAX;
      std::uint64_t v = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (text.empty() || ec != std::errc{} || end != text.data() + text.size() || v < lo || v > hi)
        s.fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                        "], got " + config::quote(text));
      return v;
    }
    case ParamType::kPositive: {
      const double v = s.positive(key);
      if (p.max > 0.0 && v > p.max)
        s.fail(key, "expected at most " + format_double(p.max) + ", got " + format_double(v));
      if (v < p.min)
        s.fail(key, "expected at least " + format_double(p.min) + ", got " + format_double(v));
      return v;
    }
    case ParamType::kBoolean:
      return s.boolean(key);
    case ParamType::kInputFile: {
      const std::string v = s.string(key);
      if (v.empty()) s.fail(key, "expected a file path");
      const std::filesystem::path path = resolve_path(v, base);
      std::error_code ec;
      if (!std::filesystem::exists(path, ec)) s.fail(key, "no such file: " + path.string());
      if (std::filesystem::is_directory(path, ec))
        s.fail(key, "is a directory, not a file: " + path.string());
      return path.string();
    }
    case ParamType::kOutputFile: {
      const std::string v = s.string(key);
      if (v.empty()) s.fail(key, "expected a file path");
      const std::filesystem::path path = resolve_path(v, base);
      std::error_code ec;
      if (std::filesystem::is_directory(path, ec))
        s.fail(key, "is a directory, not a file: " + path.string());
      if (!std::filesystem::is_directory(path.parent_path(), ec))
        s.fail(key, "no such directory: " + path.parent_path().string());
      return path.string();
    }
    case ParamType::kAssignments: {
      std::vector<std::string> v = s.strings(key);
      for (std::size_t i = 0; i < v.size(); ++i) {
        const std::size_t eq = v[i].find('=');
        if (eq == std::string::npos || eq == 0)
          s.fail(key, "element " + std::to_string(i) + ": expected key.path=value, got " +
                          config::quote(v[i]));
      }
      return v;
    }
    case ParamType::kOutages: {
      std::vector<Outage> out;
      for (const Section& o : s.sections(key)) {
        Outage outage;
        outage.station = o.string("station");
        if (!is_ground_station(outage.station))
          o.fail("station",
                 config::quote(outage.station) + " is not one of: " + ground_station_names());
        // At most 1e9 s (31 years) each, as `corvus outage inject`: sim nanoseconds are int64.
        outage.start_s = o.number("start_s", 0.0, 1e9);
        outage.duration_s = o.number("duration_s", 1e-9, 1e9);
        o.finish();
        out.push_back(std::move(outage));
      }
      return out;
    }
    case ParamType::kCommand: {
      std::vector<std::string> v = s.strings(key);
      if (v.empty() || v.front().empty()) s.fail(key, "expected a program and its arguments");
      return v;
    }
    case ParamType::kNodeNames: {
      std::string v = s.string(key);
      for (const std::string& name : split_node_names(v)) {
        if (name.empty())
          s.fail(key, "expected node names separated by commas, got " + config::quote(v));
      }
      return v;
    }
    case ParamType::kTopicNames: {
      std::vector<std::string> v = s.strings(key);
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (dds::find_topic(v[i]) == nullptr)
          s.fail(key, "element " + std::to_string(i) + ": " + config::quote(v[i]) +
                          " is not a corvus topic");
      }
      return v;
    }
  }
  throw std::logic_error("unhandled parameter type");
}

std::string outages_flow(const std::vector<Outage>& outages) {
  YAML::Emitter out;
  out << YAML::Flow << YAML::BeginSeq;
  for (const Outage& o : outages) {
    out << YAML::BeginMap << YAML::Key << "station" << YAML::Value << o.station << YAML::Key
        << "start_s" << YAML::Value << format_double(o.start_s) << YAML::Key << "duration_s"
        << YAML::Value << format_double(o.duration_s) << YAML::EndMap;
  }
  out << YAML::EndSeq;
  return out.c_str();
}

}  // namespace

const ParamSpec* NodeKind::find(std::string_view parameter) const {
  for (const ParamSpec& p : parameters) {
    if (p.name == parameter) return &p;
  }
  return nullptr;
}

std::string NodeKind::parameter_names() const {
  std::string out;
  for (const ParamSpec& p : parameters) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

const std::vector<NodeKind>& node_kinds() {
  static const std::vector<NodeKind> kinds = build_table();
  return kinds;
}

const NodeKind* find_node_kind(std::string_view name) {
  for (const NodeKind& k : node_kinds()) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

std::string node_kind_names() {
  std::string out;
  for (const NodeKind& k : node_kinds()) out += (out.empty() ? "" : ", ") + std::string(k.name);
  return out;
}

bool is_valid_node_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  const auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (!alpha(name.front())) return false;
  for (const char c : name) {
    if (!alpha(c) && !(c >= '0' && c <= '9') && c != '_' && c != '-') return false;
  }
  return true;
}

void ParameterSet::set(const ParamSpec& spec, Value value) {
  const std::string key(spec.name);
  if (values_.count(key) == 0) order_.push_back(&spec);
  values_[key] = std::move(value);
}

const ParameterSet::Value& ParameterSet::get(std::string_view key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("no parameter '" + std::string(key) + "'");
  return it->second;
}

template <typename T>
static const T& typed(const ParameterSet::Value& v, std::string_view key) {
  if (const T* p = std::get_if<T>(&v)) return *p;
  throw std::logic_error("parameter '" + std::string(key) + "' has another type");
}

const std::string& ParameterSet::text(std::string_view key) const {
  return typed<std::string>(get(key), key);
}
std::uint64_t ParameterSet::unsigned_integer(std::string_view key) const {
  return typed<std::uint64_t>(get(key), key);
}
double ParameterSet::number(std::string_view key) const {
  return typed<double>(get(key), key);
}
bool ParameterSet::boolean(std::string_view key) const {
  return typed<bool>(get(key), key);
}
const std::vector<std::string>& ParameterSet::strings(std::string_view key) const {
  return typed<std::vector<std::string>>(get(key), key);
}
const std::vector<Outage>& ParameterSet::outages(std::string_view key) const {
  return typed<std::vector<Outage>>(get(key), key);
}

std::vector<std::string> ParameterSet::to_param_arguments() const {
  std::vector<std::string> out;
  for (const ParamSpec* spec : order_) {
    if (spec->type == ParamType::kCommand) continue;
    const std::string key(spec->name);
    const Value& v = values_.at(key);
    if (const auto* s = std::get_if<std::string>(&v)) {
      out.push_back(key + "=" + *s);
    } else if (const auto* u = std::get_if<std::uint64_t>(&v)) {
      out.push_back(key + "=" + std::to_string(*u));
    } else if (const auto* d = std::get_if<double>(&v)) {
      out.push_back(key + "=" + format_double(*d));
    } else if (const auto* b = std::get_if<bool>(&v)) {
      out.push_back(key + "=" + (*b ? "true" : "false"));
    } else if (const auto* list = std::get_if<std::vector<std::string>>(&v)) {
      for (const std::string& item : *list) out.push_back(key + "=" + item);
    } else if (const auto* o = std::get_if<std::vector<Outage>>(&v)) {
      out.push_back(key + "=" + outages_flow(*o));
    }
  }
  return out;
}

ParameterSet validate_parameters(const NodeKind& kind, const Section& own, const Section* shared,
                                 const std::filesystem::path& base_directory) {
  for (const std::string& key : own.keys()) {
    if (kind.find(key) == nullptr) {
      own.fail(key, "unknown parameter of a " + std::string(kind.name) +
                        " node (it takes: " + kind.parameter_names() + ")");
    }
  }
  ParameterSet set;
  for (const ParamSpec& p : kind.parameters) {
    const std::string key(p.name);
    const Section* source = own.has(key)                            ? &own
                            : shared != nullptr && shared->has(key) ? shared
                                                                    : nullptr;
    const bool conditional = !p.when_key.empty();
    if (conditional) {
      const bool applies = set.has(p.when_key) && set.text(p.when_key) == p.when_value;
      const std::string condition = std::string(p.when_key) + ": " + std::string(p.when_value);
      if (!applies) {
        if (source == &own) own.fail(key, "allowed only with " + condition);
        continue;  // a shared value applies only to the nodes it fits
      }
      if (source == nullptr && p.default_value.empty())
        own.fail(key, "missing required parameter (with " + condition + ")");
    }
    if (source == nullptr) {
      if (p.required) own.fail(key, "missing required parameter");
      if (!p.default_value.empty()) set.set(p, default_value(p));
      continue;
    }
    set.set(p, read_value(*source, p, base_directory));
  }
  return set;
}

NodeArguments parse_node_arguments(std::string_view kind_name,
                                   const std::vector<std::string>& args) {
  const NodeKind* kind = find_node_kind(kind_name);
  if (kind == nullptr) throw ConfigError("unknown node kind '" + std::string(kind_name) + "'");
  const std::string who =
      kind->executable.empty() ? std::string(kind->name) : std::string(kind->executable);
  NodeArguments out;
  out.name = std::string(kind->name);
  YAML::Node params(YAML::NodeType::Map);
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string option = args[i];
    std::string value;
    bool has_value = false;
    if (const std::size_t eq = option.find('=');
        option.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = option.substr(eq + 1);
      option.resize(eq);
      has_value = true;
    }
    if (option == "--check" && !has_value) {
      out.check_only = true;
      continue;
    }
    if (option != "--name" && option != "--domain-id" && option != "--profile" &&
        option != "--param") {
      throw ConfigError(who + ": " + args[i] +
                        ": unknown argument (expected --name, --domain-id, --profile, --param, "
                        "--check)");
    }
    if (!has_value) {
      if (i + 1 >= args.size()) throw ConfigError(who + ": " + option + ": missing its value");
      value = args[++i];
    }
    if (option == "--name") {
      if (!is_valid_node_name(value))
        throw ConfigError(who + ": --name " + value +
                          ": expected a letter, then letters, digits, '_' or '-'");
      out.name = value;
    } else if (option == "--domain-id") {
      int id = -1;
      const auto r = std::from_chars(value.data(), value.data() + value.size(), id);
      if (r.ec != std::errc() || r.ptr != value.data() + value.size() || id < 0 ||
          id > kMaxDomainId) {
        throw ConfigError(who + ": --domain-id " + value + ": expected an integer in [0, " +
                          std::to_string(kMaxDomainId) + "]");
      }
      out.domain_id = id;
    } else if (option == "--profile") {
      out.profile = value;
    } else {
      const std::size_t eq = value.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ConfigError(who + " --param " + value + ": expected key=value");
      const std::string key = value.substr(0, eq);
      const std::string text = value.substr(eq + 1);
      const ParamSpec* spec = kind->find(key);
      if (spec == nullptr || spec->type == ParamType::kCommand) {
        throw ConfigError(who + " --param " + key + ": unknown parameter of a " +
                          std::string(kind->name) + " node (it takes: " + kind->parameter_names() +
                          ")");
      }
      const bool list = spec->type == ParamType::kAssignments;
      if (!list && params[key]) throw ConfigError(who + " --param " + key + ": given twice");
      if (list) {
        params[key].push_back(text);
      } else if (spec->type == ParamType::kOutages) {
        params[key] = config::parse_yaml(text, who + " --param " + key);
      } else {
        params[key] = text;
      }
    }
  }
  YAML::Emitter emitter;
  emitter << params;
  const config::Document doc = config::Document::parse(emitter.c_str(), who + " --param");
  const Section section(doc, doc.root(), "");
  out.parameters = validate_parameters(*kind, section, nullptr, std::filesystem::current_path());
  return out;
}

namespace {
// A station of the small_body DSN model (sim/small_body/dsn.hpp) as launch files name it.
std::string station_key(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower;
}
}  // namespace

bool is_ground_station(std::string_view name) {
  if (name == "all") return true;
  for (const auto& station : sim::small_body::dsn_stations)
    if (station_key(station.name) == name) return true;
  return false;
}

std::string ground_station_names() {
  std::string out;
  for (const auto& station : sim::small_body::dsn_stations) out += station_key(station.name) + ", ";
  return out + "all";
}

std::vector<std::string> split_node_names(std::string_view text) {
  std::vector<std::string> names;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    names.emplace_back(
        text.substr(begin, comma == std::string_view::npos ? text.npos : comma - begin));
    if (comma == std::string_view::npos) return names;
    begin = comma + 1;
  }
}

}  // namespace corvus::launch
