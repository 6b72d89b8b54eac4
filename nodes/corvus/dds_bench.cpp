#include "nodes/corvus/dds_bench.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "nodes/corvus/bench_support.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/launch/child_process.hpp"
#include "nodes/launch/launch_file.hpp"
#include "nodes/launch/unique_fd.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "policy/eval/network_policy.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"

namespace corvus::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// The ping-pong pair: the nav estimate's type on the state_stream QoS (RELIABLE, VOLATILE,
// KEEP_LAST 16), on topics of their own so a bench never mixes with a graph.
// clang-format off
constexpr dds::Topic<msg::EstimatePubSubType> kPingTopic{
    {"/bench/ping", "rt/bench/ping", "corvus::msg::dds_::Estimate_", dds::QosKind::state_stream}};
constexpr dds::Topic<msg::EstimatePubSubType> kPongTopic{
    {"/bench/pong", "rt/bench/pong", "corvus::msg::dds_::Estimate_", dds::QosKind::state_stream}};
// clang-format on

constexpr std::int64_t kStopStep = -1;
constexpr auto kMatchTimeout = 30s;
constexpr auto kWarmupTimeout = 2s;
constexpr auto kTimedTimeout = 5s;
constexpr int kHops = 5;  // sim -> nav -> policy -> shield -> executive -> sim

// An estimate as the nav node publishes it in truth mode over Boulder (what the policy reads).
msg::Estimate typical_estimate() {
  msg::Estimate e;
  e.header().step(0);
  e.header().sim_time_ns(0);
  e.header().source("nav");
  e.kind(msg::ESTIMATE_TRUTH);
  e.measurement_step(0);
  e.position_m({-1.2754e6, -4.7312e6, 4.2651e6});
  e.velocity_m_s({7.3012e3, -1.1807e3, 1.8245e3});
  e.sigma_bn({0.1234, -0.3345, 0.0567});
  e.omega_bn_b_rad_s({1.2e-4, -3.4e-4, 5.6e-5});
  e.attitude_error_norm(0.0123);
  e.body_rate_norm_rad_s(3.7e-4);
  e.max_wheel_speed_fraction(0.42);
  e.wheel_speed_norm_fraction(0.51);
  e.charge_fraction(0.87);
  e.target().target("Boulder");
  e.target().in_access(true);
  e.target().elevation_rad(0.61);
  e.target().range_m(1.21e6);
  e.target().sez_position_m({-2.1e5, 3.3e5, 1.1e6});
  e.target().sez_velocity_m_s({6.1e3, -2.2e3, -1.4e2});
  e.time_since_capture_s({540.0, 1260.0});
  return e;
}

}  // namespace

// ---- ping-pong ---------------------------------------------------------------------------------

int run_pong(dds::Transports transports, int domain_id) {
  dds::ParticipantOptions po;
  po.name = "bench_pong";
  po.domain_id = domain_id;
  po.transports = transports;
  dds::Participant participant(po);
  dds::Reader ping(participant, kPingTopic);
  dds::Writer pong(participant, kPongTopic);
  if (!pong.wait_for_readers(1, kMatchTimeout)) {
    std::fprintf(stderr, "corvus bench pong: no ping reader matched on domain %d\n", domain_id);
    return 1;
  }
  const pid_t parent = ::getppid();
  msg::Estimate m = typical_estimate();
  auto idle_since = Clock::now();
  while (true) {
    if (!ping.wait_for_data(500ms)) {
      if (::getppid() != parent || Clock::now() - idle_since > 120s) return 1;
      continue;
    }
    while (ping.take(m)) {
      if (m.header().step() == kStopStep) return 0;
      if (!pong.publish(m)) return 1;
    }
    idle_since = Clock::now();
  }
}

