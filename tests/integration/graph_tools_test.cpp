// `corvus topic` and `corvus bag` against the running earth_imaging node graph (issue 4): the real
// node processes started by `corvus launch` on a unique loopback domain, the tools as separate
// `corvus` processes started while the mission runs.
//
//   - echo --once and hz of /sim/measurement on a paced graph: a message of the mission, at the
//     rate the pace schedules (R / decision step);
//   - late joiners: echo of /ground/schedule and /fsw/config started mid-mission get the
//     TRANSIENT_LOCAL schedule (revision 0) and the latest configuration;
//   - `corvus launch --record DIR`: every mission topic with the message counts the scenario
//     implies, `corvus bag info` agrees, and `corvus bag play` into a fresh `corvus bag record` on
//     another domain reproduces the state streams byte for byte, in order.
//
//   - the scenario topology (sim/scenarios/topology.hpp): every topic's readers and writers, which
//     the step writers wait for before step 0 (nodes/graph/step_readers.hpp)
//     are the readers the running graph of each scenario has, as discovery reports them.
//
// The references are the scenario (steps, decision step), the pace given, this test's own readers
// of the graph, discovery, the mission summary and the bytes in the databases. This file owns DDS
// domain ids 212..217.
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/step_readers.hpp"
#include "nodes/tools/graph.hpp"
#include "nodes/tools/message_value.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace cdds = corvus::dds;
namespace msg = corvus::msg;
namespace ct = corvus::tools;
namespace ctest = corvus::test;
using ctest::read_file;
using ctest::TempDir;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kEchoHzDomain = 212;
constexpr int kLateJoinerDomain = 213;
constexpr int kRecordDomain = 214;
constexpr int kReplayDomain = 215;
constexpr int kEarthImagingReadersDomain = 216;
constexpr int kSmallBodyReadersDomain = 217;
// Sim seconds per wall second: a 180 s decision step every 0.1 s of wall time (10 Hz), so the
// 90-step mission takes 9 s.
constexpr double kPace = 1800.0;

const std::string kLaunchFile =
    std::string(CORVUS_SOURCE_DIR) + "/launch_configs/earth_imaging.yaml";

corvus::sim::EarthImagingScenario scenario() {
  return corvus::sim::load_earth_imaging_scenario("", {});
}

// `corvus ARGS` on `domain`, its stdout and stderr in DIR/NAME.out and DIR/NAME.err. Never left
// running: the destructor sends SIGINT, then SIGKILL 5 s later, to its pid only; wait(timeout)
// counts from the call.
std::unique_ptr<ctest::ChildProcess> start_corvus(const std::vector<std::string>& args, int domain,
                                                  const fs::path& dir, const std::string& name) {
  std::vector<std::string> full = {ctest::corvus_exe()};
  full.insert(full.end(), args.begin(), args.end());
  ctest::Stdio stdio;
  stdio.out = dir / (name + ".out");
  stdio.err = dir / (name + ".err");
  return std::make_unique<ctest::ChildProcess>(
      full, ctest::domain_environment(domain, {"CORVUS_NODE_PATH"}), stdio, 5s);
}

// What this test sees of the mission: the latest /sim/clock step, and every /fsw/config by step
// (rendered as `corvus topic echo` prints it).
class Watcher {
 public:
  explicit Watcher(int domain) : participant_(options(domain)) {
    cdds::QosOverrides deep;
    deep.depth = 64;
    cdds::ReaderOptions<msg::Clock> co;
    co.qos = deep;
    co.on_sample = [this](const msg::Clock& c, const auto&) {
      if (c.episode_done()) done_ = true;
      std::int64_t prev = step_.load();
      while (c.header().step() > prev && !step_.compare_exchange_weak(prev, c.header().step())) {
      }
    };
    clock_.emplace(participant_, cdds::topics::sim_clock, co);
    cdds::ReaderOptions<msg::FswConfig> fo;
    fo.qos = deep;
    fo.on_sample = [this](const msg::FswConfig& f, const auto&) {
      std::lock_guard lock(mutex_);
      configs_[f.header().step()] = ct::to_yaml(ct::to_value(f));
    };
    config_.emplace(participant_, cdds::topics::fsw_config, fo);
  }
  ~Watcher() {
    config_.reset();
    clock_.reset();
  }

