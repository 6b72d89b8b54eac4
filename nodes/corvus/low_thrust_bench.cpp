#include "nodes/corvus/low_thrust_bench.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "nodes/corvus/allocation_counter.hpp"
#include "nodes/corvus/bench_support.hpp"
#include "policy/env/low_thrust_env.hpp"
#include "policy/env/training_env.hpp"
#include "policy/eval/low_thrust_eval.hpp"
#include "policy/ppo/train_config.hpp"
#include "policy/ppo/trainer.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct Row {
  double steps_per_s = 0.0;
  double us_per_step = 0.0;
  double allocs_per_step = 0.0;
};

// Episodes of `env` under `policy` (nullptr: a fixed action): steps, time and allocations after
// each reset.
Row measure(policy::LowThrustEnv& env, policy::LowThrustPolicy* pi, int episodes,
            std::uint64_t seed) {
  const std::array<double, 3> fixed{0.4, -0.3, 0.2};
  long long steps = 0;
  std::uint64_t allocations = 0;
  double seconds = 0.0;
  for (int e = 0; e < episodes; ++e) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(e);
    if (pi != nullptr) pi->begin_episode(s);
    auto o = env.reset(s);
    const auto start = Clock::now();
    const std::uint64_t before = heap_allocation_count();
    while (!env.done()) {
      const std::array<double, 3> a = pi != nullptr ? pi->act(o) : fixed;
      o = env.step(a).observation;
      ++steps;
    }
    allocations += heap_allocation_count() - before;
    seconds += std::chrono::duration<double>(Clock::now() - start).count();
  }
  return {steps / seconds, 1e6 * seconds / steps, static_cast<double>(allocations) / steps};
}

}  // namespace

std::string default_low_thrust_policy_file() {
  return source_tree_path("policy/trained/low_thrust_unp.yaml");
}
std::string default_low_thrust_config_file() {
  return source_tree_path("policy/configs/low_thrust_unp.yaml");
}

int run_low_thrust_bench(const LowThrustBenchOptions& o) {
  if (!std::filesystem::exists(o.policy_file))
    throw config::ConfigError("bench low_thrust --policy " + o.policy_file + ": no such file");
  if (o.train_updates > 0 && !std::filesystem::exists(o.config_file))
    throw config::ConfigError("bench low_thrust --config " + o.config_file + ": no such file");
  const std::unique_ptr<policy::LowThrustPolicy> pi =
      policy::make_low_thrust_network_policy(o.policy_file, true);

  std::printf("corvus bench low_thrust: (a) in process, one thread, %d episodes of N = 40 per row\n",
              o.episodes);
  std::printf("  %-16s %14s %9s %14s %9s %8s\n", "environment", "π_unp steps/s", "µs/step",
              "fixed steps/s", "µs/step", "allocs");
  for (const char* e : {"unperturbed", "state", "observation", "control", "missed_thrust",
                        "missed_thrusts"}) {
    const sim::LowThrustScenario scenario =
        sim::load_low_thrust_scenario("", {std::string("environment=") + e});
    policy::LowThrustEnv env(scenario, {});
    const Row with_policy = measure(env, pi.get(), o.episodes, o.seed);
    const Row fixed = measure(env, nullptr, o.episodes, o.seed);
    std::printf("  %-16s %14.0f %9.3f %14.0f %9.3f %8.2f\n", e, with_policy.steps_per_s,
                with_policy.us_per_step, fixed.steps_per_s, fixed.us_per_step,
                with_policy.allocs_per_step + fixed.allocs_per_step);
  }

  if (o.train_updates <= 0) return 0;
  policy::TrainConfig config =
      policy::load_train_config(o.config_file, policy::training_scenarios());
  const long long shipped_steps = config.total_steps;
  config.total_steps = static_cast<long long>(o.train_updates) * config.batch_size();
  config.checkpoint_every_updates = 0;
  std::printf("(b) training with %s: %d updates of %d steps (%d epochs each)\n",
              o.config_file.c_str(), o.train_updates, config.batch_size(), config.epochs);
  std::printf("  %8s %12s %16s %16s\n", "threads", "steps/s", "shipped budget", "48e6 steps");
  double one_thread = 0.0;
  for (const int threads : {1, 2}) {
    const policy::TrainingEnvFactory factory = [&config](int) {
      return policy::make_training_env(config.scenario, config.scenario_overrides, config.shield);
    };
    policy::TrainerOptions options;
    options.seed = 1;
    options.threads = threads;
    options.progress = nullptr;
    const auto start = Clock::now();
    const policy::TrainResult r = policy::train_ppo(config, factory, options);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const double rate = static_cast<double>(r.steps) / seconds;
    if (threads == 1) one_thread = rate;
    std::printf("  %8d %12.0f %13.1f min %13.1f min%s\n", threads, rate,
                shipped_steps / rate / 60.0, 48e6 / rate / 60.0,
                threads == 1 ? "" : ("  (" + std::to_string(rate / one_thread).substr(0, 4) +
                                     "x one thread)").c_str());
  }
  return 0;
}

}  // namespace corvus::cli
