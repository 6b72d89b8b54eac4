#include "nodes/corvus/small_body_bench.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "nodes/corvus/allocation_counter.hpp"
#include "nodes/corvus/bench_support.hpp"
#include "nodes/shield/shield.hpp"
#include "policy/env/small_body_env.hpp"
#include "policy/env/small_body_setup.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// The seed of launch_configs/small_body.yaml's sim (passed to the launch explicitly as well).
constexpr std::uint64_t kGraphSeed = 1000;
constexpr auto kLaunchTimeout = 600s;

// The 1-, 5- and 15-minute load averages of the machine ("?" if unreadable).
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  if (!(in >> one >> five >> fifteen)) return "?";
  return one + " " + five + " " + fifteen;
}

// One environment of part (a) and the two policies flown on it.
struct Variant {
  std::unique_ptr<policy::SmallBodyEnv> env;
  std::unique_ptr<policy::SmallBodyPolicy> network;
  std::unique_ptr<policy::SmallBodyPolicy> baseline;
};

Variant make_variant(const std::string& policy_file, const std::vector<std::string>& overrides) {
  Variant v;
  const policy::SmallBodySetup setup = policy::load_small_body_setup("", overrides);
  v.env = std::make_unique<policy::SmallBodyEnv>(setup, shield::Shield::embedded("small_body"),
                                                 policy::SmallBodyEnvOptions{true});
  try {
    v.network = policy::make_small_body_network_policy(policy_file, *v.env, true);
  } catch (const std::exception& e) {
    throw config::ConfigError("--policy: " + std::string(e.what()));
  }
  v.baseline = policy::make_small_body_baseline_policy();
  return v;
}

// One row of part (a): a policy flown over the timed episodes.
struct Row {
  std::string observation;
  std::string policy;
  int episodes = 0;
  long steps = 0;
  double act_s = 0.0;   // Σ policy.act()
  double step_s = 0.0;  // Σ env.step()
  std::vector<double> mission_s;
  std::uint64_t act_allocations = 0;
  std::uint64_t step_allocations = 0;
  int failed = 0;
};

// An untimed warm-up episode, then `episodes` episodes from `seed`, each timed from reset to the
// end (the mission) and per call (act, step); allocations are counted per call after reset.
Row measure(policy::SmallBodyEnv& env, policy::SmallBodyPolicy& pi, int episodes,
            std::uint64_t seed) {
  Row row;
  row.observation = std::string(policy::small_body_observation_variant_name(env.mdp().observation));
  row.policy = pi.name();
  row.episodes = episodes;
  (void)policy::run_small_body_episode(env, pi, seed);
  std::array<double, sim::small_body::small_body_action_count> storage{};
  const std::span<double> preference(storage.data(), static_cast<std::size_t>(env.action_count()));
  for (int e = 0; e < episodes; ++e) {
    const std::uint64_t s = seed + static_cast<std::uint64_t>(e);
    const auto t0 = Clock::now();
    pi.begin_episode(s);
    env.reset(s);
    while (!env.done()) {
      const std::uint64_t a0 = heap_allocation_count();
      const auto ta = Clock::now();
      const int action = pi.act(env, preference);
      const auto tb = Clock::now();
      const std::uint64_t a1 = heap_allocation_count();
      const policy::SmallBodyStepResult r = env.step(action, preference);
      const auto tc = Clock::now();
      const std::uint64_t a2 = heap_allocation_count();
      row.act_s += std::chrono::duration<double>(tb - ta).count();
      row.step_s += std::chrono::duration<double>(tc - tb).count();
      row.act_allocations += a1 - a0;
      row.step_allocations += a2 - a1;
      ++row.steps;
      if (r.terminated) ++row.failed;
    }
    row.mission_s.push_back(seconds_since(t0));
  }
  return row;
}

void print_rows(const std::vector<Row>& rows) {
  std::printf("  %-13s %-16s %6s %9s %9s %7s %11s %11s %11s\n", "observation", "policy", "steps",
              "steps/s", "us/step", "act %", "mission s", "allocs/step", "allocs/step");
  std::printf("  %-13s %-16s %6s %9s %9s %7s %11s %11s %11s\n", "", "", "", "", "", "", "(median)",
              "env.step", "policy.act");
  for (const Row& r : rows) {
    const double busy = r.act_s + r.step_s;
    const double rate = static_cast<double>(r.steps) / busy;
    std::printf("  %-13s %-16s %6ld %9.0f %9.1f %6.1f%% %11.4f %11.3f %11.3f",
                r.observation.c_str(), r.policy.c_str(), r.steps, rate, 1e6 / rate,
                100.0 * r.act_s / busy, median(r.mission_s),
                static_cast<double>(r.step_allocations) / r.steps,
                static_cast<double>(r.act_allocations) / r.steps);
    if (r.failed > 0) std::printf("   (%d of %d episodes failed)", r.failed, r.episodes);
    std::printf("\n");
  }
}

