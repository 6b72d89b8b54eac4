// What the benchmarks of `corvus bench` share (dds_bench.hpp, small_body_bench.hpp): sample
// statistics, the processes they start (this executable, stopped by its own process id), a graph
// launched to its end and its mission summary, and the clean-up of a domain's SHM files.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "nodes/launch/child_process.hpp"
#include "nodes/launch/unique_fd.hpp"

namespace corvus::cli {

// ---- statistics --------------------------------------------------------------------------------

/// Nearest-rank percentiles of a sample.
struct Percentiles {
  std::size_t count = 0;
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

/// Sorts `values` and returns their percentiles (all zero for an empty sample).
Percentiles percentiles(std::vector<double>& values);

/// The median (0 for an empty sample).
double median(std::vector<double> values);

/// A trajectory hash as the summaries write it: 16 lower-case hex digits.
std::string hex_hash(std::uint64_t hash);

/// Wall seconds on the steady clock since `t0`.
double seconds_since(std::chrono::steady_clock::time_point t0);

// ---- processes ---------------------------------------------------------------------------------

/// This process's environment with `overrides` ("NAME=value") replacing or adding entries.
std::vector<std::string> environment_with(const std::vector<std::string>& overrides);

/// `path` opened for writing (created or truncated); throws launch::SystemError.
launch::UniqueFd open_for_output(const std::string& path);

/// CORVUS_SOURCE_DIR/relative: a file of the source tree this executable was built from (the
/// benchmarks' default launch files and policies).
std::string source_tree_path(const std::string& relative);

/// Creates a fresh directory, /tmp/PREFIX and six random characters (mkdtemp), and returns its
/// path; throws launch::SystemError.
std::string make_temp_directory(const std::string& prefix);

/// Waits for `child` to exit, up to `timeout`; its status, or nullopt while it still runs.
std::optional<launch::ExitStatus> wait_exit(launch::ChildProcess& child,
                                            std::chrono::milliseconds timeout);

/// Removes the files of the SHM ports of domains first .. first+count-1 that no process holds any
/// more (left by a process that was killed); never a live process's file. Errors go to stderr.
void clean_domains(int first, int count);

// ---- a graph -----------------------------------------------------------------------------------

/// Starts `corvus launch ARGS...` (this executable) with CORVUS_DOMAIN_ID=domain_id, its standard
/// output and error to the file `log`.
launch::ChildProcess spawn_launch(const std::vector<std::string>& args, int domain_id,
                                  const std::string& log);

/// What a mission summary (`corvus launch --summary`) says (nullopt fields when absent).
struct MissionSummary {
  std::optional<double> loop_wall_s;   ///< graph.wall_s
  std::optional<Percentiles> step_ms;  ///< graph.step_latency_ms
  std::optional<int> steps;            ///< graph.steps
  std::string trajectory_hash;         ///< episodes[0].trajectory_hash
  std::string time_mode;               ///< graph.time_mode
};

/// Reads a mission summary; throws std::runtime_error if it is missing or not JSON.
MissionSummary read_summary(const std::string& path);

/// One launch run to its end.
struct GraphRun {
  double launch_wall_s = 0.0;  ///< spawn to exit
  MissionSummary summary;
};

/// `corvus launch ARGS... --summary SUMMARY` (spawn_launch) waited for up to `timeout`, then its
/// summary read. Throws std::runtime_error naming run number `run` and the log if the launch fails
/// or does not end in time.
GraphRun run_launch(std::vector<std::string> args, const std::string& summary, int domain_id,
                    const std::string& log, int run, std::chrono::seconds timeout);

}  // namespace corvus::cli
