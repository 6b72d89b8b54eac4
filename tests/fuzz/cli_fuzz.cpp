// Fuzz harness: the `corvus` command line. Builds the app main.cpp builds (corvus_cli:
// add_verbs, unknown_verb) and parses a mutated argv, one argument per line of the input, without
// running the command (no verb's callback runs: they run after parsing, from main).
//
// What main() promises for a refused command line: exit code 2 and one line on stderr
// (refusal_line of the unknown-verb refusal or of a CLI::ParseError's what()). So parse may
// throw CLI::ParseError only (CallForHelp and CallForAllHelp are ParseErrors: exit 0 with the
// help on stdout); anything else would escape main's parse and end it with std::terminate.
#include <CLI/CLI.hpp>

#include "nodes/corvus/app.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {
// The line main() prints: "corvus: ", the message, one '\n' at its end only.
void expect_refusal_line(std::string_view what, const char* where) {
  const std::string line = corvus::cli::refusal_line(what);
  if (line.find('\n') != line.size() - 1 || line.find('\r') != std::string::npos ||
      line.rfind("corvus: ", 0) != 0 || line.size() <= 9)
    throw corvus::fuzz::InvariantBroken(std::string(where) + ": not one line: " + line);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input = corvus::fuzz::as_text(data, size);
  std::vector<std::string> args{"corvus"};
  for (std::size_t start = 0; start < input.size() && args.size() < 64;) {
    const std::size_t end = std::min(input.find('\n', start), input.size());
    args.emplace_back(input.substr(start, end - start));
    start = end + 1;
  }
  std::vector<char*> argv;
  for (std::string& a : args) {
    a = std::string(a.c_str());  // an embedded NUL ends the argument, as it would in a real argv
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  const int argc = static_cast<int>(args.size());

  CLI::App app{"corvus"};
  const corvus::cli::Verbs verbs = corvus::cli::add_verbs(app);
  if (const auto refusal = corvus::cli::unknown_verb(app, argc, argv.data())) {
    expect_refusal_line(*refusal, "unknown_verb");
    return 0;
  }
  try {
    app.parse(argc, argv.data());
    bool one = false;
    for (const auto& [name, run] : verbs) one = one || app.got_subcommand(name);
    if (!one) throw corvus::fuzz::InvariantBroken("parsed without a verb");
  } catch (const CLI::CallForHelp&) {
  } catch (const CLI::CallForAllHelp&) {
  } catch (const CLI::ParseError& e) {
    expect_refusal_line(e.what(), "CLI::App::parse");
  }
  return 0;
}
