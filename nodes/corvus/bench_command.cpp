// corvus bench: the headline performance figures. Without a subcommand: the in-process
// environment, measured in this process. `corvus bench dds`: raw Fast DDS ping-pong between two
// processes; `corvus bench graph`: the node graph against it (nodes/corvus/dds_bench.hpp);
// `corvus bench small_body`: the small_body environment in process and through its graph
// (nodes/corvus/small_body_bench.hpp).
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/corvus/allocation_counter.hpp"
#include "nodes/corvus/commands.hpp"
#include "nodes/corvus/dds_bench.hpp"
#include "nodes/corvus/low_thrust_bench.hpp"
#include "nodes/corvus/mpi_world.hpp"
#include "nodes/corvus/small_body_bench.hpp"
#include "nodes/corvus/train_bench.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"

namespace corvus::cli {
namespace {

struct BenchOptions {
  int episodes = 20;
  std::uint64_t seed = 7;
  std::vector<std::string> overrides;
};

struct DdsBenchOptions {
  std::vector<std::string> transports = {"loopback_default", "shm_only", "udp_loopback_only"};
  int round_trips = 2000;
  int warmup = 200;
  int domain_id = 160;
  std::string pong;  // hidden: run as the pong process of this transport choice
};

const std::map<std::string, dds::Transports>& transport_choices() {
  static const std::map<std::string, dds::Transports> choices = {
      {"loopback_default", dds::Transports::loopback_default},
      {"shm_only", dds::Transports::shm_only},
      {"udp_loopback_only", dds::Transports::udp_loopback_only}};
  return choices;
}

int run_dds_bench(const DdsBenchOptions& o) {
  if (!o.pong.empty()) return run_pong(transport_choices().at(o.pong), o.domain_id);
  const int last = o.domain_id + static_cast<int>(o.transports.size()) - 1;
  if (last > dds::kMaxDomainId) {
    throw std::runtime_error("--domain-id " + std::to_string(o.domain_id) + ": the " +
                             std::to_string(o.transports.size()) +
                             " transport choices need ids up to " + std::to_string(last) +
                             ", past " + std::to_string(dds::kMaxDomainId));
  }
  std::vector<dds::Transports> transports;
  for (const std::string& name : o.transports) transports.push_back(transport_choices().at(name));
  print_ping_pong(run_ping_pongs(transports, o.domain_id, o.round_trips, o.warmup), o.round_trips,
                  o.warmup);
  return 0;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Measure in-process decision steps per second; `dds`, `graph`: the node graph; "
      "`small_body`: the small_body environment in process and through its graph");
  cmd->add_option("--episodes", opts->episodes, "Episodes per measurement")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", opts->seed, "First episode seed")
      ->check(unsigned_64())
      ->capture_default_str();
  cmd->add_option("--set", opts->overrides, "Override a scenario key: key.path=value")->take_all();
  cmd->require_subcommand(0, 1);

  auto dds_opts = std::make_shared<DdsBenchOptions>();
  CLI::App* dds_cmd = cmd->add_subcommand(
      "dds", "Raw Fast DDS ping-pong between two processes: one-way latency per transport");
  dds_cmd->add_option("--transports", dds_opts->transports, "Transport choices to measure")
      ->check(CLI::IsMember({"loopback_default", "shm_only", "udp_loopback_only"}))
      ->capture_default_str();
  dds_cmd->add_option("--round-trips", dds_opts->round_trips, "Timed round trips per transport")
      ->check(CLI::Range(2000, 10000000))
      ->capture_default_str();
  dds_cmd->add_option("--warmup", dds_opts->warmup, "Untimed round trips first")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  dds_cmd
      ->add_option("--domain-id", dds_opts->domain_id,
                   "DDS domain of the first transport choice (the next ones take the next ids)")
      ->check(CLI::Range(0, dds::kMaxDomainId))
      ->capture_default_str();
  dds_cmd->add_option("--pong", dds_opts->pong, "Run as the pong process (internal)")
      ->check(CLI::IsMember({"loopback_default", "shm_only", "udp_loopback_only"}))
      ->group("");

