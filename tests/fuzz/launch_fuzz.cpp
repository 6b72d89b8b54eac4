// Fuzz harness: launch files (launch_configs/*.yaml, tests/data/launch/*.yaml) through
// load_launch_description with the options `corvus launch` gives it (the policy layer's scenario
// checks included). The input is written to <tmp>/launch_configs/fuzz.yaml beside links to the
// source tree's policy/ and sim/, so the shipped files' relative paths (../policy/trained/...)
// resolve as they do in the tree; the node executables are stand-ins in <tmp>/bin.
//
// Documented refusals: config::ConfigError naming the file (or option) and the key, one line
// (launch_file.hpp; ScenarioParameterError is one). Nothing else is caught: the
// std::logic_error of a ParameterSet read the schema should have made impossible would surface.
#include <cstdlib>

#include "nodes/launch/launch_file.hpp"
#include "policy/launch_checks.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {
struct Tree {
  corvus::fuzz::TempDir dir;
  std::filesystem::path file;
  corvus::launch::LaunchOptions options;
  Tree() {
    namespace fs = std::filesystem;
    fs::create_directories(dir.path() / "launch_configs");
    for (const char* sub : {"policy", "sim", "nodes", "tests"})
      fs::create_directory_symlink(fs::path(CORVUS_SOURCE_DIR) / sub, dir.path() / sub);
    file = dir.path() / "launch_configs" / "fuzz.yaml";
    // Stand-ins for the node executables (never run: loading only resolves their paths), so a
    // launch file reaches its parameters whether or not this build has the nodes.
    fs::create_directory(dir.path() / "bin");
    for (const char* kind : {"sim", "nav", "policy", "shield", "executive", "ground"}) {
      const fs::path exe = dir.path() / "bin" / (std::string("corvus-") + kind);
      corvus::fuzz::write_file(exe, "#!/bin/sh\nexit 1\n");
      fs::permissions(exe, fs::perms::owner_all);
    }
    options.node_path = {(dir.path() / "bin").string()};
    options.corvus_executable = (dir.path() / "bin" / "corvus-sim").string();
    options.search_path = "/usr/bin:/bin";
    options.check_scenario_node = corvus::policy::check_scenario_node;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Tree tree;
  corvus::fuzz::write_file(tree.file, corvus::fuzz::as_text(data, size));
  try {
    const corvus::launch::LaunchDescription d =
        corvus::launch::load_launch_description(tree.file.string(), tree.options);
    if (d.nodes.empty()) throw corvus::fuzz::InvariantBroken("a launch with no node loaded");
    for (const auto& n : d.nodes) {
      if (n.argv.empty() || n.argv[0].empty() || n.argv[0][0] != '/')
        throw corvus::fuzz::InvariantBroken("node " + n.name + ": argv[0] is not absolute");
      (void)corvus::launch::command_line_text(n.argv);
    }
  } catch (const corvus::config::ConfigError& e) {
    corvus::fuzz::expect_one_line(e.what(), "load_launch_description");
  }
  return 0;
}
