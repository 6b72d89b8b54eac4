// corvus train: train a policy with the in-process PPO trainer (policy/ppo/trainer.hpp) on the
// scenario's TrainingEnv, and write the policy file.
//
//   corvus train --scenario NAME --config FILE --out POLICY [--seed S] [--threads N]
//                [--resume CKPT] [--checkpoint CKPT] [--log CSV] [--set key.path=value ...]
//                [--progress auto|always|never]
//
// Progress (issue 16), on stdout: on a terminal, one line redrawn after every update (at most 10
// times a second) with a bar, updates done, updates/s, steps/s, the mean return of the latest
// update in which episodes ended and the ETA (nodes/corvus/progress.hpp); anywhere else the
// trainer's plain line every log_every_updates updates and at the last ("update 8/40  steps
// 3072/15360 ...  ETA 0:00:07", the format of before the bar). `auto` (the default) and `always`
// are the same here (`always` is for eval, whose plain lines are off by default); `never` prints
// neither. Under an MPI launcher the output is never taken for a terminal: OpenMPI gives rank 0 a
// pseudo-terminal for stdout even when mpirun's own output goes to a file.
//
// Everything that can be refused is refused before training starts and before anything is
// written (exit 2, one line): a missing or bad config, a --scenario that is not the config's, bad
// scenario overrides, a checkpoint that does not match, an --out in a missing directory.
// SIGINT finishes the current update, writes the checkpoint and exits with 130; a second SIGINT
// kills the process (the handler is reset after the first).
//
// Under MPI (`mpirun -np R corvus train ...`) every rank runs this command: the ranks share the
// environments and the gradient chunks (policy/ppo/trainer.hpp) and the policy file is the same
// bits for any R. The refusals are agreed on, so rank 0 alone prints one; rank 0 alone prints
// progress and writes files. mpirun ends the job on Ctrl-C (the last checkpoint is whole:
// checkpoints are written to a temporary file and renamed); SIGINT to the ranks themselves
// (`kill -INT` of each rank's pid) stops at the end of the update as in one process.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nodes/corvus/commands.hpp"
#include "nodes/corvus/mpi_world.hpp"
#include "nodes/corvus/progress.hpp"
#include "policy/env/training_env.hpp"
#include "policy/parallel/communicator.hpp"
#include "policy/ppo/train_config.hpp"
#include "policy/ppo/trainer.hpp"
#include "sim/base/code_version.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::cli {
namespace {

struct TrainOptions {
  std::string scenario;
  std::string config;
  std::string out;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string resume;
  std::string checkpoint;
  std::string log;
  std::vector<std::string> overrides;
  std::string progress = "auto";
};

// The SIGINT flag: the handler does nothing else (a lock-free atomic store is async-signal-safe).
std::atomic<bool> interrupt_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_sigint(int) {
  interrupt_requested.store(true);
}

/// Installs the SIGINT handler for the lifetime of the object (SA_RESETHAND: a second SIGINT
/// takes the default action), restoring the previous disposition after.
class SigintGuard {
 public:
  SigintGuard() {
    interrupt_requested.store(false);
    struct sigaction action {};
    action.sa_handler = on_sigint;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &previous_);
  }
  ~SigintGuard() { sigaction(SIGINT, &previous_, nullptr); }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  struct sigaction previous_ {};
};

/// The directory of `path` must exist, so a finished run never fails at its last write.
void check_writable_location(const std::string& option, const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw config::ConfigError(option + " " + path + ": directory " + parent.string() +
                              " does not exist");
  }
}

}  // namespace