  auto graph_opts = std::make_shared<GraphBenchOptions>();
  graph_opts->launch_file = default_launch_file();
  graph_opts->policy_file = default_policy_file();
  CLI::App* graph_cmd = cmd->add_subcommand(
      "graph",
      "The node graph in one run: ping-pong, lockstep decision step and mission wall time against "
      "in process, paced /sim/clock jitter");
  graph_cmd->add_option("--launch", graph_opts->launch_file, "The earth_imaging launch file")
      ->capture_default_str();
  graph_cmd->add_option("--policy", graph_opts->policy_file, "Policy of the in-process run")
      ->capture_default_str();
  graph_cmd->add_option("--runs", graph_opts->runs, "Lockstep missions through the graph")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  graph_cmd->add_option("--round-trips", graph_opts->round_trips, "Ping-pong round trips")
      ->check(CLI::Range(2000, 10000000))
      ->capture_default_str();
  graph_cmd->add_option("--warmup", graph_opts->warmup, "Untimed ping-pong round trips first")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  graph_cmd->add_option("--paced-seconds", graph_opts->paced_seconds, "Wall time of each paced run")
      ->check(finite_range(2.0, 3600.0))
      ->capture_default_str();
  graph_cmd
      ->add_option("--domain-id", graph_opts->domain_id,
                   "First of the six DDS domains used (ping-pong x3, lockstep, paced x2)")
      ->check(CLI::Range(0, dds::kMaxDomainId - 5))
      ->capture_default_str();
  graph_cmd->add_flag("--keep-logs", graph_opts->keep_logs,
                      "Keep the temporary directory of launch logs and summaries");
  graph_cmd->add_flag("--security", graph_opts->security,
                      "Each lockstep run again with DDS Security on; report the cost beside it");

