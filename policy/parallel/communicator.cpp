#include "policy/parallel/communicator.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "sim/config/yaml_config.hpp"

namespace corvus::parallel {
namespace {

class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allgather_in_place(std::span<std::byte>, std::span<const int>,
                          std::span<const int>) override {}
  void barrier() override {}
  std::vector<std::vector<std::byte>> allgather(std::span<const std::byte> mine) override {
    return {std::vector<std::byte>(mine.begin(), mine.end())};
  }
  [[noreturn]] void abort_run(std::string_view line, int exit_code) override {
    std::fprintf(stderr, "%.*s\n", static_cast<int>(line.size()), line.data());
    std::exit(exit_code);
  }
};

// The failure record exchanged by agree_on_failure: one kind byte, then the message.
enum class Kind : unsigned char { none = 0, config = 1, other = 2 };

}  // namespace

Communicator& single_process() {
  static SingleProcess world;
  return world;
}

Share share_of(int n, int rank, int size) {
  const long long nn = n;
  return {static_cast<int>(nn * rank / size), static_cast<int>(nn * (rank + 1) / size)};
}

void agree_on_failure(Communicator& comm, std::exception_ptr mine) {
  if (comm.size() == 1) {
    if (mine) std::rethrow_exception(mine);
    return;
  }
  Kind kind = Kind::none;
  std::string message;
  if (mine) {
    try {
      std::rethrow_exception(mine);
    } catch (const config::ConfigError& e) {
      kind = Kind::config;
      message = e.what();
    } catch (const std::exception& e) {
      kind = Kind::other;
      message = e.what();
    } catch (...) {
      kind = Kind::other;
      message = "unknown exception";
    }
  }
  std::vector<std::byte> record(1 + message.size());
  record[0] = static_cast<std::byte>(kind);
  std::memcpy(record.data() + 1, message.data(), message.size());
  const std::vector<std::vector<std::byte>> all = comm.allgather(record);
  if (mine) std::rethrow_exception(mine);
  for (std::size_t r = 0; r < all.size(); ++r) {
    const std::vector<std::byte>& theirs = all[r];
    if (theirs.empty() || static_cast<Kind>(theirs[0]) == Kind::none) continue;
    const std::string text =
        "rank " + std::to_string(r) + ": " +
        std::string(reinterpret_cast<const char*>(theirs.data()) + 1, theirs.size() - 1);
    if (static_cast<Kind>(theirs[0]) == Kind::config) throw config::ConfigError(text);
    throw std::runtime_error(text);
  }
}

int launched_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    if (const char* value = std::getenv(name); value != nullptr && *value != '\0')
      return std::atoi(value);
  }
  return 0;
}

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

}  // namespace corvus::parallel
