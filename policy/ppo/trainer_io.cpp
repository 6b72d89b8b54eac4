#include "policy/ppo/trainer_io.hpp"

#include <array>
#include <cinttypes>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "sim/config/yaml_config.hpp"

namespace corvus::policy {
namespace {

constexpr const char* checkpoint_format = "corvus-ppo-checkpoint-1";

std::string rng_text(const sim::Random& rng) {
  std::string out;
  for (const std::uint64_t w : rng.state()) {
    char word[24];
    std::snprintf(word, sizeof word, "%s%016" PRIx64, out.empty() ? "" : " ", w);
    out += word;
  }
  return out;
}

std::string text_field(const PolicyFile& f, const std::string& path, const std::string& key) {
  const auto it = f.state_text.find(key);
  if (it == f.state_text.end())
    throw config::ConfigError(path + ": state_text." + key + ": missing (not a checkpoint?)");
  return it->second;
}

long long integer_field(const PolicyFile& f, const std::string& path, const std::string& key) {
  const std::string text = text_field(f, path, key);
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw config::ConfigError(path + ": state_text." + key + ": expected an integer, got '" + text +
                              "'");
  return v;
}

std::uint64_t unsigned_field(const PolicyFile& f, const std::string& path, const std::string& key) {
  const std::string text = text_field(f, path, key);
  std::size_t used = 0;
  std::uint64_t v = 0;
  try {
    v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || text[0] == '-')
    throw config::ConfigError(path + ": state_text." + key + ": expected an unsigned integer");
  return v;
}

void restore_rng(sim::Random& rng, const PolicyFile& f, const std::string& path,
                 const std::string& key) {
  std::istringstream in(text_field(f, path, key));
  std::array<std::uint64_t, 4> s{};
  for (std::uint64_t& w : s) {
    std::string word;
    if (!(in >> word) || word.size() != 16 ||
        word.find_first_not_of("0123456789abcdef") != std::string::npos)
      throw config::ConfigError(path + ": state_text." + key + ": malformed generator state");
    w = std::stoull(word, nullptr, 16);
  }
  std::string extra;
  if (in >> extra)
    throw config::ConfigError(path + ": state_text." + key + ": malformed generator state");
  rng.set_state(s);
}

Eigen::VectorXd vector_field(const PolicyFile& f, const std::string& path, const std::string& key,
                             Eigen::Index size) {
  const auto it = f.state_vectors.find(key);
  if (it == f.state_vectors.end())
    throw config::ConfigError(path + ": state_vectors." + key + ": missing (not a checkpoint?)");
  if (it->second.size() != size)
    throw config::ConfigError(path + ": state_vectors." + key + ": size " +
                              std::to_string(it->second.size()) + ", expected " +
                              std::to_string(size));
  return it->second;
}
}  // namespace

void write_trainer_checkpoint(PolicyFile f, const TrainerCheckpointState& state, std::uint64_t seed,
                              const std::string& path) {
  const auto save_adam = [&](const Adam& adam, const std::string& block) {
    f.state_vectors["adam_" + block + "_m"] = adam.m;
    f.state_vectors["adam_" + block + "_v"] = adam.v;
  };
  save_adam(state.adam_actor, "actor");
  save_adam(state.adam_critic, "critic");
  if (f.network.spec.head == ActionHead::gaussian) save_adam(state.adam_log_std, "log_std");
  f.state_vectors["reward_scaling_stats"] = state.reward_scaling_stats;
  f.state_text["checkpoint_format"] = checkpoint_format;
  f.state_text["adam_t"] = std::to_string(state.adam_actor.t);
  f.state_text["updates"] = std::to_string(state.updates);
  f.state_text["steps"] = std::to_string(state.steps);
  f.state_text["seed"] = std::to_string(seed);
  f.state_text["num_envs"] = std::to_string(state.env_rngs.size());
  f.state_text["trainer_rng"] = rng_text(state.trainer_rng);
  for (std::size_t e = 0; e < state.env_rngs.size(); ++e) {
    f.state_text["env_" + std::to_string(e) + "_rng"] = rng_text(state.env_rngs[e]);
    f.state_text["env_" + std::to_string(e) + "_episodes"] = std::to_string(state.env_episodes[e]);
  }
  save_policy_file(f, path);
}

TrainerCheckpoint read_trainer_checkpoint(const std::string& path, const TrainConfig& config,
                                          std::uint64_t seed,
                                          const std::vector<std::string>& observation_names,
                                          const std::vector<std::string>& action_names,
                                          const ActorCritic& network) {
  const NetworkSpec& spec = network.spec();
  const ActionHead head = spec.head;
  const int num_envs = config.num_envs;
  const long long batch = config.batch_size();
  TrainerCheckpoint checkpoint;
  checkpoint.policy = load_policy_file(path);
  const PolicyFile& ckpt = checkpoint.policy;
  check_policy_matches(ckpt, path, config.scenario, observation_names, action_names, head);
  if (text_field(ckpt, path, "checkpoint_format") != checkpoint_format)
    throw config::ConfigError(path + ": state_text.checkpoint_format: not " +
                              std::string(checkpoint_format));
  const NetworkSpec& s = ckpt.network.spec;
  if (s.hidden != spec.hidden || s.activation != spec.activation)
    throw config::ConfigError(path + ": network: the checkpoint's network shape differs from " +
                              config.source + " network");
  if (unsigned_field(ckpt, path, "seed") != seed)
    throw config::ConfigError(path + ": state_text.seed: the checkpoint was trained with seed " +
                              text_field(ckpt, path, "seed") + ", not " + std::to_string(seed));
  if (integer_field(ckpt, path, "num_envs") != num_envs)
    throw config::ConfigError(
        path + ": state_text.num_envs: " + text_field(ckpt, path, "num_envs") + " but " +
        config.source + " num_envs is " + std::to_string(num_envs));
  const ActorCriticParameters& params = ckpt.network;
  network.check(params);
  TrainerCheckpointState& state = checkpoint.state;
  const auto restore_adam = [&](Adam& adam, const std::string& block, Eigen::Index size) {
    adam.m = vector_field(ckpt, path, "adam_" + block + "_m", size);
    adam.v = vector_field(ckpt, path, "adam_" + block + "_v", size);
    adam.t = integer_field(ckpt, path, "adam_t");
  };
  restore_adam(state.adam_actor, "actor", params.actor.size());
  restore_adam(state.adam_critic, "critic", params.critic.size());
  if (head == ActionHead::gaussian)
    restore_adam(state.adam_log_std, "log_std", params.log_std.size());
  state.reward_scaling_stats = vector_field(ckpt, path, "reward_scaling_stats", 3);
  state.updates = integer_field(ckpt, path, "updates");
  state.steps = integer_field(ckpt, path, "steps");
  if (state.steps != state.updates * batch)
    throw config::ConfigError(path + ": state_text.steps: " + std::to_string(state.steps) +
                              " steps in " + std::to_string(state.updates) + " updates, but " +
                              config.source + " has " + std::to_string(batch) +
                              " steps per update (num_envs x rollout_steps)");
  restore_rng(state.trainer_rng, ckpt, path, "trainer_rng");
  state.env_rngs.resize(static_cast<std::size_t>(num_envs));
  state.env_episodes.resize(static_cast<std::size_t>(num_envs));
  for (int e = 0; e < num_envs; ++e) {
    const std::string prefix = "env_" + std::to_string(e) + "_";
    restore_rng(state.env_rngs[static_cast<std::size_t>(e)], ckpt, path, prefix + "rng");
    state.env_episodes[static_cast<std::size_t>(e)] =
        integer_field(ckpt, path, prefix + "episodes");
  }
  return checkpoint;
}

TrainingLog::TrainingLog(const std::string& path, bool resuming,
                         const std::vector<std::string>& metric_names) {
  if (path.empty()) return;
  const bool append =
      resuming && std::filesystem::exists(path) && std::filesystem::file_size(path) > 0;
  csv_.open(path, append ? std::ios::app : std::ios::trunc);
  if (!csv_) throw std::runtime_error(path + ": cannot open for writing");
  if (!append) {
    csv_ << "update,steps,mean_return,mean_length";
    for (const std::string& m : metric_names) csv_ << "," << m;
    csv_ << ",policy_loss,value_loss,entropy,approx_kl,clip_fraction,learning_rate,steps_per_s\n";
  }
  csv_.precision(8);
}

void TrainingLog::write(const TrainingLogRow& row) {
  const double n_mb = row.minibatches;
  const PpoLossTerms& sum = row.losses;
  csv_ << row.update << "," << row.steps << "," << row.mean_return << "," << row.mean_length;
  for (const double m : row.metric_means) csv_ << "," << m;
  csv_ << "," << sum.policy_loss / n_mb << "," << sum.value_loss / n_mb << "," << sum.entropy / n_mb
       << "," << sum.approx_kl / n_mb << "," << sum.clip_fraction / n_mb << "," << row.learning_rate
       << "," << row.steps_per_s << "\n";
  csv_.flush();
}

}  // namespace corvus::policy
