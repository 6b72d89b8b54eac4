// `corvus bag play` (bag.hpp): play_bag, republishing a bag with its recorded timing.
#include "nodes/tools/bag.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <thread>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/raw_endpoint.hpp"

namespace corvus::tools {

namespace fs = std::filesystem;

using detail::check_domain;
using detail::kPoll;

PlaySummary play_bag(const PlayOptions& options, const StopFn& stop) {
  check_domain(options.domain_id);
  if (!std::isfinite(options.rate) || options.rate <= 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", options.rate);
    throw ArgumentError(std::string("--rate ") + buf + ": must be a positive number");
  }
  const BagSummary bag = read_bag(options.bag);
  for (const BagTopic& t : bag.topics) {
    const MessageType* type = find_message_type(t.name);
    if (type == nullptr) {
      throw ArgumentError("bag '" + options.bag + "': topic " + t.name + " is not a corvus topic");
    }
    if (ros_type_name(type->topic->type_name) != t.type) {
      throw ArgumentError("bag '" + options.bag + "': topic " + t.name + " has type " + t.type +
                          ", corvus's " + t.name + " is " + ros_type_name(type->topic->type_name));
    }
    if (t.serialization_format != "cdr") {
      throw ArgumentError("bag '" + options.bag + "': topic " + t.name + " is serialized as " +
                          t.serialization_format + ", not cdr");
    }
  }

  // Every payload decodes before anything is published: a bag that holds one that does not (a
  // corrupted file, a foreign writer's bytes) is refused whole, naming the message.
  for (const std::string& f : bag.files) {
    std::map<std::string, std::uint64_t> index;  // per topic, in play order
    detail::for_each_stored_message(
        (fs::path(options.bag) / f).string(), "", std::numeric_limits<std::int64_t>::max(),
        [&](std::int64_t, const std::string& topic, std::int64_t,
            const std::vector<std::uint8_t>& payload) {
          const MessageType* type = find_message_type(topic);
          if (type == nullptr)
            throw ArgumentError("bag '" + options.bag + "' (" + f + "): a message of topic " +
                                topic + ", which the bag's topics do not list");
          const std::uint64_t i = index[topic]++;
          try {
            (void)type->decode(payload);
          } catch (const ToolError& e) {
            throw ArgumentError("bag '" + options.bag + "' (" + f + "): " + topic + " message " +
                                std::to_string(i) + ": " + e.what() + "; nothing published");
          }
          return true;
        });
  }

  dds::ParticipantOptions po;
  po.name = options.node_name;
  po.domain_id = options.domain_id;
  dds::Participant participant(po);
  std::map<std::string, std::unique_ptr<RawWriter>> writers;  // by topic name
  for (const BagTopic& t : bag.topics) {
    const MessageType& type = *find_message_type(t.name);
    if (!writers.count(t.name)) {
      writers.emplace(t.name, std::make_unique<RawWriter>(participant, type,
                                                          dds::resolve_qos(type.topic->qos)));
    }
  }
  const auto wait_until = std::chrono::steady_clock::now() + options.wait_for_readers;
  for (auto& [name, w] : writers) {
    const auto left = wait_until - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds(0)) break;
    w->wait_for_readers(1, left);
  }
  // A writer counts a reader as matched before that reader has matched the writer; a best-effort
  // sample sent in between is lost. Let discovery settle on both sides before the first message.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (options.log != nullptr) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", options.rate);
    *options.log << "Playing '" << options.bag << "': " << bag.message_count << " messages at rate "
                 << buf << std::endl;
  }

  PlaySummary summary;
  const auto t0 = std::chrono::steady_clock::now();
  bool have_first = false;
  std::int64_t first_ns = 0;
  for (const std::string& f : bag.files) {
    if (summary.stopped) break;
    detail::for_each_stored_message(
        (fs::path(options.bag) / f).string(), "", std::numeric_limits<std::int64_t>::max(),
        [&](std::int64_t, const std::string& topic, std::int64_t ts,
            const std::vector<std::uint8_t>& payload) {
          if (!have_first) {
            first_ns = ts;
            have_first = true;
          }
          const auto offset = std::chrono::nanoseconds(
              static_cast<std::int64_t>(static_cast<double>(ts - first_ns) / options.rate));
          const auto due = t0 + offset;
          while (std::chrono::steady_clock::now() < due) {
            if (stop && stop()) {
              summary.stopped = true;
              break;
            }
            std::this_thread::sleep_until(std::min(due, std::chrono::steady_clock::now() + kPoll));
          }
          if (summary.stopped) return false;
          auto it = writers.find(topic);
          if (it == writers.end()) {
            ++summary.failed;
            return true;
          }
          if (it->second->publish(payload)) {
            ++summary.published;
          } else {
            ++summary.failed;
          }
          return true;
        });
  }
  const auto ack_until = std::chrono::steady_clock::now() + options.wait_for_acks;
  for (auto& [name, w] : writers) {
    const auto left = ack_until - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds(0)) break;
    w->wait_for_acknowledgments(left);
  }
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace corvus::tools