// Removes the SHM files the graph's processes left on the domain, however part (b) ends.
class DomainCleanup {
 public:
  explicit DomainCleanup(int domain_id) : domain_id_(domain_id) {}
  ~DomainCleanup() { clean_domains(domain_id_, 1); }
  DomainCleanup(const DomainCleanup&) = delete;
  DomainCleanup& operator=(const DomainCleanup&) = delete;

 private:
  int domain_id_;
};

// Part (b): the launches, then the same episode in process; returns whether the hashes agree.
bool run_graph_part(const SmallBodyBenchOptions& o, Variant& truth) {
  const std::string dir = make_temp_directory("corvus_bench_small_body_");
  const std::string policy_file = fs::absolute(o.policy_file).lexically_normal().string();
  std::vector<std::string> args = {o.launch_file, "--set",
                                   "nodes.sim.parameters.seed=" + std::to_string(kGraphSeed),
                                   "--set", "nodes.policy.parameters.policy=" + policy_file};
  // The bench's --set reaches every node of the graph as the launch file's `parameters.set`.
  if (!o.overrides.empty()) {
    args.push_back("--set");
    args.push_back("parameters.set=" + nlohmann::json(o.overrides).dump());
  }
  std::printf("\n(b) small_body through the node graph, lockstep, %d runs on DDS domain %d\n",
              o.runs, o.domain_id);
  std::printf("  corvus launch");
  for (const std::string& a : args) std::printf(" %s", a.c_str());
  std::printf(" --summary S\n  logs and summaries in %s\n", dir.c_str());
  std::fflush(stdout);

  std::vector<GraphRun> runs;
  {
    const DomainCleanup cleanup(o.domain_id);
    for (int i = 0; i < o.runs; ++i) {
      const std::string summary = dir + "/summary_" + std::to_string(i + 1) + ".json";
      const std::string log = dir + "/launch_" + std::to_string(i + 1) + ".log";
      runs.push_back(run_launch(args, summary, o.domain_id, log, i + 1, kLaunchTimeout));
    }
  }

  // The same episode in process: seed, policy and overrides of the launches, shield on, flown by
  // the code `corvus eval` uses (the policy loaded beforehand).
  std::vector<double> in_process_s;
  policy::SmallBodyEpisodeMetrics m;
  for (int i = 0; i < o.in_process_runs; ++i) {
    const auto t0 = Clock::now();
    m = policy::run_small_body_episode(*truth.env, *truth.network, kGraphSeed);
    in_process_s.push_back(seconds_since(t0));
  }
  const std::string in_process_hash = hex_hash(m.trajectory_hash);

  std::printf("  %-4s %14s %12s %6s %12s %12s %12s  %s\n", "run", "launch wall s", "loop wall s",
              "steps", "step p50 ms", "step p99 ms", "step max ms", "trajectory hash");
  std::vector<double> launch_wall, loop_wall, p50, p99;
  double step_max = 0.0;
  bool same = true;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const GraphRun& r = runs[i];
    const MissionSummary& s = r.summary;
    launch_wall.push_back(r.launch_wall_s);
    std::printf("  %-4zu %14.3f", i + 1, r.launch_wall_s);
    if (s.loop_wall_s) {
      loop_wall.push_back(*s.loop_wall_s);
      std::printf(" %12.4f", *s.loop_wall_s);
    } else {
      std::printf(" %12s", "-");
    }
    if (s.steps) {
      std::printf(" %6d", *s.steps);
    } else {
      std::printf(" %6s", "-");
    }
    if (s.step_ms) {
      p50.push_back(s.step_ms->p50);
      p99.push_back(s.step_ms->p99);
      step_max = std::max(step_max, s.step_ms->max);
      std::printf(" %12.3f %12.3f %12.3f", s.step_ms->p50, s.step_ms->p99, s.step_ms->max);
    } else {
      std::printf(" %12s %12s %12s", "-", "-", "-");
    }
    std::printf("  %s\n", s.trajectory_hash.empty() ? "-" : s.trajectory_hash.c_str());
    same = same && s.trajectory_hash == in_process_hash;
  }
  if (!p50.empty()) {
    std::printf(
        "  decision step (sim publishes step k -> sim has /fsw/config k), median over runs:\n"
        "    p50 %.3f ms   p99 %.3f ms   max %.3f ms (the largest of the runs)\n",
        median(p50), median(p99), step_max);
  }

  const double in_s = median(in_process_s);
  std::printf(
      "  mission wall time, graph vs in process (seed %llu, %s, observation %s, shield on)\n",
      static_cast<unsigned long long>(kGraphSeed), truth.network->name().c_str(),
      std::string(policy::small_body_observation_variant_name(truth.env->mdp().observation))
          .c_str());
  std::printf("    in process (run_small_body_episode): %d steps, median %.4f s of %d episodes\n",
              m.steps, in_s, o.in_process_runs);
  if (!loop_wall.empty()) {
    const double loop_s = median(loop_wall);
    std::printf(
        "    graph mission loop (graph.wall_s):   median %.4f s   ratio %.1f x in process\n",
        loop_s, loop_s / in_s);
    if (m.steps > 0) {
      std::printf("    per decision step: graph loop %.3f ms, in process %.3f ms\n",
                  1e3 * loop_s / m.steps, 1e3 * in_s / m.steps);
    }
  } else {
    std::printf("    graph mission loop: the summaries have no graph.wall_s\n");
  }
  const double launch_s = median(launch_wall);
  std::printf("    graph whole launch (spawn to exit):  median %.3f s    ratio %.1f x in process\n",
              launch_s, launch_s / in_s);
  std::printf("  trajectory hash: in process %s, graph runs %s\n", in_process_hash.c_str(),
              same ? "same" : "DIFFERENT");
  std::fflush(stdout);

  if (o.keep_logs) {
    std::printf("  kept %s\n", dir.c_str());
  } else {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  return same;
}

}  // namespace