  std::int64_t step() const { return step_.load(); }
  bool done() const { return done_.load(); }
  // True once the clock reached `step`; false after `timeout` or at the end of the episode.
  bool wait_for_step(std::int64_t step, std::chrono::milliseconds timeout) const {
    for (const auto until = Clock::now() + timeout; Clock::now() < until;) {
      if (step_.load() >= step) return true;
      if (done_.load()) return false;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  std::map<std::int64_t, std::string> configs() const {
    std::lock_guard lock(mutex_);
    return configs_;
  }

 private:
  static cdds::ParticipantOptions options(int domain) {
    cdds::ParticipantOptions o;
    o.name = "graph_tools_watcher";
    o.domain_id = domain;
    return o;
  }
  std::atomic<std::int64_t> step_{-1};
  std::atomic<bool> done_{false};
  mutable std::mutex mutex_;
  std::map<std::int64_t, std::string> configs_;
  cdds::Participant participant_;
  std::optional<cdds::Reader<msg::ClockPubSubType>> clock_;
  std::optional<cdds::Reader<msg::FswConfigPubSubType>> config_;
};

// The value of "key: V" on the line after `at` in echo's YAML (nullopt if absent).
std::optional<std::string> yaml_value(const std::string& yaml, const std::string& key_line) {
  const std::size_t at = yaml.find(key_line);
  if (at == std::string::npos) return std::nullopt;
  const std::size_t from = at + key_line.size();
  return yaml.substr(from, yaml.find('\n', from) - from);
}

// The header step of the first message echo printed ("header:\n  step: N").
std::optional<std::int64_t> echoed_step(const std::string& yaml) {
  if (yaml.rfind("header:\n  step: ", 0) != 0) return std::nullopt;
  return std::stoll(*yaml_value(yaml, "header:\n  step: "));
}

// ---- bags ---------------------------------------------------------------------------------------

// Every message of every topic of a bag's database, in timestamp order.
std::map<std::string, std::vector<std::vector<std::uint8_t>>> bag_messages(
    const fs::path& db_path) {
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> out;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    ADD_FAILURE() << "cannot open " << db_path;
    return out;
  }
  sqlite3_stmt* topics = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, "SELECT name FROM topics", -1, &topics, nullptr), SQLITE_OK);
  while (topics != nullptr && sqlite3_step(topics) == SQLITE_ROW)
    out[reinterpret_cast<const char*>(sqlite3_column_text(topics, 0))];
  sqlite3_finalize(topics);
  sqlite3_stmt* stmt = nullptr;
  const char* sql =
      "SELECT t.name, m.data FROM messages m JOIN topics t ON m.topic_id = t.id "
      "ORDER BY m.timestamp, m.id";
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  while (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) {
    const std::string topic = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 1));
    out[topic].emplace_back(p, p + sqlite3_column_bytes(stmt, 1));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

template <class PubSubT>
typename PubSubT::type decode(const std::vector<std::uint8_t>& blob) {
  PubSubT type;
  typename PubSubT::type m;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(blob.size()));
  std::copy(blob.begin(), blob.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(blob.size());
  EXPECT_TRUE(type.deserialize(&payload, &m));
  return m;
}

template <class PubSubT>
std::vector<std::int64_t> steps_of(const std::vector<std::vector<std::uint8_t>>& blobs) {
  std::vector<std::int64_t> steps;
  for (const auto& b : blobs) steps.push_back(decode<PubSubT>(b).header().step());
  return steps;
}

