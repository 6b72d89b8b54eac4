// The PPO trainer (policy/ppo/trainer.hpp) on toy environments with known optimal returns:
// it solves them within a small budget, gives the same policy file bit for bit for any thread
// count, refuses bad configs with one line naming the file and key, and resumes checkpoints.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <barrier>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "policy/network/actor_critic.hpp"
#include "policy/parallel/communicator.hpp"
#include "policy/policy_file.hpp"
#include "policy/ppo/ppo.hpp"
#include "policy/ppo/train_config.hpp"
#include "policy/ppo/trainer.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/random.hpp"

namespace corvus::policy {
namespace {

constexpr int episode_steps = 8;

/// Contextual bandit: the observation is the one-hot of a random context out of `contexts`, the
/// reward 1 only for the action equal to the context. 8-step episodes ending at the time limit
/// (truncated), so the optimal return is 8 and a uniform policy's 8 / contexts. The schedulable
/// parameter "bonus" is recorded (schedule hook test) and otherwise ignored.
class BanditEnv final : public TrainingEnv {
 public:
  explicit BanditEnv(int contexts, std::shared_ptr<std::vector<double>> bonus_log = nullptr)
      : contexts_(contexts), bonus_log_(std::move(bonus_log)) {}

  std::string scenario() const override { return "toy_bandit"; }
  int observation_size() const override { return contexts_; }
  int action_size() const override { return contexts_; }
  ActionHead action_head() const override { return ActionHead::categorical; }
  std::vector<std::string> observation_names() const override {
    std::vector<std::string> names;
    for (int k = 0; k < contexts_; ++k) names.push_back("context_" + std::to_string(k));
    return names;
  }
  std::vector<std::string> action_names() const override {
    std::vector<std::string> names;
    for (int k = 0; k < contexts_; ++k) names.push_back("choose_" + std::to_string(k));
    return names;
  }
  void reset(std::uint64_t seed, std::span<double> observation) override {
    rng_.reseed(seed);
    t_ = 0;
    hits_ = 0;
    draw(observation);
  }
  TrainingStep step(const TrainingAction& action, std::span<double> observation) override {
    const bool hit = action.discrete == context_;
    hits_ += hit;
    ++t_;
    draw(observation);
    if (t_ == episode_steps) last_accuracy_ = static_cast<double>(hits_) / episode_steps;
    return {hit ? 1.0 : 0.0, false, t_ == episode_steps};
  }
  std::vector<std::string> metric_names() const override { return {"accuracy"}; }
  void episode_metrics(std::span<double> out) const override { out[0] = last_accuracy_; }
  void set_parameter(std::string_view name, double value) override {
    if (name != "bonus")
      throw std::invalid_argument("toy_bandit: no parameter " + std::string(name));
    if (bonus_log_) bonus_log_->push_back(value);
  }

 private:
  void draw(std::span<double> observation) {
    context_ = static_cast<int>(rng_.uniform() * contexts_);
    std::fill(observation.begin(), observation.end(), 0.0);
    observation[static_cast<std::size_t>(context_)] = 1.0;
  }
  int contexts_;
  std::shared_ptr<std::vector<double>> bonus_log_;
  sim::Random rng_;
  int context_ = 0;
  int t_ = 0;
  int hits_ = 0;
  double last_accuracy_ = 0.0;
};

/// Reach a target: the observation is a target c uniform in [-1, 1], the action a scalar a, the
/// reward 1 - (a - c)^2 (a clipped to [-2, 2]). 8-step episodes that end by termination, so the
/// optimal return is 8 (a = c); the initial policy (mean 0, std 1) earns about 8 (1 - 1/3 - 1).
class ReachEnv final : public TrainingEnv {
 public:
  std::string scenario() const override { return "toy_reach"; }
  int observation_size() const override { return 1; }
  int action_size() const override { return 1; }
  ActionHead action_head() const override { return ActionHead::gaussian; }
  std::vector<std::string> observation_names() const override { return {"target"}; }
  std::vector<std::string> action_names() const override { return {"position"}; }
  void reset(std::uint64_t seed, std::span<double> observation) override {
    rng_.reseed(seed);
    t_ = 0;
    error_sum_ = 0.0;
    draw(observation);
  }
  TrainingStep step(const TrainingAction& action, std::span<double> observation) override {
    const double a = std::clamp(action.continuous[0], -2.0, 2.0);
    const double error = a - target_;
    error_sum_ += std::abs(error);
    ++t_;
    draw(observation);
    if (t_ == episode_steps) last_error_ = error_sum_ / episode_steps;
    return {1.0 - error * error, t_ == episode_steps, false};
  }
  std::vector<std::string> metric_names() const override { return {"mean_abs_error"}; }
  void episode_metrics(std::span<double> out) const override { out[0] = last_error_; }
  void set_parameter(std::string_view name, double) override {
    throw std::invalid_argument("toy_reach: no parameter " + std::string(name));
  }

