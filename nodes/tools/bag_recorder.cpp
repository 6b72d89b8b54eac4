// `corvus bag record` (bag.hpp): record_bag, subscribing to each topic once it has a writer and
// committing the samples to the bag's storage file (sqlite3 or MCAP) as they arrive.
#include "nodes/tools/bag.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <utility>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/graph.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "sim/base/atomic_file.hpp"

namespace corvus::tools {

namespace fs = std::filesystem;

namespace {

using detail::check_domain;
using detail::kMetadataFile;
using detail::kPoll;
using detail::local_time_text;

// One queued sample of the recorder.
struct Pending {
  std::int64_t topic_id = 0;
  RawSample sample;
};

class PendingQueue {
 public:
  void push(Pending&& p) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(p));
    }
    cv_.notify_one();
  }
  /// Everything queued, waiting up to `timeout` for the first item.
  std::deque<Pending> take_all(std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return !queue_.empty(); });
    return std::exchange(queue_, {});
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Pending> queue_;
};

}  // namespace

BagSummary record_bag(const RecordOptions& options, const StopFn& stop) {
  // Arguments first: nothing is created for a bad one.
  check_domain(options.domain_id);
  if (options.all && !options.topics.empty()) {
    throw ArgumentError("bag record: -a and a list of topics are exclusive");
  }
  if (!options.all && options.topics.empty()) {
    throw ArgumentError("bag record: name the topics to record, or -a for all");
  }
  if (options.commit_interval.count() <= 0 || options.depth < 1 || options.depth > dds::kMaxDepth) {
    throw ArgumentError("bag record: commit interval must be positive and depth 1.." +
                        std::to_string(dds::kMaxDepth));
  }
  std::vector<const MessageType*> wanted;
  if (options.all) {
    for (const MessageType& t : message_types()) wanted.push_back(&t);
  } else {
    for (const std::string& name : options.topics) {
      const MessageType* t = &require_message_type(name);
      if (std::find(wanted.begin(), wanted.end(), t) == wanted.end()) wanted.push_back(t);
    }
  }
  const std::string output =
      options.output.empty() ? local_time_text(std::time(nullptr), "corvus_bag_%Y_%m_%d-%H_%M_%S")
                             : options.output;
  fs::path dir(output);
  std::error_code ec;
  if (fs::exists(dir, ec)) throw ArgumentError("-o " + output + ": already exists");
  const fs::path parent = fs::absolute(dir, ec).parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw ArgumentError("-o " + output + ": parent directory " + parent.string() +
                        " does not exist");
  }
  std::string name = fs::absolute(dir, ec).lexically_normal().filename().string();
  if (name.empty())
    name = fs::absolute(dir, ec).lexically_normal().parent_path().filename().string();
  const std::string data_file =
      name + "_0" + std::string(detail::storage_extension(options.storage));

  // The participant before the directory: a DDS failure leaves nothing behind.
  Graph graph(options.domain_id, options.node_name);
  if (!fs::create_directory(dir, ec) || ec) {
    throw ToolError("-o " + output + ": cannot create the directory (" + ec.message() + ")");
  }
  std::unique_ptr<detail::FileWriter> file;
  try {
    file = detail::create_file_writer((dir / data_file).string(), options.storage,
                                      options.compression);
  } catch (...) {
    file.reset();
    fs::remove_all(dir, ec);
    throw;
  }
  if (options.log != nullptr) *options.log << "Recording to '" << output << "'" << std::endl;

  {
    PendingQueue queue;
    std::vector<std::unique_ptr<RawReader>> readers;
    std::vector<const MessageType*> waiting = wanted;
    bool uncommitted = false;
    auto commit_start = std::chrono::steady_clock::now();
    auto last_discovery_check = std::chrono::steady_clock::time_point{};
    // Topics subscribed before any writer was known (--subscribe-now): their offered QoS is
    // learnt when a writer appears, before their first message is stored (issue 16: the bags of
    // `launch --record` had `offered_qos_profiles: []` for 9 of 13 topics).
    std::map<std::int64_t, const MessageType*> qos_unknown;
    const auto learn_qos = [&](std::int64_t topic_id) {
      const auto it = qos_unknown.find(topic_id);
      if (it == qos_unknown.end()) return;
      const std::vector<Endpoint> writers = graph.writers(it->second->topic->wire_name);
      if (writers.empty()) return;
      file->set_offered_qos(topic_id, offered_qos_profiles_yaml(writers));
      qos_unknown.erase(it);
    };
    const auto learn_all_qos = [&] {
      std::vector<std::int64_t> unknown;  // learn_qos erases from the map
      for (const auto& [id, type] : qos_unknown) unknown.push_back(id);
      for (const std::int64_t id : unknown) learn_qos(id);
    };

    const auto subscribe_ready_topics = [&] {
      for (auto it = waiting.begin(); it != waiting.end();) {
        const MessageType& type = **it;
        const std::vector<Endpoint> writers = graph.writers(type.topic->wire_name);
        if (writers.empty() && !options.subscribe_now) {
          ++it;
          continue;
        }
        BagTopic topic;
        topic.name = type.topic->name;
        topic.type = ros_type_name(type.topic->type_name);
        topic.serialization_format = "cdr";
        topic.offered_qos_profiles = offered_qos_profiles_yaml(writers);
        const std::int64_t topic_id = file->add_topic(topic);
        if (writers.empty()) qos_unknown.emplace(topic_id, &type);
        readers.push_back(std::make_unique<RawReader>(
            graph.participant(), type, reader_qos_matching(writers, type.topic->qos, options.depth),
            [&queue, topic_id](RawSample&& s) {
              queue.push(Pending{topic_id, std::move(s)});
            }));
        if (options.log != nullptr) {
          *options.log << "Subscribed to topic '" << type.topic->name << "'" << std::endl;
        }
        it = waiting.erase(it);
      }
    };
    const auto store = [&](std::deque<Pending>&& batch) {
      for (Pending& p : batch) {
        if (!uncommitted) {
          uncommitted = true;
          commit_start = std::chrono::steady_clock::now();
        }
        learn_qos(p.topic_id);
        file->write(p.topic_id, p.sample.reception_ns, p.sample.bytes);
      }
      if (uncommitted &&
          std::chrono::steady_clock::now() - commit_start >= options.commit_interval) {
        file->commit();
        uncommitted = false;
      }
    };

    if (options.subscribe_now) subscribe_ready_topics();
    while (!(stop && stop())) {
      const auto now = std::chrono::steady_clock::now();
      if ((!waiting.empty() || !qos_unknown.empty()) &&
          now - last_discovery_check >= std::chrono::milliseconds(100)) {
        last_discovery_check = now;
        // A topic is subscribed once a writer is known, with a QoS that matches its writers.
        subscribe_ready_topics();
        learn_all_qos();
      }
      store(queue.take_all(kPoll));
    }
    readers.clear();  // no more samples
    store(queue.take_all(std::chrono::nanoseconds(0)));
    learn_all_qos();
  }
  file->close();  // a single self-contained file from now on
  file.reset();

  BagSummary bag = read_bag(dir.string());
  const std::string metadata = metadata_yaml(bag);
  detail::store_metadata((dir / data_file).string(), metadata);
  write_file_atomically((dir / kMetadataFile).string(), metadata);
  bag.metadata = BagSummary::Metadata::ok;
  bag.metadata_note.clear();
  return bag;
}

}  // namespace corvus::tools
