// corvus launch: start a node graph from a YAML launch file and supervise it until the mission
// ends (see nodes/launch/launch_file.hpp for the file, supervisor.hpp for the behaviour).
#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/corvus/commands.hpp"
#include "nodes/launch/launch_file.hpp"
#include "nodes/launch/launch_report.hpp"
#include "nodes/launch/security_roles.hpp"
#include "nodes/launch/signal_pipe.hpp"
#include "nodes/launch/supervisor.hpp"
#include "policy/launch_checks.hpp"
#include "sim/base/atomic_file.hpp"

namespace corvus::cli {
namespace {

struct LaunchCliOptions {
  std::string file;
  std::vector<std::string> sets;
  std::string summary;
  std::string record;
  std::string record_storage = "mcap";
  std::string host;
  std::string security;
  double pace = 0.0;
  double sigint_grace = 0.0;
  double sigterm_grace = 0.0;
  bool print = false;
  CLI::Option* security_option = nullptr;
  CLI::Option* pace_option = nullptr;
  CLI::Option* sigint_option = nullptr;
  CLI::Option* sigterm_option = nullptr;
};

void note(const std::string& line) {
  std::fprintf(stderr, "[corvus launch] %s\n", line.c_str());
}

// The private directory of one launch's generated files (a multi-host launch's DDS profiles),
// removed with everything in it when the launch ends.
class RunDirectory {
 public:
  RunDirectory() {
    const std::filesystem::path base = std::filesystem::temp_directory_path();
    std::string pattern = (base / "corvus_launch_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("mkdtemp " + pattern + ": " + std::strerror(errno));
    path_ = pattern;
  }
  ~RunDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

launch::LaunchOptions launch_options(const LaunchCliOptions& cli) {
  launch::LaunchOptions o;
  o.sets = cli.sets;
  o.summary_path = cli.summary;
  o.record_dir = cli.record;
  o.record_storage = cli.record_storage;
  o.host = cli.host;
  if (cli.security_option->count() > 0) o.security_dir = cli.security;
  if (cli.pace_option->count() > 0) o.pace = cli.pace;
  if (cli.sigint_option->count() > 0) o.sigint_grace_s = cli.sigint_grace;
  if (cli.sigterm_option->count() > 0) o.sigterm_grace_s = cli.sigterm_grace;
  o.node_path = launch::default_node_path();
  o.corvus_executable = launch::current_executable();
  if (const char* id = std::getenv("CORVUS_DOMAIN_ID"); id != nullptr && *id != '\0')
    o.environment_domain_id = id;
  if (const char* path = std::getenv("PATH"); path != nullptr) o.search_path = path;
  o.check_scenario_node = policy::check_scenario_node;  // small_body: policy/launch_checks.hpp
  return o;
}

}  // namespace

Command add_launch_command(CLI::App& app) {
  auto opts = std::make_shared<LaunchCliOptions>();
  CLI::App* cmd =
      app.add_subcommand("launch", "Start a node graph from a YAML launch file and supervise it");
  cmd->add_option("file", opts->file, "Launch file (YAML)")->required();
  cmd->add_option("--host", opts->host,
                  "Start this host's share of a launch file with `hosts` (the other hosts run "
                  "the same command with their own name)");
  cmd->add_option("--set", opts->sets, "Override a launch-file key: key.path=value")->take_all();
  cmd->add_option("--summary", opts->summary,
                  "Mission summary JSON for the sim node to write (printed at the end; the "
                  "launch report goes beside it)");
  cmd->add_option("--record", opts->record, "Record every topic with `corvus bag record` to DIR");
  cmd->add_option("--record-storage", opts->record_storage,
                  "The storage of --record's bag: mcap or sqlite3 (`bag record -s`)")
      ->check(CLI::IsMember({"sqlite3", "mcap"}))
      ->capture_default_str();
  opts->security_option =
      cmd->add_option("--security", opts->security,
                      "DDS Security for every node from the keystore DIR (made on first use; "
                      "\"\" turns the file's off)");
  opts->pace_option =
      cmd->add_option("--pace", opts->pace, "Run the sim paced at RATE x wall clock")
          ->check(finite_range(1e-9, 1e12));
  opts->sigint_option =
      cmd->add_option("--sigint-grace", opts->sigint_grace,
                      "Seconds from SIGINT to SIGTERM when stopping (default: the file's, 5)")
          ->check(finite_range(0.0, 3600.0));
  opts->sigterm_option =
      cmd->add_option("--sigterm-grace", opts->sigterm_grace,
                      "Seconds from SIGTERM to SIGKILL when stopping (default: the file's, 3)")
          ->check(finite_range(0.0, 3600.0));
  cmd->add_flag("--print", opts->print,
                "Check the file and print each node's command; start nothing");

  return [opts]() {
    const RunDirectory run_dir;
    launch::LaunchOptions lo = launch_options(*opts);
    lo.generated_dir = run_dir.path();
    const launch::LaunchDescription desc = launch::load_launch_description(opts->file, lo);
    for (const launch::GeneratedFile& f : desc.generated_files)
      write_file_atomically(f.path, f.text);
    if (opts->print) {
      for (const launch::NodeSpec& n : desc.nodes)
        std::printf("%s: %s\n", n.name.c_str(), launch::command_line_text(n.argv).c_str());
      return 0;
    }
    // A closed output pipe must not kill the launcher (its nodes would be orphaned).
    if (::signal(SIGPIPE, SIG_IGN) == SIG_ERR)
      throw std::runtime_error(std::string("signal(SIGPIPE): ") + std::strerror(errno));
    const launch::SignalPipe stop({SIGINT, SIGTERM, SIGHUP});

    launch::SupervisorOptions so;
    so.sigint_grace_s = desc.sigint_grace_s;
    so.sigterm_grace_s = desc.sigterm_grace_s;
    so.stop_fd = stop.fd();
    so.domain_id = desc.domain_id;
    so.monitor_heartbeats = true;
    so.profile = desc.profile;
    so.security_dir = desc.security_dir;
    if (!desc.security_dir.empty()) {
      bool created = false;
      try {
        launch::prepare_launch_security(desc, created);
      } catch (const std::exception& e) {
        note(std::string("FAILED: DDS Security: ") + e.what() + "; nothing was started");
        return 2;
      }
      note(std::string(created ? "created the DDS Security keystore " : "DDS Security from ") +
           desc.security_dir);
    }
    const launch::FileStamp summary_before =
        desc.summary_path.empty() ? launch::FileStamp{} : launch::file_stamp(desc.summary_path);
    const std::string started = launch::utc_now_iso8601();
    launch::LaunchOutcome outcome;
    {
      launch::Supervisor supervisor(desc.nodes, so);
      // Every node's parameters and files (scenario, policy file, DDS profile) before any starts.
      if (const auto why = supervisor.check_nodes()) {
        note("FAILED: " + desc.file + ": " + *why + "; nothing was started");
        return 2;
      }
      note("launching " + desc.name + (desc.host.empty() ? "" : " (host " + desc.host + ")") +
           " from " + desc.file + " on domain " + std::to_string(desc.domain_id) + " (" +
           std::to_string(desc.nodes.size()) + " nodes)");
      std::fflush(stderr);
      outcome = supervisor.run();
    }
    for (const std::string& line : launch::node_summary_lines(outcome)) note(line);
    if (!desc.summary_path.empty()) {
      if (const auto text = launch::read_file_if_changed(desc.summary_path, summary_before)) {
        try {
          std::fputs(launch::mission_summary_text(*text, desc.summary_path).c_str(), stdout);
        } catch (const std::exception& e) {
          note(std::string("FAILED: ") + e.what());
          return outcome.exit_code != 0 ? outcome.exit_code : 1;
        }
        std::fflush(stdout);
      } else {
        note("no mission summary was written to " + desc.summary_path);
      }
      const std::string report = launch::launch_report_path(desc.summary_path);
      try {
        write_file_atomically(report, launch::launch_report_json(desc, outcome, started));
        note("wrote " + report);
      } catch (const std::exception& e) {
        note(std::string("FAILED: ") + e.what());
        return outcome.exit_code != 0 ? outcome.exit_code : 1;
      }
    }
    note(std::string(outcome.exit_code == 0 ? "OK: " : "FAILED: ") + outcome.reason);
    return outcome.exit_code;
  };
}

}  // namespace corvus::cli
