// `corvus bag play` (bag.hpp): play_bag, republishing a bag with its recorded timing.
#include "nodes/tools/bag.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <thread>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "nodes/tools/sqlite.hpp"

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
    Database db((fs::path(options.bag) / f).string(), Database::Mode::read_only);
    std::map<std::int64_t, std::string> topic_names;
    Statement topics = db.prepare("SELECT id, name FROM topics");
    while (topics.step()) topic_names[topics.column_int64(0)] = topics.column_text(1);
    std::map<std::int64_t, std::uint64_t> index;  // per topic, in play order
    Statement messages = db.prepare("SELECT topic_id, data FROM messages ORDER BY timestamp, id");
    while (messages.step()) {
      const std::int64_t id = messages.column_int64(0);
      const auto name = topic_names.find(id);
      if (name == topic_names.end())
        throw ArgumentError("bag '" + options.bag + "' (" + f + "): a message of topic id " +
                            std::to_string(id) + ", which the topics table does not list");
      const std::uint64_t i = index[id]++;
      try {
        (void)find_message_type(name->second)->decode(messages.column_blob(1));
      } catch (const ToolError& e) {
        throw ArgumentError("bag '" + options.bag + "' (" + f + "): " + name->second +
                            " message " + std::to_string(i) + ": " + e.what() +
                            "; nothing published");
      }
    }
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
    Database db((fs::path(options.bag) / f).string(), Database::Mode::read_only);
    std::map<std::int64_t, RawWriter*> topic_writer;
    Statement topics = db.prepare("SELECT id, name FROM topics");
    while (topics.step()) {
      topic_writer[topics.column_int64(0)] = writers.at(topics.column_text(1)).get();
    }
    Statement messages =
        db.prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id");
    while (messages.step()) {
      const std::int64_t ts = messages.column_int64(1);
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
      if (summary.stopped) break;
      auto it = topic_writer.find(messages.column_int64(0));
      if (it == topic_writer.end()) {
        ++summary.failed;
        continue;
      }
      if (it->second->publish(messages.column_blob(2))) {
        ++summary.published;
      } else {
        ++summary.failed;
      }
    }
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
