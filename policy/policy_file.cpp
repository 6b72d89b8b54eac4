// The policy file: one YAML document per trained policy, human-readable and self-describing.
//
// Layout (keys appear, and are read, in this order):
//
//   # corvus policy file (format 1) ...
//   corvus_policy: 1                    # format version; checked before anything else
//   scenario: "earth_imaging"
//   code_version: "v0.1-12-gabc1234"
//   steps_trained: 2000000
//   seed: 7                             # unsigned 64-bit
//   evaluation_score: .nan              # .nan = not evaluated; otherwise a finite number
//   observation:
//     names: ["battery_soc", "sun_angle", ...]
//     normalization: {mean: [...], var: [...], count: 1e6, epsilon: 1e-08, clip: 10}
//   action:
//     head: categorical                 # or gaussian
//     names: ["idle", "image", ...]
//   network:
//     observation_size: 12
//     action_size: 4
//     hidden: [96, 96]                  # may be empty (linear policy)
//     activation: tanh                  # or relu
//     actor: |                          # mlp_parameter_count(obs, hidden, action_size) weights
//       0x1.8p+1 -0x1.999999999999ap-4 0x0p+0 -0x0p+0
//       ...
//     critic: |                         # mlp_parameter_count(obs, hidden, 1) weights
//       ...
//     log_std: ""                       # action_size weights (gaussian), none (categorical)
//   training_config: |                  # the training config (YAML text), verbatim
//     ...
//   checkpoint:                         # only in checkpoints
//     vectors: {"adam_m": {size: 1234, values: "<weights>"}}
//     text: {"rng": "..."}
//   end_of_policy_file: true            # written last: a file cut short lacks it
//
// Exactness: weights (network and checkpoint vectors) are whitespace-separated C99 hexadecimal
// floats (as printf "%a" writes and strtod / Python float.fromhex read), one exact encoding of each
// IEEE double including -0 and denormals; the parameter layout is that of network_spec.hpp.
// Other numbers (normalisation, count, epsilon, clip, evaluation_score) are the shortest decimal
// that reads back to the same double (std::to_chars), read with std::from_chars (hex is accepted
// there too). Both conversions are locale-independent. Strings are double-quoted YAML; multi-line
// text is a literal block when that reads back exactly, else a double-quoted string.
//
// Loading is strict: every error is one config::ConfigError line "<path>: <field>: <problem>".
// Saving builds the text, loads it back through the same reader and compares every field bit for
// bit before anything is written, so a file that load would refuse (or read differently) is never
// written; the write itself is whole-file-or-nothing (write_file_atomically).
#include "policy/policy_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "sim/base/atomic_file.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::policy {
namespace {

constexpr std::string_view kVersionKey = "corvus_policy";
constexpr std::string_view kEndKey = "end_of_policy_file";
constexpr int kWeightsPerLine = 4;
constexpr long long kMaxSize = 1'000'000;  // any one layer width / observation / action size

// ---------------------------------------------------------------------------------------------
// Text helpers

/// 'text' with control characters escaped (messages stay on one line), cut at 80 characters.
std::string in_quotes(std::string_view text) {
  return config::quote(text);
}

std::string index_field(std::string_view key, std::size_t i) {
  return std::string(key) + "[" + std::to_string(i) + "]";
}

std::string shortest_decimal(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

/// C99 hexadecimal float ("%a" style, e.g. -0x1.8p+1), exact and locale-independent.
std::string hex_float(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::hex);
  std::string digits(buf, result.ptr);
  if (!std::isfinite(v)) return digits;  // "nan", "inf", "-inf": refused when read back
  if (digits.front() == '-') return "-0x" + digits.substr(1);
  return "0x" + digits;
}

enum class NumberStatus { ok, not_a_number, out_of_range, not_finite };

struct ParsedNumber {
  NumberStatus status = NumberStatus::not_a_number;
  double value = 0.0;
};

/// Reads one number: decimal or C99 hex float, optional sign, the whole token. Spellings of NaN or
/// infinity (C's "nan"/"inf" or YAML's ".nan"/".inf") come back as not_finite.
ParsedNumber parse_number(std::string_view token) {
  std::string_view s = token;
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == ".nan" || lower == ".inf" || lower == "nan" || lower == "inf" ||
      lower == "infinity") {
    return {NumberStatus::not_finite, 0.0};
  }
  auto format = std::chars_format::general;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    format = std::chars_format::hex;
  }
  if (s.empty() || s.front() == '-' || s.front() == '+') return {};
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v, format);
  if (ec == std::errc::result_out_of_range) return {NumberStatus::out_of_range, 0.0};
  if (ec != std::errc{} || ptr != s.data() + s.size()) return {};
  if (!std::isfinite(v)) return {NumberStatus::not_finite, 0.0};
  return {NumberStatus::ok, negative ? -v : v};
}