 private:
  void draw(std::span<double> observation) {
    target_ = rng_.uniform(-1.0, 1.0);
    observation[0] = target_;
  }
  sim::Random rng_;
  double target_ = 0.0;
  int t_ = 0;
  double error_sum_ = 0.0;
  double last_error_ = 0.0;
};

const std::vector<std::string> toy_scenarios = {"toy_bandit", "toy_reach"};

std::filesystem::path temp_dir() {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("corvus_ppo_trainer_test_" +
       std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A small config for the bandit: 4 envs x 64 steps, 4 epochs of 4 minibatches.
std::string bandit_config(long long total_steps, const std::string& extra = "", int num_envs = 4,
                          int num_minibatches = 4) {
  return "scenario: toy_bandit\n"
         "total_steps: " +
         std::to_string(total_steps) + "\nnum_envs: " + std::to_string(num_envs) +
         "\n"
         "rollout_steps: 64\n"
         "epochs: 4\n"
         "num_minibatches: " +
         std::to_string(num_minibatches) +
         "\n"
         "learning_rate: 0.003\n"
         "entropy_coef: 0.01\n"
         "network: {hidden: [16, 16], activation: tanh}\n" +
         extra;
}

TrainerOptions quiet(std::uint64_t seed, int threads) {
  TrainerOptions o;
  o.seed = seed;
  o.threads = threads;
  o.progress = nullptr;
  o.code_version = "test";
  return o;
}

/// Mean deterministic (argmax / mean) return of a policy over `episodes` fresh episodes.
double deterministic_return(const PolicyFile& policy, TrainingEnv& env, int episodes) {
  const ActorCritic network(policy.network.spec);
  PolicyInference inference(network, policy.network);
  std::vector<double> raw(static_cast<std::size_t>(env.observation_size()));
  std::vector<double> normalized(raw.size());
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(1'000'000 + static_cast<std::uint64_t>(e), raw);  // seeds never used in training
    while (true) {
      normalize_observation(policy.normalization, raw, normalized);
      const PolicyInference::Output out = inference.act(normalized, true, nullptr);
      const TrainingStep step =
          env.step(TrainingAction{out.discrete, out.continuous, out.probabilities}, raw);
      total += step.reward;
      if (step.terminated || step.truncated) break;
    }
  }
  return total / episodes;
}

TEST(PpoTrainer, SolvesContextualBandit) {
  const TrainConfig config =
      parse_train_config_text(bandit_config(30'000), "bandit.yaml", toy_scenarios);
  const TrainResult result = train_ppo(
      config, [](int) { return std::make_unique<BanditEnv>(4); }, quiet(3, 2));
  EXPECT_EQ(result.steps, config.num_updates() * config.batch_size());
  BanditEnv env(4);
  const double ret = deterministic_return(result.policy, env, 200);
  std::printf("bandit: deterministic return %.3f (optimal %d, uniform %.1f), last mean %.3f\n", ret,
              episode_steps, episode_steps / 4.0, result.last_mean_return);
  EXPECT_GE(ret, 0.95 * episode_steps);
}

TEST(PpoTrainer, SolvesGaussianReach) {
  const TrainConfig config = parse_train_config_text(
      "scenario: toy_reach\n"
      "total_steps: 40000\n"
      "num_envs: 4\n"
      "rollout_steps: 64\n"
      "epochs: 4\n"
      "num_minibatches: 4\n"
      "learning_rate: 0.003\n"
      "entropy_coef: 0.0\n"
      "network: {hidden: [16, 16], activation: tanh, initial_log_std: -0.5}\n",
      "reach.yaml", toy_scenarios);
  const TrainResult result = train_ppo(
      config, [](int) { return std::make_unique<ReachEnv>(); }, quiet(5, 2));
  ReachEnv env;
  const double ret = deterministic_return(result.policy, env, 200);
  std::printf("reach: deterministic return %.3f (optimal %d), last mean %.3f, std %.3f\n", ret,
              episode_steps, result.last_mean_return, std::exp(result.policy.network.log_std(0)));
  EXPECT_GE(ret, 0.95 * episode_steps);
}

TEST(PpoTrainer, SameSeedSameFileWhateverTheThreadCount) {
  const std::filesystem::path dir = temp_dir();
  const TrainConfig config = parse_train_config_text(
      bandit_config(5 * 64 * 6, "reward_scaling: true\n", 5, 1), "bandit.yaml", toy_scenarios);
  // 5 envs: uneven splits over 2 and 3 threads; one 320-sample minibatch: gradient chunks of
  // 128, 128 and 64 samples spread over the threads.
  ASSERT_EQ(config.num_envs, 5);
  ASSERT_EQ(config.minibatch_size(), 320);
  const auto factory = [](int) { return std::make_unique<BanditEnv>(4); };
  std::vector<std::string> files;
  for (const int threads : {1, 2, 3}) {
    TrainerOptions o = quiet(11, threads);
    o.out_path = (dir / ("t" + std::to_string(threads) + ".policy")).string();
    train_ppo(config, factory, o);
    files.push_back(read_bytes(o.out_path));
  }
  ASSERT_FALSE(files[0].empty());
  EXPECT_EQ(files[0], files[1]) << "threads 1 vs 2";
  EXPECT_EQ(files[0], files[2]) << "threads 1 vs 3";

  TrainerOptions other = quiet(12, 2);
  other.out_path = (dir / "seed12.policy").string();
  train_ppo(config, factory, other);
  EXPECT_NE(files[0], read_bytes(other.out_path)) << "a different seed gives a different policy";

  // The policy file records the run.
  const PolicyFile p = load_policy_file((dir / "t1.policy").string());
  EXPECT_EQ(p.scenario, "toy_bandit");
  EXPECT_EQ(p.seed, 11u);
  EXPECT_EQ(p.steps_trained, config.num_updates() * config.batch_size());
  EXPECT_EQ(p.code_version, "test");
  EXPECT_EQ(p.observation_names, BanditEnv(4).observation_names());
  EXPECT_TRUE(p.state_vectors.empty() && p.state_text.empty()) << "no checkpoint state";
  EXPECT_EQ(p.training_config, train_config_yaml(config));
  EXPECT_GT(p.normalization.count, 0.0);
  std::filesystem::remove_all(dir);
}

/// A random minibatch for `spec` (categorical or gaussian).
PpoMinibatch random_minibatch(const NetworkSpec& spec, int size, sim::Random& rng) {
  PpoMinibatch b;
  b.observations.resize(spec.observation_size, size);
  for (Eigen::Index k = 0; k < b.observations.size(); ++k) b.observations(k) = rng.normal();
  if (spec.head == ActionHead::categorical) {
    b.discrete_actions.resize(size);
    for (int j = 0; j < size; ++j)
      b.discrete_actions(j) = static_cast<int>(rng.uniform() * spec.action_size);
  } else {
    b.continuous_actions.resize(spec.action_size, size);
    for (Eigen::Index k = 0; k < b.continuous_actions.size(); ++k)
      b.continuous_actions(k) = rng.normal();
  }
  b.old_log_probs.resize(size);
  b.old_values.resize(size);
  b.advantages.resize(size);
  b.returns.resize(size);
  for (int j = 0; j < size; ++j) {
    b.old_log_probs(j) = -1.5 + 0.3 * rng.normal();
    b.old_values(j) = rng.normal();
    b.advantages(j) = rng.normal();
    b.returns(j) = rng.normal();
  }
  return b;
}

/// R ranks as R threads of this process, exchanging through shared slots between two barriers:
/// the communicator the trainer gets from MPI, without MPI (so the sanitizer build runs the
/// ranks' code paths too).
class ThreadRanks {
 public:
  explicit ThreadRanks(int size) : barrier_(size), slots_(static_cast<std::size_t>(size)) {
    for (int r = 0; r < size; ++r) ranks_.push_back(std::make_unique<Rank>(*this, r));
  }
  parallel::Communicator& rank(int r) { return *ranks_[static_cast<std::size_t>(r)]; }
  int size() const { return static_cast<int>(ranks_.size()); }

 private:
  class Rank final : public parallel::Communicator {
   public:
    Rank(ThreadRanks& all, int rank) : all_(&all), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return all_->size(); }
    void allgather_in_place(std::span<std::byte> buffer, std::span<const int> counts,
                            std::span<const int> displacements) override {
      const auto r = static_cast<std::size_t>(rank_);
      const auto all = allgather(buffer.subspan(static_cast<std::size_t>(displacements[r]),
                                                static_cast<std::size_t>(counts[r])));
      for (std::size_t k = 0; k < all.size(); ++k)
        std::copy(all[k].begin(), all[k].end(), buffer.begin() + displacements[k]);
    }
    void barrier() override { all_->barrier_.arrive_and_wait(); }
    std::vector<std::vector<std::byte>> allgather(std::span<const std::byte> mine) override {
      all_->slots_[static_cast<std::size_t>(rank_)].assign(mine.begin(), mine.end());
      all_->barrier_.arrive_and_wait();
      std::vector<std::vector<std::byte>> out = all_->slots_;
      all_->barrier_.arrive_and_wait();
      return out;
    }
    [[noreturn]] void abort_run(std::string_view line, int) override {
      std::fprintf(stderr, "%.*s\n", static_cast<int>(line.size()), line.data());
      std::abort();
    }

   private:
    ThreadRanks* all_;
    int rank_;
  };
  std::barrier<> barrier_;
  std::vector<std::vector<std::byte>> slots_;
  std::vector<std::unique_ptr<Rank>> ranks_;
};

/// Trains on `ranks` thread ranks with `threads` threads each; rank 0 writes options.out_path.
void train_on_thread_ranks(const TrainConfig& config, const TrainingEnvFactory& factory,
                           const TrainerOptions& options, int ranks) {
  ThreadRanks world(ranks);
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      TrainerOptions o = options;
      o.communicator = &world.rank(r);
      train_ppo(config, factory, o);
    });
  }
  for (std::thread& t : threads) t.join();
}

TEST(PpoTrainer, SameFileOnAnyNumberOfRanks) {
  // The categorical bandit (5 envs: 5 / 3+2 / 2+2+1 / 1+1+1+2 a rank; one 320-sample minibatch:
  // chunks 128, 128, 64, spread 3 / 1+2 / 1+1+1 / 0+1+1+1) and the Gaussian reach (log-std in the
  // exchanged gradients, continuous actions in the exchanged rollout).
  const std::filesystem::path dir = temp_dir();
  const TrainConfig bandit = parse_train_config_text(
      bandit_config(5 * 64 * 4, "reward_scaling: true\ncheckpoint_every_updates: 2\n", 5, 1),
      "bandit.yaml", toy_scenarios);
  const TrainConfig reach = parse_train_config_text(
      "scenario: toy_reach\ntotal_steps: 1280\nnum_envs: 5\nrollout_steps: 64\nepochs: 2\n"
      "num_minibatches: 1\nnetwork: {hidden: [16, 16], activation: tanh, initial_log_std: -0.5}\n",
      "reach.yaml", toy_scenarios);
  ASSERT_EQ(bandit.minibatch_size(), 320);
  const TrainingEnvFactory bandits = [](int) { return std::make_unique<BanditEnv>(4); };
  const TrainingEnvFactory reaches = [](int) { return std::make_unique<ReachEnv>(); };
  for (const auto& [name, config, factory] :
       {std::tuple{"bandit", bandit, bandits}, std::tuple{"reach", reach, reaches}}) {
    TrainerOptions one = quiet(31, 1);
    one.out_path = (dir / (std::string(name) + "_one.policy")).string();
    one.checkpoint_path = one.out_path + ".ckpt";
    train_ppo(config, factory, one);
    const std::string expected = read_bytes(one.out_path);
    ASSERT_FALSE(expected.empty());
    for (const int ranks : {1, 2, 3, 4}) {
      for (const int threads : {1, 2}) {
        TrainerOptions o = quiet(31, threads);
        o.out_path = (dir / (std::string(name) + "_r" + std::to_string(ranks) + "_t" +
                             std::to_string(threads) + ".policy"))
                         .string();
        o.checkpoint_path = o.out_path + ".ckpt";
        train_on_thread_ranks(config, factory, o, ranks);
        EXPECT_EQ(read_bytes(o.out_path), expected)
            << name << ": " << ranks << " ranks, " << threads << " threads";
        EXPECT_EQ(read_bytes(o.checkpoint_path), read_bytes(one.checkpoint_path))
            << name << ": the checkpoint on " << ranks << " ranks";
      }
    }
  }
  // A checkpoint of 3 ranks resumes on 2 ranks as in one process.
  const TrainConfig longer = parse_train_config_text(
      bandit_config(5 * 64 * 6, "reward_scaling: true\n", 5, 1), "bandit.yaml", toy_scenarios);
  TrainerOptions resumed_one = quiet(31, 1);
  resumed_one.resume_path = (dir / "bandit_r3_t1.policy.ckpt").string();
  resumed_one.out_path = (dir / "resumed_one.policy").string();
  train_ppo(longer, bandits, resumed_one);
  TrainerOptions resumed_two = resumed_one;
  resumed_two.out_path = (dir / "resumed_two.policy").string();
  train_on_thread_ranks(longer, bandits, resumed_two, 2);
  EXPECT_EQ(read_bytes(resumed_one.out_path), read_bytes(resumed_two.out_path));
  EXPECT_NE(read_bytes(resumed_one.out_path), read_bytes(dir / "bandit_one.policy"));
  // More ranks than environments is refused, on every rank alike, before anything is written.
  TrainerOptions too_many = quiet(31, 1);
  too_many.out_path = (dir / "too_many.policy").string();
  ThreadRanks six(6);
  std::vector<std::string> errors(6);
  std::vector<std::thread> threads;
  for (int r = 0; r < 6; ++r) {
    threads.emplace_back([&, r] {
      TrainerOptions o = too_many;
      o.communicator = &six.rank(r);
      try {
        train_ppo(bandit, bandits, o);
      } catch (const config::ConfigError& e) {
        errors[static_cast<std::size_t>(r)] = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::string& e : errors)
    EXPECT_EQ(e,
              "bandit.yaml: num_envs: 5 environments cannot be shared by 6 ranks (every rank "
              "steps at least one)");
  EXPECT_FALSE(std::filesystem::exists(too_many.out_path));
  std::filesystem::remove_all(dir);
}

TEST(PpoTrainer, ChunkedGradientIsTheMinibatchGradientWhateverTheThreads) {
  for (const ActionHead head : {ActionHead::categorical, ActionHead::gaussian}) {
    const NetworkSpec spec{5, 3, head, {16, 16}, Activation::tanh};
    const ActorCritic network(spec);
    ActorCriticParameters params = network.make_parameters(-0.3);
    sim::Random rng(42);
    network.initialize(params, rng);
    const PpoMinibatch batch = random_minibatch(spec, 300, rng);  // chunks of 128, 128, 44
    const PpoLossConfig config{0.2, 0.1, 0.5, 0.01, true};
    ActorCriticParameters whole = network.make_parameters();
    const PpoLossTerms expected = ppo_loss_and_gradient(network, params, batch, config, whole);
    std::vector<ActorCriticParameters> chunked;
    for (const int threads : {1, 2, 3}) {
      ActorCriticParameters g = network.make_parameters();
      const PpoLossTerms t =
          chunked_ppo_loss_and_gradient(network, params, batch, config, 128, threads, g);
      EXPECT_NEAR(t.total, expected.total, 1e-12);
      EXPECT_NEAR(t.approx_kl, expected.approx_kl, 1e-12);
      EXPECT_NEAR(t.clip_fraction, expected.clip_fraction, 1e-12);
      EXPECT_LT((g.actor - whole.actor).norm(), 1e-12 * whole.actor.norm());
      EXPECT_LT((g.critic - whole.critic).norm(), 1e-12 * whole.critic.norm());
      if (head == ActionHead::gaussian) {
        EXPECT_LT((g.log_std - whole.log_std).norm(), 1e-12 * whole.log_std.norm());
      }
      chunked.push_back(std::move(g));
    }
    for (std::size_t k = 1; k < chunked.size(); ++k) {
      EXPECT_EQ(chunked[k].actor, chunked[0].actor) << "bits differ with the thread count";
      EXPECT_EQ(chunked[k].critic, chunked[0].critic);
      EXPECT_EQ(chunked[k].log_std, chunked[0].log_std);
    }
  }
}

struct BadConfig {
  std::string yaml;
  std::string message;  // expected after "<file>: "
};

TEST(PpoTrainer, RefusesBadConfigsNamingFileAndKey) {
  const std::filesystem::path dir = temp_dir();
  const std::string good = bandit_config(4096);
  const auto with = [&](const std::string& key, const std::string& line) {
    std::string text = good;
    const std::size_t at = text.find(key + ":");
    if (at != std::string::npos) text.erase(at, text.find('\n', at) - at + 1);
    return text + line + "\n";
  };
  const std::vector<BadConfig> cases = {
      {good + "learning_rat: 0.1\n", "learning_rat: unknown key"},
      {with("num_envs", "num_envs: 0"), "num_envs: value 0 is outside"},
      {with("rollout_steps", "rollout_steps: -5"), "rollout_steps: value -5 is outside"},
      {with("epochs", "epochs: many"), "epochs: expected an integer"},
      {with("num_minibatches", "num_minibatches: 3"), "num_minibatches: 3 does not divide"},
      {with("total_steps", "total_steps: 100"), "total_steps: 100 is less than one batch"},
      {with("total_steps", ""), "total_steps: missing required key"},
      {with("scenario", "scenario: mars"), "scenario: 'mars' is not one of: toy_bandit, toy_reach"},
      {with("learning_rate", "learning_rate: -0.1"), "learning_rate: value -0.1 must be positive"},
      {good + "gamma: 1.5\n", "gamma: value 1.5 is outside [0, 1]"},
      {good + "gae_lambda: .nan\n", "gae_lambda: expected a finite number"},
      {good + "clip_range: 0\n", "clip_range: value 0 must be positive"},
      {good + "shield: maybe\n", "shield: expected true or false"},
      {with("network", "network: {hidden: [16, 0]}"), "network.hidden: element 1 '0'"},
      {with("network", "network: {hidden: []}"), "network.hidden: expected a non-empty list"},
      {with("network", "network: {activation: sigmoid}"),
       "network.activation: 'sigmoid' is not one of: tanh, relu"},
      {with("network", "network: {hidden: [8], dropout: 0.1}"), "network.dropout: unknown key"},
      {good + "scenario_overrides: [spacecraft.mass_kg]\n",
       "scenario_overrides: element 0 'spacecraft.mass_kg' is not key.path=value"},
      {good + "schedules: [{parameter: bonus, start: 0, end: 1, start_fraction: 0.5, "
              "end_fraction: 0.2}]\n",
       "schedules[0].end_fraction: must be greater than start_fraction"},
      {good + "schedules: [{parameter: bonus, start: 0}]\n", "schedules[0].end: missing"},
      {good + "schedules: [{parameter: bonus, start: 0, end: 1, when: 3}]\n",
       "schedules[0].when: unknown key"},
      {good + "checkpoint_every_updates: -1\n", "checkpoint_every_updates: value -1 is outside"},
      {good + "log_every_updates: 0\n", "log_every_updates: value 0 is outside"},
  };
  for (const BadConfig& c : cases) {
    const std::string path = (dir / "bad.yaml").string();
    std::ofstream(path) << c.yaml;
    try {
      load_train_config(path, toy_scenarios);
      ADD_FAILURE() << "accepted:\n" << c.yaml;
    } catch (const config::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_EQ(what.rfind(path + ": " + c.message, 0), 0u)
          << "got:      " << what << "\nexpected: " << path << ": " << c.message;
    }
  }
  try {
    load_train_config((dir / "nonexistent.yaml").string(), toy_scenarios);
    ADD_FAILURE() << "a missing file was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nonexistent.yaml: cannot open"), std::string::npos);
  }

  // A schedule naming a parameter the environment lacks: refused before training.
  const TrainConfig bad_schedule = parse_train_config_text(
      good + "schedules: [{parameter: gravity, start: 0, end: 1}]\n", "sched.yaml", toy_scenarios);
  TrainerOptions o = quiet(1, 1);
  o.out_path = (dir / "never.policy").string();
  try {
    train_ppo(
        bad_schedule, [](int) { return std::make_unique<BanditEnv>(4); }, o);
    ADD_FAILURE() << "an unknown schedule parameter was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("sched.yaml: schedules[0].parameter: ", 0), 0u)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.out_path));
  std::filesystem::remove_all(dir);
}

TEST(PpoTrainer, ConfigTextRoundTrips) {
  const TrainConfig c = parse_train_config_text(
      bandit_config(4096,
                    "scenario_overrides: [\"a.b=1\", 'c=\"x\"']\nvalue_clip_range: 0.2\n"
                    "schedules: [{parameter: bonus, start: 0.1, end: 0.7, "
                    "start_fraction: 0.25, end_fraction: 0.75}]\n"),
      "c.yaml", toy_scenarios);
  const std::string text = train_config_yaml(c);
  const TrainConfig back = parse_train_config_text(text, "back.yaml", toy_scenarios);
  EXPECT_EQ(train_config_yaml(back), text);
  EXPECT_EQ(back.learning_rate, 0.003);
  EXPECT_EQ(back.scenario_overrides, (std::vector<std::string>{"a.b=1", "c=\"x\""}));
  ASSERT_EQ(back.schedules.size(), 1u);
  EXPECT_EQ(back.schedules[0].value_at(0.0), 0.1);
  EXPECT_DOUBLE_EQ(back.schedules[0].value_at(0.5), 0.4);
  EXPECT_EQ(back.schedules[0].value_at(1.0), 0.7);
}

TEST(PpoTrainer, SchedulesReachEnvironmentsAtEpisodeStarts) {
  const TrainConfig config =
      parse_train_config_text(bandit_config(8 * 256,
                                            "schedules: [{parameter: bonus, start: 1.0, end: 3.0, "
                                            "start_fraction: 0.0, end_fraction: 1.0}]\n"),
                              "s.yaml", toy_scenarios);
  const auto log = std::make_shared<std::vector<double>>();
  train_ppo(
      config, [log](int e) { return std::make_unique<BanditEnv>(4, e == 0 ? log : nullptr); },
      quiet(1, 1));
  ASSERT_GT(log->size(), 8u);
  EXPECT_EQ(log->front(), 1.0);
  EXPECT_TRUE(std::is_sorted(log->begin(), log->end()));
  // The last update starts at progress 7/8: 1 + 2 * 7/8.
  EXPECT_DOUBLE_EQ(log->back(), 2.75);
}

TEST(PpoTrainer, CheckpointAndResumeContinueTheRun) {
  const std::filesystem::path dir = temp_dir();
  const auto factory = [](int) { return std::make_unique<BanditEnv>(4); };
  const TrainConfig first = parse_train_config_text(
      bandit_config(4 * 256, "checkpoint_every_updates: 2\n"), "a.yaml", toy_scenarios);
  TrainerOptions o = quiet(21, 2);
  o.checkpoint_path = (dir / "run.ckpt").string();
  o.out_path = (dir / "run.policy").string();
  o.log_path = (dir / "run.csv").string();
  const TrainResult a = train_ppo(first, factory, o);
  EXPECT_EQ(a.steps, 4 * 256);
  const PolicyFile ckpt = load_policy_file(o.checkpoint_path);
  EXPECT_EQ(ckpt.steps_trained, 4 * 256);
  EXPECT_EQ(ckpt.state_text.at("updates"), "4");
  EXPECT_EQ(ckpt.state_text.at("steps"), "1024");
  EXPECT_EQ(ckpt.state_text.at("adam_t"), "64");  // 4 updates x 4 epochs x 4 minibatches
  EXPECT_EQ(ckpt.state_text.count("env_3_rng"), 1u);
  EXPECT_EQ(ckpt.state_vectors.at("adam_actor_m").size(), ckpt.network.actor.size());
  EXPECT_EQ(ckpt.state_vectors.at("adam_critic_v").size(), ckpt.network.critic.size());
  EXPECT_EQ(ckpt.network.actor, a.policy.network.actor);

  // Resume with a longer budget: the step count continues from the checkpoint.
  const TrainConfig longer =
      parse_train_config_text(bandit_config(8 * 256), "b.yaml", toy_scenarios);
  TrainerOptions r = o;
  r.resume_path = o.checkpoint_path;
  r.checkpoint_path = (dir / "resumed.ckpt").string();
  r.out_path = (dir / "resumed.policy").string();
  const TrainResult b = train_ppo(longer, factory, r);
  EXPECT_EQ(b.steps, 8 * 256);
  EXPECT_EQ(b.updates, 8);
  EXPECT_EQ(load_policy_file(r.out_path).steps_trained, 8 * 256);
  EXPECT_EQ(load_policy_file(r.checkpoint_path).state_text.at("adam_t"), "128");
  // The CSV has one header and one row per update, the resumed rows appended.
  std::ifstream csv(o.log_path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 9u);
  EXPECT_EQ(lines[0],
            "update,steps,mean_return,mean_length,accuracy,policy_loss,value_loss,entropy,"
            "approx_kl,clip_fraction,learning_rate,steps_per_s");
  EXPECT_EQ(lines[8].substr(0, 7), "8,2048,");

  // Resuming is deterministic for a checkpoint (and independent of threads).
  TrainerOptions r2 = r;
  r2.threads = 1;
  r2.checkpoint_path = "";
  r2.log_path = "";
  r2.out_path = (dir / "resumed2.policy").string();
  train_ppo(longer, factory, r2);
  EXPECT_EQ(read_bytes(r.out_path), read_bytes(r2.out_path));

  // A checkpoint from another seed is refused.
  TrainerOptions wrong = r2;
  wrong.seed = 22;
  try {
    train_ppo(longer, factory, wrong);
    ADD_FAILURE() << "a checkpoint of another seed was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("state_text.seed"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(PpoTrainer, StopFlagWritesACheckpointAndResumes) {
  const std::filesystem::path dir = temp_dir();
  const auto factory = [](int) { return std::make_unique<BanditEnv>(4); };
  const TrainConfig config =
      parse_train_config_text(bandit_config(6 * 256), "a.yaml", toy_scenarios);
  const std::atomic<bool> stop{true};  // as if SIGINT arrived during the first update
  TrainerOptions o = quiet(8, 2);
  o.checkpoint_path = (dir / "run.ckpt").string();
  o.out_path = (dir / "run.policy").string();
  o.stop = &stop;
  const TrainResult a = train_ppo(config, factory, o);
  EXPECT_TRUE(a.interrupted);
  EXPECT_EQ(a.steps, 256);
  EXPECT_FALSE(std::filesystem::exists(o.out_path)) << "no final policy for an interrupted run";
  EXPECT_EQ(load_policy_file(o.checkpoint_path).steps_trained, 256);

  TrainerOptions r = quiet(8, 1);
  r.resume_path = o.checkpoint_path;
  r.out_path = o.out_path;
  const TrainResult b = train_ppo(config, factory, r);
  EXPECT_FALSE(b.interrupted);
  EXPECT_EQ(b.steps, 6 * 256);
  EXPECT_EQ(load_policy_file(r.out_path).steps_trained, 6 * 256);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace corvus::policy
