#include "nodes/dds/qos.hpp"

#include <limits>

#include "nodes/dds/status.hpp"

namespace corvus::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

std::string_view qos_kind_name(QosKind kind) {
  switch (kind) {
    case QosKind::command:
      return "command";
    case QosKind::configuration:
      return "configuration";
    case QosKind::event:
      return "event";
    case QosKind::state_stream:
      return "state_stream";
    case QosKind::telemetry:
      return "telemetry";
    case QosKind::heartbeat:
      return "heartbeat";
  }
  return "unknown";
}

QosSpec qos_spec(QosKind kind) {
  QosSpec s;
  switch (kind) {
    case QosKind::command:
    case QosKind::configuration:
      s.reliable = true;
      s.transient_local = true;
      s.depth = 1;
      break;
    case QosKind::event:
      s.reliable = true;
      s.transient_local = true;
      s.depth = 32;
      break;
    case QosKind::state_stream:
      s.reliable = true;
      s.transient_local = false;
      // A RELIABLE KEEP_LAST writer drops a sample a matched reader has not acknowledged once its
      // history is full. A lockstep graph publishes a step about every millisecond, and a slow
      // reader (the recorder of `corvus launch --record` writing SQLite, on a loaded 2-core
      // machine) can lag it by tens of steps: 256 steps of slack.
      s.depth = 256;
      break;
    case QosKind::telemetry:
      s.reliable = false;
      s.transient_local = false;
      s.depth = 1;
      break;
    case QosKind::heartbeat:
      s.reliable = true;
      s.transient_local = false;
      s.depth = 1;
      s.deadline = kHeartbeatDeadline;
      s.liveliness_lease = kHeartbeatLease;
      break;
  }
  return s;
}

QosSpec resolve_qos(QosKind kind, const QosOverrides& o) {
  QosSpec s = qos_spec(kind);
  if (o.reliable) s.reliable = *o.reliable;
  if (o.depth) s.depth = *o.depth;
  if (o.deadline) s.deadline = *o.deadline;
  if (o.liveliness_lease) s.liveliness_lease = *o.liveliness_lease;
  if (o.data_sharing) s.data_sharing = *o.data_sharing;
  if (s.depth < 1 || s.depth > kMaxDepth) {
    throw DdsError("QoS " + std::string(qos_kind_name(kind)) + ": history depth " +
                   std::to_string(s.depth) + " outside 1.." + std::to_string(kMaxDepth));
  }
  if (s.deadline.count() < 0 || s.liveliness_lease.count() < 0) {
    throw DdsError("QoS " + std::string(qos_kind_name(kind)) + ": negative duration");
  }
  return s;
}

namespace {

Duration_t to_duration(std::chrono::nanoseconds d) {
  if (d.count() <= 0) return eprosima::fastrtps::c_TimeInfinite;
  const auto secs = d.count() / 1'000'000'000;
  const auto nsecs = d.count() % 1'000'000'000;
  if (secs >= std::numeric_limits<std::int32_t>::max()) return eprosima::fastrtps::c_TimeInfinite;
  return Duration_t(static_cast<std::int32_t>(secs), static_cast<std::uint32_t>(nsecs));
}

// The policies both ends share, on either QoS class.
template <class Qos>
void apply_common(const QosSpec& s, Qos& q) {
  q.reliability().kind =
      s.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      s.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = s.depth;
  q.deadline().period = to_duration(s.deadline);
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = to_duration(s.liveliness_lease);
  if (s.data_sharing) {
    q.data_sharing().automatic();
  } else {
    q.data_sharing().off();
  }
}

}  // namespace

fdds::DataWriterQos writer_qos(const QosSpec& s) {
  fdds::DataWriterQos q;
  apply_common(s, q);
  // How often the participant asserts the liveliness of its AUTOMATIC writers: a quarter of the
  // lease, so one lost announcement never expires it.
  q.liveliness().announcement_period = s.liveliness_lease.count() > 0
                                           ? to_duration(s.liveliness_lease / 4)
                                           : eprosima::fastrtps::c_TimeInfinite;
  q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // A sample sent to a reader that has not yet matched this writer (discovery is asymmetric: the
  // writer can see the reader first) is dropped there and resent once the reader NACKs it after
  // the writer's next heartbeat. Fast DDS's default heartbeat period is 3 s, longer than a node's
  // command deadline: a step-0 sample caught by that start-up race put a lockstep graph in safe
  // mode under load. 50 ms bounds the resend well under every deadline.
  if (s.reliable) q.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 50'000'000);
  return q;
}

fdds::DataReaderQos reader_qos(const QosSpec& s) {
  fdds::DataReaderQos q;
  apply_common(s, q);
  return q;
}

namespace {

std::string duration_text(std::chrono::nanoseconds d) {
  using namespace std::chrono;
  if (d % seconds(1) == nanoseconds(0))
    return std::to_string(duration_cast<seconds>(d).count()) + "s";
  if (d % milliseconds(1) == nanoseconds(0)) {
    return std::to_string(duration_cast<milliseconds>(d).count()) + "ms";
  }
  return std::to_string(d.count()) + "ns";
}

}  // namespace

std::string describe(const QosSpec& s) {
  std::string out = s.reliable ? "RELIABLE" : "BEST_EFFORT";
  out += s.transient_local ? " TRANSIENT_LOCAL" : " VOLATILE";
  out += " KEEP_LAST " + std::to_string(s.depth);
  if (s.deadline.count() > 0) out += " DEADLINE " + duration_text(s.deadline);
  if (s.liveliness_lease.count() > 0) out += " LIVELINESS " + duration_text(s.liveliness_lease);
  if (s.data_sharing) out += " DATA_SHARING";
  return out;
}

}  // namespace corvus::dds
