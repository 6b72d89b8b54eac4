// corvus topic (nodes/tools/topic_tools.hpp): the reflection table against the generated
// serializers, echo's YAML / --field / --csv output for known messages, TRANSIENT_LOCAL delivery
// to a late echo, hz on a 20 Hz publisher, list and info against in-process endpoints.
//
// Publishers are in-process participants of the DDS layer (loopback profile). This file owns DDS
// domain ids 190..199, one per test.
#include <gtest/gtest.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/tools/message_value.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "nodes/tools/reflection.hpp"
#include "nodes/tools/topic_tools.hpp"

namespace {

namespace cdds = corvus::dds;
namespace ct = corvus::tools;
namespace msg = corvus::msg;
using namespace std::chrono_literals;

constexpr int kDomainEcho = 190;
constexpr int kDomainTransientLocal = 191;
constexpr int kDomainFieldCsv = 192;
constexpr int kDomainHz = 193;
constexpr int kDomainList = 194;
constexpr int kDomainInfo = 195;
constexpr int kDomainInfoUnknown = 196;

cdds::ParticipantOptions options(const std::string& name, int domain) {
  cdds::ParticipantOptions o;
  o.name = name;
  o.domain_id = domain;
  return o;
}

ct::DiscoveryOptions discovery(int domain) {
  ct::DiscoveryOptions d;
  d.domain_id = domain;
  return d;
}

ct::StopFn stop_after(std::chrono::milliseconds d) {
  const auto until = std::chrono::steady_clock::now() + d;
  return [until] { return std::chrono::steady_clock::now() >= until; };
}

// Publishes `message` every `period` from its own thread until destroyed.
template <class PubSubT>
class Repeater {
 public:
  Repeater(cdds::Writer<PubSubT>& writer, typename PubSubT::type message,
           std::chrono::milliseconds period)
      : thread_([this, &writer, message, period] {
          auto next = std::chrono::steady_clock::now();
          while (!stop_.load()) {
            writer.publish(message);
            next += period;
            std::this_thread::sleep_until(next);
          }
        }) {}
  ~Repeater() {
    stop_.store(true);
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

msg::Clock known_clock() {
  msg::Clock c;
  c.header().step(7);
  c.header().sim_time_ns(1'260'000'000'000);
  c.header().source("sim");
  c.scenario("earth_imaging");
  c.episode_seed(42);
  c.epoch_julian_date(2460000.5);
  c.step_duration_ns(180'000'000'000);
  c.last_step(89);
  c.time_mode(msg::TIME_MODE_LOCKSTEP);
  c.pace_rate(1.0);
  c.episode_done(false);
  return c;
}

const char* const kKnownClockYaml =
    "header:\n"
    "  step: 7\n"
    "  sim_time_ns: 1260000000000\n"
    "  source: sim\n"
    "scenario: earth_imaging\n"
    "episode_seed: 42\n"
    "epoch_julian_date: 2460000.5\n"
    "step_duration_ns: 180000000000\n"
    "last_step: 89\n"
    "time_mode: 0\n"
    "pace_rate: 1.0\n"
    "episode_done: false\n";

// ---- the reflection table cannot drift from the IDL ---------------------------------------------

// Fills every field the table lists with a random value (sequences get 1..3 elements).
struct Filler {
  std::mt19937_64* rng;
  template <class T>
  void operator()(const char*, T& x) const {
    fill(x);
  }
  template <class T>
  void fill(T& x) const {
    if constexpr (ct::Reflected<T>) {
      ct::reflect(x, *this);
    } else if constexpr (ct::is_std_array_v<T>) {
      for (auto& e : x) fill(e);
    } else if constexpr (ct::is_std_vector_v<T>) {
      x.resize(1 + (*rng)() % 3);
      for (auto& e : x) fill(e);
    } else if constexpr (ct::is_fixed_string_v<T>) {
      std::string text = "s";
      text += std::to_string((*rng)() % 100000);
      x = text.c_str();
    } else if constexpr (std::is_same_v<T, bool>) {
      x = ((*rng)() & 1) != 0;
    } else if constexpr (std::is_integral_v<T>) {
      x = static_cast<T>((*rng)());
    } else {
      x = std::uniform_real_distribution<double>(-1e6, 1e6)(*rng);
    }
  }
};

// Serializes the fields the table lists, in its order, as CDR.
struct TableSerializer {
  eprosima::fastcdr::Cdr* cdr;
  template <class T>
  void operator()(const char*, const T& x) const {
    write(x);
  }
  template <class T>
  void write(const T& x) const {
    if constexpr (ct::Reflected<T>) {
      ct::reflect(x, *this);
    } else if constexpr (ct::is_std_array_v<T>) {
      for (const auto& e : x) write(e);
    } else if constexpr (ct::is_std_vector_v<T>) {
      *cdr << static_cast<std::uint32_t>(x.size());
      for (const auto& e : x) write(e);
    } else if constexpr (ct::is_fixed_string_v<T>) {
      *cdr << x.c_str();
    } else {
      *cdr << x;
    }
  }
};

TEST(TopicReflection, EveryTopicTableMatchesTheGeneratedSerializer) {
  std::mt19937_64 rng(2024);
  int types = 0;
  cdds::for_each_topic([&]<class PubSubT>(const cdds::Topic<PubSubT>& topic) {
    ++types;
    PubSubT type;
    for (int round = 0; round < 20; ++round) {
      typename PubSubT::type m;
      Filler{&rng}.fill(m);
      eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
      ASSERT_TRUE(type.serialize(&m, &payload)) << topic.info.name;
      const std::vector<std::uint8_t> generated(payload.data, payload.data + payload.length);

      std::vector<char> buffer(type.m_typeSize);
      eprosima::fastcdr::FastBuffer fb(buffer.data(), buffer.size());
      eprosima::fastcdr::Cdr cdr(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                                 eprosima::fastcdr::Cdr::DDS_CDR);
      cdr.serialize_encapsulation();
      TableSerializer{&cdr}.write(m);
      const std::vector<std::uint8_t> table(buffer.data(),
                                            buffer.data() + cdr.getSerializedDataLength());
      ASSERT_EQ(table, generated) << topic.info.name
                                  << ": nodes/tools/reflection.hpp disagrees with the IDL (a field "
                                  << "missing, extra or out of order)";
    }
  });
  EXPECT_EQ(types, static_cast<int>(cdds::all_topics.size()));
  EXPECT_EQ(ct::message_types().size(), cdds::all_topics.size());
}

// ---- rendering ----------------------------------------------------------------------------------

TEST(TopicFormat, DoublesPrintAsRos2Does) {
  EXPECT_EQ(ct::format_double(1.0), "1.0");
  EXPECT_EQ(ct::format_double(-0.0), "-0.0");
  EXPECT_EQ(ct::format_double(0.1), "0.1");
  EXPECT_EQ(ct::format_double(2460000.5), "2460000.5");
  EXPECT_EQ(ct::format_double(123456789.0), "123456789.0");
  EXPECT_EQ(ct::format_double(1e16), "1e+16");
  EXPECT_EQ(ct::format_double(1.5e-5), "1.5e-05");
  EXPECT_EQ(ct::format_double(0.0001), "0.0001");
  EXPECT_EQ(ct::format_double(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(ct::format_double(6.02214076e23), "6.02214076e+23");
  EXPECT_EQ(ct::format_double(std::nan("")), "nan");
  EXPECT_EQ(ct::format_double(-HUGE_VAL), "-inf");
}

TEST(TopicFormat, YamlOfNestedStructsArraysAndSequences) {
  msg::Measurement m;
  m.header().step(3);
  m.header().source("sim");
  m.valid(msg::MEASURED_LANDMARKS);
  m.position_m({1.0, 2.5, -3.0});
  msg::LandmarkObservation l;
  l.landmark_id(11);
  l.line_of_sight_b({0.0, 0.6, 0.8});
  m.landmarks().push_back(l);
  const std::string yaml = ct::to_yaml(ct::to_value(m));
  EXPECT_NE(yaml.find("header:\n  step: 3\n  sim_time_ns: 0\n  source: sim\nvalid: 32\n"),
            std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("position_m:\n- 1.0\n- 2.5\n- -3.0\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("wheel_speed_rad_s: []\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("landmarks:\n- landmark_id: 11\n  line_of_sight_b:\n  - 0.0\n  - 0.6\n  - "
                      "0.8\nposition_sigma_m: 0.0\n"),
            std::string::npos)
      << yaml;
  // Strings YAML would misread are quoted.
  EXPECT_EQ(ct::yaml_string(""), "''");
  EXPECT_EQ(ct::yaml_string("true"), "'true'");
  EXPECT_EQ(ct::yaml_string("12"), "'12'");
  EXPECT_EQ(ct::yaml_string("it's: odd"), "'it''s: odd'");
  EXPECT_EQ(ct::yaml_string("Boulder"), "Boulder");
}

TEST(TopicFormat, CsvFlattensStructsAndArraysAndKeepsSequencesInOneCell) {
  msg::Request r;
  r.header().step(5);
  r.mode(2);
  r.delta_v_m_s({0.5, 0.0, -0.5});
  r.probabilities({0.25, 0.75});
  r.policy("ppo, v1");
  const ct::Value v = ct::to_value(r);
  const ct::Value schema = ct::to_value(msg::Request{});
  EXPECT_EQ(ct::csv_header(schema),
            "header.step,header.sim_time_ns,header.source,estimate_step,action_kind,mode,"
            "delta_v_m_s.0,delta_v_m_s.1,delta_v_m_s.2,probabilities,value,inference_time_ns,"
            "policy");
  EXPECT_EQ(ct::csv_row(v), "5,0,,0,0,2,0.5,0.0,-0.5,\"[0.25, 0.75]\",0.0,0,\"ppo, v1\"");
}

TEST(TopicFormat, FieldPathsSelectAndExplain) {
  const ct::Value v = ct::to_value(known_clock());
  ASSERT_NE(ct::select_field(v, "header.step"), nullptr);
  EXPECT_EQ(ct::select_field(v, "header.step")->text, "7");
  std::string why;
  EXPECT_EQ(ct::select_field(v, "header.stp", &why), nullptr);
  EXPECT_NE(why.find("header.stp"), std::string::npos) << why;
  EXPECT_NE(why.find("sim_time_ns"), std::string::npos) << why;  // lists what there is
  EXPECT_EQ(ct::select_field(v, "scenario.x", &why), nullptr);
  // Sequences index like arrays; past this message's length is no field.
  msg::Request r;
  r.probabilities({0.25, 0.75});
  const ct::Value request = ct::to_value(r);
  ASSERT_NE(ct::select_field(request, "probabilities.1"), nullptr);
  EXPECT_EQ(ct::select_field(request, "probabilities.1")->text, "0.75");
  EXPECT_EQ(ct::select_field(request, "probabilities.2", &why), nullptr);
  EXPECT_EQ(why, "no field 'probabilities.2' ('probabilities' has 2 elements in this message)");
  // Against the bare schema any index of a sequence passes; a malformed one does not.
  const ct::Value schema = ct::to_value(msg::Request{});
  EXPECT_EQ(ct::field_path_problem(schema, "probabilities.7", false), "");
  EXPECT_EQ(ct::field_path_problem(schema, "probabilities.x", false),
            "no field 'probabilities.x' ('probabilities' is a sequence: expected an index)");
  EXPECT_EQ(ct::field_path_problem(schema, "header.step.x", false),
            "no field 'header.step.x' ('header.step' is not a struct)");
}

TEST(TopicEcho, RefusesUnknownTopicsAndFieldsBeforeTouchingDds) {
  ct::EchoOptions o;
  o.discovery = discovery(kDomainEcho);
  o.topic = "/sim/clok";
  try {
    ct::topic_echo(o, std::cout, stop_after(1ms));
    FAIL() << "unknown topic accepted";
  } catch (const ct::ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown topic '/sim/clok'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("/sim/clock"), std::string::npos);
  }
  o.topic = "/sim/clock";
  o.field = "header.nope";
  try {
    ct::topic_echo(o, std::cout, stop_after(1ms));
    FAIL() << "unknown field accepted";
  } catch (const ct::ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("--field header.nope"), std::string::npos) << e.what();
  }
  ct::HzOptions h;
  h.topic = "sim/clock";
  EXPECT_THROW(ct::topic_hz(h, std::cout, stop_after(1ms)), ct::ArgumentError);
  h.topic = "/sim/clock";
  h.window = 0;
  EXPECT_THROW(ct::topic_hz(h, std::cout, stop_after(1ms)), ct::ArgumentError);
}

// ---- echo over DDS ------------------------------------------------------------------------------

TEST(TopicEcho, PrintsAKnownMessageAsYamlThenSeparator) {
  cdds::Participant pub(options("echo_pub", kDomainEcho));
  cdds::Writer writer(pub, cdds::topics::sim_clock);
  Repeater<msg::ClockPubSubType> repeat(writer, known_clock(), 50ms);

  ct::EchoOptions o;
  o.discovery = discovery(kDomainEcho);
  o.topic = "/sim/clock";
  o.max_messages = 1;  // --once
  std::ostringstream out;
  EXPECT_EQ(ct::topic_echo(o, out, stop_after(8s)), 1u);
  EXPECT_EQ(out.str(), std::string(kKnownClockYaml) + "---\n");
}

TEST(TopicEcho, TransientLocalCommandReachesALateEcho) {
  cdds::Participant pub(options("shield", kDomainTransientLocal));
  cdds::Writer writer(pub, cdds::topics::shield_command);
  msg::Command c;
  c.header().step(12);
  c.mode(3);
  c.shield_state_name("charged");
  ASSERT_TRUE(writer.publish(c));  // once, before echo exists

  ct::EchoOptions o;
  o.discovery = discovery(kDomainTransientLocal);
  o.topic = "/shield/command";
  o.max_messages = 1;
  std::ostringstream out;
  EXPECT_EQ(ct::topic_echo(o, out, stop_after(8s)), 1u);
  EXPECT_NE(out.str().find("  step: 12\n"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\nmode: 3\n"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("\nshield_state_name: charged\n"), std::string::npos) << out.str();
}

TEST(TopicEcho, FieldAndCsv) {
  cdds::Participant pub(options("echo_pub", kDomainFieldCsv));
  cdds::Writer writer(pub, cdds::topics::sim_clock);
  Repeater<msg::ClockPubSubType> repeat(writer, known_clock(), 40ms);

  ct::EchoOptions o;
  o.discovery = discovery(kDomainFieldCsv);
  o.topic = "/sim/clock";
  o.field = "header.step";
  o.max_messages = 2;
  std::ostringstream field;
  EXPECT_EQ(ct::topic_echo(o, field, stop_after(8s)), 2u);
  EXPECT_EQ(field.str(), "7\n---\n7\n---\n");

  o.field = "header";
  o.max_messages = 1;
  std::ostringstream nested;
  EXPECT_EQ(ct::topic_echo(o, nested, stop_after(8s)), 1u);
  EXPECT_EQ(nested.str(), "step: 7\nsim_time_ns: 1260000000000\nsource: sim\n---\n");

  o.field.clear();
  o.csv = true;
  o.max_messages = 3;
  std::ostringstream csv;
  EXPECT_EQ(ct::topic_echo(o, csv, stop_after(8s)), 3u);
  const std::string row =
      "7,1260000000000,sim,earth_imaging,42,2460000.5,180000000000,89,0,1.0,false\n";
  EXPECT_EQ(csv.str(),
            "header.step,header.sim_time_ns,header.source,scenario,episode_seed,epoch_julian_date,"
            "step_duration_ns,last_step,time_mode,pace_rate,episode_done\n" +
                row + row + row);
}

// ---- hz -----------------------------------------------------------------------------------------

TEST(TopicHz, StatisticsOfKnownIntervals) {
  const ct::HzStats s = ct::hz_stats({0, 50'000'000, 100'000'000, 160'000'000, 200'000'000});
  EXPECT_NEAR(s.rate, 20.0, 1e-9);
  EXPECT_NEAR(s.min_s, 0.04, 1e-12);
  EXPECT_NEAR(s.max_s, 0.06, 1e-12);
  EXPECT_EQ(s.window, 5u);
  EXPECT_EQ(ct::format_hz(s),
            "average rate: 20.000\n\tmin: 0.040s max: 0.060s std dev: 0.00707s "
            "window: 5\n");
}

TEST(TopicHz, TwentyHertzPublisherWithinFifteenPercent) {
  cdds::Participant pub(options("hz_pub", kDomainHz));
  cdds::Writer writer(pub, cdds::topics::sim_clock);
  Repeater<msg::ClockPubSubType> repeat(writer, known_clock(), 50ms);

  ct::HzOptions o;
  o.discovery = discovery(kDomainHz);
  o.topic = "/sim/clock";
  std::ostringstream out;
  const std::uint64_t reports = ct::topic_hz(o, out, stop_after(3500ms));
  ASSERT_GE(reports, 2u) << out.str();
  // The last report covers every message since the reader matched.
  const std::string text = out.str();
  const std::size_t at = text.rfind("average rate: ");
  ASSERT_NE(at, std::string::npos) << text;
  const double rate = std::strtod(text.c_str() + at + 14, nullptr);
  EXPECT_GT(rate, 20.0 * 0.85) << text;
  EXPECT_LT(rate, 20.0 * 1.15) << text;
  EXPECT_NE(text.find("\tmin: "), std::string::npos) << text;
  EXPECT_NE(text.find("s std dev: "), std::string::npos) << text;
  EXPECT_NE(text.find("s window: "), std::string::npos) << text;
}

// ---- list / info --------------------------------------------------------------------------------

TEST(TopicList, ShowsEveryTopicWithItsType) {
  cdds::Participant pub(options("sim", kDomainList));
  cdds::Writer clock(pub, cdds::topics::sim_clock);
  cdds::Writer heartbeat(pub, cdds::topics::health_heartbeat);
  cdds::Participant sub(options("executive", kDomainList));
  cdds::Reader config(sub, cdds::topics::fsw_config);

  ct::ListOptions lo;
  lo.discovery = discovery(kDomainList);
  std::ostringstream names;
  ct::topic_list(lo, names);
  EXPECT_EQ(names.str(), "/fsw/config\n/health/heartbeat\n/sim/clock\n");
  lo.show_types = true;
  std::ostringstream typed;
  ct::topic_list(lo, typed);
  EXPECT_EQ(typed.str(),
            "/fsw/config [corvus/msg/FswConfig]\n/health/heartbeat [corvus/msg/Heartbeat]\n"
            "/sim/clock [corvus/msg/Clock]\n");
}

TEST(TopicInfo, CountsAndVerboseQos) {
  cdds::Participant pub(options("sim", kDomainInfo));
  cdds::Writer clock(pub, cdds::topics::sim_clock);
  cdds::Writer heartbeat(pub, cdds::topics::health_heartbeat);
  cdds::Participant sub(options("executive", kDomainInfo));
  cdds::Reader clock_reader(sub, cdds::topics::sim_clock);

  ct::InfoOptions io;
  io.discovery = discovery(kDomainInfo);
  io.topic = "/sim/clock";
  std::ostringstream info;
  ct::topic_info(io, info);
  EXPECT_EQ(info.str(), "Type: corvus/msg/Clock\nPublisher count: 1\nSubscription count: 1\n");

  io.topic = "/health/heartbeat";
  io.verbose = true;
  std::ostringstream verbose;
  ct::topic_info(io, verbose);
  const std::string v = verbose.str();
  EXPECT_EQ(v.rfind("Type: corvus/msg/Heartbeat\n\nPublisher count: 1\n\nNode name: sim\n"
                    "Node namespace: /\nTopic type: corvus/msg/Heartbeat\n"
                    "Endpoint type: PUBLISHER\nGID: ",
                    0),
            0u)
      << v;
  EXPECT_NE(v.find("QoS profile:\n  Reliability: RELIABLE\n  History (Depth): UNKNOWN\n"
                   "  Durability: VOLATILE\n  Lifespan: Infinite\n"
                   "  Deadline: 1000000000 nanoseconds\n  Liveliness: AUTOMATIC\n"
                   "  Liveliness lease duration: 1000000000 nanoseconds\n\n"
                   "Subscription count: 0\n\n"),
            std::string::npos)
      << v;
}

TEST(TopicInfo, UnknownTopicIsOneClearError) {
  ct::InfoOptions io;
  io.discovery = discovery(kDomainInfoUnknown);
  io.discovery.spin_time = 500ms;  // nothing runs on this domain
  io.topic = "/no/such/topic";
  try {
    std::ostringstream out;
    ct::topic_info(io, out);
    FAIL() << "unknown topic accepted";
  } catch (const ct::ArgumentError& e) {
    EXPECT_EQ(std::string(e.what()),
              "unknown topic '/no/such/topic': not a corvus topic and not seen on domain " +
                  std::to_string(kDomainInfoUnknown));
  }
  io.topic = "no-slash";
  EXPECT_THROW(
      {
        std::ostringstream out;
        ct::topic_info(io, out);
      },
      ct::ArgumentError);
}

}  // namespace
