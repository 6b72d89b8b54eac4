// The seeded mutation driver: the fuzz harnesses without libFuzzer (any compiler). Runs every
// file of the corpus directories (or single files) given, then --mutations N inputs made from
// them by a seeded generator: bit flips, byte overwrites with interesting values, inserts,
// deletes, chunk copies, splices of two inputs and swaps of YAML tokens and lines. Mutation k
// draws from its own generator seeded (seed, k), so `--seed S --only K` replays one case alone.
//
//   corvus_fuzz_<name>_replay CORPUS_DIR... [--mutations N] [--seed S] [--only K]
//                             [--max-len BYTES] [--timeout S] [--artifacts DIR] [--write FILE]
//
// --write FILE (with --only K): writes mutation K to FILE instead of running it (to add a case
// that once failed to the corpus).
//
// A failure (an exception the harness lets through, a crash, a sanitizer report, a case that runs
// longer than --timeout) writes the input to DIR/<harness>-failure (default: the working
// directory), prints how to replay it and exits non-zero.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_target.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
#define CORVUS_FUZZ_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define CORVUS_FUZZ_SANITIZED 1
#endif
#ifdef CORVUS_FUZZ_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif

#ifndef CORVUS_FUZZ_HARNESS
#define CORVUS_FUZZ_HARNESS "harness"
#endif

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

namespace {

// ---- the case being run, for the crash handlers (async-signal-safe writes only) -----------------
const Bytes* g_current = nullptr;
char g_description[256] = "";
char g_artifact[4096] = "";

void write_all(int fd, const void* p, std::size_t n) {
  const char* c = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t w = ::write(fd, c, n);
    if (w <= 0) return;
    c += w;
    n -= static_cast<std::size_t>(w);
  }
}

void say(const char* text) {
  write_all(2, text, std::strlen(text));
}

void dump_current() {
  if (g_current == nullptr) return;
  const int fd = ::open(g_artifact, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    write_all(fd, g_current->data(), g_current->size());
    ::close(fd);
  }
  say("corvus fuzz: failing input (");
  say(g_description);
  say(") written to ");
  say(g_artifact);
  say("\n");
}

extern "C" void on_fatal_signal(int sig) {
  if (sig == SIGALRM) say("corvus fuzz: the case ran past --timeout (a hang)\n");
  dump_current();
  g_current = nullptr;
  ::signal(sig, SIG_DFL);
  if (sig == SIGALRM) ::_exit(3);
  ::raise(sig);
}

#ifdef CORVUS_FUZZ_SANITIZED
extern "C" void on_sanitizer_death() {
  dump_current();
}
#endif

// ---- mutations ---------------------------------------------------------------------------------
const char* const kTokens[] = {
    "~", "null", ".nan", "-.inf", ".inf", "-1", "0", "1", "2147483648", "-9223372036854775809",
    "18446744073709551616", "1e308", "1e-320", "0x7f", "[]", "{}", "[1, 2, 3]", "{a: 1}", "&a",
    "*a", "&a [*a]", "!!binary", "!!str", "!!int", "\"\\n\"", "'x\ny'", "? ", "- ", ": ", "---",
    "...", "|", ">", "#", "true", "false", "yes", "", " ", "\t", "\n", "\"\\u0000\"", "%YAML 1.2",
    "\xff\xfe", "\xc3\x28"};

const std::uint32_t kInteresting[] = {0u,          1u,          0x7fu,       0x80u,
                                      0xffu,       0x7fffu,     0x8000u,     0xffffu,
                                      0x7fffffffu, 0x80000000u, 0xffffffffu, 0x10000u};

class Mutator {
 public:
  Mutator(std::uint64_t seed, std::size_t max_len) : rng_(seed), max_len_(max_len) {}

  std::size_t below(std::size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }

  Bytes mutate(const Bytes& base, const std::vector<Bytes>& corpus) {
    Bytes b = base;
    const std::size_t rounds = 1 + below(4);
    for (std::size_t r = 0; r < rounds; ++r) once(b, corpus);
    if (b.size() > max_len_) b.resize(max_len_);
    return b;
  }

