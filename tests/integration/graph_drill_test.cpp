// The killed-node drill of the earth_imaging node graph (issue 4): `corvus launch` runs the real
// node processes in lockstep on a unique loopback domain and this test SIGKILLs the policy node
// (the `corvus-policy` child of the launcher, found through /proc, and only that pid) from its
// /sim/clock reader once the mission passed step kKillStep.
//
//   - With respawn: the executive flies its safe mode (/fsw/config safe_mode = true) for exactly
//     the steps without a /shield/command, the first within command_deadline_s (+ a margin) of
//     that step's /sim/science (between the writers' source timestamps), the mission completes, the
//     launch report shows one restart of `policy`, the summary's `graph` section records the gap,
//     and after the respawn commands flow again.
//   - Without respawn: the mission completes in safe mode, the summary is written, `corvus launch`
//     exits non-zero and names the failed node.
//
// The references are independent of the graph's own accounting: the scenario (number of steps),
// what this test's readers saw on /sim/science, /shield/command and /fsw/config, and the pid it
// killed. This file owns DDS domain ids 210 and 211.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "tests/support/drill_helpers.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace cdds = corvus::dds;
namespace msg = corvus::msg;
namespace ctest = corvus::test;
using ctest::read_file;
using ctest::TempDir;
using ctest::write_text_file;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kRespawnDomain = 210;
constexpr int kNoRespawnDomain = 211;
constexpr int kKilledLauncherDomain = 155;
constexpr int kWatchdogDomain = 156;
constexpr int kHungWarnDomain = 157;
constexpr int kHungRestartDomain = 158;
constexpr std::int64_t kKillStep = 20;
// Small, so that the safe-mode stretch of the drill stays short (about 70 steps without respawn).
constexpr double kCommandDeadlineS = 0.3;
constexpr double kRespawnDelayS = 0.5;
// How late past command_deadline_s the executive may publish a safe-mode /fsw/config, measured
// between the writers' source timestamps of the step's /sim/science and of the configuration (so
// this test's own reception delays do not count): the executive's loop wakes at least every 20 ms
// (so it notices the deadline up to 20 ms late), its reception of the science over shared memory
// takes well under 5 ms, and the rest is for scheduling delays on a 2-core machine shared with
// builds and other tests (ctest -j2).
constexpr double kSafeModeMarginS = 0.2;
// The executive cannot fly its safe mode before the deadline; the source timestamps are on the
// host's real-time clock, the executive times the deadline on its steady clock.
constexpr double kEarlyToleranceS = 0.01;

const std::string kPolicy = std::string(CORVUS_SOURCE_DIR) + "/policy/trained/earth_imaging.yaml";

// Between two writers' source timestamps (ns, the host's clock): when the sim published a
// science sample and the executive its configuration, whenever this test received them (a sample
// redelivered by the reliability protocol arrives late, but keeps its source timestamp).
double seconds_between(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) * 1e-9;
}

// The drill's graph: launch_configs/earth_imaging.yaml with a short command deadline and, when
// asked, a respawning policy. The policy starts kPolicyStartDelayS late: the sim waits for the
// whole chain (the policy included) before step 0, but not for this test's observer, and a lockstep
// mission lasts ~0.2 s; a participant that joins may learn of another only from its periodic
// announcement (every 2 s in the loopback profile), so the delay lets the sim, shield and
// executive match the observer's readers before the mission starts.
constexpr double kPolicyStartDelayS = 3.0;

std::string drill_launch_yaml(bool respawn) {
  char start[64];
  std::snprintf(start, sizeof start, "    start_delay: %g\n", kPolicyStartDelayS);
  std::string policy = "  policy:\n    node: policy\n    parameters: {policy: " + kPolicy +
                       ", deterministic: true}\n" + start;
  if (respawn) {
    char line[96];
    std::snprintf(line, sizeof line, "    respawn: true\n    respawn_delay: %g\n", kRespawnDelayS);
    policy += line;
  }
  char executive[160];
  std::snprintf(executive, sizeof executive,
                "  executive:\n    node: executive\n    parameters: {safe_mode: charge, "
                "command_deadline_s: %g}\n",
                kCommandDeadlineS);
  return std::string("launch: drill\n") + "parameters: {scenario: earth_imaging}\n" +
         "shutdown: {sigint_grace_s: 3, sigterm_grace_s: 2}\n" + "nodes:\n" +
         "  ground:\n    node: ground\n" + executive +
         "  shield:\n    node: shield\n    parameters: {enabled: true}\n" + policy +
         "  nav:\n    node: nav\n    parameters: {mode: truth}\n" +
         "  sim:\n    node: sim\n    parameters: {seed: 1000000, mode: lockstep, "
         "config_deadline_s: 5}\n    on_exit: shutdown\n";
}

