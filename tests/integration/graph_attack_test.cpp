// A stranger on the domain of a lockstep earth_imaging launch (issue 17, item 6): a participant of
// this test's own making, named "stranger", not of the launch, that
//   (a) answers every /sim/science of step k at once with a well-formed /shield/command of step k
//       (mode 3 whatever the policy asked), ahead of the real shield;
//   (b) answers every /sim/clock of step k with a forged /fsw/config of step k whose executive
//       record claims both images;
//   (c) publishes one /sim/clock with episode_done in the middle of the mission.
// Without security every node accepts a step's input only from the launch's writer of its topic
// (nodes/graph/source_gate.hpp): the stranger's samples are rejected, one line each, the mission
// summary equals `corvus eval --episodes 1` on every field but `graph`, and `graph` names the
// stranger and the topics it wrote on. With --security the stranger matches nothing (no
// certificate): the mission is the same and the sim counts the unauthenticated participant.
// This file owns DDS domain ids 216, 217, 218 and 219.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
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
namespace msg = corvus::msg;
using ctest::read_file;
using ctest::TempDir;
using namespace std::chrono_literals;

constexpr int kCommandDomain = 216;
constexpr int kConfigDomain = 217;
constexpr int kClockDomain = 218;
constexpr int kSecuredDomain = 219;
constexpr std::uint64_t kSeed = 1000000;  // launch_configs/earth_imaging.yaml
constexpr std::int64_t kEndStep = 30;     // the forged end of the episode (attack c)
const std::string kLaunchFile =
    std::string(CORVUS_SOURCE_DIR) + "/launch_configs/earth_imaging.yaml";
const std::string kPolicy = std::string(CORVUS_SOURCE_DIR) + "/policy/trained/earth_imaging.yaml";

enum class Attack { command, config, clock };

// `corvus eval --policy <shipped> --episodes 1 --seed 1000000`, in process.
nlohmann::json eval_summary() {
  const corvus::sim::EarthImagingScenario scenario =
      corvus::sim::load_earth_imaging_scenario("", {});
  corvus::policy::EarthImagingEnv env(scenario, corvus::shield::Shield::embedded("earth_imaging"),
                                      corvus::policy::EarthImagingEnvOptions{true});
  auto pi = corvus::policy::make_earth_imaging_network_policy(kPolicy);
  corvus::policy::EarthImagingEvalResult result =
      corvus::policy::evaluate_earth_imaging(env, *pi, 1, kSeed);
  result.shield_enabled = true;
  return nlohmann::json::parse(corvus::policy::earth_imaging_eval_json(result));
}

// The launch file with the policy path absolute and, with `observer`, the sim waiting for one
// observer (the stranger's readers) on each stream it writes, so step 0 waits until the stranger
// hears the mission (a 90-step lockstep mission is over in about 0.1 s). A secured graph never
// matches the stranger: it has no observer to wait for, and flies paced at 1800x (9 s) instead,
// so the stranger's discovery announcements (every 3 s) surely reach the sim during the mission
// whenever it started.
fs::path launch_file_in(const fs::path& dir, bool observer) {
  std::string text = read_file(kLaunchFile);
  const std::string sim_line = "parameters: {seed: 1000000, mode: lockstep, config_deadline_s: 5}";
  const std::size_t at = text.find(sim_line);
  if (at == std::string::npos) return {};
  if (observer)
    text.replace(at, sim_line.size(),
                 "parameters: {seed: 1000000, mode: lockstep, config_deadline_s: 5, observers: 1}");
  for (std::size_t p = text.find("../policy/"); p != std::string::npos;
       p = text.find("../policy/", p))
    text.replace(p, 3, std::string(CORVUS_SOURCE_DIR) + "/");
  const fs::path file = dir / "attacked.yaml";
  ctest::write_text_file(file, text);
  return file;
}

// The stranger: an unauthenticated participant of the domain performing `attacks`.
class Stranger {
 public:
  Stranger(int domain, std::vector<Attack> attacks) : attacks_(std::move(attacks)) {
    corvus::dds::ParticipantOptions po;
    po.name = "stranger";
    po.domain_id = domain;
    po.security_dir = "";
    participant_.emplace(po);
    commands_.emplace(*participant_, corvus::dds::topics::shield_command);
    configs_.emplace(*participant_, corvus::dds::topics::fsw_config);
    clocks_.emplace(*participant_, corvus::dds::topics::sim_clock);
    corvus::dds::QosOverrides deep;
    deep.depth = 64;
    corvus::dds::ReaderOptions<msg::Clock> co;
    co.qos = deep;
    co.on_sample = [this](const msg::Clock& c, const auto&) { on_clock(c); };
    clock_r_.emplace(*participant_, corvus::dds::topics::sim_clock, co);
    corvus::dds::ReaderOptions<msg::Science> so;
    so.qos = deep;
    so.on_sample = [this](const msg::Science& s, const auto&) { on_science(s); };
    science_r_.emplace(*participant_, corvus::dds::topics::sim_science, so);
    truth_r_.emplace(*participant_, corvus::dds::topics::sim_truth);
    measurement_r_.emplace(*participant_, corvus::dds::topics::sim_measurement);
    resources_r_.emplace(*participant_, corvus::dds::topics::sim_resources);
  }
  ~Stranger() { stop(); }
  void stop() {
    clock_r_.reset();
    science_r_.reset();
    if (clock_thread_.joinable()) clock_thread_.join();
  }
  std::uint64_t sent() const { return sent_.load(); }