PingPongResult run_ping_pong(const PingPongOptions& o) {
  PingPongResult result;
  result.transports = o.transports;
  result.domain_id = o.domain_id;
  dds::ParticipantOptions po;
  po.name = "bench_ping";
  po.domain_id = o.domain_id;
  po.transports = o.transports;
  dds::Participant participant(po);
  dds::Writer ping(participant, kPingTopic);
  dds::Reader pong(participant, kPongTopic);

  const std::string name(dds::transports_name(o.transports));
  launch::SpawnRequest request;
  request.argv = {launch::current_executable(), "bench", "dds", "--pong", name, "--domain-id",
                  std::to_string(o.domain_id)};
  request.environment = environment_with({});
  const launch::UniqueFd devnull = open_for_output("/dev/null");
  request.stdout_fd = devnull.get();
  request.stderr_fd = STDERR_FILENO;
  launch::ChildProcess child = launch::ChildProcess::spawn(request);

  if (!ping.wait_for_readers(1, kMatchTimeout) || !pong.wait_for_writers(1, kMatchTimeout)) {
    throw std::runtime_error("ping-pong " + name + " on domain " + std::to_string(o.domain_id) +
                             ": the pong process did not match within 30 s");
  }
  msg::Estimate out = typical_estimate();
  msg::Estimate in = out;  // same capacities: taking into it does not allocate
  {
    msg::EstimatePubSubType type;
    result.payload_bytes = type.getSerializedSizeProvider(&out)();
  }

  // One round trip: publish step `step`, wait for its echo. Nothing here allocates.
  const auto round_trip = [&](std::int64_t step,
                              Clock::duration timeout) -> std::optional<Clock::duration> {
    out.header().step(step);
    const auto t0 = Clock::now();
    if (!ping.publish(out)) return std::nullopt;
    const auto end = t0 + timeout;
    while (true) {
      while (pong.take(in)) {
        if (in.header().step() == step) return Clock::now() - t0;
      }
      const auto left = end - Clock::now();
      if (left <= Clock::duration::zero() || !pong.wait_for_data(left)) return std::nullopt;
    }
  };

  std::int64_t step = 0;
  for (int i = 0; i < o.warmup; ++i) {
    if (!round_trip(step++, kWarmupTimeout)) ++result.warmup_lost;
  }
  std::vector<double> one_way_us;
  one_way_us.reserve(static_cast<std::size_t>(o.round_trips));
  for (int i = 0; i < o.round_trips; ++i) {
    const auto rtt = round_trip(step++, kTimedTimeout);
    if (!rtt) {
      throw std::runtime_error("ping-pong " + name + ": round trip " + std::to_string(i) +
                               " got no answer within 5 s");
    }
    one_way_us.push_back(std::chrono::duration<double, std::micro>(*rtt).count() / 2.0);
  }
  result.one_way_us = percentiles(one_way_us);

  out.header().step(kStopStep);
  ping.publish(out);
  (void)ping.wait_for_acknowledgments(2s);
  if (const auto status = wait_exit(child, 10s); !status || !status->success()) {
    std::fprintf(stderr, "corvus bench: pong process (%s) %s\n", name.c_str(),
                 status ? status->describe().c_str() : "did not exit; killed");
  }
  return result;
}

std::vector<PingPongResult> run_ping_pongs(const std::vector<dds::Transports>& transports,
                                           int first_domain_id, int round_trips, int warmup) {
  std::vector<PingPongResult> results;
  for (std::size_t i = 0; i < transports.size(); ++i) {
    PingPongOptions po;
    po.transports = transports[i];
    po.domain_id = first_domain_id + static_cast<int>(i);  // one domain per transport choice
    po.round_trips = round_trips;
    po.warmup = warmup;
    results.push_back(run_ping_pong(po));
  }
  return results;
}

void print_ping_pong(const std::vector<PingPongResult>& results, int round_trips, int warmup) {
  if (results.empty()) return;
  std::printf(
      "Fast DDS ping-pong, two processes: msg::Estimate (%zu bytes serialized) each way,\n"
      "state_stream QoS (%s), one-way = RTT/2 over %d round trips after %d warm-up\n",
      results.front().payload_bytes,
      dds::describe(dds::qos_spec(dds::QosKind::state_stream)).c_str(), round_trips, warmup);
  std::printf("  %-18s %6s %10s %10s %10s\n", "transports", "domain", "p50 us", "p99 us", "max us");
  for (const PingPongResult& r : results) {
    std::printf("  %-18s %6d %10.1f %10.1f %10.1f",
                std::string(dds::transports_name(r.transports)).c_str(), r.domain_id,
                r.one_way_us.p50, r.one_way_us.p99, r.one_way_us.max);
    if (r.warmup_lost > 0) std::printf("   (%d warm-up pings unanswered)", r.warmup_lost);
    std::printf("\n");
  }
  std::fflush(stdout);
}