/// The number in `token`, or a failure of `section.field` naming it.
double finite_number(const config::Section& section, const std::string& field,
                     std::string_view token) {
  const ParsedNumber n = parse_number(token);
  switch (n.status) {
    case NumberStatus::ok:
      return n.value;
    case NumberStatus::not_finite:
      section.fail(field, in_quotes(token) + " is not finite");
    case NumberStatus::out_of_range:
      section.fail(field, in_quotes(token) + " is outside the range of a double");
    case NumberStatus::not_a_number:
      break;
  }
  section.fail(field, "expected a number, got " + in_quotes(token));
}

/// Whitespace-separated tokens of a weights block.
std::vector<std::string_view> split_tokens(std::string_view text) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  const auto is_space = [](char c) {
    return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
  };
  while (i < text.size()) {
    while (i < text.size() && is_space(text[i])) ++i;
    const std::size_t start = i;
    while (i < text.size() && !is_space(text[i])) ++i;
    if (i > start) tokens.push_back(text.substr(start, i - start));
  }
  return tokens;
}

std::string encode_weights(const Eigen::VectorXd& v) {
  std::string out;
  out.reserve(static_cast<std::size_t>(v.size()) * 24);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out += hex_float(v[i]);
    if (i + 1 < v.size()) out += (i + 1) % kWeightsPerLine == 0 ? '\n' : ' ';
  }
  return out;
}

std::string describe_sizes(long long observation_size, const std::vector<int>& hidden,
                           long long outputs) {
  std::string h;
  for (const int w : hidden) h += (h.empty() ? "" : ", ") + std::to_string(w);
  return "observation_size " + std::to_string(observation_size) + ", hidden [" + h + "], " +
         std::to_string(outputs) + " output" + (outputs == 1 ? "" : "s");
}

/// Reads `section.key` as exactly `expected` finite weights; `why` explains the expected count.
Eigen::VectorXd decode_weights(const config::Section& section, std::string_view key,
                               long long expected, const std::string& why) {
  const std::string text = section.string(key);
  const std::vector<std::string_view> tokens = split_tokens(text);
  const auto found = static_cast<long long>(tokens.size());
  if (found != expected) {
    section.fail(key, "expected " + std::to_string(expected) + " weights (" + why +
                          "), the file has " + std::to_string(found) +
                          (found < expected ? " (is the file truncated?)" : ""));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(expected));
  for (std::size_t i = 0; i < tokens.size(); ++i)
    out[static_cast<Eigen::Index>(i)] = finite_number(section, index_field(key, i), tokens[i]);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Writing

/// Emits `text` as a literal block when that reads back exactly (readable multi-line text),
/// otherwise double-quoted (exact for any valid UTF-8). A literal block ("|", clip chomping) adds
/// one final newline, so a text ending in one is written without it.
void emit_text(YAML::Emitter& out, const std::string& text) {
  if (text.size() > 1 && text.back() == '\n') {
    const std::string body = text.substr(0, text.size() - 1);
    // Probe in the same setting as in the file: nested, and followed by another key.
    YAML::Emitter probe;
    probe << YAML::BeginMap << YAML::Key << "a" << YAML::Value << YAML::BeginMap << YAML::Key << "t"
          << YAML::Value << YAML::Literal << body << YAML::EndMap << YAML::Key << "z" << YAML::Value
          << 0 << YAML::EndMap;
    if (probe.good()) {
      try {
        const YAML::Node back = config::parse_yaml(probe.c_str(), "literal block probe");
        if (back["a"]["t"].IsScalar() && back["a"]["t"].Scalar() == text) {
          out << YAML::Literal << body;
          return;
        }
      } catch (const config::ConfigError&) {
        // fall through to the double-quoted form
      }
    }
  }
  out << YAML::DoubleQuoted << text;
}

void emit_weights(YAML::Emitter& out, const Eigen::VectorXd& v) {
  if (v.size() == 0) {
    out << YAML::DoubleQuoted << "";
  } else {
    out << YAML::Literal << encode_weights(v);
  }
}

void emit_names(YAML::Emitter& out, const std::vector<std::string>& names) {
  out << YAML::Flow << YAML::BeginSeq;
  for (const auto& n : names) out << YAML::DoubleQuoted << n;
  out << YAML::EndSeq;
}

void emit_numbers(YAML::Emitter& out, const Eigen::VectorXd& v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < v.size(); ++i) out << shortest_decimal(v[i]);
  out << YAML::EndSeq;
}

