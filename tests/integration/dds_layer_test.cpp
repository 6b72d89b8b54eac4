// The shared DDS layer (nodes/dds) and the message set (idl/): every message type round-trips
// through Writer/Reader, TRANSIENT_LOCAL late joiners get the last command, participants are
// confined to loopback and shared memory, the heartbeat monitor sees a node go away and a node
// get killed, SIGTERM shuts a node down cleanly with no /dev/shm file left, and the clean-up
// removes a killed node's files but never a live one's.
//
// Every participant here comes from the project's loopback profile (nodes/dds/profiles). This
// file owns DDS domain ids 170..181, one per test, so tests can run in parallel under ctest.
// Tests that need a second process re-run this binary as a child (DdsChild.*, skipped unless
// CORVUS_DDS_TEST_CHILD is set).
#include <gtest/gtest.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "nodes/corvus/allocation_counter.hpp"
#include "nodes/dds/heartbeat.hpp"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/qos.hpp"
#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

using namespace std::chrono_literals;
namespace cdds = corvus::dds;
namespace msg = corvus::msg;
namespace ctest = corvus::test;
namespace fdds = eprosima::fastdds::dds;

constexpr int kDomainRoundTrip = 170;
constexpr int kDomainLateJoiner = 171;
constexpr int kDomainConfinement = 172;
constexpr int kDomainHeartbeatGone = 173;
constexpr int kDomainHeartbeatKilled = 174;
constexpr int kDomainCleanShutdown = 175;
constexpr int kDomainSigterm = 176;
constexpr int kDomainKeepLive = 177;
constexpr int kDomainCallback = 178;
constexpr int kDomainAllocation = 179;
constexpr int kDomainParticipantId = 151;
constexpr int kDomainInert = 180;
constexpr int kDomainProfile = 181;
constexpr int kDomainRespawn = 159;

cdds::ParticipantOptions options(const std::string& name, int domain) {
  cdds::ParticipantOptions o;
  o.name = name;
  o.domain_id = domain;
  return o;
}

// ---- helpers: processes, /proc, /dev/shm --------------------------------------------------------

// Fast DDS shared-memory files this process maps or holds open.
std::set<std::string> shm_files_used_by(const std::string& pid) {
  std::set<std::string> out;
  const std::string prefix = "/dev/shm/";
  auto record = [&](const std::string& path) {
    if (path.rfind(prefix, 0) != 0) return;
    const std::string name = path.substr(prefix.size());
    // Unlinked files (" (deleted)") are gone from /dev/shm already.
    if (name.find(" (deleted)") != std::string::npos) return;
    if (cdds::is_fastdds_shm_file(name)) out.insert(name);
  };
  std::ifstream maps("/proc/" + pid + "/maps");
  for (std::string line; std::getline(maps, line);) {
    if (const auto p = line.find(prefix); p != std::string::npos) record(line.substr(p));
  }
  const std::string fd_dir = "/proc/" + pid + "/fd";
  for (int fd = 0; fd < 4096; ++fd) {
    char target[512];
    const std::string link = fd_dir + "/" + std::to_string(fd);
    const ssize_t n = ::readlink(link.c_str(), target, sizeof(target) - 1);
    if (n > 0) record(std::string(target, static_cast<std::size_t>(n)));
  }
  return out;
}

std::set<std::string> shm_files_used_by_self() {
  return shm_files_used_by("self");
}

bool file_exists(const std::string& name) {
  return ::access(("/dev/shm/" + name).c_str(), F_OK) == 0;
}

// Starts this test binary as a child running one DdsChild test, with extra environment.
pid_t spawn_child(const std::string& test, const std::vector<std::string>& extra_env) {
  return ctest::spawn_self("DdsChild." + test, extra_env);
}

bool is_child(const char* role) {
  const char* v = std::getenv("CORVUS_DDS_TEST_CHILD");
  return v != nullptr && std::string(v) == role;
}

// ---- message fillers: header plus type-specific fields, sequences at their bounds ---------------

template <class M>
void fill_header(M& m, std::int64_t step) {
  m.header().step(step);
  m.header().sim_time_ns(step * 180'000'000'000LL + 7);
  m.header().source("dds_layer_test");
}

std::vector<double> ramp(std::size_t n, double start) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = start + 0.5 * static_cast<double>(i);
  return v;
}