std::string default_small_body_policy_file() {
  return source_tree_path("policy/trained/small_body.yaml");
}

std::string default_small_body_launch_file() {
  return source_tree_path("launch_configs/small_body.yaml");
}

int run_small_body_bench(const SmallBodyBenchOptions& o) {
  // Everything is checked before anything is measured.
  if (!fs::is_regular_file(o.policy_file))
    throw config::ConfigError("--policy " + o.policy_file + ": no such file");
  if (o.runs > 0 && !fs::is_regular_file(o.launch_file))
    throw config::ConfigError("--launch " + o.launch_file + ": no such file");
  Variant given = make_variant(o.policy_file, o.overrides);
  std::vector<std::string> ekf_overrides = o.overrides;
  ekf_overrides.push_back("mdp.observation=ekf_estimate");
  Variant ekf = make_variant(o.policy_file, ekf_overrides);

  std::printf("corvus bench small_body: this machine %u cores, load average %s (1, 5, 15 min)\n",
              std::thread::hardware_concurrency(), load_average().c_str());
  std::printf(
      "\n(a) small_body in process (SmallBodyEnv, one thread, shield on): %d seven-day episode%s "
      "per row,\n    seeds %llu..%llu, after one untimed episode\n",
      o.episodes, o.episodes == 1 ? "" : "s", static_cast<unsigned long long>(o.seed),
      static_cast<unsigned long long>(o.seed + static_cast<std::uint64_t>(o.episodes) - 1));
  if (!o.overrides.empty()) {
    std::printf("  --set");
    for (const std::string& s : o.overrides) std::printf(" %s", s.c_str());
    std::printf("\n");
  }
  std::fflush(stdout);
  std::vector<Row> rows;
  for (Variant* v : {&given, &ekf}) {
    rows.push_back(measure(*v->env, *v->network, o.episodes, o.seed));
    rows.push_back(measure(*v->env, *v->baseline, o.episodes, o.seed));
  }
  print_rows(rows);
  std::printf(
      "  steps/s, us/step: policy.act + env.step (reset excluded); act %%: the policy's share;\n"
      "  mission s: reset to the end of one episode; allocations: per call, after reset\n");
  if (rows[0].act_s + rows[0].step_s > 0.0 && rows[2].act_s + rows[2].step_s > 0.0) {
    const double truth_rate = rows[0].steps / (rows[0].act_s + rows[0].step_s);
    const double ekf_rate = rows[2].steps / (rows[2].act_s + rows[2].step_s);
    std::printf("  the EKF in the loop (%s policy): %.2f x the time per step of %s\n",
                rows[2].policy.c_str(), truth_rate / ekf_rate, rows[0].observation.c_str());
  }
  std::fflush(stdout);

  bool same = true;
  if (o.runs > 0) same = run_graph_part(o, given);
  std::printf("\nload average at the end %s\n", load_average().c_str());
  return same ? 0 : 1;
}

}  // namespace corvus::cli