Command add_train_command(CLI::App& app) {
  auto opts = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand("train", "Train a policy with PPO in process");
  cmd->add_option("--scenario", opts->scenario, "Scenario name (must match the config's)")
      ->required()
      ->check(CLI::IsMember(policy::training_scenarios()));
  cmd->add_option("--config", opts->config, "Training config YAML (e.g. policy/configs/...)")
      ->required();
  cmd->add_option("--out", opts->out, "The policy file to write")->required();
  cmd->add_option("--seed", opts->seed,
                  "Seed of the run (default 1; when resuming, the checkpoint's)")
      ->check(unsigned_64());
  cmd->add_option("--threads", opts->threads, "Rollout threads (results do not depend on it)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_option("--resume", opts->resume, "Continue from this checkpoint");
  cmd->add_option("--checkpoint", opts->checkpoint, "Checkpoint file (default: <out>.ckpt)");
  cmd->add_option("--log", opts->log, "CSV log, one row per update");
  cmd->add_option("--set", opts->overrides, "Override a scenario key: key.path=value")->take_all();
  cmd->add_option("--progress", opts->progress,
                  "auto: a progress bar on a terminal, else a line every log_every_updates "
                  "updates; always: the same; never: neither")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();

  return [opts, cmd]() {
    RunWorld world;
    return world.run([&]() -> int {
      parallel::Communicator& comm = world.communicator();
      policy::TrainConfig config;
      std::string checkpoint;
      policy::TrainerOptions options;
      parallel::agreed_phase(comm, [&] {
        config = policy::load_train_config(opts->config, policy::training_scenarios());
        policy::check_ranks_share_envs(config, comm.size());
        if (config.scenario != opts->scenario) {
          throw config::ConfigError("--scenario " + opts->scenario + ": " + opts->config +
                                    " is a config for scenario " + config::quote(config.scenario));
        }
        // The overrides are checked here, before anything is printed or written: the config's own
        // first, so that an error in them names the config file and key.
        try {
          policy::make_training_env(config.scenario, config.scenario_overrides, config.shield);
        } catch (const config::ConfigError& e) {
          const std::string what = e.what();
          const std::string set = "--set ";
          throw config::ConfigError(opts->config + ": scenario_overrides: " +
                                    (what.rfind(set, 0) == 0 ? what.substr(set.size()) : what));
        }
        // --set overrides follow the config's (the later assignment wins) and are recorded with
        // them.
        config.scenario_overrides.insert(config.scenario_overrides.end(), opts->overrides.begin(),
                                         opts->overrides.end());
        if (!opts->overrides.empty())
          policy::make_training_env(config.scenario, config.scenario_overrides, config.shield);
        check_writable_location("--out", opts->out);
        checkpoint = opts->checkpoint.empty() ? opts->out + ".ckpt" : opts->checkpoint;
        check_writable_location("--checkpoint", checkpoint);
        if (!opts->log.empty()) check_writable_location("--log", opts->log);

        options.seed = opts->seed;
        if (!opts->resume.empty() && cmd->count("--seed") == 0)
          options.seed = policy::load_policy_file(opts->resume).seed;
      });
      options.threads = opts->threads;
      options.out_path = opts->out;
      options.checkpoint_path = checkpoint;
      options.resume_path = opts->resume;
      options.log_path = opts->log;
      options.code_version = build_code_version();
      options.stop = &interrupt_requested;
      options.communicator = &comm;
      // Progress on rank 0 (the top of this file): the bar on a terminal, else the plain lines.
      std::optional<ProgressBar> bar;
      const bool terminal = is_terminal(stdout) && !parallel::launched_by_mpi();
      if (!world.writer() || opts->progress == "never" || terminal) options.progress = nullptr;
      if (world.writer() && opts->progress != "never" && terminal) {
        // The mean return shown is the latest update's in which episodes ended.
        options.on_update = [&bar,
                             mean_return = std::nan("")](const policy::TrainProgress& p) mutable {
          const ProgressBar::Clock::time_point now = ProgressBar::Clock::now();
          if (!bar) {  // started with the run: a resumed run's earlier updates are not in the rate
            bar.emplace("train", p.updates_total, "updates", stdout, true,
                        now - std::chrono::duration_cast<ProgressBar::Clock::duration>(
                                  std::chrono::duration<double>(p.elapsed_seconds)),
                        p.first_update);
            bar->set_columns(terminal_columns(stdout));
          }
          if (!std::isnan(p.mean_return)) mean_return = p.mean_return;
          char extra[96];
          if (std::isnan(mean_return)) {
            std::snprintf(extra, sizeof extra, "%.0f steps/s, mean return -", p.steps_per_s);
          } else {
            std::snprintf(extra, sizeof extra, "%.0f steps/s, mean return %.2f", p.steps_per_s,
                          mean_return);
          }
          bar->update(p.updates_done, extra, now);
        };
      }
      const policy::TrainingEnvFactory factory = [&config](int) {
        return policy::make_training_env(config.scenario, config.scenario_overrides, config.shield);
      };

      const std::string ranks = comm.size() == 1
                                    ? std::string()
                                    : " on each of " + std::to_string(comm.size()) + " ranks";
      if (world.writer()) {
        std::printf(
            "corvus train: %s, %lld steps (%lld updates of %d envs x %d steps), seed %llu, "
            "%d thread%s%s%s\n",
            config.scenario.c_str(), config.num_updates() * config.batch_size(),
            config.num_updates(), config.num_envs, config.rollout_steps,
            static_cast<unsigned long long>(options.seed), options.threads,
            options.threads == 1 ? "" : "s", ranks.c_str(),
            opts->resume.empty() ? "" : (", resuming " + opts->resume).c_str());
        std::fflush(stdout);
      }
      const SigintGuard sigint;
      const policy::TrainResult result = policy::train_ppo(config, factory, options);
      if (bar) bar->finish();
      if (!world.writer()) return result.interrupted ? 130 : 0;
      // This run's figures (`corvus bench train` reads this line): rank 0's wall time in the
      // exchanges between ranks, and in the waits for the slowest rank before them.
      const long long run_updates = std::max<long long>(1, result.run_updates);
      std::printf(
          "trained %lld steps in %.3f s: %.0f steps/s, %.1f%% in rollouts, %.3f ms an update in "
          "exchanges between ranks and %.3f ms waiting for them\n",
          run_updates * config.batch_size(), result.run_seconds,
          static_cast<double>(run_updates * config.batch_size()) /
              std::max(result.run_seconds, 1e-9),
          100.0 * result.rollout_seconds / std::max(result.run_seconds, 1e-9),
          1e3 * result.exchange_seconds / static_cast<double>(run_updates),
          1e3 * result.exchange_wait_seconds / static_cast<double>(run_updates));
      if (result.interrupted) {
        std::printf(
            "interrupted after update %lld (%lld steps): wrote checkpoint %s; continue with "
            "--resume %s\n",
            result.updates, result.steps, checkpoint.c_str(), checkpoint.c_str());
        return 130;
      }
      std::printf("wrote %s (%lld steps) and checkpoint %s\n", opts->out.c_str(), result.steps,
                  checkpoint.c_str());
      return 0;
    });
  };
}

}  // namespace corvus::cli
