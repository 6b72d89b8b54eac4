// The ranks of a `corvus train` or `corvus eval` run: MPI's world when the process was started by
// an MPI launcher (mpirun, srun) and corvus was built with MPI (CMake option CORVUS_MPI, on when
// CMake's FindMPI finds one), else this process alone. Single-process runs never initialise MPI.
#pragma once

#include <memory>

#include "policy/parallel/communicator.hpp"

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

 private:
  std::unique_ptr<parallel::Communicator> owned_;
  parallel::Communicator* communicator_ = nullptr;
};

}  // namespace corvus::cli
