// The node-graph benchmarks of `corvus bench` (issue 4; DESIGN.md, "Performance goals"):
//
//   corvus bench dds     raw Fast DDS ping-pong between this process and a pong process (this
//                        executable re-run with a hidden option), one msg::Estimate each way on
//                        the state_stream QoS, per transport choice of the DDS layer.
//   corvus bench graph   in one run: the ping-pong, the earth_imaging mission through the graph
//                        (`corvus launch`, lockstep) against the same episode in process, and the
//                        paced mode's /sim/clock jitter at two rates.
//
// Every participant is a dds::Participant (loopback and shared memory only); every process started
// here is this executable (pong, launch) and is stopped by its own process id. The helpers shared
// with `corvus bench small_body` (launching a graph, reading its summary, cleaning the SHM files of
// a domain, the statistics) are in nodes/corvus/bench_support.hpp.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "nodes/corvus/bench_support.hpp"
#include "nodes/dds/participant.hpp"

namespace corvus::cli {

struct PingPongOptions {
  dds::Transports transports = dds::Transports::loopback_default;
  int domain_id = 160;
  int round_trips = 2000;  ///< timed round trips
  int warmup = 200;        ///< untimed round trips first
};

struct PingPongResult {
  dds::Transports transports = dds::Transports::loopback_default;
  int domain_id = 0;
  std::size_t payload_bytes = 0;  ///< serialized sample, CDR encapsulation included
  int warmup_lost = 0;            ///< warm-up pings without an answer in time
  Percentiles one_way_us;         ///< RTT / 2, microseconds
};

/// Runs the ping side and starts the pong process; throws std::runtime_error with one line if the
/// pong process cannot be started, the two do not match, or a timed round trip gets no answer.
PingPongResult run_ping_pong(const PingPongOptions& options);

/// run_ping_pong for each transport choice in turn, choice i on DDS domain first_domain_id + i.
std::vector<PingPongResult> run_ping_pongs(const std::vector<dds::Transports>& transports,
                                           int first_domain_id, int round_trips, int warmup);

/// The pong process: echoes every ping until the stop ping (or until its parent is gone).
int run_pong(dds::Transports transports, int domain_id);

/// The ping-pong table (one row per result).
void print_ping_pong(const std::vector<PingPongResult>& results, int round_trips, int warmup);

struct GraphBenchOptions {
  std::string launch_file;      ///< the earth_imaging launch file
  std::string policy_file;      ///< the in-process run's policy (the launch file's)
  int domain_id = 160;          ///< domains domain_id .. domain_id+5 are used
  int runs = 5;                 ///< lockstep missions through the graph
  int in_process_runs = 5;      ///< in-process episodes (timed each, median reported)
  int round_trips = 2000;       ///< per transport
  int warmup = 200;             ///< per transport
  double paced_seconds = 20.0;  ///< wall time of each paced run
  std::vector<double> paced_rates = {1.0, 10.0};
  bool keep_logs = false;  ///< keep the temporary directory (launch logs, summaries)
  /// Each lockstep run again with DDS Security on, reported beside the plain one (b').
  bool security = false;
};

/// Runs (a)..(d) of `corvus bench graph` and prints the figures; returns the exit code.
int run_graph_bench(const GraphBenchOptions& options);

/// The default launch file and policy (in the source tree this executable was built from).
std::string default_launch_file();
std::string default_policy_file();

}  // namespace corvus::cli
