// `corvus bench train`: `corvus train`'s environment steps per second on this machine for each
// number of MPI ranks and threads asked for (issue 19), each row a real `corvus train` process
// (under `mpirun -np R` for R ranks, loopback and shared memory only), with what the exchanges
// between ranks cost per update, the speed-up against one process with one thread, and a check
// that every row wrote the same policy file. Figures, never pass/fail timing.
#pragma once

#include <string>
#include <vector>

namespace corvus::cli {

struct TrainBenchOptions {
  std::string config_file;            ///< the training config (default earth_imaging's)
  int updates = 20;                   ///< PPO updates per row
  std::vector<int> ranks = {1, 2};    ///< MPI rank counts (rows under mpirun)
  std::vector<int> threads = {1, 2};  ///< threads per process
  std::string mpiexec;                ///< the MPI launcher (default: the one CMake found)
};

/// Throws config::ConfigError (one line naming the option) for a bad config or launcher, before
/// anything is measured.
int run_train_bench(const TrainBenchOptions& options);

std::string default_train_bench_config_file();
std::string default_mpiexec();

}  // namespace corvus::cli
