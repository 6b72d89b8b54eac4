// The earth_imaging mission through the node graph: the real node processes, launched by
// `corvus launch` on a unique loopback domain, must fly the same trajectory (hash) and metrics as
// the in-process environment for the same scenario, seed and policy (issue 4, "Parity"). A rogue
// publisher of malformed commands must be rejected without changing the mission.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "policy/env/earth_imaging_env.hpp"
#include "policy/eval/earth_imaging_eval.hpp"
#include "policy/eval/network_policy.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "tests/support/drill_helpers.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace ctest = corvus::test;
using ctest::read_file;
using ctest::RunResult;
using ctest::TempDir;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kParityDomain = 226;
constexpr int kRogueDomain = 227;
constexpr int kLunarDomain = 224;
constexpr int kPacedDomain = 225;
// 0.1 s of wall clock a decision step and a 50 ms command deadline: twice the margin of 3600 x,
// at which 8 of 80 runs missed a deadline with both cores saturated by other work.
constexpr int kPaceRate = 1800;
constexpr std::uint64_t kSeed = 1000000;  // launch_configs/earth_imaging.yaml
const std::string kLaunchFile =
    std::string(CORVUS_SOURCE_DIR) + "/launch_configs/earth_imaging.yaml";
const std::string kPolicy = std::string(CORVUS_SOURCE_DIR) + "/policy/trained/earth_imaging.yaml";

