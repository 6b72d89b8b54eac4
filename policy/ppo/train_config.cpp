#include "policy/ppo/train_config.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <limits>
#include <sstream>

#include "sim/config/yaml_config.hpp"

namespace corvus::policy {
namespace {

constexpr int max_count = 1 << 20;  // a sanity bound on every size (envs, steps, epochs, widths)

/// Shortest text that reads back to exactly `v` (std::to_chars round trip).
std::string exact(double v) {
  std::array<char, 64> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v);
  std::string text(buffer.data(), end);
  // Keep YAML reading it as a float, not an integer.
  if (text.find_first_of(".en") == std::string::npos) text += ".0";
  return text;
}

/// A double-quoted YAML scalar.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

const char* yes_no(bool b) {
  return b ? "true" : "false";
}

int size_key(const config::Section& s, std::string_view key, int fallback) {
  if (!s.has(key)) return fallback;
  return static_cast<int>(s.integer(key, 1, max_count));
}

bool bool_key(const config::Section& s, std::string_view key, bool fallback) {
  return s.has(key) ? s.boolean(key) : fallback;
}

double range_key(const config::Section& s, std::string_view key, double fallback, double min,
                 double max) {
  return s.has(key) ? s.number(key, min, max) : fallback;
}

double positive_key(const config::Section& s, std::string_view key, double fallback) {
  return s.has(key) ? s.positive(key) : fallback;
}

}  // namespace

double ParameterSchedule::value_at(double progress) const {
  if (progress <= start_fraction) return start;
  if (progress >= end_fraction) return end;
  const double f = (progress - start_fraction) / (end_fraction - start_fraction);
  return start + f * (end - start);
}

TrainConfig parse_train_config(const config::Document& document,
                               const std::vector<std::string>& known_scenarios) {
  const config::Section root(document, document.root(), "");
  TrainConfig c;
  c.source = document.source();

  c.scenario = root.choice("scenario", known_scenarios);
  if (root.has("scenario_overrides")) {
    c.scenario_overrides = root.strings("scenario_overrides");
    for (std::size_t i = 0; i < c.scenario_overrides.size(); ++i) {
      const std::string& o = c.scenario_overrides[i];
      const std::size_t eq = o.find('=');
      if (eq == std::string::npos || eq == 0)
        root.fail("scenario_overrides", "element " + std::to_string(i) + " " + config::quote(o) +
                                            " is not key.path=value");
    }
  }
  c.shield = bool_key(root, "shield", c.shield);

  c.total_steps = root.integer("total_steps", 1, std::numeric_limits<long long>::max() / 2);
  c.num_envs = size_key(root, "num_envs", c.num_envs);
  c.rollout_steps = size_key(root, "rollout_steps", c.rollout_steps);
  if (static_cast<long long>(c.num_envs) * c.rollout_steps > max_count)
    root.fail("rollout_steps",
              "num_envs x rollout_steps = " +
                  std::to_string(static_cast<long long>(c.num_envs) * c.rollout_steps) +
                  " exceeds " + std::to_string(max_count));
  c.epochs = size_key(root, "epochs", c.epochs);
  c.num_minibatches = size_key(root, "num_minibatches", c.num_minibatches);
  if (c.batch_size() % c.num_minibatches != 0) {
    root.fail("num_minibatches", std::to_string(c.num_minibatches) +
                                     " does not divide the batch num_envs x rollout_steps = " +
                                     std::to_string(c.batch_size()));
  }
  if (c.total_steps < c.batch_size()) {
    root.fail("total_steps", std::to_string(c.total_steps) +
                                 " is less than one batch (num_envs x rollout_steps = " +
                                 std::to_string(c.batch_size()) + ")");
  }

  c.learning_rate = positive_key(root, "learning_rate", c.learning_rate);
  c.anneal_learning_rate = bool_key(root, "anneal_learning_rate", c.anneal_learning_rate);
  c.clip_range = positive_key(root, "clip_range", c.clip_range);
  c.anneal_clip_range = bool_key(root, "anneal_clip_range", c.anneal_clip_range);
  c.value_clip_range = range_key(root, "value_clip_range", c.value_clip_range, 0.0, 1e6);
  c.gamma = range_key(root, "gamma", c.gamma, 0.0, 1.0);
  c.gae_lambda = range_key(root, "gae_lambda", c.gae_lambda, 0.0, 1.0);
  c.entropy_coef = range_key(root, "entropy_coef", c.entropy_coef, 0.0, 1e6);
  c.value_coef = range_key(root, "value_coef", c.value_coef, 0.0, 1e6);
  c.max_grad_norm = positive_key(root, "max_grad_norm", c.max_grad_norm);
  c.normalize_advantages = bool_key(root, "normalize_advantages", c.normalize_advantages);

  c.normalize_observations = bool_key(root, "normalize_observations", c.normalize_observations);
  c.observation_clip = positive_key(root, "observation_clip", c.observation_clip);
  c.reward_scaling = bool_key(root, "reward_scaling", c.reward_scaling);
  c.reward_clip = positive_key(root, "reward_clip", c.reward_clip);

  if (root.has("network")) {
    const config::Section net = root.section("network");
    if (net.has("hidden")) {
      const std::vector<std::string> widths = net.strings("hidden");
      if (widths.empty()) net.fail("hidden", "expected a non-empty list of layer widths");
      c.hidden.clear();
      for (std::size_t i = 0; i < widths.size(); ++i) {
        const std::string& w = widths[i];
        int width = 0;
        const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), width);
        if (ec != std::errc() || end != w.data() + w.size() || width < 1 || width > 65536)
          net.fail("hidden", "element " + std::to_string(i) + " " + config::quote(w) +
                                 " is not a layer width (an integer in [1, 65536])");
        c.hidden.push_back(width);
      }
    }
    if (net.has("activation"))
      c.activation = net.choice("activation", {"tanh", "relu"}) == "relu" ? Activation::relu
                                                                          : Activation::tanh;
    c.initial_log_std = range_key(net, "initial_log_std", c.initial_log_std, -20.0, 5.0);
    net.finish();
  }

  if (root.has("schedules")) {
    const std::vector<config::Section> items = root.sections("schedules");
    for (const config::Section& s : items) {
      ParameterSchedule p;
      p.parameter = s.string("parameter");
      if (p.parameter.empty()) s.fail("parameter", "must not be empty");
      for (const ParameterSchedule& q : c.schedules)
        if (q.parameter == p.parameter)
          s.fail("parameter", config::quote(p.parameter) + " is scheduled twice");
      p.start = s.number("start");
      p.end = s.number("end");
      p.start_fraction = range_key(s, "start_fraction", 0.0, 0.0, 1.0);
      p.end_fraction = range_key(s, "end_fraction", 1.0, 0.0, 1.0);
      if (!(p.end_fraction > p.start_fraction))
        s.fail("end_fraction", "must be greater than start_fraction");
      s.finish();
      c.schedules.push_back(std::move(p));
    }
  }

  if (root.has("checkpoint_every_updates"))
    c.checkpoint_every_updates =
        static_cast<int>(root.integer("checkpoint_every_updates", 0, max_count));
  c.log_every_updates = size_key(root, "log_every_updates", c.log_every_updates);

  root.finish();
  return c;
}