std::vector<std::int64_t> zero_to(std::int64_t n) {
  std::vector<std::int64_t> v;
  for (std::int64_t k = 0; k < n; ++k) v.push_back(k);
  return v;
}

// The recorded steps of `topic` are 0..steps-1, each once, in order. A run that starts late says
// so: the recorder was matched to that topic's writer only after the mission had started.
template <class PubSubT>
void expect_every_step(const std::map<std::string, std::vector<std::vector<std::uint8_t>>>& bag,
                       const std::string& topic, std::int64_t steps) {
  const auto it = bag.find(topic);
  if (it == bag.end()) return;  // reported by the caller
  const std::vector<std::int64_t> got = steps_of<PubSubT>(it->second);
  if (got == zero_to(steps)) return;
  const bool late_start = !got.empty() && got.front() > 0 && got.back() == steps - 1 &&
                          static_cast<std::int64_t>(got.size()) == steps - got.front();
  ADD_FAILURE()
      << topic << ": " << got.size() << " messages recorded, expected one per step 0.." << steps - 1
      << (late_start ? "; the first recorded is step " + std::to_string(got.front()) +
                           ": the recorder was not yet matched to its writer when the mission began"
                     : std::string("; steps missing, repeated or out of order"));
}

// "Topic: /sim/clock | Type: corvus/msg/Clock | Count: 91 | ..." lines of `bag info`.
std::map<std::string, std::uint64_t> info_counts(const std::string& info) {
  std::map<std::string, std::uint64_t> out;
  std::istringstream in(info);
  for (std::string line; std::getline(in, line);) {
    const std::size_t t = line.find("Topic: ");
    const std::size_t c = line.find(" | Count: ");
    if (t == std::string::npos || c == std::string::npos) continue;
    const std::string name = line.substr(t + 7, line.find(" | ", t) - t - 7);
    out[name] = std::stoull(line.substr(c + 10));
  }
  return out;
}

// ---- the tests ----------------------------------------------------------------------------------