// ---- what the test sees of the mission ----------------------------------------------------------

struct ConfigSeen {
  std::int64_t step = 0;
  bool safe_mode = false;
  std::int64_t command_step = 0;
  std::int64_t published_ns = 0;  // the executive's source timestamp
};

// Readers of /sim/clock, /sim/science, /shield/command and /fsw/config in this process, on the
// launch's domain; `on_clock(step)` runs in the clock reader's callback.
class MissionObserver {
 public:
  MissionObserver(int domain, std::function<void(std::int64_t)> on_clock)
      : on_clock_(std::move(on_clock)), participant_(options(domain)) {
    cdds::QosOverrides deep;
    deep.depth = 64;
    cdds::ReaderOptions<msg::Clock> co;
    co.qos = deep;
    co.on_sample = [this](const msg::Clock& c, const auto&) {
      {
        std::lock_guard lock(mutex_);
        if (c.episode_done()) {
          done_ = true;
          return;
        }
        clock_steps_.push_back(c.header().step());
      }
      on_clock_(c.header().step());
    };
    clock_.emplace(participant_, cdds::topics::sim_clock, co);
    cdds::ReaderOptions<msg::Science> so;
    so.qos = deep;
    so.on_sample = [this](const msg::Science& s, const eprosima::fastdds::dds::SampleInfo& info) {
      std::lock_guard lock(mutex_);
      science_at_.emplace(s.header().step(), info.source_timestamp.to_ns());
    };
    science_.emplace(participant_, cdds::topics::sim_science, so);
    cdds::ReaderOptions<msg::Command> mo;
    mo.qos = deep;
    mo.on_sample = [this](const msg::Command& c, const eprosima::fastdds::dds::SampleInfo& info) {
      std::lock_guard lock(mutex_);
      command_at_.emplace(c.header().step(), info.source_timestamp.to_ns());
    };
    command_.emplace(participant_, cdds::topics::shield_command, mo);
    cdds::ReaderOptions<msg::FswConfig> fo;
    fo.qos = deep;
    fo.on_sample = [this](const msg::FswConfig& f, const eprosima::fastdds::dds::SampleInfo& info) {
      std::lock_guard lock(mutex_);
      configs_.push_back(
          {f.header().step(), f.safe_mode(), f.command_step(), info.source_timestamp.to_ns()});
    };
    config_.emplace(participant_, cdds::topics::fsw_config, fo);
  }
  ~MissionObserver() {
    config_.reset();
    command_.reset();
    science_.reset();
    clock_.reset();
  }

  struct Seen {
    std::vector<std::int64_t> clock_steps;
    bool done = false;
    std::map<std::int64_t, std::int64_t> science_at;  // step -> the sim's source timestamp
    std::map<std::int64_t, std::int64_t> command_at;  // step -> the shield's source timestamp
    std::vector<ConfigSeen> configs;
  };
  Seen seen() const {
    std::lock_guard lock(mutex_);
    return Seen{clock_steps_, done_, science_at_, command_at_, configs_};
  }

 private:
  static cdds::ParticipantOptions options(int domain) {
    cdds::ParticipantOptions o;
    o.name = "drill_observer";
    o.domain_id = domain;
    return o;
  }

  mutable std::mutex mutex_;
  std::vector<std::int64_t> clock_steps_;
  bool done_ = false;
  std::map<std::int64_t, std::int64_t> science_at_;
  std::map<std::int64_t, std::int64_t> command_at_;
  std::vector<ConfigSeen> configs_;
  std::function<void(std::int64_t)> on_clock_;
  cdds::Participant participant_;
  std::optional<cdds::Reader<msg::ClockPubSubType>> clock_;
  std::optional<cdds::Reader<msg::SciencePubSubType>> science_;
  std::optional<cdds::Reader<msg::CommandPubSubType>> command_;
  std::optional<cdds::Reader<msg::FswConfigPubSubType>> config_;
};