void fill(msg::Clock& m) {
  m.scenario("earth_imaging");
  m.episode_seed(0xC0FFEEu);
  m.epoch_julian_date(2460000.5);
  m.step_duration_ns(180'000'000'000LL);
  m.last_step(89);
  m.time_mode(msg::TIME_MODE_PACED);
  m.pace_rate(10.0);
  m.episode_done(true);
}
void fill(msg::Measurement& m) {
  m.valid(msg::MEASURED_POSITION | msg::MEASURED_LANDMARKS);
  m.position_m({7.0e6, -1.0, 2.5});
  m.wheel_speed_rad_s(ramp(msg::MAX_WHEELS, 1.0));
  m.landmarks().resize(msg::MAX_LANDMARKS);
  for (std::size_t i = 0; i < m.landmarks().size(); ++i) {
    m.landmarks()[i].landmark_id(static_cast<std::uint32_t>(i));
    m.landmarks()[i].line_of_sight_b({0.0, 0.6, 0.8});
  }
  m.line_of_sight_sigma_rad(1e-4);
}
void fill(msg::Resources& m) {
  m.charge_wh(42.5);
  m.charge_fraction(0.85);
  m.wheel_momentum_b_nms({0.1, -0.2, 0.3});
  m.stored_data_bits(1.5e9);
  m.mass_kg(600.23);
  m.battery_empty(true);
}
void fill(msg::Science& m) {
  m.target().target("Boulder");
  m.target().in_access(true);
  m.target().sez_position_m({1.0, 2.0, 3.0});
  m.captures().resize(msg::MAX_INSTRUMENTS);
  m.captures()[0].instrument(msg::INSTRUMENT_IMAGER_A);
  m.captures()[0].quality(0.9);
  m.time_since_capture_s(ramp(msg::MAX_INSTRUMENTS, 180.0));
  m.preferred_mode_mask(0b1100u);
  m.reward(0.0125);
}
void fill(msg::Truth& m) {
  m.sigma_bn({0.1, 0.2, 0.3});
  m.wheel_speed_rad_s(ramp(3, -100.0));
  m.trajectory_hash(0xCBF29CE484222325ull);
}
void fill(msg::Estimate& m) {
  m.kind(msg::ESTIMATE_UPDATED);
  m.measurement_step(11);
  m.velocity_m_s({7.5e3, 0.0, -1.0});
  m.state(ramp(msg::MAX_STATE_DIM, 0.0));
  m.covariance(ramp(msg::MAX_COVARIANCE, 1e-3));
  m.target().elevation_rad(1.0);
}
void fill(msg::Request& m) {
  m.estimate_step(12);
  m.action_kind(msg::ACTION_DELTA_V);
  m.mode(3);
  m.delta_v_m_s({0.01, -0.02, 0.03});
  m.probabilities(ramp(msg::MAX_ACTIONS, 0.01));
  m.value(-1.25);
  m.inference_time_ns(1900);
  m.policy("earth_imaging_ppo_v1");
}
void fill(msg::Command& m) {
  m.request_step(12);
  m.mode(2);
  m.requested_mode(0);
  m.overridden(true);
  m.shield_state(1);
  m.shield_state_name("low_power");
  m.allowed_mask(0b0100u);
}
void fill(msg::ShieldEvent& m) {
  m.kind(msg::SHIELD_EVENT_REJECTED_INPUT);
  m.requested_mode(7);
  m.commanded_mode(2);
  m.telemetry(ramp(msg::MAX_TELEMETRY, 0.1));
  m.reason("requested mode 7 outside 0..3");
}
void fill(msg::FswConfig& m) {
  m.command_step(12);
  m.mode(1);
  m.pointing(msg::POINTING_NADIR);
  m.instrument(msg::INSTRUMENT_IMAGER_B);
  m.transmitter_on(true);
  m.waypoint(4);
  m.waypoint_position_m({100.0, 200.0, 300.0});
  m.duration_ns(180'000'000'000LL);
}
void fill(msg::Schedule& m) {
  m.revision(3);
  m.windows().resize(msg::MAX_CONTACTS);
  for (std::size_t i = 0; i < m.windows().size(); ++i) {
    m.windows()[i].station(i % 2 == 0 ? "Canberra" : "Madrid");
    m.windows()[i].start_ns(static_cast<std::int64_t>(i) * 86'400'000'000'000LL);
    m.windows()[i].end_ns(m.windows()[i].start_ns() + 10'000'000'000'000LL);
  }
}
void fill(msg::Outage& m) {
  m.outage_id(5);
  m.station("Goldstone");
  m.start_ns(1);
  m.end_ns(-1);
  m.reason("drill");
}
void fill(msg::ThrusterFault& m) {
  m.fault_id(7);
  m.start_step(20);
  m.steps(3);
  m.cancelled(false);
  m.reason() = "drill";
}

void fill(msg::Heartbeat& m) {
  m.node("dds_layer_test");
  m.sequence_number(99);
  m.period_ns(250'000'000);
  m.pid(1234);
  m.state(msg::NODE_SAFE_MODE);
}

// ---- tables -------------------------------------------------------------------------------------

TEST(DdsTopics, TableNamesAndTypesAgreeWithTheGeneratedCode) {
  std::set<std::string_view> names;
  cdds::for_each_topic([&](const auto& topic) {
    using PubSub = typename std::decay_t<decltype(topic)>::PubSubType;
    PubSub type;
    const cdds::TopicInfo& info = topic.info;
    EXPECT_EQ(type.getName(), std::string(info.type_name)) << info.name;
    EXPECT_EQ(cdds::to_wire_name(info.name), info.wire_name);
    EXPECT_EQ(cdds::to_user_name(info.wire_name), info.name);
    EXPECT_EQ(cdds::find_topic(info.name), cdds::find_topic(info.wire_name));
    ASSERT_NE(cdds::find_topic(info.name), nullptr);
    EXPECT_EQ(cdds::find_topic(info.name)->type_name, info.type_name);
    // Every type is bounded (a fixed maximum serialized size).
    EXPECT_TRUE(type.is_bounded()) << info.name;
    // Only the heartbeat is keyed.
    EXPECT_EQ(type.m_isGetKeyDefined, info.qos == cdds::QosKind::heartbeat) << info.name;
    names.insert(info.name);
  });
  EXPECT_EQ(names.size(), cdds::all_topics.size());
  for (const char* n :
       {"/sim/clock", "/sim/measurement", "/sim/resources", "/sim/science", "/sim/truth",
        "/nav/estimate", "/policy/request", "/shield/command", "/shield/event", "/fsw/config",
        "/ground/schedule", "/ground/outage", "/health/heartbeat"}) {
    EXPECT_EQ(names.count(n), 1u) << n;
  }
  EXPECT_EQ(cdds::find_topic("/no/such/topic"), nullptr);
  EXPECT_THROW(cdds::to_wire_name("sim/clock"), cdds::DdsError);
  EXPECT_THROW(cdds::to_user_name("/sim/clock"), cdds::DdsError);
}

TEST(DdsQos, BothEndsFollowTheDesignTable) {
  struct Row {
    cdds::QosKind kind;
    fdds::ReliabilityQosPolicyKind reliability;
    fdds::DurabilityQosPolicyKind durability;
    std::int32_t min_depth;
  };
  const Row rows[] = {
      {cdds::QosKind::command, fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS,
       1},
      {cdds::QosKind::configuration, fdds::RELIABLE_RELIABILITY_QOS,
       fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1},
      {cdds::QosKind::event, fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS,
       1},
      {cdds::QosKind::state_stream, fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS,
       2},
      {cdds::QosKind::telemetry, fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS,
       1},
      {cdds::QosKind::heartbeat, fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1},
  };
  for (const Row& r : rows) {
    const cdds::QosSpec spec = cdds::qos_spec(r.kind);
    const fdds::DataWriterQos w = cdds::writer_qos(spec);
    const fdds::DataReaderQos rd = cdds::reader_qos(spec);
    const std::string what(cdds::qos_kind_name(r.kind));
    EXPECT_EQ(w.reliability().kind, r.reliability) << what;
    EXPECT_EQ(rd.reliability().kind, r.reliability) << what;
    EXPECT_EQ(w.durability().kind, r.durability) << what;
    EXPECT_EQ(rd.durability().kind, r.durability) << what;
    EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS) << what;
    EXPECT_EQ(rd.history().kind, fdds::KEEP_LAST_HISTORY_QOS) << what;
    EXPECT_GE(w.history().depth, r.min_depth) << what;
    EXPECT_EQ(w.history().depth, rd.history().depth) << what;
    if (r.kind == cdds::QosKind::telemetry) {
      EXPECT_EQ(w.history().depth, 1) << what;
    }
    EXPECT_EQ(w.data_sharing().kind(), fdds::OFF) << what;
    EXPECT_EQ(rd.data_sharing().kind(), fdds::OFF) << what;
    const bool heartbeat = r.kind == cdds::QosKind::heartbeat;
    EXPECT_EQ(w.deadline().period == eprosima::fastrtps::c_TimeInfinite, !heartbeat) << what;
    EXPECT_EQ(w.deadline().period, rd.deadline().period) << what;
    EXPECT_EQ(w.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS) << what;
    EXPECT_EQ(w.liveliness().lease_duration, rd.liveliness().lease_duration) << what;
    if (heartbeat) {
      EXPECT_EQ(w.deadline().period, eprosima::fastrtps::Duration_t(1, 0));
      EXPECT_EQ(w.liveliness().lease_duration, eprosima::fastrtps::Duration_t(1, 0));
      EXPECT_LT(w.liveliness().announcement_period, w.liveliness().lease_duration);
    }
  }
  EXPECT_EQ(cdds::describe(cdds::qos_spec(cdds::QosKind::heartbeat)),
            "RELIABLE VOLATILE KEEP_LAST 1 DEADLINE 1s LIVELINESS 1s");
  cdds::QosOverrides zero_depth;
  zero_depth.depth = 0;
  EXPECT_THROW(cdds::resolve_qos(cdds::QosKind::command, zero_depth), cdds::DdsError);
  cdds::QosOverrides best_effort;
  best_effort.reliable = false;
  EXPECT_FALSE(cdds::resolve_qos(cdds::QosKind::state_stream, best_effort).reliable);
}

TEST(DdsParticipant, DomainIdComesFromTheCallerOrTheEnvironment) {
  ::unsetenv("CORVUS_DOMAIN_ID");
  EXPECT_EQ(cdds::resolve_domain_id(std::nullopt), 0);
  EXPECT_EQ(cdds::resolve_domain_id(150), 150);
  ::setenv("CORVUS_DOMAIN_ID", "121", 1);
  EXPECT_EQ(cdds::resolve_domain_id(std::nullopt), 121);
  EXPECT_EQ(cdds::resolve_domain_id(122), 122);  // the caller wins
  ::setenv("CORVUS_DOMAIN_ID", "12x", 1);
  try {
    cdds::resolve_domain_id(std::nullopt);
    ADD_FAILURE() << "no throw";
  } catch (const cdds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("CORVUS_DOMAIN_ID='12x'"), std::string::npos) << e.what();
  }
  ::setenv("CORVUS_DOMAIN_ID", "233", 1);
  EXPECT_THROW(cdds::resolve_domain_id(std::nullopt), cdds::DdsError);
  ::unsetenv("CORVUS_DOMAIN_ID");
  EXPECT_THROW(cdds::resolve_domain_id(-1), cdds::DdsError);
}

