#include "nodes/corvus/mpi_world.hpp"

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#if CORVUS_HAVE_MPI
#include <mpi.h>
#endif

namespace corvus::cli {
namespace {

#if CORVUS_HAVE_MPI
/// MPI_COMM_WORLD. Exchanges use MPI_Allgather(v) of bytes; MPI's default error handler
/// (MPI_ERRORS_ARE_FATAL) ends the whole run on a failed call.
class MpiWorld final : public parallel::Communicator {
 public:
  MpiWorld() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiWorld() override { MPI_Finalize(); }

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void allgather_in_place(std::span<std::byte> buffer, std::span<const int> counts,
                          std::span<const int> displacements) override {
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, buffer.data(), counts.data(),
                   displacements.data(), MPI_BYTE, MPI_COMM_WORLD);
  }

  void barrier() override { MPI_Barrier(MPI_COMM_WORLD); }

  std::vector<std::vector<std::byte>> allgather(std::span<const std::byte> mine) override {
    if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::runtime_error("mpi: a block of more than 2 GiB cannot be exchanged");
    const int length = static_cast<int>(mine.size());
    std::vector<int> lengths(static_cast<std::size_t>(size_));
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    std::vector<int> displacements(lengths.size());
    long long total = 0;
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      displacements[r] = static_cast<int>(total);
      total += lengths[r];
    }
    if (total > std::numeric_limits<int>::max())
      throw std::runtime_error("mpi: more than 2 GiB cannot be exchanged at once");
    std::vector<std::byte> all(static_cast<std::size_t>(total));
    MPI_Allgatherv(mine.data(), length, MPI_BYTE, all.data(), lengths.data(), displacements.data(),
                   MPI_BYTE, MPI_COMM_WORLD);
    std::vector<std::vector<std::byte>> out(lengths.size());
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      const auto* begin = all.data() + displacements[r];
      out[r].assign(begin, begin + lengths[r]);
    }
    return out;
  }

  [[noreturn]] void abort_run(std::string_view line, int exit_code) override {
    std::fprintf(stderr, "%.*s\n", static_cast<int>(line.size()), line.data());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, exit_code);
    std::_Exit(exit_code);
  }

 private:
  int rank_ = 0;
  int size_ = 1;
};
#endif

/// The world size the launcher announced (1 when none did).
int launched_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* value = std::getenv(name); value != nullptr && *value != '\0')
      return std::atoi(value);
  }
  return 1;
}

}  // namespace

bool built_with_mpi() {
  return CORVUS_HAVE_MPI != 0;
}

RunWorld::RunWorld() {
#if CORVUS_HAVE_MPI
  if (parallel::launched_by_mpi()) {
    owned_ = std::make_unique<MpiWorld>();
    communicator_ = owned_.get();
    return;
  }
#else
  if (parallel::launched_by_mpi() && launched_size() > 1) {
    throw std::runtime_error("started on " + std::to_string(launched_size()) +
                             " MPI ranks, but this corvus was built without MPI "
                             "(CORVUS_MPI=OFF or no MPI found): run it without mpirun");
  }
#endif
  communicator_ = &parallel::single_process();
}

RunWorld::~RunWorld() = default;

}  // namespace corvus::cli