TrainConfig load_train_config(const std::string& path,
                              const std::vector<std::string>& known_scenarios) {
  return parse_train_config(config::Document::load_file(path), known_scenarios);
}

TrainConfig parse_train_config_text(const std::string& text, const std::string& source,
                                    const std::vector<std::string>& known_scenarios) {
  return parse_train_config(config::Document::parse(text, source), known_scenarios);
}

std::string train_config_yaml(const TrainConfig& c) {
  std::ostringstream y;
  y << "scenario: " << quoted(c.scenario) << "\n";
  y << "scenario_overrides: [";
  for (std::size_t i = 0; i < c.scenario_overrides.size(); ++i)
    y << (i ? ", " : "") << quoted(c.scenario_overrides[i]);
  y << "]\n";
  y << "shield: " << yes_no(c.shield) << "\n";
  y << "total_steps: " << c.total_steps << "\n";
  y << "num_envs: " << c.num_envs << "\n";
  y << "rollout_steps: " << c.rollout_steps << "\n";
  y << "epochs: " << c.epochs << "\n";
  y << "num_minibatches: " << c.num_minibatches << "\n";
  y << "learning_rate: " << exact(c.learning_rate) << "\n";
  y << "anneal_learning_rate: " << yes_no(c.anneal_learning_rate) << "\n";
  y << "clip_range: " << exact(c.clip_range) << "\n";
  y << "anneal_clip_range: " << yes_no(c.anneal_clip_range) << "\n";
  y << "value_clip_range: " << exact(c.value_clip_range) << "\n";
  y << "gamma: " << exact(c.gamma) << "\n";
  y << "gae_lambda: " << exact(c.gae_lambda) << "\n";
  y << "entropy_coef: " << exact(c.entropy_coef) << "\n";
  y << "value_coef: " << exact(c.value_coef) << "\n";
  y << "max_grad_norm: " << exact(c.max_grad_norm) << "\n";
  y << "normalize_advantages: " << yes_no(c.normalize_advantages) << "\n";
  y << "normalize_observations: " << yes_no(c.normalize_observations) << "\n";
  y << "observation_clip: " << exact(c.observation_clip) << "\n";
  y << "reward_scaling: " << yes_no(c.reward_scaling) << "\n";
  y << "reward_clip: " << exact(c.reward_clip) << "\n";
  y << "network:\n  hidden: [";
  for (std::size_t i = 0; i < c.hidden.size(); ++i) y << (i ? ", " : "") << c.hidden[i];
  y << "]\n  activation: " << (c.activation == Activation::relu ? "relu" : "tanh") << "\n";
  y << "  initial_log_std: " << exact(c.initial_log_std) << "\n";
  y << "schedules:" << (c.schedules.empty() ? " []" : "") << "\n";
  for (const ParameterSchedule& s : c.schedules) {
    y << "  - parameter: " << quoted(s.parameter) << "\n";
    y << "    start: " << exact(s.start) << "\n";
    y << "    end: " << exact(s.end) << "\n";
    y << "    start_fraction: " << exact(s.start_fraction) << "\n";
    y << "    end_fraction: " << exact(s.end_fraction) << "\n";
  }
  y << "checkpoint_every_updates: " << c.checkpoint_every_updates << "\n";
  y << "log_every_updates: " << c.log_every_updates << "\n";
  return y.str();
}

}  // namespace corvus::policy