TEST(DdsParticipant, ParticipantIdComesFromTheCallerOrTheEnvironment) {
  ::unsetenv("CORVUS_DDS_PARTICIPANT_ID");
  EXPECT_EQ(cdds::resolve_participant_id(std::nullopt, 0), std::nullopt);  // the first free one
  EXPECT_EQ(cdds::resolve_participant_id(5, 0), 5);
  ::setenv("CORVUS_DDS_PARTICIPANT_ID", "40", 1);
  EXPECT_EQ(cdds::resolve_participant_id(std::nullopt, 0), 40);
  EXPECT_EQ(cdds::resolve_participant_id(6, 0), 6);  // the caller wins
  ::setenv("CORVUS_DDS_PARTICIPANT_ID", "4o", 1);
  try {
    cdds::resolve_participant_id(std::nullopt, 0);
    ADD_FAILURE() << "no throw";
  } catch (const cdds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("CORVUS_DDS_PARTICIPANT_ID='4o'"), std::string::npos)
        << e.what();
  }
  ::unsetenv("CORVUS_DDS_PARTICIPANT_ID");
  // RTPS well-known ports: the user unicast port 7400 + 250 d + 11 + 2 p must stay in 16 bits
  // and inside the domain's 250 ports.
  EXPECT_EQ(cdds::max_participant_id(0), 119);
  EXPECT_EQ(cdds::max_participant_id(232), 62);  // 7411 + 58000 + 124 = 65535
  EXPECT_EQ(cdds::resolve_participant_id(62, 232), 62);
  EXPECT_THROW(cdds::resolve_participant_id(63, 232), cdds::DdsError);
  EXPECT_THROW(cdds::resolve_participant_id(120, 0), cdds::DdsError);
  EXPECT_THROW(cdds::resolve_participant_id(-1, 0), cdds::DdsError);
}

// What discovery first tells a participant about another one, by name.
class DiscoveryOf {
 public:
  explicit DiscoveryOf(std::string name) : name_(std::move(name)) {}
  void attach(cdds::ParticipantOptions& watcher) {
    watcher.on_participant = [this](const cdds::DiscoveredParticipant& d) {
      if (d.name != name_ || d.event != cdds::DiscoveredParticipant::Event::discovered) return;
      std::lock_guard lock(mutex_);
      if (!seen_) seen_ = d;
      cv_.notify_all();
    };
  }
  std::optional<cdds::DiscoveredParticipant> wait(std::chrono::seconds timeout) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return seen_.has_value(); });
    return seen_;
  }

 private:
  std::string name_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<cdds::DiscoveredParticipant> seen_;
};

