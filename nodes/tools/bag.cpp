#include "nodes/tools/bag.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string_view>
#include <thread>
#include <utility>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/tools/graph.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "nodes/tools/sqlite.hpp"
#include "sim/base/atomic_file.hpp"

namespace corvus::tools {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kMetadataFile = "metadata.yaml";
constexpr auto kPoll = std::chrono::milliseconds(50);

constexpr std::string_view kSchema =
    "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
    "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
    "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);";

std::string local_time_text(std::time_t t, const char* format) {
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  if (std::strftime(buf, sizeof buf, format, &tm) == 0) return "?";
  return buf;
}

void check_domain(const std::optional<int>& domain_id) {
  if (domain_id && (*domain_id < 0 || *domain_id > dds::kMaxDomainId)) {
    throw ArgumentError("--domain-id " + std::to_string(*domain_id) + ": expected 0.." +
                        std::to_string(dds::kMaxDomainId));
  }
}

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

// ---- reading ------------------------------------------------------------------------------------

struct DbContents {
  std::vector<BagTopic> topics;
  std::uint64_t messages = 0;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
};

DbContents read_db_contents(Database& db) {
  DbContents c;
  Statement topics = db.prepare(
      "SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics ORDER BY id");
  while (topics.step()) {
    BagTopic t;
    t.id = topics.column_int64(0);
    t.name = topics.column_text(1);
    t.type = topics.column_text(2);
    t.serialization_format = topics.column_text(3);
    t.offered_qos_profiles = topics.column_text(4);
    c.topics.push_back(std::move(t));
  }
  Statement counts = db.prepare(
      "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id");
  bool first = true;
  while (counts.step()) {
    const std::int64_t id = counts.column_int64(0);
    const auto n = static_cast<std::uint64_t>(counts.column_int64(1));
    const std::int64_t lo = counts.column_int64(2);
    const std::int64_t hi = counts.column_int64(3);
    c.messages += n;
    c.start_ns = first ? lo : std::min(c.start_ns, lo);
    c.end_ns = first ? hi : std::max(c.end_ns, hi);
    first = false;
    for (BagTopic& t : c.topics) {
      if (t.id == id) t.message_count += n;
    }
  }
  return c;
}

// Read-only first (a finished bag, or a crashed one whose -wal/-shm files are present); a WAL that
// needs recovery needs a writable connection.
DbContents read_db_file(const std::string& path) {
  try {
    Database db(path, Database::Mode::read_only);
    return read_db_contents(db);
  } catch (const SqliteError&) {
    Database db(path, Database::Mode::read_write);
    return read_db_contents(db);
  }
}

struct MetadataFile {
  std::vector<std::string> files;
  std::uint64_t message_count = 0;
  std::map<std::string, std::uint64_t> topic_counts;
};

MetadataFile parse_metadata(const fs::path& path) {
  const YAML::Node root = YAML::LoadFile(path.string());
  const YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) throw std::runtime_error("no rosbag2_bagfile_information");
  if (info["storage_identifier"].as<std::string>() != "sqlite3") {
    throw std::runtime_error("storage_identifier is not sqlite3");
  }
  MetadataFile m;
  for (const YAML::Node& f : info["relative_file_paths"]) m.files.push_back(f.as<std::string>());
  m.message_count = info["message_count"].as<std::uint64_t>();
  for (const YAML::Node& t : info["topics_with_message_count"]) {
    m.topic_counts[t["topic_metadata"]["name"].as<std::string>()] +=
        t["message_count"].as<std::uint64_t>();
  }
  return m;
}

std::string yaml_quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string size_text(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  if (u == 0) {
    std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
  } else {
    std::snprintf(buf, sizeof buf, "%.1f %s", v, units[u]);
  }
  return buf;
}