// ---- the graph ---------------------------------------------------------------------------------

std::string default_launch_file() {
  return source_tree_path("launch_configs/earth_imaging.yaml");
}

std::string default_policy_file() {
  return source_tree_path("policy/trained/earth_imaging.yaml");
}

namespace {

// /sim/clock arrivals in this process: (arrival on the steady clock, sim time of the sample).
class ClockRecorder {
 public:
  ClockRecorder(int domain_id, std::size_t capacity) {
    arrival_s_.reserve(capacity);
    sim_s_.reserve(capacity);
    dds::ParticipantOptions po;
    po.name = "bench_clock";
    po.domain_id = domain_id;
    participant_.emplace(po);
    dds::Reader<msg::ClockPubSubType>::Options ro;
    // BEST_EFFORT matches the sim's writer whether it offers RELIABLE or BEST_EFFORT.
    ro.qos.reliable = false;
    ro.on_sample = [this](const msg::Clock& c, const eprosima::fastdds::dds::SampleInfo&) {
      const auto now = Clock::now();
      std::lock_guard lock(mutex_);
      if (!recording_) return;
      if (arrival_s_.size() == arrival_s_.capacity()) {
        ++dropped_;
        return;
      }
      arrival_s_.push_back(std::chrono::duration<double>(now.time_since_epoch()).count());
      sim_s_.push_back(static_cast<double>(c.header().sim_time_ns()) * 1e-9);
    };
    reader_.emplace(*participant_, dds::topics::sim_clock, std::move(ro));
  }
  ~ClockRecorder() {
    reader_.reset();
    participant_.reset();
  }
  void stop() {
    std::lock_guard lock(mutex_);
    recording_ = false;
  }
  // Jitter of each arrival against its schedule at `rate`, in ms (t0 fitted as the minimum offset).
  Percentiles jitter_ms(double rate) {
    std::lock_guard lock(mutex_);
    std::vector<double> offset(arrival_s_.size());
    for (std::size_t i = 0; i < offset.size(); ++i) offset[i] = arrival_s_[i] - sim_s_[i] / rate;
    const double t0 = offset.empty() ? 0.0 : *std::min_element(offset.begin(), offset.end());
    for (double& x : offset) x = (x - t0) * 1e3;
    return percentiles(offset);
  }
  // The raw samples as CSV: arrival on the steady clock (s), sim time (s).
  void write_csv(const std::string& path) {
    std::lock_guard lock(mutex_);
    std::ofstream out(path);
    out << "arrival_steady_s,sim_time_s\n";
    char line[64];
    for (std::size_t i = 0; i < arrival_s_.size(); ++i) {
      std::snprintf(line, sizeof line, "%.6f,%.3f\n", arrival_s_[i], sim_s_[i]);
      out << line;
    }
  }
  std::size_t dropped() {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  std::mutex mutex_;
  bool recording_ = true;
  std::vector<double> arrival_s_;
  std::vector<double> sim_s_;
  std::size_t dropped_ = 0;
  std::optional<dds::Participant> participant_;
  std::optional<dds::Reader<msg::ClockPubSubType>> reader_;
};

struct PacedResult {
  double rate = 1.0;
  double recorded_s = 0.0;
  Percentiles jitter_ms;
  std::size_t dropped = 0;
  std::string stop;  // how the launcher ended after SIGINT
};

PacedResult run_paced(const GraphBenchOptions& o, double rate, int domain_id,
                      const std::string& dir) {
  PacedResult r;
  r.rate = rate;
  // Room for clock ticks at up to 1 kHz wall for the whole run (the default is 10 Hz).
  ClockRecorder recorder(domain_id, static_cast<std::size_t>(o.paced_seconds * 1000.0) + 4096);
  char rate_text[32];
  std::snprintf(rate_text, sizeof rate_text, "%g", rate);
  const std::string log = dir + "/paced_" + rate_text + ".log";
  launch::ChildProcess launcher =
      spawn_launch({o.launch_file, "--pace", rate_text}, domain_id, log);
  const auto t0 = Clock::now();
  std::optional<launch::ExitStatus> early;
  while (seconds_since(t0) < o.paced_seconds) {
    early = wait_exit(launcher, std::chrono::milliseconds(200));
    if (early) break;
  }
  recorder.stop();
  r.recorded_s = seconds_since(t0);
  if (early) {
    throw std::runtime_error("paced run at rate " + std::string(rate_text) + " ended early (" +
                             early->describe() + "); see " + log);
  }
  launcher.signal_group(SIGINT);
  const auto status = wait_exit(launcher, 30s);
  r.stop = status ? status->describe() : "did not stop within 30 s of SIGINT; killed";
  if (o.keep_logs) recorder.write_csv(dir + "/paced_" + rate_text + "_clock.csv");
  r.jitter_ms = recorder.jitter_ms(rate);
  r.dropped = recorder.dropped();
  return r;
}

}  // namespace

namespace {

// The lockstep runs of (b): each run's figures and their medians.
struct LockstepRuns {
  struct Row {
    double launch_wall_s;
    std::optional<double> loop_wall_s;
    std::optional<Percentiles> step_ms;
  };
  std::vector<Row> rows;
  std::vector<double> launch_wall, loop_wall, step_p50, step_p99;
  double step_max = 0.0;
  std::string hash;
  bool hashes_agree = true;
  int runs_with_latency = 0;

