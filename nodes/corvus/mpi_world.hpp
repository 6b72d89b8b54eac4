// The ranks of a `corvus train` or `corvus eval` run: MPI's world when the process was started by
// an MPI launcher (mpirun, srun) and corvus was built with MPI (CMake option CORVUS_MPI, on when
// CMake's FindMPI finds one), else this process alone. Single-process runs never initialise MPI.
#pragma once

#include <cstdio>
#include <exception>
#include <memory>

#include "nodes/corvus/app.hpp"
#include "policy/parallel/communicator.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::cli {

/// Whether this build can run on MPI ranks.
bool built_with_mpi();

/// MPI_Init on construction when launched by MPI (MPI_THREAD_FUNNELED: only the main thread
/// exchanges), MPI_Finalize on destruction. Throws std::runtime_error when launched on more than
/// one rank by a build without MPI.
class RunWorld {
 public:
  RunWorld();
  ~RunWorld();
  RunWorld(const RunWorld&) = delete;
  RunWorld& operator=(const RunWorld&) = delete;

  parallel::Communicator& communicator() { return *communicator_; }
  bool writer() const { return communicator_->rank() == 0; }

  /// Runs a command's body and returns its exit code. A refusal or failure it throws is printed
  /// here, by rank 0 alone, as main prints them (exit 2 for a config error, 1 otherwise), while
  /// the world is still up: printed after MPI_Finalize, rank 0's line could be lost, because
  /// mpirun ends the job once another rank has exited non-zero.
  template <class Body>
  int run(Body&& body) {
    try {
      return body();
    } catch (const config::ConfigError& e) {
      if (writer()) std::fputs(refusal_line(e.what()).c_str(), stderr);
      return 2;
    } catch (const std::exception& e) {
      if (writer()) std::fputs(refusal_line(e.what()).c_str(), stderr);
      return 1;
    }
  }

 private:
  std::unique_ptr<parallel::Communicator> owned_;
  parallel::Communicator* communicator_ = nullptr;
};

}  // namespace corvus::cli