// A participant given id p announces the RTPS well-known ports of p: metatraffic unicast
// PB + DG d + d1 + PG p = 7400 + 250 d + 10 + 2 p, user unicast 7400 + 250 d + 11 + 2 p.
TEST(DdsParticipant, AGivenParticipantIdFixesTheAnnouncedPorts) {
  DiscoveryOf discovery("id_40");
  cdds::ParticipantOptions oa = options("id_watcher", kDomainParticipantId);
  discovery.attach(oa);
  cdds::Participant a(oa);
  cdds::ParticipantOptions ob = options("id_40", kDomainParticipantId);
  ob.participant_id = 40;
  cdds::Participant b(ob);
  EXPECT_EQ(b.native().get_qos().wire_protocol().participant_id, 40);
  const std::optional<cdds::DiscoveredParticipant> seen = discovery.wait(5s);
  ASSERT_TRUE(seen.has_value());
  const std::uint32_t base = 7400 + 250 * kDomainParticipantId;
  ASSERT_FALSE(seen->metatraffic_unicast.empty());
  ASSERT_FALSE(seen->default_unicast.empty());
  for (const cdds::LocatorInfo& l : seen->metatraffic_unicast)
    EXPECT_EQ(l.port, base + 10 + 2 * 40) << l.text;
  for (const cdds::LocatorInfo& l : seen->default_unicast)
    EXPECT_EQ(l.port, base + 11 + 2 * 40) << l.text;
}

TEST(DdsParticipant, ConfinementCheckRefusesStockAndWideProfiles) {
  // QoS objects only: no participant is created from these.
  const fdds::DomainParticipantQos stock;
  ASSERT_TRUE(cdds::confinement_violation(stock).has_value());
  EXPECT_NE(cdds::confinement_violation(stock)->find("useBuiltinTransports"), std::string::npos);

  fdds::DomainParticipantQos wide = stock;
  wide.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"10.1.2.3"};
  wide.transport().user_transports.push_back(udp);
  ASSERT_TRUE(cdds::confinement_violation(wide).has_value());
  EXPECT_NE(cdds::confinement_violation(wide)->find("10.1.2.3"), std::string::npos);

  udp->interfaceWhiteList = {"127.0.0.1"};
  // Whitelisted, but no explicit metatraffic locator: Fast DDS would add multicast discovery.
  ASSERT_TRUE(cdds::confinement_violation(wide).has_value());
  EXPECT_NE(cdds::confinement_violation(wide)->find("metatrafficUnicastLocatorList"),
            std::string::npos);

  const std::string_view xml = cdds::embedded_profile_text();
  EXPECT_NE(xml.find("<useBuiltinTransports>false</useBuiltinTransports>"), std::string::npos);
  EXPECT_NE(xml.find("corvus_participant"), std::string::npos);
}

// ---- round trip ---------------------------------------------------------------------------------

// Writer and reader of one topic, on two participants.
template <class PubSub>
struct Link {
  Link(cdds::Participant& w, cdds::Participant& r, const cdds::Topic<PubSub>& topic)
      : writer(w, topic), reader(r, topic) {}
  cdds::Writer<PubSub> writer;
  cdds::Reader<PubSub> reader;
};

template <class PubSub>
void round_trip(cdds::Participant& pw, cdds::Participant& pr, const cdds::Topic<PubSub>& topic,
                std::int64_t step) {
  using Message = typename PubSub::type;
  SCOPED_TRACE(std::string(topic.info.name));
  Link<PubSub> link(pw, pr, topic);
  ASSERT_TRUE(link.writer.wait_for_readers(1, 5s));
  ASSERT_TRUE(link.reader.wait_for_writers(1, 5s));
  Message sent;
  fill_header(sent, step);
  fill(sent);
  ASSERT_TRUE(link.writer.publish(sent));
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  Message got;
  fdds::SampleInfo info;
  ASSERT_TRUE(link.reader.take(got, &info));
  EXPECT_TRUE(got == sent);
  EXPECT_EQ(got.header().step(), step);
  EXPECT_EQ(got.header().source().to_string(), "dds_layer_test");
  EXPECT_FALSE(link.reader.take(got));  // exactly one sample
  EXPECT_EQ(link.writer.failures(), 0u);
}

TEST(DdsLayer, EveryMessageTypeRoundTripsThroughWriterAndReader) {
  cdds::Participant pw(options("rt_writer", kDomainRoundTrip));
  cdds::Participant pr(options("rt_reader", kDomainRoundTrip));
  EXPECT_EQ(pw.profile_source(), "embedded:corvus_loopback.xml");
  std::int64_t step = 1;
  cdds::for_each_topic([&](const auto& topic) { round_trip(pw, pr, topic, step++); });
}

TEST(DdsLayer, ReaderCallbackDeliversEachSample) {
  cdds::Participant p(options("cb", kDomainCallback));
  std::mutex m;
  std::vector<std::int64_t> steps;
  cdds::Reader<msg::ClockPubSubType>::Options ro;
  ro.on_sample = [&](const msg::Clock& c, const fdds::SampleInfo&) {
    std::lock_guard lock(m);
    steps.push_back(c.header().step());
  };
  cdds::Reader reader(p, cdds::topics::sim_clock, ro);
  cdds::Writer writer(p, cdds::topics::sim_clock);
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  msg::Clock c;  // one message reused for every publication
  for (std::int64_t k = 0; k < 5; ++k) {
    c.header().step(k);
    ASSERT_TRUE(writer.publish(c));
  }
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < end) {
    {
      std::lock_guard lock(m);
      if (steps.size() == 5) break;
    }
    std::this_thread::sleep_for(5ms);
  }
  std::lock_guard lock(m);
  EXPECT_EQ(steps, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
}