// The steps flown on a safe-mode /fsw/config, as [first, last] intervals.
std::vector<std::pair<std::int64_t, std::int64_t>> intervals_of(
    const std::map<std::int64_t, bool>& safe_by_step) {
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (const auto& [step, safe] : safe_by_step) {
    if (!safe) continue;
    if (!out.empty() && out.back().second + 1 == step) {
      out.back().second = step;
    } else {
      out.emplace_back(step, step);
    }
  }
  return out;
}

struct DrillRun {
  int exit_code = -1;
  double wall_s = 0.0;
  std::string output;
  nlohmann::json summary;
  nlohmann::json report;
  MissionObserver::Seen seen;
  std::int64_t kill_step = -1;
  pid_t killed_pid = -1;
  Clock::time_point killed_at;
  std::map<std::int64_t, ConfigSeen> config_by_step;
};

// Runs the drill; fatal failures leave `run.summary` / `run.report` null.
void run_drill(bool respawn, int domain, DrillRun& run) {
  TempDir dir("corvus_drill_");
  const fs::path file = dir.path / "drill.yaml";
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  write_text_file(file, drill_launch_yaml(respawn));

  ctest::NodeKiller killer("corvus-policy", kKillStep);
  {
    MissionObserver observer(domain, [&killer](std::int64_t step) { killer.on_clock(step); });
    ctest::ChildProcess launch = ctest::start_launch(file, summary, log, domain);
    killer.launcher = launch.pid();
    // The policy starts after its start delay; the sim waits for it (the whole chain) before
    // step 0, so the pid is known long before the kill step.
    killer.find(10s);
    run.exit_code = launch.wait_from_start(40s);
    run.wall_s = launch.wall_s();
    run.output = read_file(log);
    ASSERT_FALSE(launch.timed_out()) << run.output;
    std::this_thread::sleep_for(100ms);  // the last samples in flight to the observer
    run.seen = observer.seen();
  }
  ASSERT_TRUE(killer.error.empty()) << killer.error << "\n" << run.output;
  run.kill_step = killer.kill_step.load();
  run.killed_pid = killer.killed_pid.load();
  run.killed_at = killer.killed_at;
  ASSERT_GE(run.kill_step, kKillStep) << "the mission never reached step " << kKillStep << "\n"
                                      << run.output;
  ASSERT_GT(run.killed_pid, 0) << run.output;
  for (const ConfigSeen& c : run.seen.configs) {
    EXPECT_TRUE(run.config_by_step.emplace(c.step, c).second)
        << "two /fsw/config for step " << c.step;
  }
  ASSERT_TRUE(fs::exists(summary)) << run.output;
  run.summary = nlohmann::json::parse(read_file(summary));
  const fs::path report = dir.path / "summary.launch_report.json";
  ASSERT_TRUE(fs::exists(report)) << run.output;
  run.report = nlohmann::json::parse(read_file(report));
}

using Interval = std::pair<std::int64_t, std::int64_t>;

struct SafeMode {
  std::vector<Interval> intervals;  // every safe-mode stretch this test saw
  Interval gap{-1, -1};             // the one the kill made
  std::vector<Interval> before;     // stretches before the kill (the start-up race, see below)
};

