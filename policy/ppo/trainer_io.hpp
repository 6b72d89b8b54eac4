// The files of the PPO trainer (trainer.cpp), kept out of the algorithm: checkpoints and the CSV
// training log. Internal to train_ppo.
//
// Checkpoints are policy files (policy_file.hpp) with, in addition:
//   state_vectors: adam_<block>_m, adam_<block>_v for block in actor, critic (and log_std for a
//                  gaussian head); reward_scaling_stats = [mean, var, count] of the discounted
//                  return.
//   state_text:    checkpoint_format, adam_t, updates, steps, seed, num_envs, trainer_rng (the
//                  shuffle stream, 4 hex words), env_<e>_rng and env_<e>_episodes for every env.
//   The observation normaliser is the file's `normalization` (its count included).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "policy/network/actor_critic.hpp"
#include "policy/policy_file.hpp"
#include "policy/ppo/ppo.hpp"
#include "policy/ppo/train_config.hpp"
#include "sim/random.hpp"

namespace corvus::policy {

/// What a checkpoint holds beyond its policy file: the optimizer, the reward-scaling statistics,
/// the counters and the generators.
struct TrainerCheckpointState {
  Adam adam_actor;
  Adam adam_critic;
  Adam adam_log_std;  ///< saved and restored for a gaussian head only
  /// [mean, var, count] of the discounted return (reward scaling).
  Eigen::Vector3d reward_scaling_stats = Eigen::Vector3d::Zero();
  long long updates = 0;
  long long steps = 0;
  sim::Random trainer_rng;              ///< the shuffle stream
  std::vector<sim::Random> env_rngs;    ///< env e's action-sampling stream
  std::vector<long long> env_episodes;  ///< env e's episodes started
};

/// Writes `policy` (the run's policy file so far) with `state` added to `path`, as a checkpoint
/// of a run with `seed`.
void write_trainer_checkpoint(PolicyFile policy, const TrainerCheckpointState& state,
                              std::uint64_t seed, const std::string& path);

struct TrainerCheckpoint {
  PolicyFile policy;  ///< the weights and the observation normaliser
  TrainerCheckpointState state;
};

/// Reads the checkpoint `path` to resume a run of `config` with `seed`, on environments with
/// these observation and action names, with `network`. Throws config::ConfigError (one line
/// naming the file and key) for a checkpoint that does not match the config, seed or environment.
TrainerCheckpoint read_trainer_checkpoint(const std::string& path, const TrainConfig& config,
                                          std::uint64_t seed,
                                          const std::vector<std::string>& observation_names,
                                          const std::vector<std::string>& action_names,
                                          const ActorCritic& network);

/// One row of the CSV log: an update.
struct TrainingLogRow {
  long long update = 0;
  long long steps = 0;
  double mean_return = 0.0;
  double mean_length = 0.0;
  std::vector<double> metric_means;  ///< in TrainingEnv::metric_names order
  PpoLossTerms losses;               ///< summed over the update's minibatches
  double minibatches = 1.0;          ///< how many (the log writes the means)
  double learning_rate = 0.0;
  double steps_per_s = 0.0;
};

/// The CSV log of a run: a header, then one row per update.
class TrainingLog {
 public:
  /// Writes nothing when `path` is "". A resumed run appends to a log that is not empty;
  /// otherwise the file is truncated and starts with the header. Throws std::runtime_error naming
  /// the path if it cannot be opened.
  TrainingLog(const std::string& path, bool resuming, const std::vector<std::string>& metric_names);

  bool is_open() const { return csv_.is_open(); }
  void write(const TrainingLogRow& row);

 private:
  std::ofstream csv_;
};

}  // namespace corvus::policy
