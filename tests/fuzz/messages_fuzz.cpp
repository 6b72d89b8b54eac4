// Fuzz harness: every message deserialiser of the topic table (nodes/dds/topics.hpp), then the
// scenario checks of nodes/step/*_messages.hpp on whatever decodes, then the conversions the
// nodes apply to a message that passed its check. The input's first byte picks the topic (mod
// 14), the rest is the serialized payload (encapsulation header included), as a reader receives
// it.
//
// Documented refusals: the generated PubSubType::deserialize returns false for a truncated
// payload and lets fastcdr's exceptions (eprosima::fastcdr::exception::Exception: BadParam for a
// boolean byte other than 0/1) escape; detail::CheckedPubSubType, what every corvus reader
// registers, must turn both into `false` and agree with it. The checks return a reason, never
// throw. Nothing else is caught: std::bad_alloc from a length field would be a finding.
#include <fastcdr/exceptions/Exception.h>

#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/ground/ground_components.hpp"
#include "nodes/step/earth_imaging_messages.hpp"
#include "nodes/step/low_thrust_messages.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "tests/fuzz/fuzz_target.hpp"

namespace {
namespace g = corvus::graph;
namespace m = corvus::msg;

// The checks (and, for a message that passes, the conversions) the nodes apply.
void check(const m::Clock& x) { (void)g::check_clock(x); }
void check(const m::Measurement& x) {
  (void)g::check_measurement(x);
  (void)g::check_low_thrust_measurement(x);
  if (!g::check_small_body_measurement(x)) {
    (void)g::measured_hill_state(x);
    (void)g::propagated_hill_state(x);
    (void)g::propagated_transition(x);
  }
}
void check(const m::Resources& x) {
  (void)g::check_resources(x);
  (void)g::check_low_thrust_resources(x);
  (void)g::check_small_body_resources(x);
}
void check(const m::Science& x) {
  (void)g::check_science(x);
  (void)g::check_small_body_science(x);
}
void check(const m::Truth& x) {
  (void)g::check_truth(x);
  if (!g::check_small_body_truth(x)) (void)g::truth_hill_state(x);
}
void check(const m::Estimate& x) {
  if (!g::check_estimate(x)) (void)g::earth_imaging_observation_inputs(x);
  (void)g::check_low_thrust_estimate(x);
  if (!g::check_small_body_estimate(x)) {
    (void)g::estimate_hill_state(x);
    (void)g::estimate_covariance_diagonal(x);
  }
}
void check(const m::Request& x) {
  (void)g::check_request(x);
  (void)g::check_low_thrust_request(x);
  for (int actions : {12, 13}) (void)g::check_small_body_request(x, actions);
}
void check(const m::Command& x) {
  (void)g::check_command(x);
  (void)g::check_low_thrust_command(x);
  for (int actions : {12, 13}) (void)g::check_small_body_command(x, actions);
}
void check(const m::ShieldEvent&) {}  // logged and recorded, never acted on
void check(const m::FswConfig& x) {
  if (!g::check_config(x)) (void)g::to_configuration(x, 60.0);
  (void)g::check_low_thrust_config(x);
  for (int actions : {12, 13})
    if (!g::check_small_body_config(x, actions)) (void)g::to_small_body_configuration(x);
}
void check(const m::Schedule& x) {
  if (!g::check_small_body_schedule(x)) (void)g::schedule_windows(x);
}
void check(const m::Outage& x) { (void)corvus::ground::SmallBodyGroundComponent::check_outage(x); }
void check(const m::ThrusterFault& x) {
  if (!g::check_thruster_fault(x)) (void)g::missed_thrust_of(x);
}
void check(const m::Heartbeat&) {}  // the liveliness monitor reads the source and the counter only

template <class Topic>
void decode(const Topic& topic, const std::uint8_t* data, std::size_t size) {
  using PubSub = typename Topic::PubSubType;
  using Message = typename Topic::Message;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);

  PubSub plain;
  Message raw;
  bool decoded = false;
  try {
    decoded = plain.deserialize(&payload, &raw);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    decoded = false;  // fastcdr's refusal, documented in typed_endpoint.hpp
  }
  corvus::dds::detail::CheckedPubSubType<PubSub> checked;
  Message message;
  if (checked.deserialize(&payload, &message) != decoded)
    throw corvus::fuzz::InvariantBroken("CheckedPubSubType disagrees with the generated type");
  static const bool verbose = std::getenv("CORVUS_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s: %s\n", topic.info.name.data(), decoded ? "decoded" : "refused");
  if (!decoded) return;
  check(message);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned pick = data[0] % corvus::dds::all_topics.size();
  unsigned i = 0;
  corvus::dds::for_each_topic([&](const auto& topic) {
    if (i++ == pick) decode(topic, data + 1, size - 1);
  });
  return 0;
}