 private:
  void once(Bytes& b, const std::vector<Bytes>& corpus) {
    switch (below(b.empty() ? 2 : 10)) {
      case 0: {  // insert random bytes
        const std::size_t n = 1 + below(8);
        const std::size_t at = below(b.size() + 1);
        Bytes ins(n);
        for (auto& c : ins) c = static_cast<std::uint8_t>(below(256));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), ins.begin(), ins.end());
        return;
      }
      case 1: {  // insert a YAML token
        const std::string t = kTokens[below(std::size(kTokens))];
        const std::size_t at = below(b.size() + 1);
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), t.begin(), t.end());
        return;
      }
      case 2:  // flip a bit
        b[below(b.size())] ^= static_cast<std::uint8_t>(1u << below(8));
        return;
      case 3:  // overwrite a byte
        b[below(b.size())] = static_cast<std::uint8_t>(below(256));
        return;
      case 4: {  // overwrite 1, 2 or 4 bytes with an interesting value (either byte order)
        const std::size_t width = std::size_t{1} << below(3);
        if (b.size() < width) return;
        std::uint32_t v = kInteresting[below(std::size(kInteresting))];
        if (below(2) != 0u) v = __builtin_bswap32(v) >> (8 * (4 - width));
        const std::size_t at = below(b.size() - width + 1);
        for (std::size_t i = 0; i < width; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
        return;
      }
      case 5: {  // delete a range
        const std::size_t at = below(b.size());
        const std::size_t n = 1 + below(std::min<std::size_t>(b.size() - at, 64));
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
                b.begin() + static_cast<std::ptrdiff_t>(at + n));
        return;
      }
      case 6: {  // copy a chunk elsewhere (insert)
        const std::size_t from = below(b.size());
        const std::size_t n = 1 + below(std::min<std::size_t>(b.size() - from, 128));
        const Bytes chunk(b.begin() + static_cast<std::ptrdiff_t>(from),
                          b.begin() + static_cast<std::ptrdiff_t>(from + n));
        const std::size_t at = below(b.size() + 1);
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), chunk.begin(), chunk.end());
        return;
      }
      case 7: {  // splice: a prefix of this input, a suffix of another
        const Bytes& other = corpus[below(corpus.size())];
        if (other.empty()) return;
        const std::size_t cut = below(b.size() + 1);
        const std::size_t from = below(other.size());
        b.resize(cut);
        b.insert(b.end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
        return;
      }
      case 8: {  // replace a YAML token (a run of non-space, non-punctuation bytes)
        const std::size_t at = below(b.size());
        std::size_t lo = at, hi = at;
        const auto word = [](std::uint8_t c) {
          return c > ' ' && c != ':' && c != ',' && c != '[' && c != ']' && c != '{' && c != '}';
        };
        while (lo > 0 && word(b[lo - 1])) --lo;
        while (hi < b.size() && word(b[hi])) ++hi;
        const std::string t = kTokens[below(std::size(kTokens))];
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(lo), b.begin() + static_cast<std::ptrdiff_t>(hi));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(lo), t.begin(), t.end());
        return;
      }
      default: {  // swap two lines (YAML keys move between sections, indentation changes)
        std::vector<std::size_t> starts{0};
        for (std::size_t i = 0; i < b.size(); ++i)
          if (b[i] == '\n') starts.push_back(i + 1);
        if (starts.size() < 3) return;
        std::size_t i = below(starts.size() - 1), j = below(starts.size() - 1);
        if (i == j) return;
        if (i > j) std::swap(i, j);
        const auto line = [&](std::size_t k) {
          return Bytes(b.begin() + static_cast<std::ptrdiff_t>(starts[k]),
                       b.begin() + static_cast<std::ptrdiff_t>(starts[k + 1]));
        };
        const Bytes li = line(i), lj = line(j);
        Bytes out(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(starts[i]));
        out.insert(out.end(), lj.begin(), lj.end());
        out.insert(out.end(), b.begin() + static_cast<std::ptrdiff_t>(starts[i + 1]),
                   b.begin() + static_cast<std::ptrdiff_t>(starts[j]));
        out.insert(out.end(), li.begin(), li.end());
        out.insert(out.end(), b.begin() + static_cast<std::ptrdiff_t>(starts[j + 1]), b.end());
        b = std::move(out);
        return;
      }
    }
  }

  std::mt19937_64 rng_;
  std::size_t max_len_;
};

Bytes read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

[[noreturn]] void usage(const char* problem) {
  std::fprintf(stderr,
               "%s: %s\nusage: %s CORPUS_DIR_OR_FILE... [--mutations N] [--seed S] [--only K] "
               "[--max-len BYTES] [--timeout S] [--artifacts DIR] [--write FILE]\n",
               CORVUS_FUZZ_HARNESS, problem, CORVUS_FUZZ_HARNESS);
  std::exit(2);
}