TEST(GraphTools, EchoAndHzOfAPacedGraph) {
  TempDir dir("corvus_graph_tools_");
  const corvus::sim::EarthImagingScenario sc = scenario();
  const double expected_hz = kPace / sc.decision_step_s;
  Watcher watcher(kEchoHzDomain);
  char pace[32];
  std::snprintf(pace, sizeof pace, "%g", kPace);
  auto launch = start_corvus(
      {"launch", kLaunchFile, "--pace", pace, "--summary", (dir.path / "summary.json").string()},
      kEchoHzDomain, dir.path, "launch");

  // Mid-mission: a tenth of the way in.
  const std::int64_t join_step = sc.episode_steps / 9;
  ASSERT_TRUE(watcher.wait_for_step(join_step, 30s)) << launch->err();
  const std::int64_t step_at_start = watcher.step();
  auto echo = start_corvus({"topic", "echo", "/sim/measurement", "--once"}, kEchoHzDomain, dir.path,
                           "echo");
  auto hz = start_corvus({"topic", "hz", "/sim/measurement"}, kEchoHzDomain, dir.path, "hz");

  EXPECT_EQ(echo->wait(15s), 0) << echo->err();
  // hz for about two thirds of the mission, stopped while the graph still runs.
  const std::int64_t hz_until = sc.episode_steps * 8 / 9;
  EXPECT_TRUE(watcher.wait_for_step(hz_until, 30s)) << launch->err();
  hz->interrupt();
  EXPECT_EQ(hz->wait(10s), 0) << hz->err();
  const std::string hz_out = hz->out();
  const std::string echo_out = echo->out();

  EXPECT_EQ(launch->wait(40s), 0) << launch->err();
  EXPECT_FALSE(launch->timed_out());

  // echo: one message of the mission, published after it started, then the separator.
  const std::optional<std::int64_t> step = echoed_step(echo_out);
  ASSERT_TRUE(step.has_value()) << echo_out;
  EXPECT_GE(*step, step_at_start);
  EXPECT_LT(*step, sc.episode_steps);
  EXPECT_EQ(yaml_value(echo_out, "\n  source: "), "sim") << echo_out;
  EXPECT_EQ(echo_out.size() - echo_out.rfind("---\n"), 4u) << echo_out;
  EXPECT_EQ(echo_out.find("---\n"), echo_out.rfind("---\n")) << "--once printed more than one";

  // hz: the rate the pace schedules. The last report averages every interval since hz subscribed
  // (~5 s, ~50 intervals), so reception jitter of its first and last message (a few ms, tens
  // under load) moves it by well under 1 %; 3 % is the bound.
  const std::size_t at = hz_out.rfind("average rate: ");
  ASSERT_NE(at, std::string::npos) << hz_out << hz->err();
  const double rate = std::strtod(hz_out.c_str() + at + 14, nullptr);
  const std::size_t w = hz_out.rfind("window: ");
  ASSERT_NE(w, std::string::npos) << hz_out;
  const long window = std::strtol(hz_out.c_str() + w + 8, nullptr, 10);
  EXPECT_NEAR(rate, expected_hz, 0.03 * expected_hz) << hz_out;
  EXPECT_GE(window, 20) << hz_out;

  // The summary: a paced mission at the pace given, every step flown.
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir.path / "summary.json"));
  const nlohmann::json& g = summary["graph"];
  EXPECT_EQ(g.value("time_mode", ""), "paced") << g.dump();
  EXPECT_EQ(g.value("rate", 0.0), kPace) << g.dump();
  EXPECT_EQ(g.value("steps", -1), sc.episode_steps) << g.dump();
  std::printf(
      "echo/hz on a graph paced at %g: echo printed step %lld (joined at %lld); hz %.3f Hz "
      "(expected %.3f, %+.2f %%) over a window of %ld; mission %.1f s wall\n",
      kPace, static_cast<long long>(*step), static_cast<long long>(step_at_start), rate,
      expected_hz, 100.0 * (rate / expected_hz - 1.0), window, g.value("wall_s", 0.0));
}

TEST(GraphTools, LateJoinersGetTheScheduleAndTheLatestConfiguration) {
  TempDir dir("corvus_graph_tools_");
  const corvus::sim::EarthImagingScenario sc = scenario();
  Watcher watcher(kLateJoinerDomain);
  char pace[32];
  std::snprintf(pace, sizeof pace, "%g", kPace);
  auto launch = start_corvus(
      {"launch", kLaunchFile, "--pace", pace, "--summary", (dir.path / "summary.json").string()},
      kLateJoinerDomain, dir.path, "launch");

  // A third of the way in: the schedule was published once, before step 0.
  ASSERT_TRUE(watcher.wait_for_step(sc.episode_steps / 3, 30s)) << launch->err();
  const std::map<std::int64_t, std::string> before = watcher.configs();
  ASSERT_FALSE(before.empty());
  const std::int64_t latest_before = before.rbegin()->first;
  auto schedule = start_corvus({"topic", "echo", "/ground/schedule", "--once"}, kLateJoinerDomain,
                               dir.path, "schedule");
  auto config = start_corvus({"topic", "echo", "/fsw/config", "--once"}, kLateJoinerDomain,
                             dir.path, "config");
  EXPECT_EQ(schedule->wait(15s), 0) << schedule->err();
  EXPECT_EQ(config->wait(15s), 0) << config->err();
  const std::int64_t step_after = watcher.step();
  EXPECT_FALSE(watcher.done()) << "the tools finished after the mission: not late joiners";
  EXPECT_EQ(launch->wait(40s), 0) << launch->err();

  // The schedule: revision 0 of ground's, step 0, no contact windows (earth_imaging).
  const std::string s = schedule->out();
  EXPECT_EQ(echoed_step(s), 0) << s;
  EXPECT_EQ(yaml_value(s, "\n  source: "), "ground") << s;
  EXPECT_EQ(yaml_value(s, "\nrevision: "), "0") << s;
  EXPECT_EQ(yaml_value(s, "\nwindows: "), "[]") << s;

  // The configuration: the latest one when echo joined (at least as new as the newest this test
  // had seen before starting it), exactly as the executive published it.
  const std::string c = config->out();
  const std::optional<std::int64_t> k = echoed_step(c);
  ASSERT_TRUE(k.has_value()) << c;
  EXPECT_GE(*k, latest_before);
  EXPECT_LE(*k, step_after);
  const std::map<std::int64_t, std::string> seen = watcher.configs();
  ASSERT_TRUE(seen.count(*k)) << "step " << *k;
  EXPECT_EQ(c, seen.at(*k) + "---\n");
  std::printf(
      "late joiners at step %lld: schedule revision %s at step %lld; /fsw/config of step %lld "
      "(newest seen before: %lld, clock when they exited: %lld)\n",
      static_cast<long long>(before.rbegin()->first),
      yaml_value(s, "\nrevision: ").value_or("?").c_str(),
      static_cast<long long>(echoed_step(s).value_or(-1)), static_cast<long long>(*k),
      static_cast<long long>(latest_before), static_cast<long long>(step_after));
}

