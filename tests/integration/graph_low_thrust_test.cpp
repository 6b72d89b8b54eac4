// The low_thrust transfer through the node graph (issue 14; seed paper 002): the six node
// processes run the components of nodes/scenario_components.hpp's low_thrust row (no runner and
// no main.cpp knows the scenario), launched by `corvus launch` on a unique loopback domain, and
// must fly the same episode, field for field, as the in-process environment stepping the same
// components: in lockstep on the unperturbed model, and paced with the control errors of eqs
// 20-22 (a seeded stream the sim owns).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/step/low_thrust_messages.hpp"
#include "policy/env/low_thrust_env.hpp"
#include "policy/eval/low_thrust_eval.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace ctest = corvus::test;
using ctest::read_file;
using ctest::RunResult;
using ctest::TempDir;
using namespace std::chrono_literals;

constexpr int kLockstepDomain = 203;
constexpr int kPacedDomain = 204;
// A segment is 753,386 s: at 4e6 × a step is 0.19 s of wall clock, ten times the graph's step.
constexpr double kPaceRate = 4e6;
constexpr int kDrillDomain = 205;
constexpr int kInjectDomain = 206;
constexpr std::uint64_t kSeed = 1000;  // launch_configs/low_thrust.yaml
const std::string kLaunchFile = std::string(CORVUS_SOURCE_DIR) + "/launch_configs/low_thrust.yaml";
const std::string kPolicy = std::string(CORVUS_SOURCE_DIR) + "/policy/trained/low_thrust_unp.yaml";

const std::string kDrillFile =
    std::string(CORVUS_SOURCE_DIR) + "/launch_configs/low_thrust_mte.yaml";
const std::string kMte1Policy =
    std::string(CORVUS_SOURCE_DIR) + "/policy/trained/low_thrust_mte1.yaml";