TEST(DdsLayer, PublishAllocatesNoMoreThanFastDdsItself) {
  cdds::Participant p(options("alloc", kDomainAllocation));
  cdds::Writer writer(p, cdds::topics::nav_estimate);
  cdds::Reader reader(p, cdds::topics::nav_estimate);
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  msg::Estimate m;
  fill_header(m, 1);
  fill(m);
  msg::Estimate got;
  auto count = [&](auto&& publish) {
    for (int i = 0; i < 20; ++i) {  // warm up: history, reader sequences
      publish();
      while (reader.take(got)) {
      }
    }
    const std::uint64_t before = corvus::heap_allocation_count();
    for (int i = 0; i < 100; ++i) {
      publish();
      while (reader.take(got)) {
      }
    }
    return corvus::heap_allocation_count() - before;
  };
  const std::uint64_t ours = count([&] { ASSERT_TRUE(writer.publish(m)); });
  const std::uint64_t raw = count([&] { ASSERT_TRUE(writer.native().write(&m)); });
  std::printf(
      "heap allocations per sample: Writer::publish + take %.2f, DataWriter::write + take %.2f\n",
      static_cast<double>(ours) / 100.0, static_cast<double>(raw) / 100.0);
  EXPECT_LE(ours, raw + 5);
  EXPECT_TRUE(got == m);
}

TEST(DdsLayer, AnEndpointOutlivingItsParticipantIsInert) {
  auto p = std::make_unique<cdds::Participant>(options("inert", kDomainInert));
  cdds::Writer writer(*p, cdds::topics::sim_clock);
  cdds::Reader reader(*p, cdds::topics::sim_clock);
  std::vector<std::string> lines;
  cdds::set_error_sink([&](std::string_view line) { lines.emplace_back(line); });
  p.reset();  // deletes every entity, including the two endpoints' DDS objects
  msg::Clock c;
  EXPECT_FALSE(writer.publish(c));
  EXPECT_FALSE(reader.take(c));
  EXPECT_FALSE(reader.wait_for_data(10ms));
  cdds::set_error_sink({});
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "publish on /sim/clock failed: participant closed (1 failure)");
}

// ---- TRANSIENT_LOCAL ----------------------------------------------------------------------------

TEST(DdsLayer, LateJoinerReceivesTheLastCommandAndConfiguration) {
  cdds::Participant early(options("early", kDomainLateJoiner));
  cdds::Writer commands(early, cdds::topics::shield_command);
  cdds::Writer configs(early, cdds::topics::fsw_config);
  msg::Command c;
  msg::FswConfig f;
  for (std::int64_t k = 1; k <= 3; ++k) {
    c.header().step(k);
    c.mode(static_cast<std::int32_t>(k));
    f.header().step(k);
    ASSERT_TRUE(commands.publish(c));
    ASSERT_TRUE(configs.publish(f));
  }
  // Started after everything was published.
  cdds::Participant late(options("late", kDomainLateJoiner));
  cdds::Reader late_commands(late, cdds::topics::shield_command);
  cdds::Reader late_configs(late, cdds::topics::fsw_config);
  ASSERT_TRUE(late_commands.wait_for_data(5s));
  ASSERT_TRUE(late_configs.wait_for_data(5s));
  msg::Command got;
  ASSERT_TRUE(late_commands.take(got));
  EXPECT_EQ(got.header().step(), 3);  // KEEP_LAST 1: the last command only
  EXPECT_EQ(got.mode(), 3);
  EXPECT_FALSE(late_commands.take(got));
  msg::FswConfig got_f;
  ASSERT_TRUE(late_configs.take(got_f));
  EXPECT_EQ(got_f.header().step(), 3);
  EXPECT_FALSE(late_configs.take(got_f));
}

// ---- network confinement ------------------------------------------------------------------------

// Local addresses of this process's sockets, from /proc/net/{udp,udp6,tcp,tcp6}.
struct SocketAddresses {
  std::vector<std::string> udp4;  // "7F000001" style hex addresses
  int udp6 = 0;
  int tcp = 0;
};

SocketAddresses own_sockets() {
  std::set<std::string> inodes;
  for (int fd = 0; fd < 4096; ++fd) {
    char target[128];
    const std::string link = "/proc/self/fd/" + std::to_string(fd);
    const ssize_t n = ::readlink(link.c_str(), target, sizeof(target) - 1);
    if (n <= 0) continue;
    const std::string t(target, static_cast<std::size_t>(n));
    if (t.rfind("socket:[", 0) == 0) inodes.insert(t.substr(8, t.size() - 9));
  }
  SocketAddresses out;
  auto scan = [&](const char* file, auto&& on_match) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string sl, local, remote, st, queues, timer, retr, uid, timeout, inode;
      fields >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode;
      if (inodes.count(inode)) on_match(local);
    }
  };
  scan("/proc/self/net/udp",
       [&](const std::string& local) { out.udp4.push_back(local.substr(0, local.find(':'))); });
  scan("/proc/self/net/udp6", [&](const std::string&) { ++out.udp6; });
  scan("/proc/self/net/tcp", [&](const std::string&) { ++out.tcp; });
  scan("/proc/self/net/tcp6", [&](const std::string&) { ++out.tcp; });
  return out;
}

TEST(DdsLayer, ParticipantsUseLoopbackAndSharedMemoryOnly) {
  DiscoveryOf discovery("confined_b");
  cdds::ParticipantOptions oa = options("confined_a", kDomainConfinement);
  discovery.attach(oa);
  cdds::Participant a(oa);
  cdds::Participant b(options("confined_b", kDomainConfinement));

  // 1. The QoS the participant was created with.
  const fdds::DomainParticipantQos qos = a.native().get_qos();
  EXPECT_EQ(cdds::confinement_violation(qos), std::nullopt);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 2u);
  int shm = 0;
  int udp = 0;
  for (const auto& t : qos.transport().user_transports) {
    if (dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get())) ++shm;
    if (const auto* u =
            dynamic_cast<const eprosima::fastdds::rtps::UDPv4TransportDescriptor*>(t.get())) {
      ++udp;
      EXPECT_EQ(u->interfaceWhiteList, (std::vector<std::string>{"127.0.0.1"}));
    }
  }
  EXPECT_EQ(shm, 1);
  EXPECT_EQ(udp, 1);
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty());
  ASSERT_FALSE(builtin.initialPeersList.empty());
  for (const auto& l : builtin.initialPeersList) {
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(l), "127.0.0.1");
  }

  // 2. What the other participant announces after creation (the locators Fast DDS computed).
  const std::optional<cdds::DiscoveredParticipant> seen = discovery.wait(5s);
  ASSERT_TRUE(seen.has_value());
  EXPECT_TRUE(seen->metatraffic_multicast.empty());
  EXPECT_TRUE(seen->default_multicast.empty());
  ASSERT_FALSE(seen->metatraffic_unicast.empty());
  ASSERT_FALSE(seen->default_unicast.empty());
  for (const auto* list : {&seen->metatraffic_unicast, &seen->default_unicast}) {
    for (const cdds::LocatorInfo& l : *list) {
      EXPECT_EQ(cdds::locator_violation(l), std::nullopt) << l.text;
      EXPECT_FALSE(l.multicast) << l.text;
      EXPECT_TRUE(l.kind == cdds::LocatorInfo::Kind::shm || l.address.rfind("127.", 0) == 0)
          << l.text;
    }
  }

  // 3. The sockets this process holds: UDPv4 on 127.0.0.1 only, no IPv6, no TCP.
  const SocketAddresses sockets = own_sockets();
  EXPECT_FALSE(sockets.udp4.empty());
  for (const std::string& hex : sockets.udp4) EXPECT_EQ(hex, "0100007F") << "bound to " << hex;
  EXPECT_EQ(sockets.udp6, 0);
  EXPECT_EQ(sockets.tcp, 0);
}