// What both drills assert about the mission: every step flown once on one /fsw/config; safe mode
// on exactly the steps without a (timely) command; one stretch of it starting right after the
// kill and none after it ends; the summary's `graph` section agrees with what this test saw.
//
// A stretch before the kill is reported, not failed: it is the graph's start-up race (a node's
// reader not yet matched to its writer when step 0 is published; the sample is redelivered only
// at the writer's next heartbeat, after the short command deadline of this drill), not the
// drill's subject; the per-step check above still holds for it.
SafeMode check_mission(const DrillRun& run) {
  const corvus::sim::EarthImagingScenario scenario =
      corvus::sim::load_earth_imaging_scenario("", {});
  const std::int64_t steps = scenario.episode_steps;
  SCOPED_TRACE(run.output);

  // The mission flew every step, once, to the end.
  EXPECT_TRUE(run.seen.done) << "no /sim/clock with episode_done";
  EXPECT_EQ(static_cast<std::int64_t>(run.seen.configs.size()), steps);
  EXPECT_EQ(static_cast<std::int64_t>(run.config_by_step.size()), steps);
  for (std::int64_t k = 0; k < steps; ++k) EXPECT_TRUE(run.config_by_step.count(k)) << k;
  EXPECT_EQ(static_cast<std::int64_t>(run.seen.clock_steps.size()), steps);

  // Safe mode exactly where no command came in time.
  std::map<std::int64_t, bool> safe_by_step;
  for (const auto& [k, c] : run.config_by_step) {
    safe_by_step[k] = c.safe_mode;
    const auto command = run.seen.command_at.find(k);
    const auto science = run.seen.science_at.find(k);
    if (c.safe_mode) {
      EXPECT_EQ(c.command_step, -1) << "step " << k;
      // A command for a safe-mode step can only have come after the executive's deadline.
      if (command != run.seen.command_at.end() && science != run.seen.science_at.end()) {
        EXPECT_GT(seconds_between(science->second, command->second),
                  kCommandDeadlineS - kEarlyToleranceS)
            << "step " << k << " had a timely command but flew safe mode";
      }
    } else {
      EXPECT_EQ(c.command_step, k) << "step " << k;
      EXPECT_NE(command, run.seen.command_at.end()) << "step " << k << " commanded, but no "
                                                    << "/shield/command reached this test";
    }
  }
  SafeMode out;
  out.intervals = intervals_of(safe_by_step);
  std::size_t gap_index = out.intervals.size();
  for (std::size_t i = 0; i < out.intervals.size(); ++i) {
    if (out.intervals[i].second >= run.kill_step) {
      gap_index = i;
      break;
    }
    out.before.push_back(out.intervals[i]);
  }
  EXPECT_LT(gap_index, out.intervals.size()) << "no safe mode after the kill";
  if (gap_index == out.intervals.size()) return out;
  out.gap = out.intervals[gap_index];
  const std::int64_t first = out.gap.first;
  // The gap starts after the kill; how many steps the dead policy still answered depends on how
  // far the graph ran before this test's clock reader ran, which a busy machine stretches (3-8
  // seen with a core busy), so it is not bounded here.
  EXPECT_GE(first, run.kill_step);
  EXPECT_EQ(gap_index + 1, out.intervals.size()) << "safe mode again after the gap";
  for (const Interval& b : out.before) {
    std::printf("note: safe mode at steps %lld..%lld, before the kill (start-up race)\n",
                static_cast<long long>(b.first), static_cast<long long>(b.second));
  }

  // The first safe-mode config of the gap: command_deadline_s after the science of its step.
  if (run.seen.science_at.count(first)) {
    const double latency =
        seconds_between(run.seen.science_at.at(first), run.config_by_step.at(first).published_ns);
    EXPECT_GE(latency, kCommandDeadlineS - kEarlyToleranceS);
    EXPECT_LE(latency, kCommandDeadlineS + kSafeModeMarginS);
  } else {
    ADD_FAILURE() << "no /sim/science for step " << first;
  }

  // The summary's account of the graph.
  const nlohmann::json& g = run.summary["graph"];
  EXPECT_TRUE(g.is_object()) << run.summary.dump(2);
  if (!g.is_object()) return out;
  EXPECT_EQ(g.value("time_mode", ""), "lockstep");
  EXPECT_EQ(g.value("steps", -1), steps);
  EXPECT_EQ(g.value("configs_missing", -1), 0);
  std::int64_t safe_steps = 0;
  nlohmann::json expected_intervals = nlohmann::json::array();
  for (const auto& [a, b] : out.intervals) {
    safe_steps += b - a + 1;
    expected_intervals.push_back({a, b});
  }
  EXPECT_EQ(g.value("safe_mode_steps", -1), safe_steps);
  EXPECT_EQ(g["safe_mode_intervals"], expected_intervals);
  EXPECT_EQ(run.summary["episodes"].size(), 1u);
  return out;
}

double max_safe_mode_latency(const DrillRun& run) {
  double worst = 0.0;
  for (const auto& [k, c] : run.config_by_step) {
    if (c.safe_mode && run.seen.science_at.count(k))
      worst = std::max(worst, seconds_between(run.seen.science_at.at(k), c.published_ns));
  }
  return worst;
}

