// corvus bag (nodes/tools/bag.hpp): record -> info -> play reproduces the payloads bit for bit and
// the timing at -r 2; a recorder killed with SIGKILL leaves a bag that `bag info` reads, missing at
// most the last second; bad arguments are one clear error and create nothing.
//
// Publishers and subscribers are in-process participants of the DDS layer (loopback profile); the
// killed recorder is this test executable re-run as a child. This file owns DDS domain ids
// 200..209, one per test.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/tools/bag.hpp"
#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace cdds = corvus::dds;
namespace ct = corvus::tools;
namespace msg = corvus::msg;
namespace fs = std::filesystem;
namespace ctest = corvus::test;
using ctest::TempDir;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kDomainRecord = 200;  // the sqlite3 round trip; MCAP's: 198
constexpr int kDomainPlay = 201;    // MCAP's: 199
constexpr int kDomainKilled = 202;

cdds::ParticipantOptions options(const std::string& name, int domain) {
  cdds::ParticipantOptions o;
  o.name = name;
  o.domain_id = domain;
  return o;
}

ct::StopFn stop_after(std::chrono::milliseconds d) {
  const auto until = Clock::now() + d;
  return [until] { return Clock::now() >= until; };
}

template <class PubSubT>
std::vector<std::uint8_t> serialized(const typename PubSubT::type& m) {
  PubSubT type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  auto* data = const_cast<typename PubSubT::type*>(&m);
  if (!type.serialize(data, &payload)) return {};
  return {payload.data, payload.data + payload.length};
}