std::string head_name(ActionHead head) {
  return head == ActionHead::gaussian ? "gaussian" : "categorical";
}

std::string activation_name(Activation activation) {
  return activation == Activation::relu ? "relu" : "tanh";
}

std::string format_policy(const PolicyFile& p, const std::string& path) {
  const NetworkSpec& spec = p.network.spec;
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << std::string(kVersionKey) << YAML::Value << policy_file_format_version;
  out << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted << p.scenario;
  out << YAML::Key << "code_version" << YAML::Value << YAML::DoubleQuoted << p.code_version;
  out << YAML::Key << "steps_trained" << YAML::Value << p.steps_trained;
  out << YAML::Key << "seed" << YAML::Value << std::to_string(p.seed);
  out << YAML::Key << "evaluation_score" << YAML::Value
      << (std::isnan(p.evaluation_score) ? std::string(".nan")
                                         : shortest_decimal(p.evaluation_score));

  out << YAML::Key << "observation" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "names" << YAML::Value;
  emit_names(out, p.observation_names);
  out << YAML::Key << "normalization" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "mean" << YAML::Value;
  emit_numbers(out, p.normalization.mean);
  out << YAML::Key << "var" << YAML::Value;
  emit_numbers(out, p.normalization.var);
  out << YAML::Key << "count" << YAML::Value << shortest_decimal(p.normalization.count);
  out << YAML::Key << "epsilon" << YAML::Value << shortest_decimal(p.normalization.epsilon);
  out << YAML::Key << "clip" << YAML::Value << shortest_decimal(p.normalization.clip);
  out << YAML::EndMap << YAML::EndMap;

  out << YAML::Key << "action" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "head" << YAML::Value << head_name(spec.head);
  out << YAML::Key << "names" << YAML::Value;
  emit_names(out, p.action_names);
  out << YAML::EndMap;

  out << YAML::Key << "network" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "observation_size" << YAML::Value << spec.observation_size;
  out << YAML::Key << "action_size" << YAML::Value << spec.action_size;
  out << YAML::Key << "hidden" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const int h : spec.hidden) out << h;
  out << YAML::EndSeq;
  out << YAML::Key << "activation" << YAML::Value << activation_name(spec.activation);
  out << YAML::Key << "actor" << YAML::Value;
  emit_weights(out, p.network.actor);
  out << YAML::Key << "critic" << YAML::Value;
  emit_weights(out, p.network.critic);
  out << YAML::Key << "log_std" << YAML::Value;
  emit_weights(out, p.network.log_std);
  out << YAML::EndMap;

  out << YAML::Key << "training_config" << YAML::Value;
  emit_text(out, p.training_config);

  if (!p.state_vectors.empty() || !p.state_text.empty()) {
    out << YAML::Key << "checkpoint" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "vectors" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, v] : p.state_vectors) {
      out << YAML::Key << YAML::DoubleQuoted << name << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "size" << YAML::Value << static_cast<long long>(v.size());
      out << YAML::Key << "values" << YAML::Value;
      emit_weights(out, v);
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
    out << YAML::Key << "text" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, text] : p.state_text) {
      out << YAML::Key << YAML::DoubleQuoted << name << YAML::Value;
      emit_text(out, text);
    }
    out << YAML::EndMap << YAML::EndMap;
  }

  out << YAML::Key << std::string(kEndKey) << YAML::Value << true;
  out << YAML::EndMap;
  if (!out.good())
    throw std::runtime_error(path + ": cannot format the policy: " + out.GetLastError());
  return "# corvus policy file (format " + std::to_string(policy_file_format_version) +
         "): a trained policy and everything needed to fly it.\n"
         "# Weights: whitespace-separated C99 hexadecimal floats (exact), in the parameter layout\n"
         "# of policy/network/network_spec.hpp. Other numbers: shortest exact decimals.\n" +
         std::string(out.c_str()) + "\n";
}