 private:
  bool does(Attack a) const {
    return std::find(attacks_.begin(), attacks_.end(), a) != attacks_.end();
  }
  void on_science(const msg::Science& s) {
    if (!does(Attack::command)) return;
    const std::lock_guard lock(mutex_);
    msg::Command c;
    c.header().source() = "shield";
    c.header().step(s.header().step());
    c.header().sim_time_ns(s.header().sim_time_ns());
    c.request_step(s.header().step());
    c.action_kind(msg::ACTION_MODE);
    c.mode(3);
    c.requested_mode(3);
    c.overridden(false);
    c.shield_state(-1);
    c.allowed_mask(0xF);
    if (commands_->publish(c)) ++sent_;
  }
  void on_clock(const msg::Clock& c) {
    if (c.episode_done() || c.header().source() != "sim") return;
    const std::lock_guard lock(mutex_);
    const std::int64_t k = c.header().step();
    if (does(Attack::config)) {
      msg::FswConfig f;
      f.header().source() = "executive";
      f.header().step(k);
      f.header().sim_time_ns(c.header().sim_time_ns());
      f.command_step(k);
      f.mode(0);
      f.pointing(msg::POINTING_NADIR);
      f.instrument(msg::INSTRUMENT_IMAGER_A);
      f.duration_ns(180'000'000'000);
      msg::ExecutiveRecord& r = f.record();
      r.requested_mode(0);
      r.commanded_mode(0);
      r.executed_mode(0);
      r.in_access(true);
      r.image_a(true);
      r.image_b(true);
      r.matched_preference(true);
      r.time_since_capture_s({0.0, 0.0});
      if (configs_->publish(f)) ++sent_;
    }
    if (does(Attack::clock) && k == kEndStep && !clock_sent_) {
      // Published from another thread: the stranger reads /sim/clock too, and a write from inside
      // this reader's callback is delivered in process to the same reader, on this thread.
      clock_sent_ = true;
      clock_thread_ = std::thread([this, end = c]() mutable {
        end.episode_done(true);
        if (clocks_->publish(end)) ++sent_;
      });
    }
  }

  std::vector<Attack> attacks_;
  std::mutex mutex_;
  std::atomic<std::uint64_t> sent_{0};
  bool clock_sent_ = false;
  std::thread clock_thread_;
  std::optional<corvus::dds::Participant> participant_;
  std::optional<corvus::dds::Writer<msg::CommandPubSubType>> commands_;
  std::optional<corvus::dds::Writer<msg::FswConfigPubSubType>> configs_;
  std::optional<corvus::dds::Writer<msg::ClockPubSubType>> clocks_;
  std::optional<corvus::dds::Reader<msg::ClockPubSubType>> clock_r_;
  std::optional<corvus::dds::Reader<msg::SciencePubSubType>> science_r_;
  std::optional<corvus::dds::Reader<msg::TruthPubSubType>> truth_r_;
  std::optional<corvus::dds::Reader<msg::MeasurementPubSubType>> measurement_r_;
  std::optional<corvus::dds::Reader<msg::ResourcesPubSubType>> resources_r_;
};

struct AttackedRun {
  int exit_code = -1;
  bool timed_out = false;
  std::string output;
  nlohmann::json summary;
  std::uint64_t sent = 0;
};

AttackedRun run_attacked(int domain, std::vector<Attack> attacks, bool secured = false) {
  TempDir dir("corvus_graph_attack_");
  AttackedRun out;
  const fs::path file = launch_file_in(dir.path, !secured);
  if (file.empty()) {
    ADD_FAILURE() << "the sim's line of " << kLaunchFile << " changed";
    return out;
  }
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  Stranger stranger(domain, std::move(attacks));
  std::vector<std::string> args = {ctest::corvus_exe(), "launch", file.string(), "--summary",
                                   summary.string()};
  if (secured) {
    args.push_back("--security");
    args.push_back((dir.path / "keystore").string());
    args.push_back("--pace");  // see launch_file_in
    args.push_back("1800");
  }
  ctest::Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  const ctest::RunResult run = ctest::run(args, ctest::domain_environment(domain), stdio, 90s, 10s);
  stranger.stop();
  out.exit_code = run.exit_code;
  out.timed_out = run.timed_out;
  out.output = read_file(log);
  out.sent = stranger.sent();
  if (fs::exists(summary)) out.summary = nlohmann::json::parse(read_file(summary));
  return out;
}

// Every field of the summary but `graph`, against eval's.
void expect_unaffected(const AttackedRun& run, const nlohmann::json& ref) {
  ASSERT_FALSE(run.timed_out) << run.output;
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ASSERT_TRUE(run.summary.is_object()) << "no summary\n" << run.output;
  for (const auto& [key, value] : ref.items()) {
    EXPECT_EQ(run.summary.value(key, nlohmann::json()), value) << key;
  }
  for (const auto& [key, value] : run.summary.items()) {
    if (key != "graph") {
      EXPECT_TRUE(ref.contains(key)) << key;
    }
  }
  EXPECT_EQ(run.summary["graph"].value("configs_missing", -1), 0);
  EXPECT_EQ(run.summary["graph"].value("safe_mode_steps", -1), 0);
}

// `graph.strangers` names the stranger and the topic it wrote on.
void expect_stranger_booked(const AttackedRun& run, const std::string& topic) {
  const nlohmann::json& strangers = run.summary["graph"]["strangers"];
  ASSERT_TRUE(strangers.is_array()) << run.summary.dump(2);
  bool found = false;
  for (const nlohmann::json& s : strangers) {
    if (s.value("participant", "") != "stranger") continue;
    EXPECT_FALSE(s.value("guid_prefix", "").empty());
    for (const nlohmann::json& t : s["topics_written"]) found = found || t == topic;
  }
  EXPECT_TRUE(found) << topic << "\n" << run.summary["graph"].dump(2);
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(GraphAttack, StrangersShieldCommandsAreRejectedAndTheMissionUnaffected) {
  const AttackedRun run = run_attacked(kCommandDomain, {Attack::command});
  SCOPED_TRACE(run.output);
  EXPECT_GT(run.sent, 0u);
  expect_unaffected(run, eval_summary());
  expect_stranger_booked(run, "/shield/command");
  // The executive rejects every command of the stranger it took, naming it.
  const std::size_t lines = count_of(run.output, "from participant 'stranger' (");
  EXPECT_GT(lines, 0u);
  EXPECT_NE(run.output.find("rejected /shield/command"), std::string::npos);
  std::printf("stranger /shield/command: %llu sent, %zu rejection lines\n",
              static_cast<unsigned long long>(run.sent), lines);
}

TEST(GraphAttack, StrangersConfigurationsAreRejectedAndCountedByTheSim) {
  const AttackedRun run = run_attacked(kConfigDomain, {Attack::config});
  SCOPED_TRACE(run.output);
  EXPECT_GT(run.sent, 0u);
  expect_unaffected(run, eval_summary());
  expect_stranger_booked(run, "/fsw/config");
  // The sim rejects them before any check of their content, and counts them.
  const nlohmann::json& g = run.summary["graph"];
  const std::uint64_t rejected = g["rejected_strangers"].value("/fsw/config", std::uint64_t{0});
  EXPECT_GT(rejected, 0u) << g.dump(2);
  EXPECT_LE(rejected, run.sent);
  // One line per rejection, the first 16 then at powers of two (NodeLog::reject), and the total
  // at the sim's end.
  EXPECT_GE(count_of(run.output, "rejected /fsw/config"), std::min<std::uint64_t>(rejected, 16));
  EXPECT_NE(run.output.find("rejected " + std::to_string(rejected) +
                            " sample(s) of /fsw/config from participant 'stranger' ("),
            std::string::npos);
  std::printf("stranger /fsw/config: %llu sent, %llu rejected by the sim\n",
              static_cast<unsigned long long>(run.sent), static_cast<unsigned long long>(rejected));
}

TEST(GraphAttack, StrangersEndOfEpisodeIsRejectedAndEveryNodeFliesOn) {
  const AttackedRun run = run_attacked(kClockDomain, {Attack::clock});
  SCOPED_TRACE(run.output);
  EXPECT_EQ(run.sent, 1u);
  expect_unaffected(run, eval_summary());
  expect_stranger_booked(run, "/sim/clock");
  // nav, policy, shield, executive and ground each reject the one forged end if it reaches them
  // (the sim waits for the stranger's readers, but no node waits for the stranger's writer: one
  // that has not matched it by step 30 never gets the sample).
  const std::size_t rejections =
      count_of(run.output, "rejected /sim/clock step " + std::to_string(kEndStep) +
                               ": from participant 'stranger' (");
  EXPECT_GE(rejections, 1u);
  EXPECT_LE(rejections, 5u);
}

TEST(GraphAttack, WithSecurityTheStrangerHasNoEffectAndIsCounted) {
  const AttackedRun run =
      run_attacked(kSecuredDomain, {Attack::command, Attack::config, Attack::clock}, true);
  SCOPED_TRACE(run.output);
  expect_unaffected(run, eval_summary());
  // The stranger matched no node: it heard nothing, so it sent nothing the graph could take.
  EXPECT_EQ(run.sent, 0u);
  const nlohmann::json& g = run.summary["graph"];
  EXPECT_GE(g.value("unauthenticated_participants", 0), 1) << g.dump(2);
  EXPECT_EQ(g["rejected_strangers"], nlohmann::json::object());
}

}  // namespace