// Runs `corvus launch FILE --summary SUMMARY` on `domain` with its output in `log`; bounded by
// `timeout` (then SIGINT, and SIGKILL 10 s later, to the launcher's pid only).
RunResult run_launch(int domain, const fs::path& summary, const fs::path& log,
                     std::chrono::seconds timeout, const std::vector<std::string>& extra = {},
                     const std::string& launch_file = kLaunchFile) {
  std::vector<std::string> args = {ctest::corvus_exe(), "launch", launch_file, "--summary",
                                   summary.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  ctest::Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  return ctest::run(args, ctest::domain_environment(domain), stdio, timeout, 10s);
}

struct InProcess {
  nlohmann::json json;
  std::uint64_t hash = 0;
  double wall_s = 0.0;
};

// The same mission in process: `corvus eval --policy <shipped> --episodes 1 --seed 1000000`.
InProcess run_in_process(const std::vector<std::string>& sets = {}) {
  const corvus::sim::EarthImagingScenario scenario =
      corvus::sim::load_earth_imaging_scenario("", sets);
  corvus::policy::EarthImagingEnv env(scenario, corvus::shield::Shield::embedded("earth_imaging"),
                                      corvus::policy::EarthImagingEnvOptions{true});
  auto pi = corvus::policy::make_earth_imaging_network_policy(kPolicy);
  const auto start = Clock::now();
  corvus::policy::EarthImagingEvalResult result =
      corvus::policy::evaluate_earth_imaging(env, *pi, 1, kSeed);
  InProcess out;
  out.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  result.shield_enabled = true;
  out.hash = result.episodes.front().trajectory_hash;
  out.json = nlohmann::json::parse(corvus::policy::earth_imaging_eval_json(result));
  return out;
}

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void expect_parity(const nlohmann::json& graph, const InProcess& ref) {
  ASSERT_EQ(graph["episodes"].size(), 1u);
  EXPECT_EQ(graph["episodes"][0]["trajectory_hash"], hex(ref.hash));
  EXPECT_EQ(graph["episodes"][0]["trajectory_hash"], ref.json["episodes"][0]["trajectory_hash"]);
  // Every metric, bit for bit (the JSON prints doubles in shortest round-trip form).
  EXPECT_EQ(graph["episodes"], ref.json["episodes"]);
  EXPECT_EQ(graph["aggregate"], ref.json["aggregate"]);
  EXPECT_EQ(graph["failures"], ref.json["failures"]);
  EXPECT_EQ(graph["shield_overrides"], ref.json["shield_overrides"]);
  EXPECT_EQ(graph["site"], ref.json["site"]);
  EXPECT_EQ(graph["policy"], ref.json["policy"]);
  EXPECT_EQ(graph["shield"], ref.json["shield"]);
}

TEST(GraphParity, LaunchedGraphMatchesInProcessRun) {
  TempDir dir("corvus_graph_");
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  const RunResult run = run_launch(kParityDomain, summary, log, 45s);
  const std::string output = read_file(log);
  ASSERT_FALSE(run.timed_out) << output;
  ASSERT_EQ(run.exit_code, 0) << output;
  ASSERT_TRUE(fs::exists(summary)) << output;
  const nlohmann::json graph = nlohmann::json::parse(read_file(summary));

  const InProcess ref = run_in_process();
  expect_parity(graph, ref);
  EXPECT_NE(output.find(", 0 missed configs"), std::string::npos) << output;
  const nlohmann::json& g = graph["graph"];
  EXPECT_EQ(g["time_mode"], "lockstep");
  EXPECT_EQ(g["steps"], 90);
  EXPECT_EQ(g["configs_missing"], 0);
  EXPECT_EQ(g["safe_mode_steps"], 0);
  EXPECT_EQ(g["step_latency_ms"]["count"], 90);
  std::printf(
      "graph mission (corvus launch, 6 processes): %.3f s wall; in process: %.4f s; "
      "trajectory hash %s (graph) vs %s (in process)\n",
      run.wall_s, ref.wall_s, graph["episodes"][0]["trajectory_hash"].get<std::string>().c_str(),
      hex(ref.hash).c_str());
}

// A launch-wide scenario override reaches every node that reads the scenario (sim, policy,
// executive): the graph flies the lunar orbit and target exactly as `corvus eval --set site=lunar`.
TEST(GraphParity, LaunchWideScenarioOverrideReachesEveryNode) {
  TempDir dir("corvus_graph_");
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  const RunResult run =
      run_launch(kLunarDomain, summary, log, 45s, {"--set", "parameters.set=[site=lunar]"});
  const std::string output = read_file(log);
  ASSERT_FALSE(run.timed_out) << output;
  ASSERT_EQ(run.exit_code, 0) << output;
  const nlohmann::json graph = nlohmann::json::parse(read_file(summary));
  EXPECT_EQ(graph["site"], "lunar");
  expect_parity(graph, run_in_process({"site=lunar"}));
}

// Paced (hardware-in-the-loop style) at kPaceRate x wall clock: 0.1 s a decision step, and the
// executive's command deadline half of it. The graph answers in about a millisecond, so no
// configuration is late and the trajectory is the lockstep one; the summary says how the schedule
// went.
TEST(GraphParity, PacedGraphKeepsItsScheduleAndMatchesInProcessRun) {
  TempDir dir("corvus_graph_");
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  const RunResult run =
      run_launch(kPacedDomain, summary, log, 60s, {"--pace", std::to_string(kPaceRate)});
  const std::string output = read_file(log);
  ASSERT_FALSE(run.timed_out) << output;
  ASSERT_EQ(run.exit_code, 0) << output;
  const nlohmann::json graph = nlohmann::json::parse(read_file(summary));
  const nlohmann::json& g = graph["graph"];
  EXPECT_EQ(g["time_mode"], "paced");
  EXPECT_EQ(g["rate"], kPaceRate);
  EXPECT_EQ(g["steps"], 90);
  EXPECT_EQ(g["configs_late"], 0) << output;
  EXPECT_EQ(g["configs_missing"], 0) << output;
  // Step 0 too: every node had matched its writers before the sim started (graph_start_test).
  EXPECT_EQ(g["safe_mode_steps"], 0) << output;
  // 90 steps of 180 s at 1800 x: 9 s of wall clock (the schedule, not the graph's speed).
  EXPECT_NEAR(g["wall_s"].get<double>(), 90 * 180.0 / kPaceRate, 0.2);
  EXPECT_EQ(g["step_latency_ms"]["count"], 90);
  SCOPED_TRACE(output);
  expect_parity(graph, run_in_process());
  std::printf("paced x1800: wall %.3f s, step latency p50 %.3f ms, clock lateness p99 %.3f ms\n",
              g["wall_s"].get<double>(), g["step_latency_ms"]["p50"].get<double>(),
              g["clock_lateness_ms"]["p99"].get<double>());
}

TEST(GraphParity, RoguePublisherIsRejectedAndMissionUnaffected) {
  TempDir dir("corvus_graph_");
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";

  corvus::dds::ParticipantOptions po;
  po.name = "rogue";
  po.domain_id = kRogueDomain;
  corvus::dds::Participant rogue(po);
  corvus::dds::Writer commands(rogue, corvus::dds::topics::shield_command);
  corvus::dds::Writer requests(rogue, corvus::dds::topics::policy_request);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> sent{0};
  std::thread spammer([&] {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    corvus::msg::Command c;
    c.header().source() = "rogue";
    corvus::msg::Request r;
    r.header().source() = "rogue";
    r.probabilities({0.25, 0.25, 0.25, 0.25});
    std::int64_t i = 0;
    while (!stop.load()) {
      // NaN impulse at step 0; mode 9; a step far in the future; a request with NaN probabilities.
      c.header().step(0);
      c.request_step(0);
      c.mode(2);
      c.requested_mode(2);
      c.delta_v_m_s({nan, 0.0, 0.0});
      commands.publish(c);
      c.delta_v_m_s({0.0, 0.0, 0.0});
      c.mode(9);
      commands.publish(c);
      c.mode(0);
      c.header().step(100000 + i);
      c.request_step(100000 + i);
      commands.publish(c);
      r.header().step(0);
      r.mode(0);
      r.probabilities()[1] = nan;
      requests.publish(r);
      sent += 4;
      ++i;
      std::this_thread::sleep_for(2ms);
    }
  });
  // Let the rogue writers match before the graph starts, so the nodes see them from step 0.
  std::this_thread::sleep_for(200ms);
  const RunResult run = run_launch(kRogueDomain, summary, log, 45s);
  stop = true;
  spammer.join();
  const std::string output = read_file(log);
  ASSERT_FALSE(run.timed_out) << output;
  ASSERT_EQ(run.exit_code, 0) << output;
  ASSERT_TRUE(fs::exists(summary)) << output;
  EXPECT_GT(sent.load(), 0u);
  // The rogue writers match the nodes' readers while the (sub-second) mission runs, so which
  // samples reach a node before it exits varies; every one that does is rejected as a stranger's
  // (nodes/graph/source_gate.hpp), before its content is looked at (the content checks are
  // components_test's and the fuzz corpora's).
  const bool commands_rejected = output.find("rejected /shield/command") != std::string::npos;
  const bool requests_rejected = output.find("rejected /policy/request") != std::string::npos;
  EXPECT_TRUE(commands_rejected || requests_rejected) << output;
  EXPECT_NE(output.find("from participant 'rogue' ("), std::string::npos) << output;
  for (const std::string r :
       {"mode 9 is not in 0..3", "non-finite delta_v", "non-finite probabilities"})
    EXPECT_EQ(output.find(r), std::string::npos) << r;
  SCOPED_TRACE(output);
  const nlohmann::json s = nlohmann::json::parse(read_file(summary));
  // Whether the sim's discovery learnt the rogue's writers before its (0.1-s) mission ended
  // varies; those it did are the rogue's.
  for (const nlohmann::json& st : s.at("graph").at("strangers")) {
    EXPECT_EQ(st.value("participant", ""), "rogue") << st.dump();
    for (const nlohmann::json& t : st.at("topics_written"))
      EXPECT_TRUE(t == "/policy/request" || t == "/shield/command") << t;
  }
  expect_parity(s, run_in_process());
}

}  // namespace