std::uint64_t number(const char* text, const char* option) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (end == text || *end != '\0') usage((std::string(option) + ": expected a number").c_str());
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> inputs;
  std::uint64_t mutations = 0, seed = 1;
  long long only = -1;
  std::size_t max_len = 1 << 20;
  unsigned timeout_s = 20;
  fs::path artifacts = ".";
  fs::path write_to;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage((a + ": missing its value").c_str());
      return argv[++i];
    };
    if (a == "--mutations") mutations = number(value(), "--mutations");
    else if (a == "--seed") seed = number(value(), "--seed");
    else if (a == "--only") only = static_cast<long long>(number(value(), "--only"));
    else if (a == "--max-len") max_len = number(value(), "--max-len");
    else if (a == "--timeout") timeout_s = static_cast<unsigned>(number(value(), "--timeout"));
    else if (a == "--artifacts") artifacts = value();
    else if (a == "--write") write_to = value();
    else if (a.rfind("--", 0) == 0) usage(("unknown option " + a).c_str());
    else inputs.emplace_back(a);
  }
  if (inputs.empty()) usage("no corpus given");
  if (!write_to.empty() && only < 0) usage("--write needs --only");

  std::vector<Bytes> corpus;
  std::vector<std::string> names;
  for (const fs::path& p : inputs) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        corpus.push_back(read_file(f));
        names.push_back(f.string());
      }
    } else if (fs::is_regular_file(p, ec)) {
      corpus.push_back(read_file(p));
      names.push_back(p.string());
    } else {
      usage(("no such file or directory: " + p.string()).c_str());
    }
  }
  if (corpus.empty()) usage("the corpus is empty");

  std::snprintf(g_artifact, sizeof g_artifact, "%s/%s-failure", artifacts.c_str(),
                CORVUS_FUZZ_HARNESS);
  // The handlers run on their own stack: a stack overflow (deep recursion on a nested input) is
  // one of the crashes to report. Under a sanitizer, SIGSEGV/SIGBUS/SIGFPE stay the sanitizer's
  // (its report names the fault; the death callback writes the input).
  static std::vector<char> alt_stack(1 << 16);
  stack_t ss{};
  ss.ss_sp = alt_stack.data();
  ss.ss_size = alt_stack.size();
  ::sigaltstack(&ss, nullptr);
  struct sigaction sa{};
  sa.sa_handler = on_fatal_signal;
  sa.sa_flags = SA_ONSTACK;
  sigemptyset(&sa.sa_mask);
#ifdef CORVUS_FUZZ_SANITIZED
  __sanitizer_set_death_callback(on_sanitizer_death);
  for (int sig : {SIGILL, SIGABRT, SIGALRM}) ::sigaction(sig, &sa, nullptr);
#else
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) ::sigaction(sig, &sa, nullptr);
#endif

  const auto run = [&](const Bytes& input) {
    g_current = &input;
    ::alarm(timeout_s);
    try {
      LLVMFuzzerTestOneInput(input.data(), input.size());
    } catch (const std::exception& e) {
      ::alarm(0);
      std::fprintf(stderr, "corvus fuzz: %s: an input escaped the harness: %s\n",
                   CORVUS_FUZZ_HARNESS, e.what());
      dump_current();
      std::exit(1);
    } catch (...) {
      ::alarm(0);
      std::fprintf(stderr, "corvus fuzz: %s: an input escaped the harness (not a std::exception)\n",
                   CORVUS_FUZZ_HARNESS);
      dump_current();
      std::exit(1);
    }
    ::alarm(0);
    g_current = nullptr;
  };

  const auto start = std::chrono::steady_clock::now();
  std::uint64_t cases = 0;
  if (only < 0) {
    for (std::size_t i = 0; i < corpus.size(); ++i) {
      std::snprintf(g_description, sizeof g_description, "corpus file %s", names[i].c_str());
      run(corpus[i]);
      ++cases;
    }
  }
  for (std::uint64_t k = 0; k < mutations; ++k) {
    if (only >= 0 && k != static_cast<std::uint64_t>(only)) continue;
    std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                      static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32)};
    std::mt19937_64 seeder(seq);
    Mutator m(seeder(), max_len);
    const Bytes& base = corpus[m.below(corpus.size())];
    const Bytes input = m.mutate(base, corpus);
    if (!write_to.empty()) {
      std::ofstream(write_to, std::ios::binary)
          .write(reinterpret_cast<const char*>(input.data()), static_cast<std::streamsize>(input.size()));
      std::printf("%s: mutation %" PRIu64 " of --seed %" PRIu64 " written to %s\n",
                  CORVUS_FUZZ_HARNESS, k, seed, write_to.c_str());
      return 0;
    }
    std::snprintf(g_description, sizeof g_description,
                  "mutation %" PRIu64 " of --seed %" PRIu64 "; replay with --seed %" PRIu64
                  " --only %" PRIu64,
                  k, seed, seed, k);
    run(input);
    ++cases;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s: %zu corpus inputs, %" PRIu64 " cases run in %.2f s, no failure\n",
              CORVUS_FUZZ_HARNESS, corpus.size(), cases, seconds);
  return 0;
}
