// The processes of one training or evaluation run, as the trainer and the evaluation see them:
// ranks 0 .. size-1 that split environments and episodes between them and exchange blocks of
// bytes. No MPI here: `corvus` gives an MPI communicator (nodes/corvus/mpi_world.hpp) when it
// runs under mpirun, and everything else gets the single process, for which every exchange is a
// no-op. Results never depend on the number of ranks because every reduction is done in a fixed
// order after an exchange of the parts (never by MPI_Allreduce, whose summation order MPI leaves
// to the implementation and the rank count).
#pragma once

#include <cstddef>
#include <exception>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace corvus::parallel {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  /// MPI_Allgatherv in place: every rank passes the same-sized `buffer` with its own block
  /// [displacements[rank], + counts[rank]) filled (counts and displacements in bytes, one per
  /// rank); on return every block holds its owner's bytes on every rank.
  virtual void allgather_in_place(std::span<std::byte> buffer, std::span<const int> counts,
                                  std::span<const int> displacements) = 0;
  /// Returns once every rank has called it (MPI_Barrier).
  virtual void barrier() = 0;
  /// Every rank's bytes (of any length), in rank order, on every rank.
  virtual std::vector<std::vector<std::byte>> allgather(std::span<const std::byte> mine) = 0;
  /// Ends every process of the run now with `exit_code` (MPI_Abort), after this process wrote
  /// `line` (one line naming its rank) to stderr. For failures only one rank meets.
  [[noreturn]] virtual void abort_run(std::string_view line, int exit_code) = 0;
};

/// The run of one process: rank 0 of 1.
Communicator& single_process();

/// The items rank `rank` of `size` owns of `n`: [begin, end) = [rank n / size, (rank+1) n / size)
/// (contiguous, in rank order, sizes differing by at most one).
struct Share {
  int begin = 0;
  int end = 0;
  int count() const { return end - begin; }
};
Share share_of(int n, int rank, int size);

/// `data` holds `items` consecutive equal-sized items, of which this rank filled its share
/// (share_of(items, rank, size)); on return every rank holds every item.
template <class T>
void allgather_shares(Communicator& comm, std::span<T> data, int items) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (comm.size() == 1 || items == 0) return;
  const std::size_t item_bytes = data.size_bytes() / static_cast<std::size_t>(items);
  std::vector<int> counts(static_cast<std::size_t>(comm.size()));
  std::vector<int> displacements(counts.size());
  for (int r = 0; r < comm.size(); ++r) {
    const Share s = share_of(items, r, comm.size());
    counts[static_cast<std::size_t>(r)] =
        static_cast<int>(item_bytes * static_cast<std::size_t>(s.count()));
    displacements[static_cast<std::size_t>(r)] =
        static_cast<int>(item_bytes * static_cast<std::size_t>(s.begin));
  }
  comm.allgather_in_place(std::as_writable_bytes(data), counts, displacements);
}

/// The run agrees on whether a phase every rank goes through (loading, checking) failed: every
/// rank passes the exception it met (or nullptr) and, if any rank met one, every rank throws: its
/// own, or else the lowest failing rank's message as "rank K: ..." (a ConfigError if that one was).
/// With one process it rethrows `mine`, if any.
void agree_on_failure(Communicator& comm, std::exception_ptr mine);

/// Runs `phase` on every rank and agrees on its failure (agree_on_failure).
template <class Phase>
void agreed_phase(Communicator& comm, Phase&& phase) {
  std::exception_ptr mine;
  try {
    phase();
  } catch (...) {
    mine = std::current_exception();
  }
  agree_on_failure(comm, mine);
}

/// The rank this process was started as by an MPI launcher (OpenMPI's OMPI_COMM_WORLD_RANK, PMIx's
/// PMIX_RANK, MPICH/Hydra's PMI_RANK), 0 when not started by one. Known before MPI_Init, so a
/// command can let rank 0 alone print the refusals every rank meets alike.
int launched_rank();
/// Whether this process was started by an MPI launcher (one of those variables is set).
bool launched_by_mpi();

}  // namespace corvus::parallel
