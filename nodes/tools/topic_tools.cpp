#include "nodes/tools/topic_tools.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "nodes/dds/topics.hpp"
#include "nodes/tools/graph.hpp"
#include "nodes/tools/raw_endpoint.hpp"

namespace corvus::tools {

namespace {

constexpr auto kPoll = std::chrono::milliseconds(50);

void check_topic_name(const std::string& topic) {
  if (topic.size() < 2 || topic.front() != '/') {
    throw ArgumentError("topic '" + topic + "': expected a ROS 2 style name such as /sim/clock");
  }
}

void check_discovery(const DiscoveryOptions& d) {
  if (d.spin_time.count() <= 0) throw ArgumentError("--spin-time must be positive");
  if (d.domain_id && (*d.domain_id < 0 || *d.domain_id > dds::kMaxDomainId)) {
    throw ArgumentError("--domain-id " + std::to_string(*d.domain_id) + ": expected 0.." +
                        std::to_string(dds::kMaxDomainId));
  }
}

std::string duration_text(std::chrono::nanoseconds d) {
  return d.count() <= 0 ? "Infinite" : std::to_string(d.count()) + " nanoseconds";
}

std::string liveliness_text(Endpoint::Liveliness l) {
  switch (l) {
    case Endpoint::Liveliness::automatic:
      return "AUTOMATIC";
    case Endpoint::Liveliness::manual_by_participant:
      return "MANUAL_BY_PARTICIPANT";
    case Endpoint::Liveliness::manual_by_topic:
      return "MANUAL_BY_TOPIC";
  }
  return "UNKNOWN";
}

// A bounded queue of received samples, filled on Fast DDS threads, drained by the tool's thread.
class SampleQueue {
 public:
  void push(RawSample&& s) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(s));
    }
    cv_.notify_one();
  }
  bool pop(RawSample& out, std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [&] { return !queue_.empty(); })) return false;
    out = std::move(queue_.front());
    queue_.pop_front();
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<RawSample> queue_;
};

// Lets discovery run for `duration`, or until stop().
void listen(std::chrono::nanoseconds duration, const StopFn& stop) {
  const auto until = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < until && !(stop && stop())) {
    std::this_thread::sleep_for(
        std::min<std::chrono::nanoseconds>(kPoll, until - std::chrono::steady_clock::now()));
  }
}

// Waits for the topic's first writer (printing a notice once), then lets the other writers'
// announcements arrive, and returns the writers known by then. Nullopt if stopped first.
std::optional<std::vector<Endpoint>> await_writers(const Graph& graph, const dds::TopicInfo& topic,
                                                   std::ostream* log, const StopFn& stop) {
  const std::string wire(topic.wire_name);
  // Discovery of a running writer can take up to its participant's announcement period (2 s).
  if (!graph.wait_for_writer(wire, std::chrono::milliseconds(3000), stop)) {
    if (stop && stop()) return std::nullopt;
    if (log != nullptr) {
      *log << "WARNING: topic [" << topic.name << "] does not appear to be published yet"
           << std::endl;
    }
    while (!graph.wait_for_writer(wire, std::chrono::hours(24), stop)) {
      if (stop && stop()) return std::nullopt;
    }
  }
  graph.settle(std::chrono::milliseconds(100), std::chrono::milliseconds(100),
               std::chrono::milliseconds(500));
  std::vector<Endpoint> writers = graph.writers(wire);
  for (const Endpoint& w : writers) {
    if (w.type_name != topic.type_name && log != nullptr) {
      *log << "WARNING: topic [" << topic.name << "] is published with type "
           << ros_type_name(w.type_name) << " by " << (w.node.empty() ? w.gid : w.node) << ", not "
           << ros_type_name(topic.type_name) << std::endl;
    }
  }
  return writers;
}

}  // namespace

// ---- list / info --------------------------------------------------------------------------------

void topic_list(const ListOptions& options, std::ostream& out, const StopFn& stop) {
  check_discovery(options.discovery);
  Graph graph(options.discovery.domain_id, options.discovery.node_name);
  listen(options.discovery.spin_time, stop);
  for (const TopicSummary& t : graph.topics()) {
    out << t.name;
    if (options.show_types) {
      out << " [";
      for (std::size_t i = 0; i < t.types.size(); ++i) {
        out << (i > 0 ? ", " : "") << ros_type_name(t.types[i]);
      }
      out << "]";
    }
    out << "\n";
  }
  out.flush();
}