std::string time_text(std::int64_t ns) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1'000'000'000);
  const int ms = static_cast<int>((ns / 1'000'000) % 1000);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s.%03d (%lld.%03d)",
                local_time_text(secs, "%b %e %Y %H:%M:%S").c_str(), ms,
                static_cast<long long>(secs), ms);
  return buf;
}

}  // namespace

BagSummary read_bag(const std::string& directory) {
  std::error_code ec;
  if (directory.empty() || !fs::is_directory(directory, ec)) {
    throw ArgumentError("bag '" + directory + "': no such directory");
  }
  BagSummary bag;
  bag.directory = directory;
  const fs::path dir(directory);
  std::optional<MetadataFile> meta;
  if (!fs::exists(dir / kMetadataFile, ec)) {
    bag.metadata = BagSummary::Metadata::missing;
    bag.metadata_note = "metadata.yaml missing (the recording did not finish)";
  } else {
    try {
      meta = parse_metadata(dir / kMetadataFile);
    } catch (const std::exception& e) {
      bag.metadata = BagSummary::Metadata::unreadable;
      bag.metadata_note = "metadata.yaml unreadable (" + std::string(e.what()) + ")";
    }
  }
  if (meta) {
    for (const std::string& f : meta->files) {
      if (fs::exists(dir / f, ec)) bag.files.push_back(f);
    }
  }
  if (bag.files.empty()) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".db3") {
        bag.files.push_back(e.path().filename().string());
      }
    }
    std::sort(bag.files.begin(), bag.files.end());
    if (meta && !bag.files.empty()) {
      bag.metadata = BagSummary::Metadata::stale;
      bag.metadata_note = "metadata.yaml names files that are not in the bag";
    }
  }
  if (bag.files.empty()) {
    throw ArgumentError("bag '" + directory + "': not a bag (no .db3 file)");
  }

  bool first = true;
  for (const std::string& f : bag.files) {
    const std::string path = (dir / f).string();
    DbContents c;
    try {
      c = read_db_file(path);
    } catch (const SqliteError& e) {
      throw ToolError(std::string("bag '") + directory + "': " + e.what());
    }
    for (const char* suffix : {"", "-wal"}) {
      const fs::path p = path + suffix;
      if (fs::exists(p, ec)) bag.size_bytes += fs::file_size(p, ec);
    }
    if (c.messages > 0) {
      bag.start_ns = first ? c.start_ns : std::min(bag.start_ns, c.start_ns);
      bag.end_ns = first ? c.end_ns : std::max(bag.end_ns, c.end_ns);
      first = false;
    }
    bag.message_count += c.messages;
    for (BagTopic& t : c.topics) {
      auto it = std::find_if(bag.topics.begin(), bag.topics.end(),
                             [&](const BagTopic& b) { return b.name == t.name; });
      if (it == bag.topics.end()) {
        bag.topics.push_back(std::move(t));
      } else {
        it->message_count += t.message_count;
      }
    }
  }

  if (meta && bag.metadata == BagSummary::Metadata::ok) {
    bool same = meta->message_count == bag.message_count;
    for (const BagTopic& t : bag.topics) {
      auto it = meta->topic_counts.find(t.name);
      same = same && it != meta->topic_counts.end() && it->second == t.message_count;
    }
    if (!same) {
      bag.metadata = BagSummary::Metadata::stale;
      bag.metadata_note = "metadata.yaml is stale (it counts " +
                          std::to_string(meta->message_count) + " messages, the database holds " +
                          std::to_string(bag.message_count) + ")";
    }
  }
  return bag;
}

