// A reader of the node graph survives any byte string (issue 18): a sample whose CDR is valid
// except one boolean byte of 2 (the generated deserializer throws on it), a truncated sample and
// random bytes are each refused and counted, and the next well-formed sample is delivered with its
// values. The bad payloads come from a raw writer (nodes/tools/raw_endpoint: bytes published as
// they are), the reader is the typed cdds::Reader every node reads through.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "corvus/msg/faultPubSubTypes.h"
#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/tools/raw_endpoint.hpp"

namespace {

using namespace std::chrono_literals;
namespace msg = corvus::msg;
namespace cdds = corvus::dds;
namespace tools = corvus::tools;
constexpr int kDomain = 207;

std::vector<std::uint8_t> serialize(msg::ThrusterFault m) {
  msg::ThrusterFaultPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

msg::ThrusterFault fault(bool cancelled, std::uint32_t id) {
  msg::ThrusterFault m;
  m.header().source() = "rogue";
  m.fault_id(id);
  m.start_step(4);
  m.steps(2);
  m.cancelled(cancelled);
  m.reason() = "test";
  return m;
}

TEST(DdsMalformedSamples, AReaderRefusesUndecodableBytesAndTakesTheNextSample) {
  cdds::ParticipantOptions wo;
  wo.name = "rogue_writer";
  wo.domain_id = kDomain;
  cdds::Participant writer_p(wo);
  cdds::ParticipantOptions ro;
  ro.name = "victim_reader";
  ro.domain_id = kDomain;
  cdds::Participant reader_p(ro);

  const tools::MessageType& type = tools::require_message_type("/fault/thruster");
  tools::RawWriter raw(writer_p, type, cdds::resolve_qos(cdds::topics::fault_thruster.info.qos));
  cdds::Reader reader(reader_p, cdds::topics::fault_thruster);
  ASSERT_TRUE(raw.wait_for_readers(1, 10s));
  ASSERT_TRUE(reader.wait_for_writers(1, 10s));

  // The boolean `cancelled`: the one byte that differs between false and true; 2 is neither.
  const std::vector<std::uint8_t> off = serialize(fault(false, 5));
  const std::vector<std::uint8_t> on = serialize(fault(true, 5));
  ASSERT_EQ(off.size(), on.size());
  std::vector<std::uint8_t> bad_bool = off;
  int differing = 0;
  for (std::size_t i = 0; i < off.size(); ++i) {
    if (off[i] != on[i]) {
      ++differing;
      bad_bool[i] = 2;
    }
  }
  ASSERT_EQ(differing, 1);
  const std::vector<std::uint8_t> truncated(off.begin(), off.begin() + 10);
  std::vector<std::uint8_t> noise(off.size());
  std::uint32_t x = 12345;
  for (auto& b : noise) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  noise[0] = 0;  // a CDR_LE encapsulation, so the body is what fails
  noise[1] = 1;

  const std::uint64_t refused_before = reader.undecodable_samples();
  for (const std::vector<std::uint8_t>* bytes :
       std::initializer_list<const std::vector<std::uint8_t>*>{&bad_bool, &truncated, &noise})
    ASSERT_TRUE(raw.publish(*bytes));
  ASSERT_TRUE(raw.publish(serialize(fault(false, 9))));
  ASSERT_TRUE(raw.wait_for_acknowledgments(10s));

  msg::ThrusterFault got;
  std::vector<std::uint32_t> ids;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (ids.empty() && std::chrono::steady_clock::now() < until) {
    (void)reader.wait_for_data(100ms);
    while (reader.take(got)) ids.push_back(got.fault_id());
  }
  ASSERT_EQ(ids.size(), 1u);  // only the well-formed sample
  EXPECT_EQ(ids[0], 9u);
  EXPECT_EQ(got.start_step(), 4);
  EXPECT_EQ(got.steps(), 2);
  EXPECT_FALSE(got.cancelled());
  EXPECT_GE(reader.undecodable_samples() - refused_before, 2u);  // the bool and the truncation
  EXPECT_FALSE(reader.last_undecodable_reason().empty());
}

}  // namespace