// ---- heartbeat ----------------------------------------------------------------------------------

TEST(DdsHeartbeat, MonitorSeesAWriterGoAway) {
  cdds::Participant monitor_p(options("monitor", kDomainHeartbeatGone));
  std::atomic<int> changes{0};
  cdds::HeartbeatMonitorOptions mo;
  mo.on_change = [&](const cdds::NodeHealth&) { ++changes; };
  cdds::HeartbeatMonitor monitor(monitor_p, mo);
  {
    cdds::Participant node(options("node_a", kDomainHeartbeatGone));
    cdds::HeartbeatPublisher beat(node, {.period = 100ms, .qos = {}});
    beat.set_step(5, 900'000'000'000LL);
    ASSERT_TRUE(monitor.wait_for("node_a", true, 5s));
    beat.set_state(msg::NODE_RUNNING, "ok");
    const auto until = std::chrono::steady_clock::now() + 3s;
    while (std::chrono::steady_clock::now() < until && monitor.node("node_a")->step != 5) {
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_EQ(monitor.node("node_a")->step, 5);
  }  // heartbeat writer and participant deleted
  const auto gone = std::chrono::steady_clock::now();
  ASSERT_TRUE(monitor.wait_for("node_a", false, 2s));
  const auto detected = std::chrono::steady_clock::now() - gone;
  EXPECT_LT(detected, 2s);
  std::printf("stopped node reported dead after %lld ms (%s)\n",
              static_cast<long long>(
                  std::chrono::duration_cast<std::chrono::milliseconds>(detected).count()),
              std::string(cdds::reason_name(monitor.node("node_a")->reason)).c_str());
  const cdds::NodeHealth h = *monitor.node("node_a");
  EXPECT_FALSE(h.alive);
  EXPECT_GE(changes.load(), 2);
  EXPECT_THROW(cdds::HeartbeatPublisher(monitor_p, {.period = 600ms, .qos = {}}), cdds::DdsError);
}

// Child: publishes heartbeats until killed (at most 30 s).
TEST(DdsChild, HeartbeatUntilKilled) {
  if (!is_child("heartbeat"))
    GTEST_SKIP() << "child process of DdsHeartbeat.MonitorSeesAKilledNode";
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  cdds::Participant node(options("victim", kDomainHeartbeatKilled));
  cdds::HeartbeatPublisher beat(node, {.period = 100ms, .qos = {}});
  cdds::Writer stream(node, cdds::topics::sim_clock);  // a second endpoint: more SHM state
  std::this_thread::sleep_for(30s);
}

TEST(DdsHeartbeat, MonitorSeesAKilledNodeAndItsFilesAreCleanedUp) {
  const std::vector<std::string> before = cdds::list_fastdds_shm_files();
  std::optional<std::chrono::steady_clock::duration> detected;
  std::set<std::string> child_files;
  const pid_t child = spawn_child("HeartbeatUntilKilled", {"CORVUS_DDS_TEST_CHILD=heartbeat"});
  ASSERT_GT(child, 0);
  {
    cdds::Participant monitor_p(options("monitor", kDomainHeartbeatKilled));
    cdds::HeartbeatMonitor monitor(monitor_p);
    const bool up = monitor.wait_for("victim", true, 10s);
    if (up) {
      child_files = shm_files_used_by(std::to_string(child));
      const auto alive = monitor.node("victim");
      EXPECT_EQ(alive->pid, child);
    }
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    const auto killed = std::chrono::steady_clock::now();
    ASSERT_TRUE(ctest::wait_status(child, 5s).has_value());
    ASSERT_TRUE(up) << "child heartbeat never seen";
    ASSERT_TRUE(monitor.wait_for("victim", false, 3s));
    detected = std::chrono::steady_clock::now() - killed;
    const cdds::NodeHealth h = *monitor.node("victim");
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(*detected).count();
    RecordProperty("death_detected_ms", std::to_string(ms));
    std::printf("killed node reported dead after %lld ms (%s)\n", static_cast<long long>(ms),
                std::string(cdds::reason_name(h.reason)).c_str());
    EXPECT_TRUE(h.reason == cdds::NodeHealth::Reason::liveliness_lost ||
                h.reason == cdds::NodeHealth::Reason::deadline_missed)
        << cdds::reason_name(h.reason);
  }
  ASSERT_TRUE(detected.has_value());
  EXPECT_LT(*detected, 2500ms)
      << "death detected after "
      << std::chrono::duration_cast<std::chrono::milliseconds>(*detected).count() << " ms";

  // The killed child left its shared-memory files behind; clean only files that appeared during
  // this test (never anybody else's).
  ASSERT_FALSE(child_files.empty());
  std::set<std::string> left;
  for (const std::string& f : child_files) {
    if (file_exists(f)) left.insert(f);
  }
  EXPECT_FALSE(left.empty()) << "SIGKILL should leave files behind";
  const std::set<std::string> old(before.begin(), before.end());
  cdds::ShmCleanupOptions co;
  co.select = [&](std::string_view name) { return old.count(std::string(name)) == 0; };
  // The monitor's port, which the child had mapped, outlives the monitor without its lock file
  // (rule 2a); it was created seconds ago, so the default grace would keep it a while.
  co.orphan_grace = std::chrono::seconds(0);
  const cdds::ShmCleanupReport report = cdds::clean_stale_shm_files(co);
  EXPECT_TRUE(report.errors.empty()) << report.errors.front();
  for (const std::string& f : left) {
    EXPECT_FALSE(file_exists(f)) << f << " not cleaned";
    EXPECT_NE(std::find(report.removed.begin(), report.removed.end(), f), report.removed.end())
        << f;
  }
}

// Child: a node named "twin" heartbeating until killed (the same name in two processes).
TEST(DdsChild, TwinHeartbeatUntilKilled) {
  if (!is_child("twin")) GTEST_SKIP() << "child process of DdsHeartbeat.AStoppedPredecessor";
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  cdds::Participant node(options("twin", kDomainRespawn));
  cdds::HeartbeatPublisher beat(node, {.period = 100ms, .qos = {}});
  std::this_thread::sleep_for(30s);
}

// A hung process (SIGSTOP) replaced by a new one under its name: the old writer's lease ends after
// the new process was heard from, and that loss belongs to the old process, not to the node.
TEST(DdsHeartbeat, AStoppedPredecessorsLeaseDoesNotKillItsSuccessor) {
  std::mutex m;
  std::vector<cdds::NodeHealth> changes;
  cdds::HeartbeatMonitorOptions mo;
  mo.on_change = [&](const cdds::NodeHealth& h) {
    std::lock_guard lock(m);
    changes.push_back(h);
  };
  cdds::Participant monitor_p(options("monitor", kDomainRespawn));
  cdds::HeartbeatMonitor monitor(monitor_p, mo);
  const pid_t first = spawn_child("TwinHeartbeatUntilKilled", {"CORVUS_DDS_TEST_CHILD=twin"});
  ASSERT_GT(first, 0);
  const bool first_up = monitor.wait_for("twin", true, 10s);
  ASSERT_EQ(::kill(first, SIGSTOP), 0);
  const pid_t second = spawn_child("TwinHeartbeatUntilKilled", {"CORVUS_DDS_TEST_CHILD=twin"});
  ASSERT_GT(second, 0);
  bool second_heard = false;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (first_up && std::chrono::steady_clock::now() < until) {
    if (const auto h = monitor.node("twin"); h && h->pid == second) {
      second_heard = true;
      break;
    }
    std::this_thread::sleep_for(10ms);
  }
  // Past the stopped process's lease (kHeartbeatLease) with margin.
  std::this_thread::sleep_for(cdds::kHeartbeatLease * 3);
  const std::optional<cdds::NodeHealth> now = monitor.node("twin");
  ::kill(first, SIGKILL);
  ::kill(second, SIGKILL);
  ASSERT_TRUE(ctest::wait_status(first, 5s).has_value());
  ASSERT_TRUE(ctest::wait_status(second, 5s).has_value());
  ASSERT_TRUE(first_up) << "first heartbeat never seen";
  ASSERT_TRUE(second_heard) << "the second process was never heard from";
  ASSERT_TRUE(now.has_value());
  EXPECT_TRUE(now->alive) << cdds::reason_name(now->reason);
  EXPECT_EQ(now->pid, second);
  std::lock_guard lock(m);
  for (const cdds::NodeHealth& h : changes) {
    EXPECT_TRUE(h.alive) << "reported dead (" << cdds::reason_name(h.reason) << ") for pid "
                         << h.pid;
  }
}

// ---- profile override ---------------------------------------------------------------------------

// Child: CORVUS_DDS_PROFILE names a file (a copy of the embedded loopback profile).
TEST(DdsChild, ProfileFromEnvironment) {
  if (!is_child("profile")) GTEST_SKIP() << "child process of DdsParticipant.ProfileOverride";
  const char* path = std::getenv("CORVUS_DDS_PROFILE");
  ASSERT_NE(path, nullptr);
  cdds::Participant p(options("profiled", kDomainProfile));
  EXPECT_EQ(p.profile_source(), path);
  EXPECT_EQ(cdds::confinement_violation(p.native().get_qos()), std::nullopt);
  // One profile source per process: asking for another one is refused with one line.
  cdds::ParticipantOptions other = options("other", kDomainProfile);
  other.profile_path = "/nonexistent/profile.xml";
  try {
    cdds::Participant q(other);
    ADD_FAILURE() << "no throw";
  } catch (const cdds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("one profile source per process"), std::string::npos)
        << e.what();
  }
}

// Child: CORVUS_DDS_PROFILE names a missing file.
TEST(DdsChild, MissingProfile) {
  if (!is_child("missing_profile"))
    GTEST_SKIP() << "child process of DdsParticipant.ProfileOverride";
  try {
    cdds::Participant p(options("unprofiled", kDomainProfile));
    ADD_FAILURE() << "no throw";
  } catch (const cdds::DdsError& e) {
    EXPECT_EQ(std::string(e.what()),
              "DDS profile /nonexistent/corvus.xml: cannot open for reading");
  }
}

TEST(DdsParticipant, ProfileOverrideFromTheEnvironment) {
  char dir_template[] = "/tmp/corvus_dds_profile_XXXXXX";
  ASSERT_NE(::mkdtemp(dir_template), nullptr);
  const std::string path = std::string(dir_template) + "/corvus_loopback_copy.xml";
  {
    std::ofstream out(path);
    out << cdds::embedded_profile_text();
  }
  for (const auto& [role, env] :
       {std::pair<std::string, std::string>{"profile", "CORVUS_DDS_PROFILE=" + path},
        std::pair<std::string, std::string>{"missing_profile",
                                            "CORVUS_DDS_PROFILE=/nonexistent/corvus.xml"}}) {
    SCOPED_TRACE(role);
    const pid_t child = spawn_child(role == "profile" ? "ProfileFromEnvironment" : "MissingProfile",
                                    {"CORVUS_DDS_TEST_CHILD=" + role, env});
    ASSERT_GT(child, 0);
    const std::optional<int> status = ctest::wait_status(child, 10s);
    if (!status) ::kill(child, SIGKILL);
    ASSERT_TRUE(status.has_value());
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << "child status " << *status;
  }
  std::remove(path.c_str());
  ::rmdir(dir_template);
}

// ---- shutdown -----------------------------------------------------------------------------------

TEST(DdsShutdown, SignalSetsTheFlagAndWakesEveryWaiter) {
  cdds::install_shutdown_handlers();
  cdds::reset_shutdown_request();
  EXPECT_FALSE(cdds::shutdown_requested());
  EXPECT_FALSE(cdds::wait_for_shutdown(20ms));
  std::atomic<int> woken{0};
  std::vector<std::thread> waiters;
  for (int i = 0; i < 3; ++i) {
    waiters.emplace_back([&] {
      if (cdds::wait_for_shutdown(5s)) ++woken;
    });
  }
  std::this_thread::sleep_for(20ms);
  ASSERT_EQ(::raise(SIGTERM), 0);
  for (auto& t : waiters) t.join();
  EXPECT_EQ(woken.load(), 3);
  EXPECT_TRUE(cdds::shutdown_requested());
  EXPECT_EQ(cdds::shutdown_signal(), SIGTERM);
  cdds::reset_shutdown_request();
  EXPECT_FALSE(cdds::shutdown_requested());
  cdds::request_shutdown();
  EXPECT_TRUE(cdds::wait_for_shutdown(1s));
  EXPECT_EQ(cdds::shutdown_signal(), 0);
  cdds::reset_shutdown_request();
}

TEST(DdsShutdown, DestroyingAParticipantLeavesNoSharedMemoryFile) {
  std::set<std::string> used_during;
  {
    cdds::Participant a(options("shm_a", kDomainCleanShutdown));
    cdds::Participant b(options("shm_b", kDomainCleanShutdown));
    cdds::Writer w(a, cdds::topics::sim_resources);
    cdds::Reader r(b, cdds::topics::sim_resources);
    ASSERT_TRUE(w.wait_for_readers(1, 5s));
    msg::Resources m;
    ASSERT_TRUE(w.publish(m));
    ASSERT_TRUE(r.wait_for_data(5s));
    used_during = shm_files_used_by_self();
  }
  ASSERT_FALSE(used_during.empty()) << "the participants used no shared memory";
  for (const std::string& f : used_during) EXPECT_FALSE(file_exists(f)) << f << " left behind";
  EXPECT_TRUE(shm_files_used_by_self().empty());
  const std::vector<std::uint32_t> ports = cdds::shm_ports_of_domain(kDomainCleanShutdown);
  for (const std::uint32_t p : ports) {
    EXPECT_FALSE(file_exists("fastrtps_port" + std::to_string(p))) << p;
  }
}

// Child: a node that runs until SIGTERM, then returns normally.
TEST(DdsChild, RunUntilSigterm) {
  if (!is_child("sigterm")) GTEST_SKIP() << "child process of DdsShutdown.SigtermShutsANodeDown";
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  cdds::install_shutdown_handlers();
  cdds::Participant node(options("sigterm_node", kDomainSigterm));
  cdds::HeartbeatPublisher beat(node, {.period = 100ms, .qos = {}});
  cdds::Writer w(node, cdds::topics::sim_clock);
  cdds::Reader r(node, cdds::topics::fsw_config);
  ASSERT_TRUE(cdds::wait_for_shutdown(30s));
}

TEST(DdsShutdown, SigtermShutsANodeDownCleanly) {
  const pid_t child = spawn_child("RunUntilSigterm", {"CORVUS_DDS_TEST_CHILD=sigterm"});
  ASSERT_GT(child, 0);
  std::set<std::string> child_files;
  {
    cdds::Participant monitor_p(options("monitor", kDomainSigterm));
    cdds::HeartbeatMonitor monitor(monitor_p);
    const bool up = monitor.wait_for("sigterm_node", true, 10s);
    if (up) child_files = shm_files_used_by(std::to_string(child));
    ASSERT_EQ(::kill(child, SIGTERM), 0);
    const std::optional<int> status = ctest::wait_status(child, 5s);
    if (!status) ::kill(child, SIGKILL);
    ASSERT_TRUE(up);
    ASSERT_TRUE(status.has_value()) << "no exit within 5 s of SIGTERM";
    EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << "status " << *status;
    EXPECT_TRUE(monitor.wait_for("sigterm_node", false, 3s));
  }
  ASSERT_FALSE(child_files.empty());
  // The files the child used and owned are gone (a port of the monitor's participant that the
  // child opened belonged to the monitor, which is gone too).
  for (const std::string& f : child_files) EXPECT_FALSE(file_exists(f)) << f << " left behind";
}

TEST(DdsShm, CleanupNeverRemovesTheFilesOfALiveParticipant) {
  cdds::Participant a(options("live_a", kDomainKeepLive));
  cdds::Participant b(options("live_b", kDomainKeepLive));
  cdds::Writer w(a, cdds::topics::sim_clock);
  cdds::Reader r(b, cdds::topics::sim_clock);
  ASSERT_TRUE(w.wait_for_readers(1, 5s));
  const std::set<std::string> mine = shm_files_used_by_self();
  ASSERT_FALSE(mine.empty());
  cdds::ShmCleanupOptions co;
  co.no_other_participants = true;  // even when told nothing else runs
  co.orphan_grace = std::chrono::seconds(0);
  co.select = [&](std::string_view name) {
    for (const std::string& f : mine) {
      if (f.rfind(std::string(name), 0) == 0) return true;  // object key or one of its files
    }
    return false;
  };
  const cdds::ShmCleanupReport report = cdds::clean_stale_shm_files(co);
  EXPECT_TRUE(report.removed.empty()) << report.removed.front();
  EXPECT_FALSE(report.in_use.empty());
  for (const std::string& f : mine) EXPECT_TRUE(file_exists(f)) << f;
  msg::Clock c;
  EXPECT_TRUE(w.publish(c));
  EXPECT_TRUE(r.wait_for_data(5s));
}

}  // namespace
