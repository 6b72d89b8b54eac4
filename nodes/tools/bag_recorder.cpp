// `corvus bag record` (bag.hpp): record_bag, subscribing to each topic once it has a writer and
// committing the samples to the bag's database as they arrive.
#include "nodes/tools/bag.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <filesystem>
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
#include "nodes/tools/sqlite.hpp"
#include "sim/base/atomic_file.hpp"

namespace corvus::tools {

namespace fs = std::filesystem;

namespace {

using detail::check_domain;
using detail::kMetadataFile;
using detail::kPoll;
using detail::kSchema;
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
  const std::string db_file = name + "_0.db3";

  // The participant before the directory: a DDS failure leaves nothing behind.
  Graph graph(options.domain_id, options.node_name);
  if (!fs::create_directory(dir, ec) || ec) {
    throw ToolError("-o " + output + ": cannot create the directory (" + ec.message() + ")");
  }
  std::optional<Database> db;
  try {
    db.emplace((dir / db_file).string(), Database::Mode::create);
    Statement wal = db->prepare("PRAGMA journal_mode=WAL");
    if (!wal.step() || wal.column_text(0) != "wal") db->fail("cannot switch to WAL mode");
    db->exec("PRAGMA synchronous=NORMAL");
    db->exec(kSchema);
  } catch (...) {
    db.reset();
    fs::remove_all(dir, ec);
    throw;
  }
  if (options.log != nullptr) *options.log << "Recording to '" << output << "'" << std::endl;

  {
    Statement insert_topic = db->prepare(
        "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) "
        "VALUES (?, ?, ?, ?)");
    Statement insert_message =
        db->prepare("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)");

    PendingQueue queue;
    std::vector<std::unique_ptr<RawReader>> readers;
    std::vector<const MessageType*> waiting = wanted;
    bool in_transaction = false;
    auto transaction_start = std::chrono::steady_clock::now();
    auto last_discovery_check = std::chrono::steady_clock::time_point{};

    const auto subscribe_ready_topics = [&] {
      for (auto it = waiting.begin(); it != waiting.end();) {
        const MessageType& type = **it;
        const std::vector<Endpoint> writers = graph.writers(type.topic->wire_name);
        if (writers.empty() && !options.subscribe_now) {
          ++it;
          continue;
        }
        insert_topic.bind(1, type.topic->name)
            .bind(2, ros_type_name(type.topic->type_name))
            .bind(3, std::string_view("cdr"))
            .bind(4, offered_qos_profiles_yaml(writers))
            .run();
        const std::int64_t topic_id = db->last_insert_rowid();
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
    const auto commit = [&] {
      if (!in_transaction) return;
      db->exec("COMMIT");
      in_transaction = false;
    };
    const auto store = [&](std::deque<Pending>&& batch) {
      for (Pending& p : batch) {
        if (!in_transaction) {
          db->exec("BEGIN");
          in_transaction = true;
          transaction_start = std::chrono::steady_clock::now();
        }
        insert_message.bind(1, p.topic_id)
            .bind(2, p.sample.reception_ns)
            .bind_blob(3, p.sample.bytes);
        insert_message.run();
      }
      if (in_transaction &&
          std::chrono::steady_clock::now() - transaction_start >= options.commit_interval) {
        commit();
      }
    };

    if (options.subscribe_now) subscribe_ready_topics();
    while (!(stop && stop())) {
      const auto now = std::chrono::steady_clock::now();
      if (!waiting.empty() && now - last_discovery_check >= std::chrono::milliseconds(100)) {
        last_discovery_check = now;
        // A topic is subscribed once a writer is known, with a QoS that matches its writers.
        subscribe_ready_topics();
      }
      store(queue.take_all(kPoll));
    }
    readers.clear();  // no more samples
    store(queue.take_all(std::chrono::nanoseconds(0)));
    commit();
  }  // the statements are finalized before the connection closes
  // A single self-contained file from now on (the WAL is checkpointed and removed).
  db->exec("PRAGMA journal_mode=DELETE");
  db.reset();

  BagSummary bag = read_bag(dir.string());
  write_file_atomically((dir / kMetadataFile).string(), metadata_yaml(bag));
  bag.metadata = BagSummary::Metadata::ok;
  bag.metadata_note.clear();
  return bag;
}

}  // namespace corvus::tools
