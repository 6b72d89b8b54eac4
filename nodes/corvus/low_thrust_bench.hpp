// `corvus bench low_thrust`: the low_thrust figures of seed paper 002 (issue 14), reported as
// figures and ratios, never as pass/fail timing checks.
//
//   (a) in process, one thread: decision steps per second of policy::LowThrustEnv in each of the
//       paper's six environments, under the shipped π_unp (network inference included) and under a
//       fixed action (the environment alone), and the heap allocations per step after reset;
//   (b) training: `corvus train`'s environment steps per second with a config (default π_unp's),
//       for 1 and 2 threads, over a few updates, and the wall time that implies for the shipped
//       budget and for the paper's 48e6 steps.
#pragma once

#include <cstdint>
#include <string>

namespace corvus::cli {

struct LowThrustBenchOptions {
  std::string policy_file;    ///< the network policy of (a)
  std::string config_file;    ///< the training config of (b)
  int episodes = 5000;        ///< timed episodes per row of (a)
  std::uint64_t seed = 1000;  ///< first episode seed of (a)
  int train_updates = 10;     ///< PPO updates per row of (b); 0: skip (b)
};

/// Throws config::ConfigError (one line naming the option) for a missing file, before anything
/// is measured.
int run_low_thrust_bench(const LowThrustBenchOptions& options);

std::string default_low_thrust_policy_file();
std::string default_low_thrust_config_file();

}  // namespace corvus::cli