  void add(const GraphRun& run) {
    const MissionSummary& s = run.summary;
    rows.push_back({run.launch_wall_s, s.loop_wall_s, s.step_ms});
    launch_wall.push_back(run.launch_wall_s);
    if (s.loop_wall_s) loop_wall.push_back(*s.loop_wall_s);
    if (s.step_ms) {
      ++runs_with_latency;
      step_p50.push_back(s.step_ms->p50);
      step_p99.push_back(s.step_ms->p99);
      step_max = std::max(step_max, s.step_ms->max);
    }
    if (hash.empty()) hash = s.trajectory_hash;
    hashes_agree = hashes_agree && s.trajectory_hash == hash;
  }

  void print_rows() const {
    std::printf("  %-4s %14s %14s %13s %13s %13s\n", "run", "launch wall s", "loop wall s",
                "step p50 ms", "step p99 ms", "step max ms");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      std::printf("  %-4zu %14.3f %14.4f", i + 1, r.launch_wall_s, r.loop_wall_s.value_or(NAN));
      if (r.step_ms) {
        std::printf(" %13.3f %13.3f %13.3f\n", r.step_ms->p50, r.step_ms->p99, r.step_ms->max);
      } else {
        std::printf(" %13s %13s %13s\n", "-", "-", "-");
      }
    }
  }
};

// (b') the secured runs beside the plain ones: their rows, then each figure's ratio.
void print_security_cost(const LockstepRuns& plain, const LockstepRuns& secured, int domain) {
  std::printf("\n(b') the same runs with DDS Security on (corvus launch --security: PKI-DH, "
              "Access-Permissions, AES-GCM-GMAC; governance ENCRYPT), each right after its plain "
              "run (domain %d)\n",
              domain);
  secured.print_rows();
  const auto ratio_line = [](const char* what, const std::vector<double>& a,
                             const std::vector<double>& b, const char* unit, double scale) {
    if (a.empty() || b.empty()) {
      std::printf("    %-28s -\n", what);
      return;
    }
    const double pa = median(a) * scale;
    const double sb = median(b) * scale;
    std::printf("    %-28s plain %10.3f %s   secured %10.3f %s   ratio %.2f (%+.1f %%)\n", what, pa,
                unit, sb, unit, sb / pa, 100.0 * (sb / pa - 1.0));
  };
  std::printf("  medians over runs, secured against plain:\n");
  ratio_line("decision step p50", plain.step_p50, secured.step_p50, "ms", 1.0);
  ratio_line("decision step p99", plain.step_p99, secured.step_p99, "ms", 1.0);
  ratio_line("mission loop (graph.wall_s)", plain.loop_wall, secured.loop_wall, "s ", 1.0);
  ratio_line("whole launch (spawn to exit)", plain.launch_wall, secured.launch_wall, "s ", 1.0);
  std::printf("  trajectory hash: plain %s, secured %s (%s)\n", plain.hash.c_str(),
              secured.hash.c_str(),
              secured.hashes_agree && secured.hash == plain.hash ? "same" : "DIFFERENT");
}

}  // namespace

