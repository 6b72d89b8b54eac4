// What every fuzz harness of tests/fuzz shares: the libFuzzer entry point each defines, the
// checks of what a refused input may throw, and a private temporary directory for loaders that
// read files.
//
// A harness returns 0 for every input: a refusal it documents (config::ConfigError and the like,
// one line) is caught inside it; anything else (another exception type, a multi-line message, a
// crash, a hang) escapes and is a finding, reported by libFuzzer or by the replay driver
// (replay_main.cpp) with the input that caused it.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace corvus::fuzz {

/// Thrown by a harness when an input broke an invariant that is not an exception of the code
/// under test (a two-line error message, a value a successful load should never return).
class InvariantBroken : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// A refusal is one line: every documented error type promises it (config::ConfigError,
/// tools::ArgumentError), and the command prints it as one line on stderr.
/// CORVUS_FUZZ_VERBOSE=1 prints each refusal (to see how deep the seeds of a corpus reach).
inline void expect_one_line(const char* what, std::string_view where) {
  const std::string_view text(what);
  static const bool verbose = std::getenv("CORVUS_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(where.size()), where.data(), what);
  if (text.empty() || text.find('\n') != std::string_view::npos ||
      text.find('\r') != std::string_view::npos)
    throw InvariantBroken(std::string(where) + ": the refusal is not one line: " +
                          std::string(text.substr(0, 300)));
}

/// A directory of this process under the system temporary directory, removed at exit.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "corvus_fuzz_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Writes `bytes` to `path` whole (truncating).
inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace corvus::fuzz