TEST(GraphDrill, KilledPolicyRespawnsAndTheExecutiveBridgesTheGapInSafeMode) {
  DrillRun run;
  run_drill(true, kRespawnDomain, run);
  if (HasFatalFailure()) return;
  SCOPED_TRACE(run.output);
  EXPECT_EQ(run.exit_code, 0) << "a node that recovers after a respawn is not a failure";

  const SafeMode safe = check_mission(run);
  ASSERT_GE(safe.gap.first, 0);
  const corvus::sim::EarthImagingScenario scenario =
      corvus::sim::load_earth_imaging_scenario("", {});
  // The policy rejoined: commands again from the end of the gap to the last step.
  const std::int64_t first_safe = safe.gap.first;
  const std::int64_t last_safe = safe.gap.second;
  EXPECT_LT(last_safe, scenario.episode_steps - 1) << "the respawned policy never rejoined";
  for (std::int64_t k = last_safe + 1; k < scenario.episode_steps; ++k) {
    ASSERT_TRUE(run.config_by_step.count(k));
    EXPECT_FALSE(run.config_by_step.at(k).safe_mode) << k;
  }

  // The launch report: one restart of policy, after the kill and the respawn delay.
  const nlohmann::json& policy = run.report["nodes"]["policy"];
  EXPECT_EQ(run.report["result"], "ok");
  EXPECT_TRUE(run.report["mission_completed"]);
  EXPECT_EQ(policy["restarts"], 1);
  EXPECT_FALSE(policy["failed"]);
  ASSERT_EQ(policy["runs"].size(), 2u) << policy.dump(2);
  EXPECT_EQ(policy["runs"][0]["pid"], run.killed_pid);
  EXPECT_EQ(policy["runs"][0]["signal"], "SIGKILL");
  EXPECT_NE(policy["runs"][1]["pid"], run.killed_pid);
  // The mission summary lists the respawn in steps, with the safe-mode gap it ended.
  const nlohmann::json& respawns = run.summary.at("graph").at("respawns");
  ASSERT_EQ(respawns.size(), 1u) << run.summary.at("graph").dump();
  EXPECT_EQ(respawns[0]["node"], "policy");
  const std::int64_t rejoined = respawns[0]["rejoined_at_step"];
  // The respawned policy's first request ends the executive's safe mode: the step after the
  // gap, or its last step if that request came after the deadline.
  EXPECT_GE(rejoined, last_safe);
  EXPECT_LE(rejoined, last_safe + 1);
  EXPECT_EQ(respawns[0]["safe_mode_interval"], nlohmann::json::array({first_safe, last_safe}));
  ASSERT_EQ(policy["downtime_s"].size(), 1u);
  const double down = policy["total_downtime_s"];
  EXPECT_GE(down, kRespawnDelayS - 0.01);  // the report rounds to ms
  for (const char* node : {"sim", "nav", "shield", "executive", "ground"})
    EXPECT_EQ(run.report["nodes"][node]["restarts"], 0) << node;

  const std::int64_t gap = last_safe - first_safe + 1;
  const double gap_s = seconds_between(run.config_by_step.at(first_safe).published_ns,
                                       run.config_by_step.at(last_safe).published_ns);
  const double first_latency = seconds_between(run.seen.science_at.at(first_safe),
                                               run.config_by_step.at(first_safe).published_ns);
  RecordProperty("kill_step", std::to_string(run.kill_step));
  RecordProperty("gap_steps", std::to_string(gap));
  std::printf(
      "respawn drill: killed policy pid %d at clock step %lld; safe mode steps %lld..%lld (%lld "
      "steps, %.2f s); first safe config %.3f s after its science (deadline %.2f s), worst "
      "%.3f s; policy down %.3f s (report); launch %.1f s wall\n",
      static_cast<int>(run.killed_pid), static_cast<long long>(run.kill_step),
      static_cast<long long>(first_safe), static_cast<long long>(last_safe),
      static_cast<long long>(gap), gap_s, first_latency, kCommandDeadlineS,
      max_safe_mode_latency(run), down, run.wall_s);
}