void topic_info(const InfoOptions& options, std::ostream& out, const StopFn& stop) {
  check_discovery(options.discovery);
  check_topic_name(options.topic);
  const std::string wire = dds::to_wire_name(options.topic);
  Graph graph(options.discovery.domain_id, options.discovery.node_name);
  listen(options.discovery.spin_time, stop);
  const std::vector<Endpoint> endpoints = graph.endpoints(wire);
  const dds::TopicInfo* table = dds::find_topic(options.topic);
  if (endpoints.empty() && table == nullptr) {
    throw ArgumentError("unknown topic '" + options.topic +
                        "': not a corvus topic and not seen on domain " +
                        std::to_string(graph.participant().domain_id()));
  }
  std::vector<std::string> types;
  for (const Endpoint& e : endpoints) {
    const std::string t = ros_type_name(e.type_name);
    if (std::find(types.begin(), types.end(), t) == types.end()) types.push_back(t);
  }
  if (types.empty()) types.push_back(ros_type_name(table->type_name));
  std::string type_line;
  for (const std::string& t : types) type_line += (type_line.empty() ? "" : ", ") + t;

  const auto count = [&](Endpoint::Kind k) {
    return std::count_if(endpoints.begin(), endpoints.end(),
                         [k](const Endpoint& e) { return e.kind == k; });
  };
  const std::string sep = options.verbose ? "\n" : "";
  out << "Type: " << type_line << "\n" << sep;
  for (const Endpoint::Kind kind : {Endpoint::Kind::publisher, Endpoint::Kind::subscription}) {
    const bool pub = kind == Endpoint::Kind::publisher;
    out << (pub ? "Publisher count: " : "Subscription count: ") << count(kind) << "\n" << sep;
    if (!options.verbose) continue;
    for (const Endpoint& e : endpoints) {
      if (e.kind != kind) continue;
      out << "Node name: " << (e.node.empty() ? "_NODE_NAME_UNKNOWN_" : e.node) << "\n"
          << "Node namespace: /\n"
          << "Topic type: " << ros_type_name(e.type_name) << "\n"
          << "Endpoint type: " << (pub ? "PUBLISHER" : "SUBSCRIPTION") << "\n"
          << "GID: " << e.gid << "\n"
          << "QoS profile:\n"
          << "  Reliability: " << (e.reliable ? "RELIABLE" : "BEST_EFFORT")
          << "\n"
          // History is not part of what DDS discovery announces.
          << "  History (Depth): UNKNOWN\n"
          << "  Durability: " << (e.transient_local ? "TRANSIENT_LOCAL" : "VOLATILE") << "\n"
          << "  Lifespan: " << duration_text(e.lifespan) << "\n"
          << "  Deadline: " << duration_text(e.deadline) << "\n"
          << "  Liveliness: " << liveliness_text(e.liveliness) << "\n"
          << "  Liveliness lease duration: " << duration_text(e.liveliness_lease) << "\n\n";
    }
  }
  out.flush();
}

// ---- echo ---------------------------------------------------------------------------------------

std::uint64_t topic_echo(const EchoOptions& options, std::ostream& out, const StopFn& stop) {
  check_discovery(options.discovery);
  check_topic_name(options.topic);
  const MessageType& type = require_message_type(options.topic);
  const Value schema = type.schema();
  if (!options.field.empty()) {
    // Against the bare schema an index into a sequence cannot be checked (its length is each
    // message's); a message whose sequence is shorter prints nothing.
    const std::string why = field_path_problem(schema, options.field, false);
    if (!why.empty()) {
      throw ArgumentError("--field " + options.field + ": " + ros_type_name(type.topic->type_name) +
                          " has " + why);
    }
  }
  if (options.depth < 1 || options.depth > dds::kMaxDepth) {
    throw ArgumentError("echo: history depth " + std::to_string(options.depth) + " outside 1.." +
                        std::to_string(dds::kMaxDepth));
  }

  Graph graph(options.discovery.domain_id, options.discovery.node_name);
  const auto writers = await_writers(graph, *type.topic, options.log, stop);
  if (!writers) return 0;
  SampleQueue queue;
  RawReader reader(graph.participant(), type,
                   reader_qos_matching(*writers, type.topic->qos, options.depth),
                   [&queue](RawSample&& s) { queue.push(std::move(s)); });

  std::uint64_t printed = 0;
  RawSample sample;
  while (options.max_messages == 0 || printed < options.max_messages) {
    if (!queue.pop(sample, kPoll)) {
      if (stop && stop()) break;
      continue;
    }
    Value message;
    try {
      message = type.decode(sample.bytes);
    } catch (const ToolError& e) {
      if (options.log != nullptr) *options.log << "corvus topic echo: " << e.what() << std::endl;
      continue;
    }
    const Value* v = options.field.empty() ? &message : select_field(message, options.field);
    if (v == nullptr) continue;  // an index beyond this message's sequence
    if (options.csv) {
      if (printed == 0) out << csv_header(*v, options.field) << "\n";
      out << csv_row(*v) << "\n";
    } else {
      out << to_yaml(*v) << "---\n";
    }
    out.flush();
    ++printed;
  }
  return printed;
}