// ---------------------------------------------------------------------------------------------
// Reading

/// Refuses non-scalar and repeated mapping keys anywhere (yaml-cpp keeps both of a repeated key
/// and lookups would silently see only the first).
void check_keys(const YAML::Node& node, const std::string& source, const std::string& path) {
  const auto where = [&](const std::string& p) {
    return source + ": " + (p.empty() ? "<root>" : p);
  };
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        throw config::ConfigError(where(path) + ": a key is not a plain string");
      const std::string key = kv.first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second) throw config::ConfigError(where(child) + ": duplicate key");
      check_keys(kv.second, source, child);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) check_keys(node[i], source, index_field(path, i));
  }
}

long long integer_value(const config::Section& section, const std::string& field,
                        std::string_view token, long long min, long long max) {
  long long v = 0;
  const char* end = token.data() + token.size();
  const char* begin = token.data();
  if (!token.empty() && token.front() == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec != std::errc{} || ptr != end || begin == end)
    section.fail(field, "expected an integer, got " + in_quotes(token));
  if (v < min || v > max) {
    section.fail(field, std::to_string(v) + (min == 1 && v < 1 ? " must be positive" : "") +
                            " (allowed " + std::to_string(min) + " to " + std::to_string(max) +
                            ")");
  }
  return v;
}

/// Names: non-empty, unique.
std::vector<std::string> read_names(const config::Section& section, std::string_view key) {
  std::vector<std::string> names = section.strings(key);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) section.fail(index_field(key, i), "empty name");
    for (std::size_t j = 0; j < i; ++j) {
      if (names[j] == names[i]) {
        section.fail(index_field(key, i), "duplicate name " + in_quotes(names[i]) + " (also at [" +
                                              std::to_string(j) + "])");
      }
    }
  }
  return names;
}

/// A list of `size` finite numbers; `why` explains the size.
Eigen::VectorXd read_numbers(const config::Section& section, std::string_view key, std::size_t size,
                             const std::string& why) {
  const std::vector<std::string> tokens = section.strings(key);
  if (tokens.size() != size) {
    section.fail(key, "expected " + std::to_string(size) + " numbers (" + why + "), the file has " +
                          std::to_string(tokens.size()));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(size));
  for (std::size_t i = 0; i < size; ++i)
    out[static_cast<Eigen::Index>(i)] = finite_number(section, index_field(key, i), tokens[i]);
  return out;
}

double read_number(const config::Section& section, std::string_view key) {
  return finite_number(section, std::string(key), section.string(key));
}

/// parameter count of an MLP, in 64 bits (sizes are bounded, so no overflow).
long long parameter_count(long long inputs, const std::vector<int>& hidden, long long outputs) {
  long long count = 0;
  long long n_in = inputs;
  for (const int h : hidden) {
    count += h * n_in + h;
    n_in = h;
  }
  return count + outputs * n_in + outputs;
}