int run_graph_bench(const GraphBenchOptions& o) {
  if (!fs::exists(o.launch_file))
    throw std::runtime_error("--launch " + o.launch_file + ": no such file");
  const std::string dir = make_temp_directory("corvus_bench_graph_");
  const int d = o.domain_id;
  std::printf("corvus bench graph: %s, DDS domains %d..%d, this machine %u cores, logs in %s\n",
              o.launch_file.c_str(), d, d + 5, std::thread::hardware_concurrency(), dir.c_str());
  std::fflush(stdout);

  // (a) raw ping-pong, one domain per transport choice.
  std::printf("\n(a) ");
  const std::vector<PingPongResult> pp =
      run_ping_pongs({dds::Transports::loopback_default, dds::Transports::shm_only,
                      dds::Transports::udp_loopback_only},
                     d, o.round_trips, o.warmup);
  clean_domains(d, 3);
  print_ping_pong(pp, o.round_trips, o.warmup);

  // (b) the mission through the graph, lockstep; with --security each run is followed by the same
  // run with DDS Security on (a keystore made by the first secured launch), so both see the
  // machine as it is at the time.
  const std::string keystore = dir + "/keystore";
  LockstepRuns plain;
  LockstepRuns secured;
  for (int i = 0; i < o.runs; ++i) {
    const std::string summary = dir + "/summary_" + std::to_string(i) + ".json";
    const std::string log = dir + "/lockstep_" + std::to_string(i) + ".log";
    plain.add(run_launch({o.launch_file}, summary, d + 3, log, i, 600s));
    if (o.security) {
      const std::string ssummary = dir + "/secured_summary_" + std::to_string(i) + ".json";
      const std::string slog = dir + "/secured_lockstep_" + std::to_string(i) + ".log";
      secured.add(
          run_launch({o.launch_file, "--security", keystore}, ssummary, d + 3, slog, i, 600s));
    }
  }
  clean_domains(d + 3, 1);

  // (c) the same episode in process (seed and shield of the launch file, the shipped policy).
  const sim::EarthImagingScenario scenario = sim::load_earth_imaging_scenario("", {});
  policy::EarthImagingEnv env(scenario, shield::Shield::embedded("earth_imaging"),
                              policy::EarthImagingEnvOptions{true});
  const auto pi = policy::make_earth_imaging_network_policy(o.policy_file, true);
  constexpr std::uint64_t kSeed = 1000000;
  std::vector<double> in_process;
  std::uint64_t in_process_hash = 0;
  int in_process_steps = 0;
  for (int i = 0; i < o.in_process_runs; ++i) {
    const auto t0 = Clock::now();
    const policy::EarthImagingEpisodeMetrics m = policy::run_earth_imaging_episode(env, *pi, kSeed);
    in_process.push_back(seconds_since(t0));
    in_process_hash = m.trajectory_hash;
    in_process_steps = m.steps;
  }

  const PingPongResult& def = pp[0];
  const double budget_p50_ms = 2.0 * kHops * def.one_way_us.p50 * 1e-3;
  const double budget_p99_ms = 2.0 * kHops * def.one_way_us.p99 * 1e-3;
  std::printf("\n(b) earth_imaging through the graph, lockstep, %d runs (domain %d)\n", o.runs,
              d + 3);
  plain.print_rows();
  const std::vector<double>& loop_wall = plain.loop_wall;
  const std::vector<double>& launch_wall = plain.launch_wall;
  const double step_max = plain.step_max;
  if (plain.runs_with_latency > 0) {
    const double p50 = median(plain.step_p50);
    const double p99 = median(plain.step_p99);
    std::printf(
        "  decision step (sim publishes step k -> sim has /fsw/config k), median over runs:\n"
        "    p50 %.3f ms   p99 %.3f ms   max %.3f ms (largest of the runs)\n",
        p50, p99, step_max);
    std::printf(
        "  goal: within 2 x sum of one-way latencies of its %d hops (loopback_default)\n"
        "    2 x %d x p50 %.1f us = %.3f ms   -> decision step p50 is %.2f x the hop sum (%s)\n"
        "    2 x %d x p99 %.1f us = %.3f ms   -> decision step p99 is %.2f x the hop sum (%s)\n",
        kHops, kHops, def.one_way_us.p50, budget_p50_ms, p50 / (budget_p50_ms / 2.0),
        p50 <= budget_p50_ms ? "goal met" : "goal NOT met", kHops, def.one_way_us.p99,
        budget_p99_ms, p99 / (budget_p99_ms / 2.0),
        p99 <= budget_p99_ms ? "goal met" : "goal NOT met");
  } else {
    std::printf("  decision-step latency: the summaries have no graph.step_latency_ms\n");
  }
  std::printf("\n(c) mission wall time, graph vs in process (seed %llu, %s, shield on)\n",
              static_cast<unsigned long long>(kSeed), o.policy_file.c_str());
  const double in_s = median(in_process);
  std::printf("  in process: %d steps, median %.4f s over %d episodes\n", in_process_steps, in_s,
              o.in_process_runs);
  if (!loop_wall.empty()) {
    const double loop_s = median(loop_wall);
    std::printf("  graph mission loop (graph.wall_s): median %.4f s   ratio %.1f x in process\n",
                loop_s, loop_s / in_s);
  } else {
    std::printf("  graph mission loop: the summaries have no graph.wall_s\n");
  }
  const double launch_s = median(launch_wall);
  std::printf("  graph whole launch (spawn to exit): median %.3f s   ratio %.1f x in process\n",
              launch_s, launch_s / in_s);
  const std::string& graph_hash = plain.hash;
  const bool parity = plain.hashes_agree && graph_hash == hex_hash(in_process_hash) &&
                      (!o.security || (secured.hashes_agree && secured.hash == graph_hash));
  std::printf("  trajectory hash: graph %s, in process %s (%s)\n", graph_hash.c_str(),
              hex_hash(in_process_hash).c_str(),
              plain.hashes_agree && graph_hash == hex_hash(in_process_hash) ? "same" : "DIFFERENT");
  if (o.security) print_security_cost(plain, secured, d + 3);
  std::fflush(stdout);

  // (d) paced jitter of /sim/clock.
  std::printf(
      "\n(d) paced mode: /sim/clock arrival jitter against its schedule, %g s wall per rate\n",
      o.paced_seconds);
  std::printf("  %-6s %6s %8s %10s %10s %10s\n", "rate", "domain", "samples", "p50 ms", "p99 ms",
              "max ms");
  for (std::size_t i = 0; i < o.paced_rates.size(); ++i) {
    const int domain = d + 4 + static_cast<int>(i);
    const PacedResult r = run_paced(o, o.paced_rates[i], domain, dir);
    std::printf("  %-6g %6d %8zu %10.3f %10.3f %10.3f   (launcher after SIGINT: %s)\n", r.rate,
                domain, r.jitter_ms.count, r.jitter_ms.p50, r.jitter_ms.p99, r.jitter_ms.max,
                r.stop.c_str());
    if (r.dropped > 0) std::printf("    (%zu samples not recorded)\n", r.dropped);
    std::fflush(stdout);
    clean_domains(domain, 1);
  }

  if (!o.keep_logs) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  return parity ? 0 : 1;
}

}  // namespace corvus::cli
