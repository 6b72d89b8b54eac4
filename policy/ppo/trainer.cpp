// The PPO trainer, in one readable place (in the spirit of CleanRL's single-file ppo.py, which is
// the checklist followed here; Huang et al. 2022, "The 37 Implementation Details of PPO"):
//
//   for update = 1 .. total_steps / (num_envs x rollout_steps):
//     anneal the learning rate and clip range linearly to 0                 (CleanRL 'anneal_lr')
//     roll out rollout_steps in each of num_envs environments, sampling from the policy
//     update the running observation / return statistics                    (Engstrom et al. 2020)
//     GAE per environment, with the time-limit bootstrap                    (Schulman et al. 2016)
//     for epoch = 1 .. epochs: shuffle, and per minibatch:
//       clipped surrogate + value loss - entropy bonus, gradient            (Schulman et al. 2017)
//       global gradient-norm clipping, Adam (eps 1e-5)
//     log, checkpoint
//
// Determinism whatever the thread count or timing:
// - Environment e owns its action-sampling stream and its episode counter; the seed of its n-th
//   episode is a SplitMix64 hash of (seed, e, n). Each environment is stepped by exactly one
//   thread, and threads only write to the columns of the rollout buffer that their environments
//   own.
// - All threads read the same parameters and the same observation normaliser, both frozen for
//   the rollout; each thread has its own PolicyInference (its buffers).
// - After the rollout, statistics are merged environment by environment in index order (Chan,
//   Golub & LeVeque 1979, the parallel form of Welford's update); the minibatch shuffle draws from
//   the trainer's own stream.
// - Learning splits each minibatch into fixed 128-sample chunks whose gradients the same threads
//   compute and which are summed in chunk order (ChunkedLoss), so the chunking, not the thread
//   count, fixes the rounding.
//
// Optimizer: three Adam instances (actor, critic, log-std) sharing the learning rate and stepped
// together, so their step counts t are equal. Adam is element-wise, so this is exactly one Adam
// over the concatenated parameter vector.
//
// Checkpoints are policy files with the trainer state added, and the log is a CSV file; both are
// read and written in trainer_io.cpp (trainer_io.hpp gives the checkpoint layout).
// On --resume the weights, optimizer, normaliser, return statistics, counters and generators are
// restored and training continues from the next update. The environments are not part of the
// checkpoint (TrainingEnv has no state export): each starts a fresh episode with the next episode
// number of its counter, so a resumed run is deterministic for its checkpoint but is not
// step-for-step the run that was not interrupted (the episodes in flight at the checkpoint are
// dropped).
#include "policy/ppo/trainer.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include "policy/network/actor_critic.hpp"
#include "policy/parallel/byte_archive.hpp"
#include "policy/parallel/communicator.hpp"
#include "policy/ppo/ppo.hpp"
#include "policy/ppo/trainer_io.hpp"
#include "sim/base/code_version.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/random.hpp"

namespace corvus::policy {
namespace {

/// Samples per gradient chunk (see ChunkedLoss). A constant, never the thread count, so results
/// do not depend on threads. 128 is also the fastest size measured here for the [96, 96] network
/// (about 15 us a sample against 35 us in one 512-sample call).
constexpr int gradient_chunk_size = 128;

// ------------------------------------------------------------------------------------------------
// Seeds: every stream is a SplitMix64 hash of the run seed, a stream tag and up to two indices.

enum class Stream : std::uint64_t { network_init = 1, shuffle = 2, env_actions = 3, episodes = 4 };

std::uint64_t derive_seed(std::uint64_t seed, Stream stream, std::uint64_t a = 0,
                          std::uint64_t b = 0) {
  std::uint64_t s = seed;
  s = sim::splitmix64(s) ^ static_cast<std::uint64_t>(stream);
  s = sim::splitmix64(s) ^ a;
  s = sim::splitmix64(s) ^ b;
  return sim::splitmix64(s);
}

// ------------------------------------------------------------------------------------------------
// Running moments, merged with the parallel update of Chan, Golub & LeVeque (1979): combining
// (mean_a, var_a, n_a) with a batch (mean_b, var_b, n_b) gives the moments of the union exactly.

struct ScalarMoments {
  double mean = 0.0;
  double var = 1.0;
  double count = 0.0;
};

template <typename Mean, typename Var>
void chan_merge(Mean& mean, Var& var, double& count, const Mean& batch_mean, const Var& batch_var,
                double batch_count) {
  if (batch_count <= 0.0) return;
  const double total = count + batch_count;
  const Mean delta = batch_mean - mean;
  const Var m2 = var * count + batch_var * batch_count +
                 delta * delta * (count * batch_count / total);  // element-wise for arrays
  mean = mean + delta * (batch_count / total);
  var = m2 / total;
  count = total;
}

// ------------------------------------------------------------------------------------------------
// A pool of worker threads: run(task) calls task(w) for w = 0 .. size-1 (the calling thread is
// worker 0) and returns when all are done, rethrowing the first exception.

class WorkerPool {
 public:
  explicit WorkerPool(int size) {
    for (int w = 1; w < size; ++w) threads_.emplace_back([this, w] { loop(w); });
  }
  ~WorkerPool() {
    {
      const std::lock_guard lock(mutex_);
      quit_ = true;
    }
    start_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }

