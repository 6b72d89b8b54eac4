#include "nodes/corvus/train_bench.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "nodes/corvus/bench_support.hpp"
#include "nodes/corvus/mpi_world.hpp"
#include "policy/env/training_env.hpp"
#include "policy/ppo/train_config.hpp"
#include "sim/base/atomic_file.hpp"
#include "sim/config/yaml_config.hpp"

#ifndef CORVUS_MPIEXEC
#define CORVUS_MPIEXEC ""
#endif

namespace corvus::cli {
namespace {

/// What `corvus train` reports on its last line (train_command.cpp: "trained ... steps/s ...").
struct TrainFigures {
  double steps_per_s = 0.0;
  double rollout_percent = 0.0;
  double exchange_ms_per_update = 0.0;
  double wait_ms_per_update = 0.0;
};

std::optional<TrainFigures> parse_figures(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::optional<TrainFigures> found;
  while (std::getline(in, line)) {
    TrainFigures f;
    long long steps = 0;
    double seconds = 0.0;
    if (std::sscanf(line.c_str(),
                    "trained %lld steps in %lf s: %lf steps/s, %lf%% in rollouts, "
                    "%lf ms an update in exchanges between ranks and %lf ms waiting for them",
                    &steps, &seconds, &f.steps_per_s, &f.rollout_percent, &f.exchange_ms_per_update,
                    &f.wait_ms_per_update) == 6)
      found = f;
  }
  return found;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string self_executable() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

}  // namespace

std::string default_train_bench_config_file() {
  return source_tree_path("policy/configs/earth_imaging.yaml");
}

std::string default_mpiexec() {
  return CORVUS_MPIEXEC;
}

int run_train_bench(const TrainBenchOptions& o) {
  policy::TrainConfig config =
      policy::load_train_config(o.config_file, policy::training_scenarios());
  config.total_steps = static_cast<long long>(o.updates) * config.batch_size();
  config.checkpoint_every_updates = 0;
  config.log_every_updates = o.updates;
  const bool mpi_rows = !o.ranks.empty();
  if (mpi_rows && !built_with_mpi())
    throw config::ConfigError("--ranks: this corvus was built without MPI (CORVUS_MPI=OFF)");
  if (mpi_rows && (o.mpiexec.empty() || access(o.mpiexec.c_str(), X_OK) != 0))
    throw config::ConfigError("--mpiexec " + config::quote(o.mpiexec) +
                              ": not an executable MPI launcher");
  for (const int r : o.ranks)
    if (r > config.num_envs)
      throw config::ConfigError("--ranks " + std::to_string(r) + ": more ranks than the " +
                                std::to_string(config.num_envs) + " environments of " +
                                o.config_file);

  const std::string dir = make_temp_directory("corvus_bench_train_");
  const std::string config_path = dir + "/config.yaml";
  write_file_atomically(config_path, policy::train_config_yaml(config));
  std::printf("corvus train with %s (%s): %d updates of %d envs x %d steps = %lld steps a row\n",
              o.config_file.c_str(), config.scenario.c_str(), o.updates, config.num_envs,
              config.rollout_steps, config.total_steps);
  std::printf("  %-24s %12s %10s %12s %16s %12s\n", "processes", "steps/s", "speed-up", "rollouts",
              "transfers/upd", "waits/upd");
  // Loopback and shared memory only (as the MPI tests): OpenMPI's MCA parameters by environment.
  std::vector<std::string> environment =
      environment_with({"OMPI_MCA_btl=self,vader", "OMPI_MCA_btl_vader_single_copy_mechanism=none",
                        "OMPI_MCA_pml=ob1", "OMPI_MCA_oob_tcp_if_include=lo",
                        "OMPI_MCA_btl_tcp_if_include=lo", "OMPI_MCA_hwloc_base_binding_policy=none",
                        "OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"});
  // One row: `corvus train` as a child process (under mpirun for ranks > 0), its figures and
  // its policy file.
  int row = 0;
  const auto run_row = [&](int ranks, int threads) {
    const std::string out = dir + "/row" + std::to_string(row) + ".policy";
    const std::string log = dir + "/row" + std::to_string(row) + ".out";
    ++row;
    launch::SpawnRequest request;
    if (ranks > 0) request.argv = {o.mpiexec, "--oversubscribe", "-np", std::to_string(ranks)};
    for (const std::string& a :
         {self_executable(), std::string("train"), std::string("--scenario"), config.scenario,
          std::string("--config"), config_path, std::string("--out"), out, std::string("--threads"),
          std::to_string(threads), std::string("--seed"), std::string("1")})
      request.argv.push_back(a);
    request.environment = environment;
    const launch::UniqueFd output = open_for_output(log);
    request.stdout_fd = output.get();
    request.stderr_fd = output.get();
    launch::ChildProcess child = launch::ChildProcess::spawn(request);
    const std::optional<launch::ExitStatus> status = wait_exit(child, std::chrono::hours(2));
    const std::optional<TrainFigures> f = parse_figures(log);
    if (!status || !status->success() || !f) {
      throw std::runtime_error("bench train: the row of " + std::to_string(ranks) + " ranks x " +
                               std::to_string(threads) + " threads failed (" +
                               (status ? status->describe() : std::string("timed out")) +
                               "); its output is in " + log);
    }
    return std::pair{*f, read_file(out)};
  };
  std::vector<int> rows_ranks = {0};  // 0: one process, no mpirun (threads alone)
  rows_ranks.insert(rows_ranks.end(), o.ranks.begin(), o.ranks.end());
  // A warm-up run, not reported: the first process of a series runs measurably slower (page
  // cache, CPU clock), which would bias the baseline every speed-up is against.
  run_row(0, o.threads.front());
  double baseline = 0.0;
  std::string first_policy;
  bool identical = true;
  for (const int ranks : rows_ranks) {
    for (const int threads : o.threads) {
      const auto [f, policy] = run_row(ranks, threads);
      if (first_policy.empty()) first_policy = policy;
      identical = identical && policy == first_policy;
      if (baseline == 0.0) baseline = f.steps_per_s;
      const std::string what =
          ranks == 0
              ? "1 process x " + std::to_string(threads) + " thread" + (threads > 1 ? "s" : "")
              : std::to_string(ranks) + " rank" + (ranks > 1 ? "s" : "") + " x " +
                    std::to_string(threads) + " thread" + (threads > 1 ? "s" : "");
      char transfers[32] = "-", waits[32] = "-";
      if (ranks > 1) {
        std::snprintf(transfers, sizeof transfers, "%.2f ms", f.exchange_ms_per_update);
        std::snprintf(waits, sizeof waits, "%.2f ms", f.wait_ms_per_update);
      }
      std::printf("  %-24s %12.0f %9.2fx %11.0f%% %16s %12s\n", what.c_str(), f.steps_per_s,
                  f.steps_per_s / baseline, f.rollout_percent, transfers, waits);
      std::fflush(stdout);
    }
  }
  std::printf("  policy files of all rows: %s\n",
              identical ? "the same bytes" : "DIFFERENT (a determinism defect)");
  std::filesystem::remove_all(dir);
  return identical ? 0 : 1;
}

}  // namespace corvus::cli