// ---- hz -----------------------------------------------------------------------------------------

HzStats hz_stats(const std::vector<std::int64_t>& times_ns) {
  HzStats s;
  if (times_ns.size() < 2) return s;
  std::vector<double> intervals;
  intervals.reserve(times_ns.size() - 1);
  for (std::size_t i = 1; i < times_ns.size(); ++i) {
    intervals.push_back(static_cast<double>(times_ns[i] - times_ns[i - 1]) * 1e-9);
  }
  double sum = 0;
  for (double d : intervals) sum += d;
  const double n = static_cast<double>(intervals.size());
  const double mean = sum / n;
  double var = 0;
  for (double d : intervals) var += (d - mean) * (d - mean);
  s.rate = mean > 0 ? 1.0 / mean : 0.0;
  s.min_s = *std::min_element(intervals.begin(), intervals.end());
  s.max_s = *std::max_element(intervals.begin(), intervals.end());
  s.std_dev_s = std::sqrt(var / n);
  s.window = intervals.size() + 1;
  return s;
}

std::string format_hz(const HzStats& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %zu\n", s.rate,
                s.min_s, s.max_s, s.std_dev_s, s.window);
  return buf;
}

std::uint64_t topic_hz(const HzOptions& options, std::ostream& out, const StopFn& stop) {
  check_discovery(options.discovery);
  check_topic_name(options.topic);
  const MessageType& type = require_message_type(options.topic);
  if (options.window < 1)
    throw ArgumentError("--window " + std::to_string(options.window) + ": expected at least 1");
  if (options.report_period.count() <= 0) throw ArgumentError("hz: report period must be positive");

  Graph graph(options.discovery.domain_id, options.discovery.node_name);
  const auto writers = await_writers(graph, *type.topic, options.log, stop);
  if (!writers) return 0;

  std::mutex mutex;
  std::deque<std::int64_t> times;  // reception times, oldest first
  std::uint64_t received = 0;
  RawReader reader(graph.participant(), type, reader_qos_matching(*writers, type.topic->qos, 100),
                   [&](RawSample&& s) {
                     std::lock_guard lock(mutex);
                     times.push_back(s.reception_ns);
                     while (times.size() > options.window + 1) times.pop_front();
                     ++received;
                   });

  std::uint64_t reports = 0;
  std::uint64_t reported_at = 0;
  auto next = std::chrono::steady_clock::now() + options.report_period;
  while (!(stop && stop())) {
    std::this_thread::sleep_for(
        std::min<std::chrono::nanoseconds>(kPoll, next - std::chrono::steady_clock::now()));
    if (std::chrono::steady_clock::now() < next) continue;
    next += options.report_period;
    std::vector<std::int64_t> snapshot;
    std::uint64_t count = 0;
    {
      std::lock_guard lock(mutex);
      snapshot.assign(times.begin(), times.end());
      count = received;
    }
    if (count < 2) continue;  // nothing to report before the second message
    if (count == reported_at) {
      out << "no new messages\n" << std::flush;
      continue;
    }
    reported_at = count;
    std::sort(snapshot.begin(), snapshot.end());
    out << format_hz(hz_stats(snapshot)) << std::flush;
    ++reports;
  }
  return reports;
}

}  // namespace corvus::tools