void read_normalization(const config::Section& obs, std::size_t size, ObservationNormalization& n) {
  const config::Section s = obs.section("normalization");
  const std::string why = "one per observation name";
  n.mean = read_numbers(s, "mean", size, why);
  n.var = read_numbers(s, "var", size, why);
  n.count = read_number(s, "count");
  if (n.count < 0.0) s.fail("count", shortest_decimal(n.count) + " is negative");
  n.epsilon = read_number(s, "epsilon");
  if (n.epsilon < 0.0) s.fail("epsilon", shortest_decimal(n.epsilon) + " is negative");
  n.clip = read_number(s, "clip");
  if (!(n.clip > 0.0)) s.fail("clip", shortest_decimal(n.clip) + " must be positive");
  for (Eigen::Index i = 0; i < n.var.size(); ++i) {
    const auto field = index_field("var", static_cast<std::size_t>(i));
    if (n.var[i] < 0.0) s.fail(field, shortest_decimal(n.var[i]) + " is negative");
    if (!(n.var[i] + n.epsilon > 0.0))
      s.fail(field, "var + epsilon is zero: normalisation would divide by zero");
  }
  s.finish();
}

void read_checkpoint(const config::Section& root, PolicyFile& p) {
  const config::Section c = root.section("checkpoint");
  const config::Section vectors = c.section("vectors");
  for (const std::string& name : vectors.keys()) {
    const config::Section v = vectors.section(name);
    const long long size =
        integer_value(v, "size", v.string("size"), 0, std::numeric_limits<int>::max());
    p.state_vectors[name] = decode_weights(v, "values", size, "its size");
    v.finish();
  }
  vectors.finish();
  const config::Section text = c.section("text");
  for (const std::string& name : text.keys()) p.state_text[name] = text.string(name);
  text.finish();
  c.finish();
}

PolicyFile parse_policy(const config::Document& doc) {
  check_keys(doc.root(), doc.source(), "");
  const config::Section root(doc, doc.root(), "");
  PolicyFile p;

  // The version first: a newer file may have any layout.
  if (!root.has(kVersionKey))
    root.fail(kVersionKey, "missing: this is not a corvus policy file (no format version)");
  const std::string version_text = root.string(kVersionKey);
  const long long version =
      integer_value(root, std::string(kVersionKey), version_text, LLONG_MIN, LLONG_MAX);
  if (version != policy_file_format_version) {
    root.fail(kVersionKey, "format version " + std::to_string(version) +
                               " is not supported (this build reads version " +
                               std::to_string(policy_file_format_version) + ")");
  }

  p.scenario = root.string("scenario");
  if (p.scenario.empty()) root.fail("scenario", "empty scenario name");
  p.code_version = root.string("code_version");
  p.steps_trained =
      integer_value(root, "steps_trained", root.string("steps_trained"), 0, LLONG_MAX);
  {
    const std::string seed = root.string("seed");
    const auto [ptr, ec] = std::from_chars(seed.data(), seed.data() + seed.size(), p.seed);
    if (ec != std::errc{} || ptr != seed.data() + seed.size() || seed.empty())
      root.fail("seed", "expected an unsigned 64-bit integer, got " + in_quotes(seed));
  }
  {
    const std::string score = root.string("evaluation_score");
    const ParsedNumber n = parse_number(score);
    if (score == ".nan" || score == ".NaN" || score == ".NAN") {
      p.evaluation_score = std::numeric_limits<double>::quiet_NaN();
    } else if (n.status == NumberStatus::ok) {
      p.evaluation_score = n.value;
    } else {
      root.fail("evaluation_score",
                "expected a finite number or .nan (not evaluated), got " + in_quotes(score));
    }
  }

  const config::Section obs = root.section("observation");
  p.observation_names = read_names(obs, "names");
  read_normalization(obs, p.observation_names.size(), p.normalization);
  obs.finish();

  const config::Section action = root.section("action");
  NetworkSpec& spec = p.network.spec;
  spec.head = action.choice("head", {"categorical", "gaussian"}) == "gaussian"
                  ? ActionHead::gaussian
                  : ActionHead::categorical;
  p.action_names = read_names(action, "names");
  action.finish();

  const config::Section net = root.section("network");
  spec.observation_size = static_cast<int>(
      integer_value(net, "observation_size", net.string("observation_size"), 1, kMaxSize));
  spec.action_size =
      static_cast<int>(integer_value(net, "action_size", net.string("action_size"), 1, kMaxSize));
  {
    const std::vector<std::string> hidden = net.strings("hidden");
    for (std::size_t i = 0; i < hidden.size(); ++i) {
      spec.hidden.push_back(
          static_cast<int>(integer_value(net, index_field("hidden", i), hidden[i], 1, kMaxSize)));
    }
  }
  spec.activation =
      net.choice("activation", {"tanh", "relu"}) == "relu" ? Activation::relu : Activation::tanh;
  if (p.observation_names.size() != static_cast<std::size_t>(spec.observation_size)) {
    obs.fail("names", std::to_string(p.observation_names.size()) +
                          " names, but network.observation_size is " +
                          std::to_string(spec.observation_size));
  }
  if (p.action_names.size() != static_cast<std::size_t>(spec.action_size)) {
    action.fail("names", std::to_string(p.action_names.size()) +
                             " names, but network.action_size is " +
                             std::to_string(spec.action_size));
  }
  const long long actor_count =
      parameter_count(spec.observation_size, spec.hidden, spec.action_size);
  const long long critic_count = parameter_count(spec.observation_size, spec.hidden, 1);
  if (actor_count > std::numeric_limits<int>::max())
    net.fail("hidden", "the actor would have " + std::to_string(actor_count) + " parameters");
  p.network.actor =
      decode_weights(net, "actor", actor_count,
                     describe_sizes(spec.observation_size, spec.hidden, spec.action_size));
  p.network.critic = decode_weights(net, "critic", critic_count,
                                    describe_sizes(spec.observation_size, spec.hidden, 1));
  p.network.log_std =
      spec.head == ActionHead::gaussian
          ? decode_weights(net, "log_std", spec.action_size, "one per action dimension")
          : decode_weights(net, "log_std", 0, "a categorical head has no log-std");
  net.finish();

  p.training_config = root.string("training_config");
  if (root.has("checkpoint")) read_checkpoint(root, p);

  if (!root.has(kEndKey))
    root.fail(kEndKey, "missing: the file is truncated (this key is written last)");
  if (root.string(kEndKey) != "true") root.fail(kEndKey, "expected true (is the file truncated?)");
  root.finish();
  return p;
}