  auto small_body_opts = std::make_shared<SmallBodyBenchOptions>();
  small_body_opts->policy_file = default_small_body_policy_file();
  small_body_opts->launch_file = default_small_body_launch_file();
  CLI::App* small_body_cmd = cmd->add_subcommand(
      "small_body",
      "small_body in process (steps per second, mission wall time, allocations per step; truth "
      "and EKF) and through its node graph (lockstep launches against in process)");
  small_body_cmd
      ->add_option("--episodes", small_body_opts->episodes,
                   "Timed seven-day episodes per in-process row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  small_body_cmd->add_option("--seed", small_body_opts->seed, "First episode seed in process")
      ->check(unsigned_64())
      ->capture_default_str();
  small_body_cmd
      ->add_option("--set", small_body_opts->overrides,
                   "Override a scenario or mdp key: key.path=value (in process and in the graph)")
      ->take_all();
  small_body_cmd
      ->add_option("--policy", small_body_opts->policy_file,
                   "Network policy file (in process and in the graph)")
      ->capture_default_str();
  small_body_cmd->add_option("--launch", small_body_opts->launch_file, "The small_body launch file")
      ->capture_default_str();
  small_body_cmd
      ->add_option("--runs", small_body_opts->runs,
                   "Lockstep missions through the graph (0: in process only)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  small_body_cmd->add_option("--domain-id", small_body_opts->domain_id, "DDS domain of the graph")
      ->check(CLI::Range(0, dds::kMaxDomainId))
      ->capture_default_str();
  small_body_cmd->add_flag("--keep-logs", small_body_opts->keep_logs,
                           "Keep the temporary directory of launch logs and summaries");

  auto low_thrust_opts = std::make_shared<LowThrustBenchOptions>();
  low_thrust_opts->policy_file = default_low_thrust_policy_file();
  low_thrust_opts->config_file = default_low_thrust_config_file();
  CLI::App* low_thrust_cmd = cmd->add_subcommand(
      "low_thrust",
      "low_thrust in process (steps per second in each of the paper's environments, allocations "
      "per step) and `corvus train`'s steps per second for 1 and 2 threads");
  low_thrust_cmd
      ->add_option("--episodes", low_thrust_opts->episodes, "Timed episodes per in-process row")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  low_thrust_cmd->add_option("--seed", low_thrust_opts->seed, "First episode seed")
      ->check(unsigned_64())
      ->capture_default_str();
  low_thrust_cmd->add_option("--policy", low_thrust_opts->policy_file, "Network policy file")
      ->capture_default_str();
  low_thrust_cmd->add_option("--config", low_thrust_opts->config_file, "Training config of (b)")
      ->capture_default_str();
  low_thrust_cmd
      ->add_option("--train-updates", low_thrust_opts->train_updates,
                   "PPO updates per training row (0: skip the training rows)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();

  auto train_opts = std::make_shared<TrainBenchOptions>();
  train_opts->config_file = default_train_bench_config_file();
  train_opts->mpiexec = default_mpiexec();
  if (!built_with_mpi()) train_opts->ranks.clear();  // the rows of one process only
  CLI::App* train_cmd = cmd->add_subcommand(
      "train",
      "`corvus train`'s steps per second for each number of MPI ranks and threads, the cost of "
      "the exchanges between ranks per update, and that every row trains the same policy file");
  train_cmd->add_option("--config", train_opts->config_file, "Training config")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  train_cmd->add_option("--updates", train_opts->updates, "PPO updates per row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  train_cmd
      ->add_option("--ranks", train_opts->ranks,
                   "MPI rank counts, one row each under mpirun (beside the rows of one "
                   "process without it)")
      ->delimiter(',')
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  train_cmd->add_option("--threads", train_opts->threads, "Threads per process, a row each")
      ->delimiter(',')
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  train_cmd->add_option("--mpiexec", train_opts->mpiexec, "The MPI launcher")
      ->capture_default_str();

  return [cmd, opts, dds_cmd, dds_opts, graph_cmd, graph_opts, small_body_cmd, small_body_opts,
          low_thrust_cmd, low_thrust_opts, train_cmd, train_opts]() {
    // bench's own options serve the earth_imaging measurement only; given before a subcommand
    // they would be silently ignored.
    if (dds_cmd->parsed() || graph_cmd->parsed() || small_body_cmd->parsed() ||
        low_thrust_cmd->parsed() || train_cmd->parsed()) {
      for (const char* name : {"--episodes", "--seed", "--set"})
        if (cmd->count(name) > 0)
          throw CLI::ValidationError(name,
                                     "an option of `corvus bench` itself; a subcommand "
                                     "takes its own after its name");
    }
    if (dds_cmd->parsed()) return run_dds_bench(*dds_opts);
    if (graph_cmd->parsed()) return run_graph_bench(*graph_opts);
    if (small_body_cmd->parsed()) return run_small_body_bench(*small_body_opts);
    if (low_thrust_cmd->parsed()) return run_low_thrust_bench(*low_thrust_opts);
    if (train_cmd->parsed()) return run_train_bench(*train_opts);
    const sim::EarthImagingScenario scenario =
        sim::load_earth_imaging_scenario("", opts->overrides);
    policy::EarthImagingEnv env(scenario, shield::Shield::embedded("earth_imaging"),
                                policy::EarthImagingEnvOptions{true});
    const auto pi = policy::make_baseline_policy();
    std::array<double, policy::EarthImagingEnv::action_count> preference{};

    // Warm-up episode, then timed episodes; allocations are counted inside step() only.
    policy::run_earth_imaging_episode(env, *pi, opts->seed);
    long steps = 0;
    std::uint64_t step_allocations = 0;
    double step_seconds = 0.0;
    for (int e = 0; e < opts->episodes; ++e) {
      pi->begin_episode(opts->seed + 1 + e);
      env.reset(opts->seed + 1 + e);
      while (!env.done()) {
        const int action = pi->act(env, preference);
        const std::uint64_t before = heap_allocation_count();
        const auto t0 = std::chrono::steady_clock::now();
        env.step(action, preference);
        const auto t1 = std::chrono::steady_clock::now();
        step_allocations += heap_allocation_count() - before;
        step_seconds += std::chrono::duration<double>(t1 - t0).count();
        ++steps;
      }
    }
    const double rate = steps / step_seconds;
    std::printf("earth_imaging in-process environment (one core, baseline policy, shield on)\n");
    std::printf("  decision steps            %ld over %d episodes\n", steps, opts->episodes);
    std::printf("  decision steps per second %.0f  (goal >= 5000; bsk_rl ~29 per core: %.0fx)\n",
                rate, rate / 29.0);
    std::printf("  microseconds per step     %.1f\n", 1e6 / rate);
    std::printf("  heap allocations per step %.3f  (goal 0)\n",
                static_cast<double>(step_allocations) / steps);
    return 0;
  };
}

}  // namespace corvus::cli