// The scenario's topology (sim/scenarios/topology.hpp) against the launched graph, found by
// discovery once step 1 has begun (every node has created all its endpoints by then): for every
// topic of the graph, the participants that read it and those that write it. The step writers wait
// for the topology's readers before step 0 (step_readers.hpp): a reader missing from the topology
// lets step 0 start with a reader its writer does not know, which loses step 0's sample
// (VOLATILE); an extra one would stall the start.
void expect_topology_of_running_graph(const std::string& scenario, const fs::path& launch_file,
                                      const char* pace, int domain) {
  TempDir dir("corvus_graph_tools_");
  Watcher watcher(domain);
  const ct::Graph discovery(domain, "graph_tools_discovery");
  auto launch = start_corvus({"launch", launch_file.string(), "--pace", pace, "--summary",
                              (dir.path / "summary.json").string()},
                             domain, dir.path, "launch");
  ASSERT_TRUE(watcher.wait_for_step(1, 30s)) << launch->err();
  const corvus::sim::Topology& topology = corvus::sim::scenario_topology(scenario);
  // Discovery of a third participant (this one) can lag the graph's own on a loaded machine: wait
  // (bounded) until every participant of the topology has announced its endpoints.
  const auto everyone_announced = [&] {
    for (const corvus::sim::Participant& p : topology.participants) {
      bool seen = false;
      for (const corvus::dds::TopicInfo& info : corvus::dds::all_topics) {
        for (const ct::Endpoint& e : discovery.endpoints("rt" + std::string(info.name)))
          seen = seen || e.node == p.name;
      }
      if (!seen) return false;
    }
    return true;
  };
  const auto announced_by = std::chrono::steady_clock::now() + 15s;
  do {
    discovery.settle(500ms, 500ms, 5s);
  } while (!everyone_announced() && std::chrono::steady_clock::now() < announced_by);
  int topics = 0;
  for (const corvus::dds::TopicInfo& info : corvus::dds::all_topics) {
    if (info.name == corvus::dds::topics::health_heartbeat.info.name) continue;
    ++topics;
    for (const auto kind : {ct::Endpoint::Kind::subscription, ct::Endpoint::Kind::publisher}) {
      const bool reading = kind == ct::Endpoint::Kind::subscription;
      std::vector<std::string> expected;
      for (const std::string_view node :
           reading ? topology.readers(info.name) : topology.writers(info.name))
        expected.emplace_back(node);
      std::vector<std::string> found;
      for (const ct::Endpoint& e : discovery.endpoints("rt" + std::string(info.name))) {
        if (e.kind == kind && e.node != "graph_tools_watcher") found.push_back(e.node);
      }
      std::sort(expected.begin(), expected.end());
      std::sort(found.begin(), found.end());
      EXPECT_EQ(found, expected) << scenario << " " << info.name
                                 << (reading ? " readers" : " writers");
      // The count a step writer waits for, against the readers discovery found.
      if (reading) {
        EXPECT_EQ(corvus::graph::step_reader_count(scenario, info.name),
                  static_cast<int>(found.size()));
      }
    }
  }
  EXPECT_EQ(topics, 13);
  EXPECT_FALSE(watcher.done()) << "the mission ended before discovery was read";
  launch->interrupt();  // the launch stops its nodes on SIGINT
  (void)launch->wait(20s);
  EXPECT_FALSE(launch->timed_out()) << launch->err();
}