nlohmann::json launch(int domain, const std::vector<std::string>& extra, std::string& output,
                      const std::string& file = kLaunchFile) {
  TempDir dir("corvus_low_thrust_");
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  std::vector<std::string> args = {ctest::corvus_exe(), "launch", file, "--summary",
                                   summary.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  ctest::Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  const RunResult run = ctest::run(args, ctest::domain_environment(domain), stdio, 60s, 10s);
  output = read_file(log);
  EXPECT_FALSE(run.timed_out) << output;
  EXPECT_EQ(run.exit_code, 0) << output;
  if (!fs::exists(summary)) return nlohmann::json();
  return nlohmann::json::parse(read_file(summary));
}

nlohmann::json in_process(
    const std::vector<std::string>& sets, const std::string& policy = kPolicy,
    std::optional<corvus::sim::low_thrust::MissedThrust> fault = std::nullopt) {
  corvus::policy::LowThrustEnv env(corvus::sim::load_low_thrust_scenario("", sets),
                                   {false, fault});
  auto pi = corvus::policy::make_low_thrust_network_policy(policy, true);
  const corvus::policy::LowThrustEvalResult result =
      corvus::policy::evaluate_low_thrust(env, *pi, 1, kSeed);
  return nlohmann::json::parse(corvus::policy::low_thrust_eval_json(result));
}

void expect_parity(const nlohmann::json& graph, const nlohmann::json& ref,
                   const std::string& output) {
  ASSERT_TRUE(graph.contains("episodes")) << output;
  ASSERT_EQ(graph["episodes"].size(), 1u);
  // Every field of the episode and the aggregate, bit for bit (shortest round-trip doubles).
  EXPECT_EQ(graph["episodes"], ref["episodes"]);
  EXPECT_EQ(graph["aggregate"], ref["aggregate"]);
  for (const char* key : {"scenario", "environment", "policy", "shield", "faults"})
    EXPECT_EQ(graph[key], ref[key]) << key;
  const nlohmann::json& g = graph["graph"];
  EXPECT_EQ(g["steps"], 40);
  EXPECT_EQ(g["configs_missing"], 0);
  EXPECT_EQ(g["configs_late"], 0);
}

TEST(LowThrustGraph, LockstepFliesTheInProcessEpisodeFieldForField) {
  std::string output;
  const nlohmann::json graph = launch(kLockstepDomain, {}, output);
  expect_parity(graph, in_process({}), output);
  EXPECT_EQ(graph["graph"]["time_mode"], "lockstep");
  std::printf("low_thrust through the graph: trajectory hash %s, final mass %.3f kg\n",
              graph["episodes"][0]["trajectory_hash"].get<std::string>().c_str(),
              graph["episodes"][0]["final_mass_kg"].get<double>());
}

TEST(LowThrustGraph, PacedWithControlErrorsFliesTheSameEpisode) {
  std::string output;
  const nlohmann::json graph =
      launch(kPacedDomain,
             {"--pace", std::to_string(kPaceRate), "--set", "parameters.set=[environment=control]"},
             output);
  expect_parity(graph, in_process({"environment=control"}), output);
  EXPECT_EQ(graph["graph"]["time_mode"], "paced");
}

// The drill of launch_configs/low_thrust_mte.yaml: the ground's scripted fault (segments 20-22)
// reaches the sim before the episode starts, so the graph flies exactly the in-process episode with
// the same event, every field; the summary and the bag record the event, and the missed segments
// carry no impulse.
TEST(LowThrustGraph, MissedThrustDrillEqualsTheInProcessRunWithTheSameEvent) {
  TempDir bag("corvus_low_thrust_mte_bag_");
  std::string output;
  const nlohmann::json graph =
      launch(kDrillDomain, {"--record", (bag.path / "bag").string()}, output, kDrillFile);
  const nlohmann::json ref = in_process({}, kMte1Policy, corvus::sim::low_thrust::MissedThrust{20, 3});
  expect_parity(graph, ref, output);
  ASSERT_EQ(graph["faults"].size(), 1u) << graph["faults"].dump();
  EXPECT_EQ(graph["faults"][0]["start_step"], 20);
  EXPECT_EQ(graph["faults"][0]["steps"], 3);
  EXPECT_EQ(graph["faults"][0]["source"], "ground");
  const nlohmann::json& e = graph["episodes"][0];
  EXPECT_EQ(e["missed_thrust_start"], 20);
  EXPECT_EQ(e["missed_thrust_steps"], 3);
  for (int k = 20; k < 23; ++k) EXPECT_EQ(e["impulse_m_s"][k].get<double>(), 0.0) << k;
  EXPECT_GT(e["impulse_m_s"][23].get<double>(), 0.0);  // the policy thrusts again after it
  // The bag holds the fault as the ground sent it, then the ground's marker.
  const fs::path csv = bag.path / "fault.csv";
  ctest::Stdio to_csv;
  to_csv.out = csv;
  const RunResult exported = ctest::run(
      {ctest::corvus_exe(), "bag", "export", (bag.path / "bag").string(), "--topic",
       "/fault/thruster"},
      ctest::environment(), to_csv, 30s, 5s);
  ASSERT_EQ(exported.exit_code, 0);
  const std::string text = read_file(csv);
  EXPECT_NE(text.find(",ground,1,20,3,false,scripted missed-thrust event"), std::string::npos)
      << text;
  EXPECT_NE(text.find(",ground,0,-1,0,false,"), std::string::npos) << text;
}

// `corvus fault inject` on a running graph (paced, so the injection lands mid-transfer): the sim's
// thruster misses the two segments from step 30, the summary names the injector, and the verb
// reports success only once the sim acknowledged the sample.
TEST(LowThrustGraph, FaultInjectedOnARunningGraphIsFlownAndRecorded) {
  TempDir dir("corvus_low_thrust_inject_");
  const fs::path summary = dir.path / "summary.json";
  ctest::Stdio stdio;
  stdio.out = dir.path / "launch.log";
  stdio.err_to_out = true;
  const pid_t graph = ctest::spawn({ctest::corvus_exe(), "launch", kLaunchFile, "--pace",
                                    std::to_string(kPaceRate), "--summary", summary.string()},
                                   ctest::domain_environment(kInjectDomain), stdio);
  ASSERT_GT(graph, 0);
  const RunResult inject = ctest::run(
      {ctest::corvus_exe(), "fault", "inject", "--missed-thrust", "--start-step", "30", "--steps",
       "2", "--domain-id", std::to_string(kInjectDomain), "--wait", "20"},
      ctest::environment(), {}, 30s, 5s);
  const std::optional<int> status = ctest::wait_status(graph, 60s, ctest::OnTimeout::kill);
  const std::string output = read_file(dir.path / "launch.log");
  ASSERT_TRUE(status.has_value()) << output;
  EXPECT_EQ(ctest::exit_code_of(*status), 0) << output;
  EXPECT_EQ(inject.exit_code, 0);
  ASSERT_TRUE(fs::exists(summary)) << output;
  const nlohmann::json j = nlohmann::json::parse(read_file(summary));
  ASSERT_EQ(j["faults"].size(), 1u) << j["faults"].dump() << "\n" << output;
  EXPECT_EQ(j["faults"][0]["source"], "corvus-fault");
  EXPECT_EQ(j["faults"][0]["start_step"], 30);
  const nlohmann::json& e = j["episodes"][0];
  EXPECT_EQ(e["missed_thrust_start"], 30);
  EXPECT_EQ(e["missed_thrust_steps"], 2);
  EXPECT_EQ(e["impulse_m_s"][30].get<double>(), 0.0);
  EXPECT_EQ(e["impulse_m_s"][31].get<double>(), 0.0);
}

// Bad faults are refused by the verb with one line naming the option, and by the sim's check.
TEST(LowThrustGraph, BadFaultsAreRefused) {
  for (const std::vector<std::string>& extra :
       std::vector<std::vector<std::string>>{{"--start-step", "-1"},
                                             {"--start-step", "3", "--steps", "0"},
                                             {"--start-step", "nan"},
                                             {"--start-step", "3", "--id", "1"}}) {
    std::vector<std::string> args = {ctest::corvus_exe(), "fault", "inject", "--missed-thrust",
                                     "--wait", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = ctest::run(args, ctest::environment(), {}, 30s, 5s);
    EXPECT_NE(r.exit_code, 0) << extra[1];
  }
  corvus::msg::ThrusterFault f;
  f.header().source() = "rogue";
  f.fault_id(9);
  f.start_step(5);
  f.steps(0);
  EXPECT_TRUE(corvus::graph::check_thruster_fault(f).has_value());
  f.steps(2);
  EXPECT_FALSE(corvus::graph::check_thruster_fault(f).has_value());
  f.start_step(-3);
  EXPECT_TRUE(corvus::graph::check_thruster_fault(f).has_value());
  f.start_step(5);
  f.header().source() = "";
  EXPECT_TRUE(corvus::graph::check_thruster_fault(f).has_value());
}

}  // namespace