std::string format_bag_info(const BagSummary& bag) {
  constexpr int kWidth = 19;  // "Topic information: "
  auto label = [&](std::string_view name) {
    std::string l = std::string(name) + ":";
    l.resize(kWidth, ' ');
    return l;
  };
  std::string out = "\n";
  for (std::size_t i = 0; i < bag.files.size(); ++i) {
    out += (i == 0 ? label("Files") : std::string(kWidth, ' ')) + bag.files[i] + "\n";
  }
  out += label("Bag size") + size_text(bag.size_bytes) + "\n";
  out += label("Storage id") + "sqlite3\n";
  if (bag.metadata != BagSummary::Metadata::ok) {
    out += label("Metadata") + bag.metadata_note + "; figures read from the database\n";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3fs", static_cast<double>(bag.end_ns - bag.start_ns) * 1e-9);
  out += label("Duration") + buf + "\n";
  if (bag.message_count > 0) {
    out += label("Start") + time_text(bag.start_ns) + "\n";
    out += label("End") + time_text(bag.end_ns) + "\n";
  }
  out += label("Messages") + std::to_string(bag.message_count) + "\n";
  out += label("Topic information");
  if (bag.topics.empty()) out += "\n";
  for (std::size_t i = 0; i < bag.topics.size(); ++i) {
    const BagTopic& t = bag.topics[i];
    out += (i == 0 ? "" : std::string(kWidth, ' ')) + "Topic: " + t.name + " | Type: " + t.type +
           " | Count: " + std::to_string(t.message_count) +
           " | Serialization Format: " + t.serialization_format + "\n";
  }
  return out + "\n";
}

std::string metadata_yaml(const BagSummary& bag) {
  const std::string duration = std::to_string(bag.end_ns - bag.start_ns);
  const std::string start = std::to_string(bag.start_ns);
  std::string y = "rosbag2_bagfile_information:\n";
  y += "  version: 5\n";
  y += "  storage_identifier: sqlite3\n";
  y += "  duration:\n    nanoseconds: " + duration + "\n";
  y += "  starting_time:\n    nanoseconds_since_epoch: " + start + "\n";
  y += "  message_count: " + std::to_string(bag.message_count) + "\n";
  y += "  topics_with_message_count:";
  y += bag.topics.empty() ? " []\n" : "\n";
  for (const BagTopic& t : bag.topics) {
    y += "    - topic_metadata:\n";
    y += "        name: " + t.name + "\n";
    y += "        type: " + t.type + "\n";
    y += "        serialization_format: " + t.serialization_format + "\n";
    y += "        offered_qos_profiles: " + yaml_quoted(t.offered_qos_profiles) + "\n";
    y += "      message_count: " + std::to_string(t.message_count) + "\n";
  }
  y += "  compression_format: \"\"\n";
  y += "  compression_mode: \"\"\n";
  y += "  relative_file_paths:\n";
  for (const std::string& f : bag.files) y += "    - " + f + "\n";
  y += "  files:\n";
  for (const std::string& f : bag.files) {
    y += "    - path: " + f + "\n";
    y += "      starting_time:\n        nanoseconds_since_epoch: " + start + "\n";
    y += "      duration:\n        nanoseconds: " + duration + "\n";
    y += "      message_count: " + std::to_string(bag.message_count) + "\n";
  }
  return y;
}

// ---- record -------------------------------------------------------------------------------------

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

// ---- play ---------------------------------------------------------------------------------------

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

// ---- export -------------------------------------------------------------------------------------

namespace {

// The shape of an export: the topic's schema (a default-constructed message) with every message
// merged in, so that a sequence holds, at each index, an element of that index from some message
// (its longest instance decides how many), with the sequences nested in those elements merged
// alike. Leaf texts are not used.
void merge_shape(Value& shape, const Value& v) {
  if (v.kind == Value::Kind::structure) {
    for (std::size_t i = 0; i < v.fields.size() && i < shape.fields.size(); ++i) {
      merge_shape(shape.fields[i].second, v.fields[i].second);
    }
  } else if (v.kind == Value::Kind::array || v.kind == Value::Kind::sequence) {
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      if (i < shape.items.size()) {
        merge_shape(shape.items[i], v.items[i]);
      } else {
        shape.items.push_back(v.items[i]);
      }
    }
  }
}

std::string child_path(const std::string& prefix, std::string_view name) {
  return prefix.empty() ? std::string(name) : prefix + "." + std::string(name);
}

// One column name per leaf of the shape, in field order.
void shape_columns(const Value& shape, const std::string& prefix, std::vector<std::string>& out) {
  switch (shape.kind) {
    case Value::Kind::structure:
      for (const auto& [name, field] : shape.fields) {
        shape_columns(field, child_path(prefix, name), out);
      }
      return;
    case Value::Kind::array:
    case Value::Kind::sequence:
      for (std::size_t i = 0; i < shape.items.size(); ++i) {
        shape_columns(shape.items[i], child_path(prefix, std::to_string(i)), out);
      }
      return;
    case Value::Kind::number:
    case Value::Kind::string:
      out.push_back(prefix.empty() ? "value" : prefix);
      return;
  }
}

// The cells of one message, lined up with shape_columns(shape): `v` null (an element beyond this
// message's sequence) leaves every cell under `shape` empty.
void shape_cells(const Value& shape, const Value* v, std::vector<std::string>& out) {
  switch (shape.kind) {
    case Value::Kind::structure:
      for (std::size_t i = 0; i < shape.fields.size(); ++i) {
        const Value* f = v != nullptr && i < v->fields.size() ? &v->fields[i].second : nullptr;
        shape_cells(shape.fields[i].second, f, out);
      }
      return;
    case Value::Kind::array:
    case Value::Kind::sequence:
      for (std::size_t i = 0; i < shape.items.size(); ++i) {
        const Value* item = v != nullptr && i < v->items.size() ? &v->items[i] : nullptr;
        shape_cells(shape.items[i], item, out);
      }
      return;
    case Value::Kind::number:
    case Value::Kind::string:
      out.push_back(v != nullptr ? v->text : std::string());
      return;
  }
}

bool has_prefix(std::string_view column, std::string_view field) {
  return column == field ||
         (column.size() > field.size() && column.substr(0, field.size()) == field &&
          column[field.size()] == '.');
}

void append_csv_cell(std::string_view s, std::string& out) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

// Calls f(id, timestamp_ns, bytes) for every message of `topic` in one database file with an id
// up to `max_id`, in play order. Read-only first; a WAL that needs recovery needs a writable
// connection (only before the first message has been handed out, so none is handed out twice).
template <class F>
void for_each_message_in_file(const std::string& path, const std::string& topic,
                              std::int64_t max_id, F&& f) {
  bool handed_out = false;
  const auto read = [&](Database::Mode mode) {
    Database db(path, mode);
    Statement messages = db.prepare(
        "SELECT m.id, m.timestamp, m.data FROM messages m JOIN topics t ON m.topic_id = t.id "
        "WHERE t.name = ? AND m.id <= ? ORDER BY m.timestamp, m.id");
    messages.bind(1, std::string_view(topic)).bind(2, max_id);
    while (messages.step()) {
      handed_out = true;
      f(messages.column_int64(0), messages.column_int64(1), messages.column_blob(2));
    }
  };
  try {
    read(Database::Mode::read_only);
  } catch (const SqliteError&) {
    if (handed_out) throw;
    read(Database::Mode::read_write);
  }
}

}  // namespace

