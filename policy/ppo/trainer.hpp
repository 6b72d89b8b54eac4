// The PPO trainer loop (Schulman et al. 2017, with the CleanRL ppo.py checklist): vectorised
// TrainingEnvs stepped by a pool of threads, GAE, minibatch epochs of the clipped surrogate,
// checkpoints, `--resume`, a progress line (or a callback after each update) and a CSV log. The
// whole algorithm is in trainer.cpp; the checkpoint and log files are read and written in
// trainer_io.cpp.
//
// Determinism: the same seed and config give the same policy file bit for bit whatever the thread
// count, because every random draw comes from a stream owned by one environment or by the
// trainer, every environment is stepped by exactly one thread, and every reduction over
// environments (normalisation statistics, episode records) runs afterwards in environment order.
//
// Ranks (`mpirun -np R corvus train`): rank r steps the environments share_of(num_envs, r, R) and
// computes the gradient chunks share_of(chunks, r, R) of every minibatch; the rollout columns and
// the chunk gradients are exchanged (allgather) and every rank then does the same reductions in
// the same order, so the parameters are the same bits on every rank and for every R. Rank 0 alone
// writes the policy, the checkpoints and the log, and prints.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "policy/env/training_env.hpp"
#include "policy/parallel/communicator.hpp"
#include "policy/policy_file.hpp"
#include "policy/ppo/ppo.hpp"
#include "policy/ppo/train_config.hpp"

namespace corvus::policy {

/// Builds environment `env_index` (0 .. num_envs-1). Every call must build the same environment
/// (same scenario, same overrides); the index is for factories that want it.
using TrainingEnvFactory = std::function<std::unique_ptr<TrainingEnv>(int env_index)>;

/// What train_ppo tells TrainerOptions::on_update after each update, on rank 0.
struct TrainProgress {
  long long updates_done = 0;   ///< PPO updates done in total (resumed ones included)
  long long updates_total = 0;  ///< the config's num_updates
  long long first_update = 0;   ///< updates done before this call (a resumed checkpoint's)
  long long steps = 0;          ///< environment steps trained in total
  long long total_steps = 0;    ///< updates_total x the batch
  double steps_per_s = 0.0;     ///< this call's steps over its wall time
  /// Mean undiscounted return of the episodes that ended in this update (NaN: none did).
  double mean_return = std::numeric_limits<double>::quiet_NaN();
  double elapsed_seconds = 0.0;  ///< wall time of this call so far
};

struct TrainerOptions {
  std::uint64_t seed = 0;
  int threads = 1;               ///< rollout threads (capped at num_envs); never changes results
  std::string out_path;          ///< the final policy file ("" = not written)
  std::string checkpoint_path;   ///< checkpoints ("" = none)
  std::string resume_path;       ///< a checkpoint to continue from ("" = start fresh)
  std::string log_path;          ///< CSV log, one row per update ("" = none)
  std::string code_version;      ///< stamped into the files ("" = this build's git version)
  std::FILE* progress = stdout;  ///< progress lines (nullptr = silent)
  /// Polled after every update: when it reads true the trainer writes a checkpoint and returns
  /// with `interrupted` set (the SIGINT path of `corvus train`).
  const std::atomic<bool>* stop = nullptr;
  /// The ranks of the run (nullptr = this process alone). Never changes results.
  parallel::Communicator* communicator = nullptr;
  /// Called on rank 0 after every update (empty = none), whatever `progress` is: `corvus train`
  /// draws its terminal progress bar from it (nodes/corvus/progress.hpp).
  std::function<void(const TrainProgress&)> on_update;
};

struct TrainResult {
  PolicyFile policy;      ///< the final policy (what out_path holds; no checkpoint state)
  long long steps = 0;    ///< environment steps trained in total (resumed runs included)
  long long updates = 0;  ///< PPO updates done in total
  bool interrupted = false;
  double last_mean_return = std::numeric_limits<double>::quiet_NaN();  ///< last update's
  /// Wall time of this run (this call: resumed updates not included), in its rollouts and, on
  /// rank 0, in the exchanges between ranks (the rollout columns and the chunk gradients; 0 for
  /// one process): the transfers, and the waits for the slowest rank before them (a barrier).
  long long run_updates = 0;  ///< updates done by this call
  double run_seconds = 0.0;
  double rollout_seconds = 0.0;
  double exchange_seconds = 0.0;
  double exchange_wait_seconds = 0.0;
};

/// A duration as h:mm:ss ("-" for a negative or non-finite one): the ETA of the progress lines.
std::string duration_text(double seconds);

/// Throws config::ConfigError naming the config's num_envs when `ranks` ranks cannot share its
/// environments (every rank steps at least one).
void check_ranks_share_envs(const TrainConfig& config, int ranks);

/// Trains a policy. Throws config::ConfigError (one line naming the file and key) for problems
/// found before training starts: a schedule naming a parameter the environment does not have, a
/// checkpoint that does not match the config, seed or environment; std::runtime_error naming the
/// path for files that cannot be written.
TrainResult train_ppo(const TrainConfig& config, const TrainingEnvFactory& make_env,
                      const TrainerOptions& options);

/// The minibatch loss and gradient as train_ppo computes them (exposed for tests): advantages
/// normalised over the whole minibatch (if configured), then ppo_loss_and_gradient on consecutive
/// chunks of `chunk_size` samples spread over `threads` threads, combined as the size-weighted mean
/// in chunk order. The same gradient as one ppo_loss_and_gradient call up to rounding, and the
/// same bits whatever `threads` is. (train_ppo uses chunks of 128 samples.)
PpoLossTerms chunked_ppo_loss_and_gradient(const ActorCritic& network,
                                           const ActorCriticParameters& params,
                                           const PpoMinibatch& batch, const PpoLossConfig& config,
                                           int chunk_size, int threads,
                                           ActorCriticParameters& gradient);

}  // namespace corvus::policy