TEST(GraphDrill, WithoutRespawnTheMissionEndsInSafeModeAndTheLaunchFailsNamingThePolicy) {
  DrillRun run;
  run_drill(false, kNoRespawnDomain, run);
  if (HasFatalFailure()) return;
  SCOPED_TRACE(run.output);
  EXPECT_NE(run.exit_code, 0);

  const SafeMode safe = check_mission(run);
  ASSERT_GE(safe.gap.first, 0);
  const corvus::sim::EarthImagingScenario scenario =
      corvus::sim::load_earth_imaging_scenario("", {});
  EXPECT_EQ(safe.gap.second, scenario.episode_steps - 1) << "safe mode to the end";

  // The launcher names the failed node, in its last line and in the report.
  EXPECT_NE(run.output.find("[corvus launch] FAILED: node failed: policy "), std::string::npos);
  EXPECT_EQ(run.report["result"], "failed");
  EXPECT_TRUE(run.report["mission_completed"]);
  EXPECT_EQ(run.report["reason"].get<std::string>().rfind("node failed: policy ", 0), 0u)
      << run.report["reason"];
  const nlohmann::json& policy = run.report["nodes"]["policy"];
  EXPECT_TRUE(policy["failed"]);
  EXPECT_EQ(policy["restarts"], 0);
  ASSERT_EQ(policy["runs"].size(), 1u) << policy.dump(2);
  EXPECT_EQ(policy["runs"][0]["pid"], run.killed_pid);
  EXPECT_EQ(policy["runs"][0]["signal"], "SIGKILL");
  for (const char* node : {"sim", "nav", "shield", "executive", "ground"})
    EXPECT_FALSE(run.report["nodes"][node]["failed"]) << node;

  std::printf(
      "no-respawn drill: killed policy pid %d at clock step %lld; safe mode steps %lld..%lld; "
      "first safe config %.3f s after its science (deadline %.2f s), worst %.3f s; launch exit "
      "%d in %.1f s wall\n",
      static_cast<int>(run.killed_pid), static_cast<long long>(run.kill_step),
      static_cast<long long>(safe.gap.first), static_cast<long long>(safe.gap.second),
      seconds_between(run.seen.science_at.at(safe.gap.first),
                      run.config_by_step.at(safe.gap.first).published_ns),
      kCommandDeadlineS, max_safe_mode_latency(run), run.exit_code, run.wall_s);
}

// The Fast DDS port files of `domain` in /dev/shm.
std::vector<std::string> port_files_of(int domain) {
  const std::set<std::string> ports = corvus::dds::shm_port_file_names(domain);
  std::vector<std::string> out;
  for (const std::string& f : corvus::dds::list_fastdds_shm_files())
    if (ports.count(f)) out.push_back(f);
  return out;
}

// Whether some process maps or holds open one of `files` of /dev/shm.
bool any_process_uses(const std::vector<std::string>& files) {
  for (const auto& proc : fs::directory_iterator("/proc")) {
    const std::string maps = read_file(proc.path() / "maps");
    for (const std::string& f : files)
      if (maps.find("/dev/shm/" + f) != std::string::npos) return true;
  }
  return false;
}