BagCsv export_bag_csv(const std::string& bag_dir, const std::string& topic,
                      const std::vector<std::string>& fields) {
  const BagSummary bag = read_bag(bag_dir);
  const auto in_bag = std::find_if(bag.topics.begin(), bag.topics.end(),
                                   [&](const BagTopic& t) { return t.name == topic; });
  if (in_bag == bag.topics.end()) {
    std::string names;
    for (const BagTopic& t : bag.topics) names += (names.empty() ? "" : ", ") + t.name;
    throw ArgumentError("--topic " + topic + ": not in bag '" + bag_dir + "' (" +
                        (names.empty() ? "it has no topics" : "its topics: " + names) + ")");
  }
  const MessageType* type = find_message_type(topic);
  if (type == nullptr) {
    throw ArgumentError("bag '" + bag_dir + "': topic " + topic + " (" + in_bag->type +
                        ") is not a corvus topic");
  }
  const std::string type_name = ros_type_name(type->topic->type_name);
  if (type_name != in_bag->type) {
    throw ArgumentError("bag '" + bag_dir + "': topic " + topic + " has type " + in_bag->type +
                        ", corvus's " + topic + " is " + type_name);
  }
  if (in_bag->serialization_format != "cdr") {
    throw ArgumentError("bag '" + bag_dir + "': topic " + topic + " is serialized as " +
                        in_bag->serialization_format + ", not cdr");
  }

  // A field the type does not have is refused before any message is read.
  const Value schema = type->schema();
  for (const std::string& field : fields) {
    const std::string problem = field_path_problem(schema, field, false);
    if (!problem.empty()) {
      throw ArgumentError("--fields " + field + ": " + topic + " (" + type_name + ") has " +
                          problem);
    }
  }

  // Two passes over the messages (the shape, then the rows), so that memory holds one decoded
  // message at a time and the CSV, not every decoded message. The second pass reads the messages
  // the first one saw, even from a bag that is still being recorded (ids only grow).
  std::vector<std::int64_t> max_ids(bag.files.size(), std::numeric_limits<std::int64_t>::max());
  bool first_pass = true;
  const auto for_each_message = [&](const auto& f) {
    for (std::size_t i = 0; i < bag.files.size(); ++i) {
      const std::string& file = bag.files[i];
      const std::string path = (fs::path(bag_dir) / file).string();
      std::int64_t seen = 0;
      try {
        for_each_message_in_file(
            path, topic, max_ids[i],
            [&](std::int64_t id, std::int64_t timestamp, const std::vector<std::uint8_t>& bytes) {
              seen = std::max(seen, id);
              Value message;
              try {
                message = type->decode(bytes);
              } catch (const ToolError& e) {
                throw ToolError("bag '" + bag_dir + "': " + file + " message " +
                                std::to_string(id) + " (" + topic + "): " + e.what());
              }
              f(timestamp, message);
            });
      } catch (const SqliteError& e) {
        throw ToolError(std::string("bag '") + bag_dir + "': " + e.what());
      }
      if (first_pass) max_ids[i] = seen;
    }
    first_pass = false;
  };

  Value shape = schema;
  for_each_message([&](std::int64_t, const Value& message) { merge_shape(shape, message); });
  std::vector<std::string> all_columns;
  shape_columns(shape, "", all_columns);

  std::vector<std::size_t> selected;  // indices into all_columns
  if (fields.empty()) {
    for (std::size_t i = 0; i < all_columns.size(); ++i) selected.push_back(i);
  } else {
    std::vector<bool> taken(all_columns.size(), false);
    for (const std::string& field : fields) {
      const std::string problem = field_path_problem(shape, field, true);
      if (!problem.empty()) {
        throw ArgumentError("--fields " + field + ": " + topic + " (" + type_name + ") has " +
                            problem);
      }
      for (std::size_t i = 0; i < all_columns.size(); ++i) {
        if (!taken[i] && has_prefix(all_columns[i], field)) {
          taken[i] = true;
          selected.push_back(i);
        }
      }
    }
  }

  BagCsv csv;
  csv.columns = selected.size() + 1;
  csv.text = "recv_time_ns";
  for (std::size_t i : selected) {
    csv.text += ',';
    append_csv_cell(all_columns[i], csv.text);
  }
  csv.text += '\n';
  std::vector<std::string> cells;
  for_each_message([&](std::int64_t timestamp, const Value& message) {
    cells.clear();
    shape_cells(shape, &message, cells);
    csv.text += std::to_string(timestamp);
    for (std::size_t i : selected) {
      csv.text += ',';
      append_csv_cell(cells[i], csv.text);
    }
    csv.text += '\n';
    ++csv.rows;
  });
  return csv;
}

}  // namespace corvus::tools