msg::Clock clock_at(std::int64_t step) {
  msg::Clock c;
  c.header().step(step);
  c.header().sim_time_ns(step * 180'000'000'000);
  c.header().source("sim");
  c.scenario("earth_imaging");
  c.step_duration_ns(180'000'000'000);
  c.pace_rate(0.1 * static_cast<double>(step));
  return c;
}

// Every message of a topic in a bag's database, in timestamp order.
std::vector<std::vector<std::uint8_t>> blobs_of(const fs::path& db_path, const std::string& topic) {
  std::vector<std::vector<std::uint8_t>> out;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    ADD_FAILURE() << "cannot open " << db_path;
    return out;
  }
  sqlite3_stmt* stmt = nullptr;
  const char* sql =
      "SELECT m.data FROM messages m JOIN topics t ON m.topic_id = t.id WHERE t.name = ? "
      "ORDER BY m.timestamp, m.id";
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_bind_text(stmt, 1, topic.c_str(), -1, SQLITE_TRANSIENT);
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
    out.emplace_back(p, p + sqlite3_column_bytes(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

// ---- arguments ----------------------------------------------------------------------------------

TEST(BagArguments, BadArgumentsAreOneClearErrorAndCreateNothing) {
  TempDir tmp("corvus_bag_test_");
  const fs::path out = tmp.path / "bag";
  auto refuse = [&](ct::RecordOptions o, const std::string& expected) {
    try {
      ct::record_bag(o, stop_after(1ms));
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const ct::ArgumentError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out)) << expected;
  };
  ct::RecordOptions o;
  o.output = out.string();
  refuse(o, "name the topics to record, or -a");
  o.all = true;
  o.topics = {"/sim/clock"};
  refuse(o, "-a and a list of topics are exclusive");
  o.all = false;
  o.topics = {"/sim/clock", "/sim/clok"};
  refuse(o, "unknown topic '/sim/clok'");
  o.topics = {"/sim/clock"};
  o.output = (tmp.path / "missing" / "bag").string();
  refuse(o, "does not exist");
  o.output = tmp.path.string();
  refuse(o, "already exists");

  try {
    ct::read_bag((tmp.path / "nope").string());
    ADD_FAILURE() << "missing bag accepted";
  } catch (const ct::ArgumentError& e) {
    EXPECT_EQ(std::string(e.what()),
              "bag '" + (tmp.path / "nope").string() + "': no such directory");
  }
  EXPECT_THROW(ct::read_bag(tmp.path.string()), ct::ArgumentError);  // not a bag

  ct::PlayOptions p;
  p.bag = (tmp.path / "nope").string();
  for (double rate : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    p.rate = rate;
    try {
      ct::play_bag(p, stop_after(1ms));
      ADD_FAILURE() << "rate " << rate << " accepted";
    } catch (const ct::ArgumentError& e) {
      EXPECT_NE(std::string(e.what()).find("--rate"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("must be a positive number"), std::string::npos);
    }
  }
  p.rate = 1.0;
  EXPECT_THROW(ct::play_bag(p, stop_after(1ms)), ct::ArgumentError);  // missing bag
}

// ---- record -> info -> play ---------------------------------------------------------------------

struct Received {
  std::vector<std::uint8_t> bytes;
  Clock::time_point at;
};

// Every message of a topic in a bag's storage file, through corvus's own reader (the MCAP file;
// integration.mcap_bag reads such files with npm's @mcap/core).
std::vector<std::vector<std::uint8_t>> stored_payloads(const fs::path& file,
                                                       const std::string& topic) {
  std::vector<std::vector<std::uint8_t>> out;
  ct::detail::for_each_stored_message(file.string(), topic,
                                      std::numeric_limits<std::int64_t>::max(),
                                      [&out](std::int64_t, const std::string&, std::int64_t,
                                             const std::vector<std::uint8_t>& payload) {
                                        out.push_back(payload);
                                        return true;
                                      });
  return out;
}

struct RoundTripCase {
  ct::BagStorage storage;
  const char* identifier;  // metadata.yaml's storage_identifier
  const char* file;        // the bag's one storage file
  int record_domain;
  int play_domain;
};

class BagRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

INSTANTIATE_TEST_SUITE_P(
    Storages, BagRoundTrip,
    ::testing::Values(RoundTripCase{ct::BagStorage::sqlite3, "sqlite3", "mission_0.db3",
                                    kDomainRecord, kDomainPlay},
                      RoundTripCase{ct::BagStorage::mcap, "mcap", "mission_0.mcap", 198, 199}),
    [](const ::testing::TestParamInfo<RoundTripCase>& info) {
      return std::string(info.param.identifier);
    });

TEST_P(BagRoundTrip, RecordInfoPlayReproducesPayloadsAndTiming) {
  const RoundTripCase& param = GetParam();
  TempDir tmp("corvus_bag_test_");
  const fs::path bag_dir = tmp.path / "mission";
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> sent;  // topic -> payloads
  std::vector<Clock::time_point> clock_sent_at;

  // Record.
  {
    cdds::Participant pub(options("sim", param.record_domain));
    cdds::Writer clock(pub, cdds::topics::sim_clock);
    cdds::Writer command(pub, cdds::topics::shield_command);
    cdds::Writer heartbeat(pub, cdds::topics::health_heartbeat);

    ct::RecordOptions ro;
    ro.domain_id = param.record_domain;
    ro.storage = param.storage;
    ro.output = bag_dir.string();
    ro.topics = {"/sim/clock", "/shield/command", "/health/heartbeat"};
    std::atomic<bool> stop{false};
    std::optional<ct::BagSummary> recorded;
    std::string record_error;
    std::thread recorder([&] {
      try {
        recorded = ct::record_bag(ro, [&] { return stop.load(); });
      } catch (const std::exception& e) {
        record_error = e.what();
      }
    });
    const bool matched = clock.wait_for_readers(1, 5s) && command.wait_for_readers(1, 2s) &&
                         heartbeat.wait_for_readers(1, 2s);
    if (matched) {
      auto next = Clock::now();
      for (int i = 0; i < 20; ++i) {
        const msg::Clock c = clock_at(i);
        clock_sent_at.push_back(Clock::now());
        ASSERT_TRUE(clock.publish(c));
        sent["/sim/clock"].push_back(serialized<msg::ClockPubSubType>(c));
        if (i % 7 == 3) {
          msg::Command cmd;
          cmd.header().step(i);
          cmd.mode(i % 4);
          cmd.shield_state_name((std::string("s") + std::to_string(i)).c_str());
          ASSERT_TRUE(command.publish(cmd));
          sent["/shield/command"].push_back(serialized<msg::CommandPubSubType>(cmd));
        }
        if (i % 4 == 0) {
          msg::Heartbeat hb;
          hb.node("sim");
          hb.sequence_number(static_cast<std::uint64_t>(i));
          hb.state(msg::NODE_RUNNING);
          ASSERT_TRUE(heartbeat.publish(hb));
          sent["/health/heartbeat"].push_back(serialized<msg::HeartbeatPubSubType>(hb));
        }
        next += 50ms;
        std::this_thread::sleep_until(next);
      }
      clock.wait_for_acknowledgments(2s);
      command.wait_for_acknowledgments(2s);
      heartbeat.wait_for_acknowledgments(2s);
      std::this_thread::sleep_for(150ms);  // the recorder's queue
    }
    stop.store(true);
    recorder.join();
    ASSERT_TRUE(matched) << "the recorder never subscribed";
    ASSERT_TRUE(record_error.empty()) << record_error;
    ASSERT_TRUE(recorded.has_value());
  }

  // Info: the layout, and the counts from both the database and metadata.yaml.
  ASSERT_TRUE(fs::exists(bag_dir / "metadata.yaml"));
  ASSERT_TRUE(fs::exists(bag_dir / param.file));
  const ct::BagSummary bag = ct::read_bag(bag_dir.string());
  EXPECT_EQ(bag.metadata, ct::BagSummary::Metadata::ok) << bag.metadata_note;
  EXPECT_EQ(bag.message_count, 20u + 3u + 5u);
  const std::string info = ct::format_bag_info(bag);
  EXPECT_NE(info.find(std::string("\nFiles:             ") + param.file + "\n"), std::string::npos)
      << info;
  EXPECT_NE(info.find(std::string("\nStorage id:        ") + param.identifier + "\n"),
            std::string::npos)
      << info;
  EXPECT_NE(info.find("\nMessages:          28\n"), std::string::npos) << info;
  EXPECT_NE(info.find("Topic: /sim/clock | Type: corvus/msg/Clock | Count: 20 | "
                      "Serialization Format: cdr\n"),
            std::string::npos)
      << info;
  EXPECT_NE(info.find("Topic: /shield/command | Type: corvus/msg/Command | Count: 3 | "),
            std::string::npos)
      << info;
  EXPECT_NE(info.find("Topic: /health/heartbeat | Type: corvus/msg/Heartbeat | Count: 5 | "),
            std::string::npos)
      << info;
  EXPECT_EQ(info.find("Metadata:"), std::string::npos) << info;
  {
    std::ifstream meta(bag_dir / "metadata.yaml");
    const std::string text((std::istreambuf_iterator<char>(meta)),
                           std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(std::string("rosbag2_bagfile_information:\n  version: 9\n  "
                                    "storage_identifier: ") +
                        param.identifier + "\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("  message_count: 28\n"), std::string::npos) << text;
    EXPECT_NE(text.find(std::string("  relative_file_paths:\n    - ") + param.file + "\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("offered_qos_profiles: \"- history: 3\\n  depth: 0\\n  reliability: 1\\n  "
                        "durability: 1\\n"),
              std::string::npos)
        << text;  // /shield/command: RELIABLE, TRANSIENT_LOCAL
  }
  // Stored bit for bit: the CDR payloads as published, encapsulation header included.
  for (const auto& [topic, payloads] : sent) {
    const fs::path file = bag_dir / param.file;
    EXPECT_EQ(param.storage == ct::BagStorage::sqlite3 ? blobs_of(file, topic)
                                                       : stored_payloads(file, topic),
              payloads)
        << topic;
  }

  // Play at -r 2 into subscribers on another domain.
  cdds::Participant sub(options("subscriber", param.play_domain));
  std::mutex mutex;
  std::map<std::string, std::vector<Received>> received;
  std::vector<std::unique_ptr<ct::RawReader>> readers;
  cdds::QosOverrides deep;
  deep.depth = 100;
  for (const char* topic : {"/sim/clock", "/shield/command", "/health/heartbeat"}) {
    const ct::MessageType& type = ct::require_message_type(topic);
    readers.push_back(std::make_unique<ct::RawReader>(
        sub, type, cdds::resolve_qos(type.topic->qos, deep),
        [&mutex, &received, topic](ct::RawSample&& s) {
          std::lock_guard lock(mutex);
          received[topic].push_back({std::move(s.bytes), Clock::now()});
        }));
  }
  ct::PlayOptions po;
  po.domain_id = param.play_domain;
  po.bag = bag_dir.string();
  po.rate = 2.0;
  po.wait_for_readers = 4000ms;
  const ct::PlaySummary played = ct::play_bag(po, stop_after(8s));
  EXPECT_EQ(played.published, 28u);
  EXPECT_EQ(played.failed, 0u);
  std::this_thread::sleep_for(100ms);
  readers.clear();

  std::lock_guard lock(mutex);
  for (const auto& [topic, payloads] : sent) {
    std::vector<std::vector<std::uint8_t>> got;
    for (const Received& r : received[topic]) got.push_back(r.bytes);
    EXPECT_EQ(got, payloads) << topic << ": the played payloads differ from the published ones";
  }
  // Timing: the clock's inter-message gaps, recorded ~50 ms, played ~25 ms.
  const std::vector<Received>& clocks = received["/sim/clock"];
  ASSERT_EQ(clocks.size(), 20u);
  const double sent_span =
      std::chrono::duration<double>(clock_sent_at.back() - clock_sent_at.front()).count();
  const double played_span =
      std::chrono::duration<double>(clocks.back().at - clocks.front().at).count();
  RecordProperty("played_span_ms", std::to_string(static_cast<int>(played_span * 1000)));
  EXPECT_NEAR(played_span, sent_span / 2.0, 0.05 * sent_span / 2.0 + 0.02)
      << "recorded span " << sent_span << " s, played at -r 2 in " << played_span << " s";
  for (std::size_t i = 1; i < clocks.size(); ++i) {
    const double gap = std::chrono::duration<double>(clocks[i].at - clocks[i - 1].at).count();
    EXPECT_NEAR(gap, 0.025, 0.015) << "gap " << i;
  }
}

// ---- a recorder killed with SIGKILL -------------------------------------------------------------

std::set<std::string> shm_files_mapped_by(pid_t pid) {
  std::set<std::string> out;
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const std::size_t at = line.find("/dev/shm/");
    if (at == std::string::npos || line.find(" (deleted)") != std::string::npos) continue;
    const std::string name = line.substr(at + 9);
    if (cdds::is_fastdds_shm_file(name)) out.insert(name);
  }
  return out;
}

pid_t spawn_recorder_child(const fs::path& bag_dir) {
  return ctest::spawn_self("BagChild.RecordUntilKilled",
                           {"CORVUS_BAG_TEST_CHILD=" + bag_dir.string()});
}

// Child of BagCrash.KilledRecorderLeavesAReadableBag: records /sim/clock until killed (30 s at
// most).
TEST(BagChild, RecordUntilKilled) {
  const char* dir = std::getenv("CORVUS_BAG_TEST_CHILD");
  if (dir == nullptr) GTEST_SKIP() << "child process of BagCrash.KilledRecorderLeavesAReadableBag";
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  ct::RecordOptions ro;
  ro.domain_id = kDomainKilled;
  ro.output = dir;
  ro.topics = {"/sim/clock"};
  ro.storage = ct::BagStorage::sqlite3;  // a killed MCAP recorder: integration.mcap_bag's cut file
  ct::record_bag(ro, stop_after(30s));
}

TEST(BagCrash, KilledRecorderLeavesAReadableBagMissingAtMostTheLastSecond) {
  TempDir tmp("corvus_bag_test_");
  const fs::path bag_dir = tmp.path / "crashed";
  auto pub = std::make_unique<cdds::Participant>(options("sim", kDomainKilled));
  auto clock = std::make_unique<cdds::Writer<msg::ClockPubSubType>>(*pub, cdds::topics::sim_clock);

  const pid_t child = spawn_recorder_child(bag_dir);
  ASSERT_GT(child, 0);
  const bool matched = clock->wait_for_readers(1, 6s);
  std::set<std::string> child_files;
  std::vector<Clock::time_point> sent_at;
  Clock::time_point killed_at;
  if (matched) {
    child_files = shm_files_mapped_by(child);
    auto next = Clock::now();
    for (int i = 0; i < 40; ++i) {  // 2 s at 20 Hz, then the kill
      sent_at.push_back(Clock::now());
      clock->publish(clock_at(i));
      next += 50ms;
      std::this_thread::sleep_until(next);
    }
    killed_at = Clock::now();
    ASSERT_EQ(::kill(child, SIGKILL), 0);
  } else {
    ::kill(child, SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(matched) << "the recorder child never subscribed";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  // The bag: no metadata.yaml, but `bag info` reads the database.
  EXPECT_FALSE(fs::exists(bag_dir / "metadata.yaml"));
  const ct::BagSummary bag = ct::read_bag(bag_dir.string());
  EXPECT_EQ(bag.metadata, ct::BagSummary::Metadata::missing);
  const std::string info = ct::format_bag_info(bag);
  EXPECT_NE(info.find("Metadata:          metadata.yaml missing"), std::string::npos) << info;
  EXPECT_NE(info.find("Topic: /sim/clock | Type: corvus/msg/Clock | Count: "), std::string::npos)
      << info;

  // Every message published more than a second before the kill is in it.
  std::set<std::int64_t> steps;
  for (const auto& blob : blobs_of(bag_dir / "crashed_0.db3", "/sim/clock")) {
    msg::ClockPubSubType type;
    msg::Clock c;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(blob.size()));
    std::copy(blob.begin(), blob.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(blob.size());
    ASSERT_TRUE(type.deserialize(&payload, &c));
    steps.insert(c.header().step());
  }
  EXPECT_EQ(bag.message_count, steps.size());
  int expected = 0;
  for (std::size_t i = 0; i < sent_at.size(); ++i) {
    if (sent_at[i] > killed_at - 1s) continue;
    ++expected;
    EXPECT_TRUE(steps.count(static_cast<std::int64_t>(i))) << "step " << i << " lost";
  }
  EXPECT_GE(expected, 15);
  RecordProperty("recorded_of_40_before_kill", std::to_string(steps.size()));
  std::printf("killed recorder: %zu of 40 messages before the kill are in the bag\n", steps.size());

  // The killed child's shared-memory files, and this domain's ports it leaves without an owner
  // (never anybody else's: only this test uses the domain). The publisher had the child's port
  // mapped, so it goes first.
  clock.reset();
  pub.reset();
  ASSERT_FALSE(child_files.empty());
  std::set<std::string> select = child_files;
  for (std::uint32_t port : cdds::shm_ports_of_domain(kDomainKilled)) {
    const std::string name = "fastrtps_port" + std::to_string(port);
    for (const char* suffix : {"", "_el", "_sl"}) select.insert(name + suffix);
    select.insert("sem." + name + "_mutex");
  }
  cdds::ShmCleanupOptions co;
  co.select = [&](std::string_view name) { return select.count(std::string(name)) > 0; };
  co.orphan_grace = std::chrono::seconds(0);
  const cdds::ShmCleanupReport report = cdds::clean_stale_shm_files(co);
  EXPECT_TRUE(report.errors.empty()) << report.errors.front();
  for (const std::string& f : child_files) {
    EXPECT_FALSE(fs::exists("/dev/shm/" + f)) << f << " left behind";
  }
}

}  // namespace