  void run(const std::function<void(int)>& task) {
    {
      const std::lock_guard lock(mutex_);
      task_ = &task;
      pending_ = size() - 1;
      error_ = nullptr;
      ++generation_;
    }
    start_.notify_all();
    std::exception_ptr mine;
    try {
      task(0);
    } catch (...) {
      mine = std::current_exception();
    }
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    task_ = nullptr;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop(int w) {
    std::uint64_t seen = 0;
    while (true) {
      const std::function<void(int)>* task = nullptr;
      {
        std::unique_lock lock(mutex_);
        start_.wait(lock, [&] { return quit_ || generation_ != seen; });
        if (quit_) return;
        seen = generation_;
        task = task_;
      }
      std::exception_ptr error;
      try {
        (*task)(w);
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard lock(mutex_);
      if (error && !error_) error_ = error;
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* task_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool quit_ = false;
  std::exception_ptr error_;
};

// ------------------------------------------------------------------------------------------------
// The minibatch loss and gradient, in fixed chunks spread over the workers. The PPO loss is a mean
// over samples, so the gradient of a minibatch is the size-weighted mean of the gradients of its
// chunks; the chunks depend only on the minibatch size and are summed in chunk order, so the bits
// do not depend on the thread count. Advantages are normalised over the whole minibatch first,
// exactly as ppo_loss_and_gradient does (mean, unbiased std + 1e-8; CleanRL), and the chunks are
// then evaluated without normalisation.

class ChunkedLoss {
 public:
  ChunkedLoss(const ActorCritic& network, int minibatch_size, int chunk_size,
              parallel::Communicator& comm)
      : network_(&network), comm_(&comm) {
    const NetworkSpec& spec = network.spec();
    for (int start = 0; start < minibatch_size; start += chunk_size) {
      const int n = std::min(chunk_size, minibatch_size - start);
      PpoMinibatch c;
      c.observations.resize(spec.observation_size, n);
      if (spec.head == ActionHead::categorical) c.discrete_actions.resize(n);
      if (spec.head == ActionHead::gaussian) c.continuous_actions.resize(spec.action_size, n);
      c.old_log_probs.resize(n);
      c.old_values.resize(n);
      c.advantages.resize(n);
      c.returns.resize(n);
      starts_.push_back(start);
      chunks_.push_back(std::move(c));
      gradients_.push_back(network.make_parameters());
      terms_.emplace_back();
    }
    const ActorCriticParameters& g = gradients_.front();
    stride_ = g.actor.size() + g.critic.size() + g.log_std.size() + kTerms;
    if (comm.size() > 1) exchange_.resize(stride_ * static_cast<Eigen::Index>(chunks_.size()));
  }

  /// Wall time in the exchanges of chunk gradients between ranks, and in the waits before them.
  double exchange_seconds() const { return exchange_seconds_; }
  double exchange_wait_seconds() const { return wait_seconds_; }

  PpoLossTerms compute(const ActorCriticParameters& params, const PpoMinibatch& batch,
                       PpoLossConfig config, ActorCriticParameters& gradient, WorkerPool& pool) {
    const Eigen::Index n = batch.advantages.size();
    advantages_ = batch.advantages;
    if (config.normalize_advantages) {
      const double mean = advantages_.mean();
      const double var =
          n > 1 ? (advantages_.array() - mean).square().sum() / static_cast<double>(n - 1) : 0.0;
      advantages_ = (advantages_.array() - mean) / (std::sqrt(var) + 1e-8);
      config.normalize_advantages = false;
    }
    const int count = static_cast<int>(chunks_.size());
    const int workers = pool.size();
    const parallel::Share mine = parallel::share_of(count, comm_->rank(), comm_->size());
    pool.run([&](int w) {
      for (int c = mine.begin + w; c < mine.end; c += workers) {
        PpoMinibatch& chunk = chunks_[static_cast<std::size_t>(c)];
        const Eigen::Index start = starts_[static_cast<std::size_t>(c)];
        const Eigen::Index size = chunk.advantages.size();
        chunk.observations = batch.observations.middleCols(start, size);
        if (chunk.discrete_actions.size() > 0)
          chunk.discrete_actions = batch.discrete_actions.segment(start, size);
        if (chunk.continuous_actions.size() > 0)
          chunk.continuous_actions = batch.continuous_actions.middleCols(start, size);
        chunk.old_log_probs = batch.old_log_probs.segment(start, size);
        chunk.old_values = batch.old_values.segment(start, size);
        chunk.advantages = advantages_.segment(start, size);
        chunk.returns = batch.returns.segment(start, size);
        terms_[static_cast<std::size_t>(c)] = ppo_loss_and_gradient(
            *network_, params, chunk, config, gradients_[static_cast<std::size_t>(c)]);
      }
    });
    if (comm_->size() > 1) exchange(mine);
    PpoLossTerms total;
    gradient.spec = params.spec;
    for (int c = 0; c < count; ++c) {
      const double weight =
          static_cast<double>(chunks_[static_cast<std::size_t>(c)].advantages.size()) /
          static_cast<double>(n);
      const ActorCriticParameters& g = gradients_[static_cast<std::size_t>(c)];
      const PpoLossTerms& t = terms_[static_cast<std::size_t>(c)];
      if (c == 0) {
        gradient.actor = weight * g.actor;
        gradient.critic = weight * g.critic;
        gradient.log_std = weight * g.log_std;
      } else {
        gradient.actor += weight * g.actor;
        gradient.critic += weight * g.critic;
        gradient.log_std += weight * g.log_std;
      }
      total.total += weight * t.total;
      total.policy_loss += weight * t.policy_loss;
      total.value_loss += weight * t.value_loss;
      total.entropy += weight * t.entropy;
      total.approx_kl += weight * t.approx_kl;
      total.clip_fraction += weight * t.clip_fraction;
    }
    return total;
  }

 private:
  // The ranks' chunks to every rank: chunk c's gradient and loss terms are row c of exchange_
  // (actor, critic, log-std, then the kTerms terms), gathered in chunk order.
  static constexpr Eigen::Index kTerms = 6;
  void exchange(parallel::Share mine) {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point arrived = Clock::now();
    comm_->barrier();
    const Clock::time_point start = Clock::now();
    wait_seconds_ += std::chrono::duration<double>(start - arrived).count();
    const auto row = [&](int c) { return exchange_.segment(stride_ * c, stride_); };
    for (int c = mine.begin; c < mine.end; ++c) {
      const ActorCriticParameters& g = gradients_[static_cast<std::size_t>(c)];
      const PpoLossTerms& t = terms_[static_cast<std::size_t>(c)];
      auto r = row(c);
      Eigen::Index at = 0;
      r.segment(at, g.actor.size()) = g.actor;
      at += g.actor.size();
      r.segment(at, g.critic.size()) = g.critic;
      at += g.critic.size();
      r.segment(at, g.log_std.size()) = g.log_std;
      at += g.log_std.size();
      r.segment(at, kTerms) << t.total, t.policy_loss, t.value_loss, t.entropy, t.approx_kl,
          t.clip_fraction;
    }
    parallel::allgather_shares(*comm_, std::span<double>(exchange_.data(), exchange_.size()),
                               static_cast<int>(chunks_.size()));
    for (int c = 0; c < static_cast<int>(chunks_.size()); ++c) {
      if (c >= mine.begin && c < mine.end) continue;
      ActorCriticParameters& g = gradients_[static_cast<std::size_t>(c)];
      PpoLossTerms& t = terms_[static_cast<std::size_t>(c)];
      const auto r = row(c);
      Eigen::Index at = 0;
      g.actor = r.segment(at, g.actor.size());
      at += g.actor.size();
      g.critic = r.segment(at, g.critic.size());
      at += g.critic.size();
      g.log_std = r.segment(at, g.log_std.size());
      at += g.log_std.size();
      t = {r(at), r(at + 1), r(at + 2), r(at + 3), r(at + 4), r(at + 5)};
    }
    exchange_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  }

  const ActorCritic* network_;
  parallel::Communicator* comm_;
  Eigen::Index stride_ = 0;
  Eigen::VectorXd exchange_;
  double exchange_seconds_ = 0.0;
  double wait_seconds_ = 0.0;
  std::vector<Eigen::Index> starts_;
  std::vector<PpoMinibatch> chunks_;
  std::vector<ActorCriticParameters> gradients_;
  std::vector<PpoLossTerms> terms_;
  Eigen::VectorXd advantages_;
};

// ------------------------------------------------------------------------------------------------
// One environment of the vector and what it owns.

struct FinishedEpisode {
  double episode_return = 0.0;  ///< undiscounted sum of raw rewards
  int length = 0;
  std::vector<double> metrics;  ///< TrainingEnv::episode_metrics
};

template <class Archive, class Episode>
void visit_fields(Archive& a, Episode& e) {
  a(e.episode_return);
  a(e.length);
  a(e.metrics);
}

struct EnvSlot {
  std::unique_ptr<TrainingEnv> env;
  sim::Random action_rng;
  long long episodes = 0;           ///< episodes started: the next episode's number
  std::vector<double> observation;  ///< the current raw observation
  std::vector<double> normalized;   ///< scratch for the bootstrap value of a truncated episode
  double episode_return = 0.0;
  int episode_length = 0;
  double discounted_return = 0.0;         ///< reward scaling: gamma-discounted running return
  std::vector<FinishedEpisode> finished;  ///< episodes that ended in this rollout
};

/// The rollout of one update. Column (or element) e * rollout_steps + t is step t of env e.
struct Rollout {
  Rollout(int obs_size, int action_size, ActionHead head, int envs, int steps)
      : n(envs * steps),
        raw_obs(obs_size, n),
        obs(obs_size, n),
        discrete(head == ActionHead::categorical ? n : 0),
        continuous(head == ActionHead::gaussian ? action_size : 0,
                   head == ActionHead::gaussian ? n : 0),
        log_probs(n),
        values(n),
        next_values(n),
        rewards(n),
        discounted_returns(n),
        advantages(n),
        returns(n),
        terminated(std::make_unique<bool[]>(n)),
        episode_end(std::make_unique<bool[]>(n)),
        env_obs_mean(obs_size, envs),
        env_obs_var(obs_size, envs) {}

  int n;
  Eigen::MatrixXd raw_obs;  ///< the observations acted on, raw (for the normaliser statistics)
  Eigen::MatrixXd obs;      ///< the same, normalised with the frozen normaliser
  Eigen::VectorXi discrete;
  Eigen::MatrixXd continuous;
  Eigen::VectorXd log_probs, values, next_values, rewards, discounted_returns, advantages, returns;
  std::unique_ptr<bool[]> terminated;         ///< s_{t+1} is terminal
  std::unique_ptr<bool[]> episode_end;        ///< the episode ended after step t
  Eigen::MatrixXd env_obs_mean, env_obs_var;  ///< per-env moments of raw_obs
};

void check_env_matches(const TrainingEnv& env, const TrainingEnv& first, int index) {
  if (env.scenario() != first.scenario() || env.observation_size() != first.observation_size() ||
      env.action_size() != first.action_size() || env.action_head() != first.action_head() ||
      env.metric_names() != first.metric_names()) {
    throw std::invalid_argument("train: environment " + std::to_string(index) +
                                " differs from environment 0 (the factory must build one kind)");
  }
}

/// Starts the next episode of env e: schedules first (at the update's progress), then reset with
/// the seed of (run seed, e, episode number).
void start_episode(EnvSlot& slot, int e, std::uint64_t seed, const TrainConfig& config,
                   double progress) {
  for (const ParameterSchedule& s : config.schedules)
    slot.env->set_parameter(s.parameter, s.value_at(progress));
  slot.env->reset(derive_seed(seed, Stream::episodes, static_cast<std::uint64_t>(e),
                              static_cast<std::uint64_t>(slot.episodes)),
                  slot.observation);
  ++slot.episodes;
  slot.episode_return = 0.0;
  slot.episode_length = 0;
  slot.discounted_return = 0.0;
}

/// Steps env e for rollout_steps with the frozen policy and normaliser, filling its columns of
/// the rollout. Touches nothing but the slot, its columns and the thread's inference buffers.
void collect(EnvSlot& slot, int e, PolicyInference& inference,
             const ObservationNormalization& normalizer, const TrainConfig& config,
             std::uint64_t seed, double progress, Rollout& r) {
  const int steps = config.rollout_steps;
  const auto column = [&](Eigen::MatrixXd& m, int col) {
    return std::span<double>(m.col(col).data(), static_cast<std::size_t>(m.rows()));
  };
  const auto critic_value = [&](std::span<const double> raw) {
    normalize_observation(normalizer, raw, slot.normalized);
    return inference.act(slot.normalized, /*deterministic=*/true, nullptr).value;
  };
  const std::vector<std::string> metric_names = slot.env->metric_names();
  for (int t = 0; t < steps; ++t) {
    const int i = e * steps + t;
    std::copy(slot.observation.begin(), slot.observation.end(), r.raw_obs.col(i).data());
    normalize_observation(normalizer, slot.observation, column(r.obs, i));
    const PolicyInference::Output out =
        inference.act(column(r.obs, i), /*deterministic=*/false, &slot.action_rng);
    if (r.discrete.size() > 0) r.discrete(i) = out.discrete;
    if (r.continuous.size() > 0)
      std::copy(out.continuous.begin(), out.continuous.end(), r.continuous.col(i).data());
    r.log_probs(i) = out.log_prob;
    r.values(i) = out.value;

    const TrainingAction action{out.discrete, out.continuous, out.probabilities};
    const TrainingStep step = slot.env->step(action, slot.observation);
    r.rewards(i) = step.reward;
    slot.episode_return += step.reward;
    ++slot.episode_length;
    slot.discounted_return = config.gamma * slot.discounted_return + step.reward;
    r.discounted_returns(i) = slot.discounted_return;
    r.terminated[i] = step.terminated;
    r.episode_end[i] = step.terminated || step.truncated;
    r.next_values(i) = 0.0;  // terminated: no bootstrap; otherwise filled below
    if (r.episode_end[i]) {
      FinishedEpisode done{slot.episode_return, slot.episode_length,
                           std::vector<double>(metric_names.size())};
      slot.env->episode_metrics(done.metrics);
      slot.finished.push_back(std::move(done));
      // Time-limit bootstrap (Pardo et al. 2018): a truncated episode's last step is valued with
      // V(final observation), as if it continued; a terminated one is not bootstrapped.
      if (!step.terminated) r.next_values(i) = critic_value(slot.observation);
      start_episode(slot, e, seed, config, progress);
    }
  }
  // V(s_{t+1}) of the steps that did not end an episode: the next step's value, and for the last
  // step the value of the observation the next rollout starts from.
  for (int t = 0; t < steps; ++t) {
    const int i = e * steps + t;
    if (r.episode_end[i]) continue;
    r.next_values(i) = t + 1 < steps ? r.values(i + 1) : critic_value(slot.observation);
  }
  // This env's observation moments (two-pass), merged in env order after the rollout.
  const auto block = r.raw_obs.middleCols(e * steps, steps);
  const Eigen::VectorXd mean = block.rowwise().mean();
  r.env_obs_mean.col(e) = mean;
  r.env_obs_var.col(e) = (block.colwise() - mean).array().square().rowwise().mean();
}

// ------------------------------------------------------------------------------------------------
// Logging.

double mean_or_nan(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (const double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

std::span<double> as_span(Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

}  // namespace

PpoLossTerms chunked_ppo_loss_and_gradient(const ActorCritic& network,
                                           const ActorCriticParameters& params,
                                           const PpoMinibatch& batch, const PpoLossConfig& config,
                                           int chunk_size, int threads,
                                           ActorCriticParameters& gradient) {
  if (chunk_size < 1 || threads < 1)
    throw std::invalid_argument("chunked_ppo_loss_and_gradient: chunk_size and threads >= 1");
  WorkerPool pool(threads);
  ChunkedLoss loss(network, static_cast<int>(batch.advantages.size()), chunk_size,
                   parallel::single_process());
  return loss.compute(params, batch, config, gradient, pool);
}

std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "-";
  const long long s = std::llround(seconds);
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  return buffer;
}

void check_ranks_share_envs(const TrainConfig& config, int ranks) {
  if (ranks > config.num_envs) {
    throw config::ConfigError(config.source + ": num_envs: " + std::to_string(config.num_envs) +
                              " environments cannot be shared by " + std::to_string(ranks) +
                              " ranks (every rank steps at least one)");
  }
}

namespace {

/// train_ppo on the ranks of `comm`; sets `setup_agreed` once every rank has got through the
/// setup (after which a failure is one rank's own).
TrainResult train_on_ranks(const TrainConfig& config, const TrainingEnvFactory& make_env,
                           const TrainerOptions& options, parallel::Communicator& comm,
                           bool& setup_agreed) {
  using Clock = std::chrono::steady_clock;
  if (options.threads < 1) throw std::invalid_argument("train: threads must be at least 1");
  const std::uint64_t seed = options.seed;
  const int num_envs = config.num_envs;
  const int steps = config.rollout_steps;
  const long long num_updates = config.num_updates();
  const long long batch = config.batch_size();
  const int ranks = comm.size();
  const bool writer = comm.rank() == 0;  // rank 0 alone writes files and prints
  check_ranks_share_envs(config, ranks);
  // This rank's environments.
  const parallel::Share own = parallel::share_of(num_envs, comm.rank(), ranks);

  // --- The environments (CleanRL: gym.vector.SyncVectorEnv; here num_envs TrainingEnvs). -------
  // Every rank keeps a slot per environment (the generators and counters of all of them go into
  // checkpoints) and builds only its own.
  std::vector<EnvSlot> envs(static_cast<std::size_t>(num_envs));
  for (int e = 0; e < num_envs; ++e) {
    EnvSlot& slot = envs[static_cast<std::size_t>(e)];
    slot.action_rng.reseed(derive_seed(seed, Stream::env_actions, static_cast<std::uint64_t>(e)));
    if (e < own.begin || e >= own.end) continue;
    slot.env = make_env(e);
    if (!slot.env) throw std::invalid_argument("train: the environment factory returned nothing");
    if (e > own.begin)
      check_env_matches(*slot.env, *envs[static_cast<std::size_t>(own.begin)].env, e);
    slot.observation.assign(static_cast<std::size_t>(slot.env->observation_size()), 0.0);
    slot.normalized.assign(slot.observation.size(), 0.0);
  }
  const TrainingEnv& env0 = *envs[static_cast<std::size_t>(own.begin)].env;
  if (env0.scenario() != config.scenario) {
    throw config::ConfigError(config.source + ": scenario: " + config::quote(config.scenario) +
                              " but the environment is " + config::quote(env0.scenario()));
  }
  const int obs_size = env0.observation_size();
  const ActionHead head = env0.action_head();
  const std::vector<std::string> observation_names = env0.observation_names();
  const std::vector<std::string> action_names = env0.action_names();
  const std::vector<std::string> metric_names = env0.metric_names();
  // Schedules must name parameters the environment has: refused here, before training.
  for (std::size_t k = 0; k < config.schedules.size(); ++k) {
    const ParameterSchedule& s = config.schedules[k];
    try {
      for (EnvSlot& slot : envs)
        if (slot.env) slot.env->set_parameter(s.parameter, s.value_at(0.0));
    } catch (const std::invalid_argument& error) {
      throw config::ConfigError(config.source + ": schedules[" + std::to_string(k) +
                                "].parameter: " + error.what());
    }
  }

  // --- The network: orthogonal init (CleanRL layer_init), state-independent log-std. ----------
  const NetworkSpec spec{obs_size, env0.action_size(), head, config.hidden, config.activation};
  const ActorCritic network(spec);
  ActorCriticParameters params = network.make_parameters(config.initial_log_std);
  {
    sim::Random init_rng(derive_seed(seed, Stream::network_init));
    network.initialize(params, init_rng);
    if (head == ActionHead::gaussian) params.log_std.setConstant(config.initial_log_std);
  }
  ActorCriticParameters gradient = network.make_parameters();
  Adam adam_actor(static_cast<int>(params.actor.size()));
  Adam adam_critic(static_cast<int>(params.critic.size()));
  Adam adam_log_std(static_cast<int>(params.log_std.size()));

  // Observation normaliser (mean 0, var 1, count 0 until the first rollout's statistics).
  // Without normalisation it is the identity up to the clip, which still applies.
  ObservationNormalization normalizer;
  normalizer.mean = Eigen::VectorXd::Zero(obs_size);
  normalizer.var = Eigen::VectorXd::Ones(obs_size);
  normalizer.count = 0.0;
  normalizer.epsilon = config.normalize_observations ? 1e-8 : 0.0;
  normalizer.clip = config.observation_clip;
  ScalarMoments return_stats;  // reward scaling: moments of the discounted return
  sim::Random shuffle_rng(derive_seed(seed, Stream::shuffle));
  long long update = 0;  // updates completed
  long long global_step = 0;

  // --- Resume (the checkpoint is checked against this run in read_trainer_checkpoint). --------
  const bool resuming = !options.resume_path.empty();
  if (resuming) {
    const TrainerCheckpoint ckpt = read_trainer_checkpoint(
        options.resume_path, config, seed, observation_names, action_names, network);
    const TrainerCheckpointState& state = ckpt.state;
    params = ckpt.policy.network;
    normalizer = ckpt.policy.normalization;
    const auto restore_adam = [](Adam& adam, const Adam& saved) {
      adam.m = saved.m;
      adam.v = saved.v;
      adam.t = saved.t;
    };
    restore_adam(adam_actor, state.adam_actor);
    restore_adam(adam_critic, state.adam_critic);
    if (head == ActionHead::gaussian) restore_adam(adam_log_std, state.adam_log_std);
    const Eigen::Vector3d& rs = state.reward_scaling_stats;
    return_stats = {rs(0), rs(1), rs(2)};
    update = state.updates;
    global_step = state.steps;
    shuffle_rng = state.trainer_rng;
    for (int e = 0; e < num_envs; ++e) {
      EnvSlot& slot = envs[static_cast<std::size_t>(e)];
      slot.action_rng = state.env_rngs[static_cast<std::size_t>(e)];
      slot.episodes = state.env_episodes[static_cast<std::size_t>(e)];
    }
  }

  // --- The records of the run. ------------------------------------------------------------------
  const std::string config_text = train_config_yaml(config);
  const std::string code_version =
      options.code_version.empty() ? build_code_version() : options.code_version;
  const auto make_policy_file = [&] {
    PolicyFile f;
    f.scenario = config.scenario;
    f.observation_names = observation_names;
    f.normalization = normalizer;
    f.action_names = action_names;
    f.network = params;
    f.training_config = config_text;
    f.steps_trained = global_step;
    f.seed = seed;
    f.code_version = code_version;
    return f;
  };
  // Every rank's generators and episode counters to every rank (4 state words and the counter of
  // each environment), for the checkpoint.
  const auto gather_env_states = [&] {
    if (ranks == 1) return;
    constexpr std::size_t words = 5;
    std::vector<std::uint64_t> states(static_cast<std::size_t>(num_envs) * words);
    for (int e = own.begin; e < own.end; ++e) {
      const EnvSlot& slot = envs[static_cast<std::size_t>(e)];
      const std::array<std::uint64_t, 4> state = slot.action_rng.state();
      std::copy(state.begin(), state.end(),
                states.begin() + static_cast<std::ptrdiff_t>(e * words));
      states[e * words + 4] = static_cast<std::uint64_t>(slot.episodes);
    }
    parallel::allgather_shares(comm, std::span<std::uint64_t>(states), num_envs);
    for (int e = 0; e < num_envs; ++e) {
      if (e >= own.begin && e < own.end) continue;
      EnvSlot& slot = envs[static_cast<std::size_t>(e)];
      std::array<std::uint64_t, 4> state{};
      std::copy_n(states.begin() + static_cast<std::ptrdiff_t>(e * words), 4, state.begin());
      slot.action_rng.set_state(state);
      slot.episodes = static_cast<long long>(states[e * words + 4]);
    }
  };
  const auto write_checkpoint = [&] {
    if (options.checkpoint_path.empty()) return;
    gather_env_states();
    if (!writer) return;
    std::vector<sim::Random> env_rngs;
    std::vector<long long> env_episodes;
    for (const EnvSlot& slot : envs) {
      env_rngs.push_back(slot.action_rng);
      env_episodes.push_back(slot.episodes);
    }
    const TrainerCheckpointState state{.adam_actor = adam_actor,
                                       .adam_critic = adam_critic,
                                       .adam_log_std = adam_log_std,
                                       .reward_scaling_stats = Eigen::Vector3d(
                                           return_stats.mean, return_stats.var, return_stats.count),
                                       .updates = update,
                                       .steps = global_step,
                                       .trainer_rng = shuffle_rng,
                                       .env_rngs = std::move(env_rngs),
                                       .env_episodes = std::move(env_episodes)};
    write_trainer_checkpoint(make_policy_file(), state, seed, options.checkpoint_path);
  };
  TrainingLog log(writer ? options.log_path : std::string(), resuming, metric_names);
  // Every rank is through the setup: from here on a failure is one rank's own.
  parallel::agree_on_failure(comm, nullptr);
  setup_agreed = true;

  // --- First episodes (a resumed run starts fresh ones too: see the top of this file). --------
  const auto progress_at = [&](long long step) {
    return static_cast<double>(step) / static_cast<double>(config.total_steps);
  };
  for (int e = own.begin; e < own.end; ++e)
    start_episode(envs[static_cast<std::size_t>(e)], e, seed, config, progress_at(global_step));

  // --- Threads: worker w of W steps the contiguous range [w n / W, (w+1) n / W) of this rank's n
  // environments.
  // ----------------------------------------------------------------------------------
  WorkerPool pool(std::min(options.threads, own.count()));
  std::vector<PolicyInference> inference;
  for (int w = 0; w < pool.size(); ++w) inference.emplace_back(network, params);

  Rollout rollout(obs_size, spec.action_size, head, num_envs, steps);
  const int minibatch_size = config.minibatch_size();
  PpoMinibatch mb;
  mb.observations.resize(obs_size, minibatch_size);
  if (head == ActionHead::categorical) mb.discrete_actions.resize(minibatch_size);
  if (head == ActionHead::gaussian) mb.continuous_actions.resize(spec.action_size, minibatch_size);
  mb.old_log_probs.resize(minibatch_size);
  mb.old_values.resize(minibatch_size);
  mb.advantages.resize(minibatch_size);
  mb.returns.resize(minibatch_size);
  std::vector<int> indices(static_cast<std::size_t>(rollout.n));
  ChunkedLoss loss(network, minibatch_size, gradient_chunk_size, comm);
  // The rollout columns of every rank to every rank, and the episodes that ended in them.
  const auto exchange_rollout = [&] {
    const auto all = [&](auto& m) {
      using T = std::remove_reference_t<decltype(*m.data())>;
      parallel::allgather_shares(comm, std::span<T>(m.data(), static_cast<std::size_t>(m.size())),
                                 num_envs);
    };
    all(rollout.obs);
    all(rollout.discrete);
    all(rollout.continuous);
    all(rollout.log_probs);
    all(rollout.values);
    all(rollout.next_values);
    all(rollout.rewards);
    all(rollout.discounted_returns);
    all(rollout.env_obs_mean);
    all(rollout.env_obs_var);
    const std::size_t n = static_cast<std::size_t>(rollout.n);
    parallel::allgather_shares(comm, std::span<bool>(rollout.terminated.get(), n), num_envs);
    parallel::allgather_shares(comm, std::span<bool>(rollout.episode_end.get(), n), num_envs);
    parallel::ByteWriter mine;
    for (int e = own.begin; e < own.end; ++e) mine(envs[static_cast<std::size_t>(e)].finished);
    const std::vector<std::vector<std::byte>> theirs = comm.allgather(mine.bytes());
    for (int r = 0; r < ranks; ++r) {
      if (r == comm.rank()) continue;
      parallel::ByteReader reader(theirs[static_cast<std::size_t>(r)]);
      const parallel::Share share = parallel::share_of(num_envs, r, ranks);
      for (int e = share.begin; e < share.end; ++e)
        reader(envs[static_cast<std::size_t>(e)].finished);
    }
  };

  TrainResult result;
  const Clock::time_point run_start = Clock::now();
  const long long first_update = update;
  double rollout_seconds = 0.0;  // wall time in rollouts, for the progress line
  while (update < num_updates) {
    const Clock::time_point update_start = Clock::now();
    // Linear annealing over updates (CleanRL: frac = 1 - (iteration - 1) / num_iterations).
    const double frac = 1.0 - static_cast<double>(update) / static_cast<double>(num_updates);
    const double learning_rate = config.learning_rate * (config.anneal_learning_rate ? frac : 1.0);
    const double clip_range = config.clip_range * (config.anneal_clip_range ? frac : 1.0);
    const double progress = progress_at(global_step);

    // 1. Rollout: every env steps rollout_steps with the frozen parameters and normaliser.
    const ObservationNormalization frozen = normalizer;
    for (EnvSlot& slot : envs) slot.finished.clear();
    const int workers = pool.size();
    pool.run([&](int w) {
      for (int e = own.begin + w * own.count() / workers;
           e < own.begin + (w + 1) * own.count() / workers; ++e) {
        collect(envs[static_cast<std::size_t>(e)], e, inference[static_cast<std::size_t>(w)],
                frozen, config, seed, progress, rollout);
      }
    });
    global_step += batch;
    const Clock::time_point rollout_end = Clock::now();
    if (ranks > 1) {
      comm.barrier();  // the wait for the slowest rank's rollout, timed apart from the transfer
      const Clock::time_point all_done = Clock::now();
      exchange_rollout();
      result.exchange_wait_seconds += std::chrono::duration<double>(all_done - rollout_end).count();
      result.exchange_seconds += std::chrono::duration<double>(Clock::now() - all_done).count();
    }

    // 2. Statistics, merged in env order. The observation normaliser changes only between
    //    rollouts. Reward scaling (Engstrom et al. 2020, "Implementation Matters", Sec. 3):
    //    rewards are divided by the running std of the discounted return, including this
    //    rollout's returns (rewards do not affect acting, so nothing needs freezing).
    if (config.normalize_observations) {
      for (int e = 0; e < num_envs; ++e) {
        Eigen::ArrayXd mean = normalizer.mean.array(), var = normalizer.var.array();
        chan_merge(mean, var, normalizer.count, Eigen::ArrayXd(rollout.env_obs_mean.col(e)),
                   Eigen::ArrayXd(rollout.env_obs_var.col(e)), static_cast<double>(steps));
        normalizer.mean = mean.matrix();
        normalizer.var = var.matrix();
      }
    }
    if (config.reward_scaling) {
      for (int e = 0; e < num_envs; ++e) {
        const auto g = rollout.discounted_returns.segment(e * steps, steps);
        const double mean = g.mean();
        const double var = (g.array() - mean).square().mean();
        chan_merge(return_stats.mean, return_stats.var, return_stats.count, mean, var,
                   static_cast<double>(steps));
      }
      const double scale = 1.0 / std::sqrt(return_stats.var + 1e-8);
      rollout.rewards =
          (rollout.rewards * scale).cwiseMax(-config.reward_clip).cwiseMin(config.reward_clip);
    }
    std::vector<double> episode_returns, episode_lengths;
    std::vector<std::vector<double>> episode_metrics(metric_names.size());
    for (const EnvSlot& slot : envs) {
      for (const FinishedEpisode& ep : slot.finished) {
        episode_returns.push_back(ep.episode_return);
        episode_lengths.push_back(ep.length);
        for (std::size_t m = 0; m < metric_names.size(); ++m)
          episode_metrics[m].push_back(ep.metrics[m]);
      }
    }

    // 3. GAE per environment (Schulman et al. 2016, eq. 16), returns = advantages + values.
    for (int e = 0; e < num_envs; ++e) {
      const std::size_t off = static_cast<std::size_t>(e) * static_cast<std::size_t>(steps);
      const std::size_t len = static_cast<std::size_t>(steps);
      const auto seg = [&](Eigen::VectorXd& v) { return std::span<double>(v.data() + off, len); };
      compute_gae(seg(rollout.rewards), seg(rollout.values), seg(rollout.next_values),
                  std::span<const bool>(rollout.terminated.get() + off, len),
                  std::span<const bool>(rollout.episode_end.get() + off, len), config.gamma,
                  config.gae_lambda, seg(rollout.advantages), seg(rollout.returns));
    }

    // 4. Learning: epochs of shuffled minibatches (Schulman et al. 2017, Algorithm 1).
    const PpoLossConfig loss_config{clip_range, config.value_clip_range, config.value_coef,
                                    config.entropy_coef, config.normalize_advantages};
    PpoLossTerms sum;
    int minibatches_done = 0;
    for (int epoch = 0; epoch < config.epochs; ++epoch) {
      // Fisher-Yates shuffle from the trainer's stream.
      for (int i = 0; i < rollout.n; ++i) indices[static_cast<std::size_t>(i)] = i;
      for (int i = rollout.n - 1; i > 0; --i) {
        const int j = static_cast<int>(shuffle_rng.uniform() * (i + 1));
        std::swap(indices[static_cast<std::size_t>(i)], indices[static_cast<std::size_t>(j)]);
      }
      for (int start = 0; start < rollout.n; start += minibatch_size) {
        for (int k = 0; k < minibatch_size; ++k) {
          const int i = indices[static_cast<std::size_t>(start + k)];
          mb.observations.col(k) = rollout.obs.col(i);
          if (head == ActionHead::categorical) mb.discrete_actions(k) = rollout.discrete(i);
          if (head == ActionHead::gaussian)
            mb.continuous_actions.col(k) = rollout.continuous.col(i);
          mb.old_log_probs(k) = rollout.log_probs(i);
          mb.old_values(k) = rollout.values(i);
          mb.advantages(k) = rollout.advantages(i);
          mb.returns(k) = rollout.returns(i);
        }
        const PpoLossTerms terms = loss.compute(params, mb, loss_config, gradient, pool);
        clip_gradient_norm(gradient, config.max_grad_norm);
        adam_actor.step(as_span(params.actor), as_span(gradient.actor), learning_rate);
        adam_critic.step(as_span(params.critic), as_span(gradient.critic), learning_rate);
        if (head == ActionHead::gaussian)
          adam_log_std.step(as_span(params.log_std), as_span(gradient.log_std), learning_rate);
        sum.policy_loss += terms.policy_loss;
        sum.value_loss += terms.value_loss;
        sum.entropy += terms.entropy;
        sum.approx_kl += terms.approx_kl;
        sum.clip_fraction += terms.clip_fraction;
        ++minibatches_done;
      }
    }
    ++update;

    // 5. Records: the CSV row, the progress callback and line, checkpoints.
    const Clock::time_point now = Clock::now();
    const double update_seconds = std::chrono::duration<double>(now - update_start).count();
    rollout_seconds += std::chrono::duration<double>(rollout_end - update_start).count();
    const double run_seconds = std::chrono::duration<double>(now - run_start).count();
    const double run_steps_per_s =
        static_cast<double>((update - first_update) * batch) / std::max(run_seconds, 1e-9);
    const double n_mb = std::max(minibatches_done, 1);
    const double mean_return = mean_or_nan(episode_returns);
    result.last_mean_return = mean_return;
    if (writer && log.is_open()) {
      std::vector<double> metric_means;
      for (const std::vector<double>& m : episode_metrics) metric_means.push_back(mean_or_nan(m));
      log.write({.update = update,
                 .steps = global_step,
                 .mean_return = mean_return,
                 .mean_length = mean_or_nan(episode_lengths),
                 .metric_means = std::move(metric_means),
                 .losses = sum,
                 .minibatches = n_mb,
                 .learning_rate = learning_rate,
                 .steps_per_s = static_cast<double>(batch) / update_seconds});
    }
    if (writer && options.on_update) {
      options.on_update({.updates_done = update,
                         .updates_total = num_updates,
                         .first_update = first_update,
                         .steps = global_step,
                         .total_steps = num_updates * batch,
                         .steps_per_s = run_steps_per_s,
                         .mean_return = mean_return,
                         .elapsed_seconds = run_seconds});
    }
    if (writer && options.progress &&
        (update % config.log_every_updates == 0 || update == num_updates)) {
      const double eta = static_cast<double>(num_updates - update) * run_seconds /
                         static_cast<double>(update - first_update);
      std::fprintf(
          options.progress,
          "update %lld/%lld  steps %lld/%lld  %.0f steps/s (%.0f%% rollout)  mean return %s"
          "  ETA %s\n",
          update, num_updates, global_step, num_updates * batch, run_steps_per_s,
          100.0 * rollout_seconds / std::max(run_seconds, 1e-9),
          episode_returns.empty() ? "-" : std::to_string(mean_return).c_str(),
          duration_text(eta).c_str());
      std::fflush(options.progress);
    }
    bool stopping = options.stop != nullptr && options.stop->load();
    if (ranks > 1) {  // the run stops when any rank is asked to
      const std::byte flag = stopping ? std::byte{1} : std::byte{0};
      for (const std::vector<std::byte>& f : comm.allgather(std::span<const std::byte>(&flag, 1)))
        stopping = stopping || (!f.empty() && f[0] != std::byte{0});
    }
    if (stopping && update < num_updates) {
      write_checkpoint();
      result.interrupted = true;
      break;
    }
    if (config.checkpoint_every_updates > 0 && update % config.checkpoint_every_updates == 0 &&
        update < num_updates)
      write_checkpoint();
  }

  // --- The end: the final checkpoint and the policy file. ---------------------------------------
  result.steps = global_step;
  result.updates = update;
  result.policy = make_policy_file();
  result.run_updates = update - first_update;
  result.run_seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
  result.rollout_seconds = rollout_seconds;
  result.exchange_seconds += loss.exchange_seconds();
  result.exchange_wait_seconds += loss.exchange_wait_seconds();
  if (!result.interrupted) {
    write_checkpoint();
    if (writer && !options.out_path.empty()) save_policy_file(result.policy, options.out_path);
  }
  return result;
}

}  // namespace

TrainResult train_ppo(const TrainConfig& config, const TrainingEnvFactory& make_env,
                      const TrainerOptions& options) {
  parallel::Communicator& comm =
      options.communicator != nullptr ? *options.communicator : parallel::single_process();
  bool setup_agreed = false;
  try {
    return train_on_ranks(config, make_env, options, comm, setup_agreed);
  } catch (...) {
    if (comm.size() == 1) throw;
    // A failure in the setup is agreed on (every rank throws the same error, rank 0 reports it);
    // one in training is this rank's alone: it ends the run, naming the rank.
    if (!setup_agreed) parallel::agree_on_failure(comm, std::current_exception());
    std::string what = "unknown exception";
    try {
      throw;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    comm.abort_run("corvus train: rank " + std::to_string(comm.rank()) + " of " +
                       std::to_string(comm.size()) + " failed: " + what,
                   1);
    throw;  // not reached: abort_run does not return
  }
}

}  // namespace corvus::policy