TEST(GraphTools, TopologyIsTheReadersAndWritersOfTheRunningEarthImagingGraph) {
  expect_topology_of_running_graph("earth_imaging", kLaunchFile, "1800",
                                   kEarthImagingReadersDomain);
}

TEST(GraphTools, TopologyIsTheReadersAndWritersOfTheRunningSmallBodyGraph) {
  expect_topology_of_running_graph("small_body",
                                   fs::path(CORVUS_SOURCE_DIR) / "launch_configs/small_body.yaml",
                                   "2000", kSmallBodyReadersDomain);
}

TEST(GraphTools, RecordedMissionHasEveryTopicAndReplaysByteForByte) {
  TempDir dir("corvus_graph_tools_");
  const corvus::sim::EarthImagingScenario sc = scenario();
  const std::int64_t steps = sc.episode_steps;
  const fs::path bag = dir.path / "mission";
  // sqlite3, read here with sqlite itself (MCAP, the default, is read by npm's @mcap/core in
  // integration.mcap_bag).
  auto launch = start_corvus({"launch", kLaunchFile, "--record", bag.string(), "--record-storage",
                              "sqlite3", "--summary", (dir.path / "summary.json").string()},
                             kRecordDomain, dir.path, "launch");
  ASSERT_EQ(launch->wait(40s), 0) << launch->err();
  ASSERT_TRUE(fs::exists(bag / "metadata.yaml")) << launch->err();
  ASSERT_TRUE(fs::exists(bag / "mission_0.db3")) << launch->err();
  const nlohmann::json summary = nlohmann::json::parse(read_file(dir.path / "summary.json"));

  // Every mission topic, with the counts a 90-step lockstep mission implies.
  const auto recorded = bag_messages(bag / "mission_0.db3");
  for (const cdds::TopicInfo& t : cdds::all_topics)
    EXPECT_TRUE(recorded.count(std::string(t.name))) << t.name << " not in the bag";
  const auto count = [&](const char* topic) -> std::int64_t {
    const auto it = recorded.find(topic);
    return it == recorded.end() ? -1 : static_cast<std::int64_t>(it->second.size());
  };
  // One message per step of every per-step stream, in step order.
  expect_every_step<msg::MeasurementPubSubType>(recorded, "/sim/measurement", steps);
  expect_every_step<msg::ResourcesPubSubType>(recorded, "/sim/resources", steps);
  expect_every_step<msg::SciencePubSubType>(recorded, "/sim/science", steps);
  expect_every_step<msg::EstimatePubSubType>(recorded, "/nav/estimate", steps);
  expect_every_step<msg::RequestPubSubType>(recorded, "/policy/request", steps);
  expect_every_step<msg::CommandPubSubType>(recorded, "/shield/command", steps);
  expect_every_step<msg::FswConfigPubSubType>(recorded, "/fsw/config", steps);
  // The clock and the truth at every boundary: steps 0..89, then the end of the episode.
  EXPECT_GE(count("/sim/clock"), steps + 1);
  std::set<std::int64_t> clock_steps;
  int done = 0;
  for (const auto& b : recorded.at("/sim/clock")) {
    const msg::Clock c = decode<msg::ClockPubSubType>(b);
    clock_steps.insert(c.header().step());
    done += c.episode_done() ? 1 : 0;
  }
  EXPECT_EQ(done, 1);
  for (std::int64_t k = 0; k <= steps; ++k) EXPECT_TRUE(clock_steps.count(k)) << "clock " << k;
  EXPECT_EQ(steps_of<msg::TruthPubSubType>(recorded.at("/sim/truth")), zero_to(steps + 1));
  // One /shield/event per override the mission booked; the schedule once; no outage configured.
  int overrides = 0;
  for (const auto& [rule, n] : summary["shield_overrides"].items()) overrides += n.get<int>();
  EXPECT_EQ(count("/shield/event"), overrides);
  EXPECT_EQ(count("/ground/schedule"), 1);
  EXPECT_EQ(count("/ground/outage"), 0);
  EXPECT_GT(count("/health/heartbeat"), 0);

  // `corvus bag info` reports those counts.
  auto info = start_corvus({"bag", "info", bag.string()}, kRecordDomain, dir.path, "info");
  ASSERT_EQ(info->wait(15s), 0) << info->err();
  const std::string info_out = info->out();
  const std::map<std::string, std::uint64_t> reported = info_counts(info_out);
  std::uint64_t total = 0;
  for (const auto& [topic, blobs] : recorded) {
    ASSERT_TRUE(reported.count(topic)) << topic << "\n" << info_out;
    EXPECT_EQ(reported.at(topic), blobs.size()) << topic;
    total += blobs.size();
  }
  EXPECT_EQ(reported.size(), recorded.size()) << info_out;
  EXPECT_NE(info_out.find("\nMessages:          " + std::to_string(total) + "\n"),
            std::string::npos)
      << info_out;
  EXPECT_EQ(info_out.find("Metadata:"), std::string::npos) << "metadata.yaml missing or stale\n"
                                                           << info_out;

  // Play into a fresh recorder on another domain: the state streams, byte for byte, in order.
  const fs::path replayed = dir.path / "replayed";
  auto recorder = start_corvus({"bag", "record", "-a", "-s", "sqlite3", "-o", replayed.string()},
                               kReplayDomain, dir.path, "rec");
  auto play = start_corvus({"bag", "play", bag.string(), "--wait-for-readers", "10"}, kReplayDomain,
                           dir.path, "play");
  EXPECT_EQ(play->wait(30s), 0) << play->err();
  std::this_thread::sleep_for(300ms);  // the recorder's queue (it commits every 200 ms)
  recorder->interrupt();
  ASSERT_EQ(recorder->wait(10s), 0) << recorder->err();
  ASSERT_TRUE(fs::exists(replayed / "replayed_0.db3")) << recorder->err();
  const auto again = bag_messages(replayed / "replayed_0.db3");
  std::size_t compared = 0;
  for (const cdds::TopicInfo& t : cdds::all_topics) {
    if (t.qos != cdds::QosKind::state_stream) continue;
    const std::string name(t.name);
    ASSERT_TRUE(again.count(name)) << name << " not replayed\n" << play->err() << recorder->err();
    EXPECT_TRUE(again.at(name) == recorded.at(name))
        << name << ": " << again.at(name).size() << " messages replayed, "
        << recorded.at(name).size() << " recorded, or different bytes";
    compared += again.at(name).size();
  }
  std::printf(
      "recorded mission: %zu topics, %llu messages (/sim/measurement %lld, /fsw/config %lld, "
      "/sim/clock %lld, /shield/event %lld, /health/heartbeat %lld); replayed %zu state-stream "
      "messages identical\n",
      recorded.size(), static_cast<unsigned long long>(total),
      static_cast<long long>(count("/sim/measurement")),
      static_cast<long long>(count("/fsw/config")), static_cast<long long>(count("/sim/clock")),
      static_cast<long long>(count("/shield/event")),
      static_cast<long long>(count("/health/heartbeat")), compared);
}

}  // namespace