PolicyFile parse_policy_text(const std::string& text, const std::string& source) {
  const config::Document doc = config::Document::parse(text, source);
  try {
    return parse_policy(doc);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(source + ": unreadable YAML: " + e.msg);
  }
}

// ---------------------------------------------------------------------------------------------
// Exact comparison (for the save-time read-back check)

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  return a.size() == 0 ||
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

/// The first field that differs, or nothing.
std::optional<std::string> first_difference(const PolicyFile& a, const PolicyFile& b) {
  const NetworkSpec& sa = a.network.spec;
  const NetworkSpec& sb = b.network.spec;
  const std::pair<bool, const char*> checks[] = {
      {a.scenario == b.scenario, "scenario"},
      {a.code_version == b.code_version, "code_version"},
      {a.steps_trained == b.steps_trained, "steps_trained"},
      {a.seed == b.seed, "seed"},
      {(std::isnan(a.evaluation_score) && std::isnan(b.evaluation_score)) ||
           same_bits(a.evaluation_score, b.evaluation_score),
       "evaluation_score"},
      {a.observation_names == b.observation_names, "observation.names"},
      {same_bits(a.normalization.mean, b.normalization.mean), "observation.normalization.mean"},
      {same_bits(a.normalization.var, b.normalization.var), "observation.normalization.var"},
      {same_bits(a.normalization.count, b.normalization.count), "observation.normalization.count"},
      {same_bits(a.normalization.epsilon, b.normalization.epsilon),
       "observation.normalization.epsilon"},
      {same_bits(a.normalization.clip, b.normalization.clip), "observation.normalization.clip"},
      {sa.head == sb.head, "action.head"},
      {a.action_names == b.action_names, "action.names"},
      {sa.observation_size == sb.observation_size, "network.observation_size"},
      {sa.action_size == sb.action_size, "network.action_size"},
      {sa.hidden == sb.hidden, "network.hidden"},
      {sa.activation == sb.activation, "network.activation"},
      {same_bits(a.network.actor, b.network.actor), "network.actor"},
      {same_bits(a.network.critic, b.network.critic), "network.critic"},
      {same_bits(a.network.log_std, b.network.log_std), "network.log_std"},
      {a.training_config == b.training_config, "training_config"},
      {a.state_text == b.state_text, "checkpoint.text"},
  };
  for (const auto& [same, field] : checks)
    if (!same) return std::string(field);
  if (a.state_vectors.size() != b.state_vectors.size()) return "checkpoint.vectors";
  for (const auto& [name, v] : a.state_vectors) {
    const auto it = b.state_vectors.find(name);
    if (it == b.state_vectors.end() || !same_bits(v, it->second))
      return "checkpoint.vectors." + name;
  }
  return std::nullopt;
}