// A launcher killed by SIGKILL cannot clean up: its nodes die (parent-death signal) and leave
// their shared-memory files. The next launch on the domain removes them before it starts.
TEST(GraphDrill, ALaunchCleansWhatAKilledLaunchLeftOnItsDomain) {
  TempDir dir("corvus_killed_launcher_");
  const std::string file = std::string(CORVUS_SOURCE_DIR) + "/launch_configs/earth_imaging.yaml";
  const fs::path log = dir.path / "first.log";
  {
    ctest::ChildProcess first = ctest::start_launch(file, dir.path / "first.json", log, kKilledLauncherDomain,
                                      {"--pace", "1000"});
    const auto until = std::chrono::steady_clock::now() + 30s;
    while (read_file(log).find("flying seed") == std::string::npos &&
           std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(50ms);
    ASSERT_NE(read_file(log).find("flying seed"), std::string::npos) << read_file(log);
    std::this_thread::sleep_for(1s);
    ASSERT_EQ(::kill(first.pid(), SIGKILL), 0);
    EXPECT_EQ(first.wait(10s), 128 + SIGKILL);
  }
  // The nodes exit on their parent-death signal (SIGTERM: a graceful exit, which takes a moment);
  // what they leave stays.
  const auto until = std::chrono::steady_clock::now() + 20s;
  std::vector<std::string> left = port_files_of(kKilledLauncherDomain);
  while (any_process_uses(left) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(200ms);
    left = port_files_of(kKilledLauncherDomain);
  }
  ASSERT_FALSE(any_process_uses(left)) << "the killed launch's nodes are still running";
  ASSERT_FALSE(left.empty()) << "a killed launch left nothing to clean (Fast DDS changed?)";

  const fs::path second_log = dir.path / "second.log";
  ctest::ChildProcess second =
      ctest::start_launch(file, dir.path / "second.json", second_log, kKilledLauncherDomain);
  EXPECT_EQ(second.wait_from_start(60s), 0) << read_file(second_log);
  const std::string out = read_file(second_log);
  EXPECT_NE(out.find("stale Fast DDS shared-memory files before the start (left by a killed run)"),
            std::string::npos)
      << out;
  for (const std::string& f : left) EXPECT_NE(out.find(f), std::string::npos) << f << "\n" << out;
  EXPECT_NE(out.find("OK: mission complete"), std::string::npos) << out;
  EXPECT_TRUE(port_files_of(kKilledLauncherDomain).empty());
}

// The executive killed for good: without the watchdog the sim would fly its last configuration
// (imaging, nadir) to the end. After `watchdog_missed_configs` misses in a row it flies the
// scenario's safe configuration (charge, sun pointing) and the summary says from when. The sim's
// deadline (0.35 s) is longer than the executive's for a command (kCommandDeadlineS): while the
// executive lives, a late command still gives a configuration in time (at 0.1 s, step 0 was
// held once in CI, its command slow under the other test's load).
TEST(GraphDrill, WithTheExecutiveDeadTheWatchdogFliesTheSafeConfigurationAndSaysWhen) {
  constexpr std::int64_t kKillExecutiveStep = 30;
  constexpr int kWatchdogMisses = 3;
  TempDir dir("corvus_watchdog_");
  const fs::path file = dir.path / "watchdog.yaml";
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  char executive[200];
  std::snprintf(executive, sizeof executive,
                "  executive:\n    node: executive\n    parameters: {safe_mode: charge, "
                "command_deadline_s: %g}\n    start_delay: %g\n",
                kCommandDeadlineS, kPolicyStartDelayS);
  write_text_file(file, std::string("launch: watchdog\n") +
                            "parameters: {scenario: earth_imaging}\n" +
                            "shutdown: {sigint_grace_s: 3, sigterm_grace_s: 2}\n" + "nodes:\n" +
                            "  ground:\n    node: ground\n" + executive +
                            "  shield:\n    node: shield\n    parameters: {enabled: true}\n" +
                            "  policy:\n    node: policy\n    parameters: {policy: " + kPolicy +
                            ", deterministic: true}\n" +
                            "  nav:\n    node: nav\n    parameters: {mode: truth}\n" +
                            "  sim:\n    node: sim\n    parameters: {seed: 1000000, mode: "
                            "lockstep, config_deadline_s: 0.35, watchdog_missed_configs: " +
                            std::to_string(kWatchdogMisses) + "}\n    on_exit: shutdown\n");
  ctest::NodeKiller killer("corvus-executiv", kKillExecutiveStep);  // comm: 15 characters
  std::string output;
  int exit_code = -1;
  {
    MissionObserver observer(kWatchdogDomain,
                             [&killer](std::int64_t step) { killer.on_clock(step); });
    ctest::ChildProcess launch = ctest::start_launch(file, summary, log, kWatchdogDomain);
    killer.launcher = launch.pid();
    killer.find(10s);
    exit_code = launch.wait_from_start(60s);
    output = read_file(log);
    ASSERT_FALSE(launch.timed_out()) << output;
  }
  SCOPED_TRACE(output);
  ASSERT_TRUE(killer.error.empty()) << killer.error;
  const std::int64_t kill = killer.kill_step.load();
  ASSERT_GE(kill, kKillExecutiveStep);
  EXPECT_NE(exit_code, 0);  // the executive failed: the launch says so
  ASSERT_TRUE(fs::exists(summary));
  const nlohmann::json g = nlohmann::json::parse(read_file(summary)).at("graph");
  const corvus::sim::EarthImagingScenario scenario =
      corvus::sim::load_earth_imaging_scenario("", {});
  const std::int64_t last = scenario.episode_steps - 1;
  // Configurations stop after the kill (the executive may have answered the steps in flight).
  ASSERT_EQ(g.at("missing_config_intervals").size(), 1u) << g.dump();
  const std::int64_t first_missing = g.at("missing_config_intervals").at(0).at(0);
  EXPECT_GE(first_missing, kill);
  EXPECT_EQ(g.at("missing_config_intervals").at(0).at(1), last);
  // The third miss in a row trips the watchdog; it flies the safe configuration to the end.
  const std::int64_t trip = first_missing + kWatchdogMisses - 1;
  EXPECT_EQ(g.at("watchdog_intervals"), nlohmann::json::array({{trip, last}})) << g.dump();
  EXPECT_EQ(g.at("watchdog_steps"), last - trip + 1);
  EXPECT_NE(output.find("watchdog: no /fsw/config for 3 steps in a row; flying the safe "
                        "configuration (charge, sun pointing) from step " +
                        std::to_string(trip)),
            std::string::npos);
}

// A policy stopped (SIGSTOP) for 3 s in a paced mission: alive, but its heartbeat stops. The
// launcher's monitor reports it live within the heartbeat deadline (1 s, nodes/dds/qos.hpp) with
// the node's name and records it in the launch report; on_hang: restart kills it, and its respawn
// flies the rest of the mission.
struct HungRun {
  int exit_code = -1;
  std::string output;
  nlohmann::json report;
};

HungRun run_with_a_hung_policy(int domain, bool restart) {
  HungRun run;
  TempDir dir("corvus_hung_");
  const fs::path file = dir.path / "hung.yaml";
  const fs::path log = dir.path / "launch.log";
  std::string text = read_file(fs::path(CORVUS_SOURCE_DIR) / "launch_configs/earth_imaging.yaml");
  const std::string policy_line = "    parameters: {policy: ../policy/trained/earth_imaging.yaml, "
                                  "deterministic: true}\n";
  const std::size_t at = text.find(policy_line);
  EXPECT_NE(at, std::string::npos) << text;
  if (at == std::string::npos) return run;
  text.replace(at, policy_line.size(),
               "    parameters: {policy: " + kPolicy + ", deterministic: true}\n" +
                   (restart ? "    on_hang: restart\n    respawn: true\n" : ""));
  write_text_file(file, text);
  ctest::ChildProcess launch =
      ctest::start_launch(file, dir.path / "summary.json", log, domain, {"--pace", "1500"});
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (read_file(log).find("flying seed") == std::string::npos &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(20ms);
  std::this_thread::sleep_for(1s);
  const pid_t policy = ctest::find_child(launch.pid(), "corvus-policy");
  EXPECT_GT(policy, 0);
  if (policy > 0) {
    ::kill(policy, SIGSTOP);
    std::this_thread::sleep_for(3s);
    ::kill(policy, SIGCONT);
  }
  run.exit_code = launch.wait_from_start(60s);
  run.output = read_file(log);
  const fs::path report = dir.path / "summary.launch_report.json";
  if (fs::exists(report)) run.report = nlohmann::json::parse(read_file(report));
  return run;
}

TEST(GraphDrill, AHungNodeIsReportedLiveAndRecorded) {
  const HungRun run = run_with_a_hung_policy(kHungWarnDomain, false);
  SCOPED_TRACE(run.output);
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.output.find("] policy (pid "), std::string::npos);
  EXPECT_NE(run.output.find("is alive but its heartbeat stopped (deadline missed"),
            std::string::npos);
  ASSERT_TRUE(run.report.is_object());
  const nlohmann::json& losses = run.report["nodes"]["policy"]["heartbeat_losses"];
  ASSERT_EQ(losses.size(), 1u) << losses.dump();
  EXPECT_EQ(losses[0]["reason"], "deadline missed");
  EXPECT_EQ(losses[0]["action"], "warn");
  EXPECT_GE(losses[0]["step"].get<int>(), 0);
  // Stopped 3 s and found once the 1-s deadline passed, it is back within the stop's remaining
  // 2 s plus a heartbeat period (0.25 s) and delivery; never as long as the stop itself. (Under
  // load the deadline's callback comes late, which only shortens it.)
  const double back = losses[0]["back_after_s"].get<double>();
  EXPECT_GT(back, 0.5);
  EXPECT_LT(back, 3.0);
  for (const char* other : {"sim", "nav", "shield", "executive", "ground"})
    EXPECT_TRUE(run.report["nodes"][other]["heartbeat_losses"].empty()) << other;
}

TEST(GraphDrill, AHungNodeWithOnHangRestartIsKilledAndRespawned) {
  const HungRun run = run_with_a_hung_policy(kHungRestartDomain, true);
  SCOPED_TRACE(run.output);
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.output.find("on_hang: restart: killing it"), std::string::npos);
  ASSERT_TRUE(run.report.is_object());
  const nlohmann::json& policy = run.report["nodes"]["policy"];
  ASSERT_EQ(policy["heartbeat_losses"].size(), 1u) << policy.dump();
  EXPECT_EQ(policy["heartbeat_losses"][0]["action"], "restart");
  EXPECT_EQ(policy["restarts"], 1);
  ASSERT_EQ(policy["runs"].size(), 2u) << policy.dump();
  EXPECT_EQ(policy["runs"][0]["signal"], "SIGKILL");
  EXPECT_EQ(policy["runs"][1]["exit_code"], 0);
}

}  // namespace
