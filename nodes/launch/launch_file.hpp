// A launch file: the YAML node graph `corvus launch` starts. Loading checks everything (keys,
// node kinds, every node's parameters against the schema table, files, executables) and resolves
// it into the exact command lines to run, so a bad file is refused before anything starts.
//
//   launch: earth_imaging            # name of the launch (letters, digits, '_', '-')
//   domain_id: 42                    # optional; else CORVUS_DOMAIN_ID; else 0
//   profile: ""                      # optional DDS participant profile (XML); "" = the default
//   security: keystore               # optional DDS Security keystore (made on first use); "" = off
//   shutdown: {sigint_grace_s: 5, sigterm_grace_s: 3}   # optional stop escalation
//   parameters: {scenario: earth_imaging}   # optional, for every node whose kind takes the key
//   nodes:                           # started in this order; the key is the node's name
//     sim:
//       node: sim                    # kind: sim nav policy shield executive ground process
//       parameters: {seed: 1000000}
//       on_exit: shutdown            # shutdown: stop the graph when it exits; default continue
//     policy:
//       node: policy
//       parameters: {policy: ../policy/trained/earth_imaging.yaml}
//       respawn: true                # restart it when it fails (exit != 0 or killed)
//       respawn_delay: 1.0           # seconds before a restart (default 0)
//       respawn_max_retries: 3       # restarts allowed (default -1: no limit)
//     late:
//       node: ground
//       start_delay: 2.0             # seconds after the launch starts (default 0)
//
// Relative paths in the file resolve against its directory. `--set key.path=value` overrides an
// existing key, e.g. --set nodes.sim.parameters.seed=7.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nodes/launch/node_schema.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::launch {

/// One process to run, fully resolved.
struct NodeSpec {
  std::string name;
  std::string kind;
  std::string scenario;  ///< the corvus node's `scenario` parameter; empty if it has none
  std::vector<std::string> argv;         ///< argv[0] is the absolute path of the program
  std::vector<std::string> environment;  ///< "KEY=value" entries set on top of the launcher's
  bool respawn = false;
  double respawn_delay_s = 0.0;
  int respawn_max_retries = -1;  ///< -1: no limit
  bool shutdown_on_exit = false;
  double start_delay_s = 0.0;
  /// A corvus node executable: `argv` + --check checks its parameters and files without DDS.
  bool checkable = false;
  /// on_hang: restart — a hung node (alive, heartbeat missed) is killed, and its respawn (if
  /// any) follows; otherwise the launcher only warns.
  bool restart_on_hang = false;
  /// A service of the other nodes (the recorder, the bridge, a discovery server): stopped once
  /// every node that is not a service has ended (a host's share without the sim ends so).
  bool serves_others = false;
};

/// A file the launcher writes before it starts anything (a multi-host launch's DDS profiles).
struct GeneratedFile {
  std::string path;
  std::string text;
};

struct LaunchDescription {
  std::string name;
  std::string file;  ///< absolute path of the launch file
  int domain_id = 0;
  std::string profile;  ///< absolute path, empty for the default profile
  /// The DDS Security keystore (absolute), empty without security: every node gets
  /// CORVUS_DDS_SECURITY, a corvus node also CORVUS_DDS_PERMISSIONS, the grant of its scenario
  /// (nodes/launch/security_roles.hpp makes them).
  std::string security_dir;
  double sigint_grace_s = 5.0;
  double sigterm_grace_s = 3.0;
  std::string summary_path;  ///< the sim node's `summary` (absolute), empty if none
  /// A multi-host launch (`hosts`): this machine's share, its profile (`profile`) and the
  /// discovery server's, to write before the start; `nodes` holds this host's nodes only.
  std::string host;
  std::vector<GeneratedFile> generated_files;
  std::vector<NodeSpec> nodes;
  std::string resolved_yaml;  ///< the file with its overrides applied, for records of the run
};

/// Checks of a node's scenario that belong to a layer above the launcher (the small_body setup
/// and its `mdp` section are policy/'s): called with the node's kind, its checked parameters, its
/// `set` overrides and its scenario, for every node that has a `scenario` parameter and is not an
/// earth_imaging one (the launcher checks those `set`s itself). Throws config::ConfigError for a
/// bad `set` (the launcher names the file and where the sets are), ScenarioParameterError for a
/// parameter of the node its scenario refuses. `corvus launch` sets policy::check_scenario_node
/// (policy/launch_checks.hpp); unset, no such check is made.
using ScenarioNodeCheck =
    std::function<void(const std::string& kind, const ParameterSet& values,
                       const std::vector<std::string>& sets, const std::string& scenario)>;

/// A node parameter its scenario refuses, "mode: 'x' does not serve ..." (the launcher names the
/// file and the node: "<file>: nodes.<name>.parameters.mode: ...").
class ScenarioParameterError : public config::ConfigError {
 public:
  using config::ConfigError::ConfigError;
};

struct LaunchOptions {
  std::vector<std::string> sets;  ///< --set key.path=value
  /// --security DIR (relative: to the working directory): overrides the file's `security`.
  std::optional<std::string> security_dir;
  std::string summary_path;       ///< --summary (relative: to the working directory)
  std::string record_dir;         ///< --record: adds node `record`, `corvus bag record -a -o DIR`
  std::string record_storage = "mcap";    ///< --record-storage: its `bag record -s`
  std::optional<double> pace;             ///< --pace R: every sim node runs paced at rate R
  /// --host NAME: the share of a multi-host launch file to start here (required with `hosts`).
  std::string host;
  /// Where a multi-host launch's generated profiles go (the launch command's private directory).
  std::string generated_dir;
  std::optional<double> sigint_grace_s;   ///< overrides the file's shutdown.sigint_grace_s
  std::optional<double> sigterm_grace_s;  ///< overrides the file's shutdown.sigterm_grace_s
  /// Directories searched, in order, for the node executables corvus-<kind>.
  std::vector<std::string> node_path;
  std::string corvus_executable;                     ///< the `corvus` command (for --record)
  std::optional<std::string> environment_domain_id;  ///< the value of CORVUS_DOMAIN_ID, if set
  std::string search_path;                           ///< PATH, for `process` commands without a '/'
  ScenarioNodeCheck check_scenario_node;  ///< the policy layer's checks (see ScenarioNodeCheck)
};

/// Loads, checks and resolves a launch file. Throws config::ConfigError with one line naming the
/// file (or the --set/--option) and the key, e.g.
/// "launch.yaml: nodes.policy.parameters.policy: missing required parameter".
LaunchDescription load_launch_description(const std::string& file, const LaunchOptions& options);

/// The node-executable directories from CORVUS_NODE_PATH (':'-separated), else the directory of
/// the running executable.
std::vector<std::string> default_node_path();

/// The running executable (/proc/self/exe).
std::string current_executable();

/// The command line of a node as a shell-readable line (for logs and --print).
std::string command_line_text(const std::vector<std::string>& argv);

}  // namespace corvus::launch