void check_names(const std::string& path, const std::string& field,
                 std::span<const std::string> expected, const std::vector<std::string>& in_file) {
  const auto fail = [&](const std::string& f, const std::string& problem) {
    throw config::ConfigError(path + ": " + f + ": " + problem);
  };
  const std::string counts = expected.size() == in_file.size()
                                 ? ""
                                 : " (expected " + std::to_string(expected.size()) +
                                       " names, the file has " + std::to_string(in_file.size()) +
                                       ")";
  const std::size_t common = std::min(expected.size(), in_file.size());
  for (std::size_t i = 0; i < common; ++i) {
    if (expected[i] == in_file[i]) continue;
    std::string hint;
    const auto at = std::find(in_file.begin(), in_file.end(), expected[i]);
    if (at != in_file.end()) {
      hint = "; the file has " + in_quotes(expected[i]) + " at [" +
             std::to_string(at - in_file.begin()) + "] (different order)";
    }
    fail(index_field(field, i), "expected " + in_quotes(expected[i]) + ", the file has " +
                                    in_quotes(in_file[i]) + hint + counts);
  }
  if (expected.size() > in_file.size()) {
    fail(field, "expected " + std::to_string(expected.size()) + " names, the file has " +
                    std::to_string(in_file.size()) +
                    " (first missing: " + in_quotes(expected[in_file.size()]) + ")");
  }
  if (expected.size() < in_file.size()) {
    fail(field, "expected " + std::to_string(expected.size()) + " names, the file has " +
                    std::to_string(in_file.size()) +
                    " (first extra: " + in_quotes(in_file[expected.size()]) + ")");
  }
}

}  // namespace

void save_policy_file(const PolicyFile& policy, const std::string& path) {
  const std::string text = format_policy(policy, path);
  // Read the text back through the loader: never write what load would refuse or read otherwise.
  PolicyFile back;
  try {
    back = parse_policy_text(text, path);
  } catch (const config::ConfigError& e) {
    throw config::ConfigError(std::string(e.what()) + " (not saved)");
  }
  if (const auto field = first_difference(policy, back)) {
    throw config::ConfigError(
        path + ": " + *field +
        ": would not read back exactly (not saved; is a string valid UTF-8?)");
  }
  write_file_atomically(path, text);
}

PolicyFile load_policy_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw config::ConfigError(path + ": is a directory, not a policy file");
  const config::Document doc = config::Document::load_file(path);
  try {
    return parse_policy(doc);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(path + ": unreadable YAML: " + e.msg);
  }
}

void check_policy_matches(const PolicyFile& policy, const std::string& path,
                          std::string_view scenario, std::span<const std::string> observation_names,
                          std::span<const std::string> action_names, ActionHead head) {
  if (policy.scenario != scenario) {
    throw config::ConfigError(path + ": scenario: expected " + in_quotes(scenario) +
                              ", the file has " + in_quotes(policy.scenario));
  }
  check_names(path, "observation.names", observation_names, policy.observation_names);
  if (policy.network.spec.head != head) {
    throw config::ConfigError(path + ": action.head: expected " + in_quotes(head_name(head)) +
                              ", the file has " + in_quotes(head_name(policy.network.spec.head)));
  }
  check_names(path, "action.names", action_names, policy.action_names);
}

}  // namespace corvus::policy
