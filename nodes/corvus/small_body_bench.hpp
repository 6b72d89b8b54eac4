// `corvus bench small_body`: the small_body environment's figures (seed paper 001), reported as
// figures and ratios, never as pass/fail timing checks.
//
//   (a) in process, one thread: decision steps per second of policy::SmallBodyEnv (the whole
//       simulator of a seven-day episode) under the shipped policy (network inference included)
//       and under the scripted baseline, the median wall time of one mission, and the heap
//       allocations per step after reset (the counter of nodes/corvus/allocation_counter.hpp);
//       once with the scenario as given (--set) and once more with mdp.observation=ekf_estimate
//       (the EKF in the loop).
//   (b) through the node graph: lockstep missions of launch_configs/small_body.yaml (`corvus
//       launch`, on one DDS domain, with the helpers of nodes/corvus/bench_support.hpp): launch and
//       loop wall time and decision-step latency per run, the mission wall time against the same
//       episode in process (seed 1000, the same policy and overrides), and whether the trajectory
//       hashes agree.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace corvus::cli {

struct SmallBodyBenchOptions {
  std::string policy_file;             ///< the network policy (both parts)
  std::string launch_file;             ///< the small_body launch file of part (b)
  int episodes = 5;                    ///< timed seven-day episodes per row of (a)
  std::uint64_t seed = 1000;           ///< first episode seed of (a)
  std::vector<std::string> overrides;  ///< --set: scenario and mdp overrides (both parts)
  int runs = 3;                        ///< lockstep missions through the graph; 0: skip (b)
  int in_process_runs = 5;             ///< in-process repeats of the graph's episode
  int domain_id = 166;                 ///< the DDS domain of (b)
  bool keep_logs = false;              ///< keep the temporary directory of (b)
};

/// Runs (a) and (b) and prints the figures. Throws config::ConfigError (one line naming the
/// option) for a missing policy file or a bad --set, before anything is measured; returns 1 if
/// the graph's trajectory hash differs from the in-process one, else 0.
int run_small_body_bench(const SmallBodyBenchOptions& options);

/// The shipped small_body policy and launch file (in the source tree this executable was built
/// from).
std::string default_small_body_policy_file();
std::string default_small_body_launch_file();

}  // namespace corvus::cli
