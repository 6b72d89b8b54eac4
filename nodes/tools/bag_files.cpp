// The storage files of a bag (bag_storage.hpp): rosbag2's sqlite3 database (.db3) and MCAP
// (.mcap, nodes/tools/mcap.hpp), behind one reading and one writing interface for record, info,
// play and export.
#include <algorithm>
#include <map>
#include <numeric>
#include <string>

#include "nodes/tools/bag_storage.hpp"
#include "nodes/tools/mcap.hpp"
#include "nodes/tools/ros2idl.hpp"
#include "nodes/tools/sqlite.hpp"

namespace corvus::tools::detail {

namespace fs = std::filesystem;

std::optional<BagStorage> storage_of_file(const fs::path& path) {
  if (path.extension() == ".db3") return BagStorage::sqlite3;
  if (path.extension() == ".mcap") return BagStorage::mcap;
  return std::nullopt;
}

std::string_view storage_identifier(BagStorage storage) {
  return storage == BagStorage::mcap ? "mcap" : "sqlite3";
}

std::string_view storage_extension(BagStorage storage) {
  return storage == BagStorage::mcap ? ".mcap" : ".db3";
}

namespace {

// ---- sqlite3 ----------------------------------------------------------------------------------

FileContents read_db_contents(Database& db) {
  FileContents c;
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
// needs recovery needs a writable connection (only before anything was handed out).
template <class Read>
void with_database(const std::string& path, bool& handed_out, Read&& read) {
  try {
    Database db(path, Database::Mode::read_only);
    read(db);
  } catch (const SqliteError&) {
    if (handed_out) throw;
    Database db(path, Database::Mode::read_write);
    read(db);
  }
}

void for_each_db_message(const std::string& path, const std::string& topic, std::int64_t max_id,
                         const StoredMessageFn& f) {
  bool handed_out = false;
  with_database(path, handed_out, [&](Database& db) {
    Statement messages = db.prepare(
        "SELECT m.id, t.name, m.timestamp, m.data FROM messages m JOIN topics t ON m.topic_id = "
        "t.id WHERE (? = '' OR t.name = ?) AND m.id <= ? ORDER BY m.timestamp, m.id");
    messages.bind(1, std::string_view(topic)).bind(2, std::string_view(topic)).bind(3, max_id);
    while (messages.step()) {
      handed_out = true;
      if (!f(messages.column_int64(0), messages.column_text(1), messages.column_int64(2),
             messages.column_blob(3)))
        return;
    }
  });
}

class DbWriter final : public FileWriter {
 public:
  explicit DbWriter(const std::string& path) : db_(path, Database::Mode::create) {
    Statement wal = db_.prepare("PRAGMA journal_mode=WAL");
    if (!wal.step() || wal.column_text(0) != "wal") db_.fail("cannot switch to WAL mode");
    db_.exec("PRAGMA synchronous=NORMAL");
    db_.exec(kSchema);
    insert_topic_.emplace(
        db_.prepare("INSERT INTO topics (name, type, serialization_format, offered_qos_profiles, "
                    "type_description_hash) VALUES (?, ?, ?, ?, '')"));
    insert_definition_.emplace(db_.prepare(
        "INSERT INTO message_definitions (topic_type, encoding, encoded_message_definition, "
        "type_description_hash) VALUES (?, 'ros2idl', ?, '')"));
    insert_message_.emplace(
        db_.prepare("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)"));
    update_qos_.emplace(db_.prepare("UPDATE topics SET offered_qos_profiles = ? WHERE id = ?"));
  }
  void set_offered_qos(std::int64_t topic_id, const std::string& qos) override {
    update_qos_->bind(1, qos).bind(2, topic_id).run();
  }
  std::int64_t add_topic(const BagTopic& t) override {
    insert_topic_->bind(1, t.name)
        .bind(2, t.type)
        .bind(3, t.serialization_format)
        .bind(4, t.offered_qos_profiles)
        .run();
    const std::int64_t id = db_.last_insert_rowid();
    if (std::find(defined_.begin(), defined_.end(), t.type) == defined_.end()) {
      insert_definition_->bind(1, t.type).bind(2, ros2idl_schema(t.type)).run();
      defined_.push_back(t.type);
    }
    return id;
  }
  void write(std::int64_t topic_id, std::int64_t timestamp_ns,
             const std::vector<std::uint8_t>& payload) override {
    if (!in_transaction_) {
      db_.exec("BEGIN");
      in_transaction_ = true;
    }
    insert_message_->bind(1, topic_id).bind(2, timestamp_ns).bind_blob(3, payload);
    insert_message_->run();
  }
  void commit() override {
    if (!in_transaction_) return;
    db_.exec("COMMIT");
    in_transaction_ = false;
  }
  void close() override {
    commit();
    insert_topic_.reset();  // the statements are finalized before the connection changes mode
    insert_message_.reset();
    update_qos_.reset();
    insert_definition_.reset();
    // A single self-contained file from now on (the WAL is checkpointed and removed).
    db_.exec("PRAGMA journal_mode=DELETE");
  }

 private:
  Database db_;
  std::optional<Statement> insert_topic_;
  std::optional<Statement> insert_message_;
  std::optional<Statement> update_qos_;
  std::optional<Statement> insert_definition_;
  std::vector<std::string> defined_;  // the types in message_definitions
  bool in_transaction_ = false;
};

// ---- MCAP -------------------------------------------------------------------------------------

BagTopic topic_of(const mcap::Reader& r, const mcap::Channel& c) {
  BagTopic t;
  t.id = c.id;
  t.name = c.topic;
  const auto schema = std::find_if(r.schemas().begin(), r.schemas().end(),
                                   [&](const mcap::Schema& s) { return s.id == c.schema_id; });
  t.type = schema == r.schemas().end() ? std::string() : schema->name;
  t.serialization_format = c.message_encoding;
  const auto qos = c.metadata.find("offered_qos_profiles");
  t.offered_qos_profiles = qos == c.metadata.end() ? std::string() : qos->second;
  return t;
}

mcap::Reader open_mcap(const std::string& path) {
  try {
    return mcap::Reader(path);
  } catch (const mcap::McapError& e) {
    throw StorageError(e.what());
  }
}

FileContents read_mcap_contents(const std::string& path) {
  const mcap::Reader r = open_mcap(path);
  FileContents c;
  for (const mcap::Channel& ch : r.channels()) c.topics.push_back(topic_of(r, ch));
  bool first = true;
  r.for_each_message([&](const mcap::MessageView& m) {
    const auto t = static_cast<std::int64_t>(m.log_time);
    c.start_ns = first ? t : std::min(c.start_ns, t);
    c.end_ns = first ? t : std::max(c.end_ns, t);
    first = false;
    ++c.messages;
    for (BagTopic& topic : c.topics)
      if (topic.id == m.channel->id) ++topic.message_count;
  });
  return c;
}

void for_each_mcap_message(const std::string& path, const std::string& topic, std::int64_t max_id,
                           const StoredMessageFn& f) {
  const mcap::Reader r = open_mcap(path);
  struct Ref {
    std::uint64_t log_time;
    const mcap::Channel* channel;
    std::span<const std::byte> data;
  };
  std::vector<Ref> refs;
  r.for_each_message([&](const mcap::MessageView& m) {
    if (topic.empty() || m.channel->topic == topic) refs.push_back({m.log_time, m.channel, m.data});
  });
  // Play order: by log time, then as stored (ids are the file order, 1-based).
  std::vector<std::size_t> order(refs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return refs[a].log_time < refs[b].log_time;
  });
  std::vector<std::uint8_t> payload;
  for (const std::size_t i : order) {
    const auto id = static_cast<std::int64_t>(i) + 1;
    if (id > max_id) continue;
    const Ref& m = refs[i];
    payload.assign(reinterpret_cast<const std::uint8_t*>(m.data.data()),
                   reinterpret_cast<const std::uint8_t*>(m.data.data()) + m.data.size());
    if (!f(id, m.channel->topic, static_cast<std::int64_t>(m.log_time), payload)) return;
  }
}

class McapFileWriter final : public FileWriter {
 public:
  McapFileWriter(const std::string& path, BagCompression compression)
      : writer_(path, options_for(compression)) {}
  // A topic's schema and channel are written with its first message, or at close for a topic
  // that had none, so its QoS can still be learnt until then (set_offered_qos).
  std::int64_t add_topic(const BagTopic& t) override {
    topics_.push_back({t, 0, 0});
    return static_cast<std::int64_t>(topics_.size());
  }
  void set_offered_qos(std::int64_t topic_id, const std::string& qos) override {
    topics_.at(static_cast<std::size_t>(topic_id - 1)).topic.offered_qos_profiles = qos;
  }
  void write(std::int64_t topic_id, std::int64_t timestamp_ns,
             const std::vector<std::uint8_t>& payload) override {
    Topic& topic = topics_.at(static_cast<std::size_t>(topic_id - 1));
    const auto t = static_cast<std::uint64_t>(timestamp_ns);
    writer_.write(channel_of(topic), ++topic.sequence, t, t,
                  std::as_bytes(std::span<const std::uint8_t>(payload)));
  }
  void commit() override { writer_.flush(); }
  void close() override {
    for (Topic& topic : topics_) channel_of(topic);
    writer_.close();
  }

 private:
  struct Topic {
    BagTopic topic;
    std::uint16_t channel;  // 0 until written
    std::uint32_t sequence;
  };
  std::uint16_t channel_of(Topic& topic) {
    if (topic.channel != 0) return topic.channel;
    const BagTopic& t = topic.topic;
    auto schema = schemas_.find(t.type);
    if (schema == schemas_.end())
      schema =
          schemas_.emplace(t.type, writer_.add_schema(t.type, "ros2idl", ros2idl_schema(t.type)))
              .first;
    topic.channel = writer_.add_channel(schema->second, t.name, t.serialization_format,
                                        {{"offered_qos_profiles", t.offered_qos_profiles}});
    return topic.channel;
  }
  static mcap::WriterOptions options_for(BagCompression compression) {
    mcap::WriterOptions o;  // ros2 profile, the default chunk size
    o.compression =
        compression == BagCompression::zstd ? mcap::Compression::zstd : mcap::Compression::none;
    return o;
  }
  mcap::Writer writer_;
  std::map<std::string, std::uint16_t> schemas_;
  std::vector<Topic> topics_;  // by id - 1
};

}  // namespace

FileContents read_file_contents(const std::string& path) {
  if (storage_of_file(path) == BagStorage::mcap) return read_mcap_contents(path);
  try {
    FileContents c;
    bool handed_out = false;
    with_database(path, handed_out, [&](Database& db) { c = read_db_contents(db); });
    return c;
  } catch (const SqliteError& e) {
    throw StorageError(e.what());
  }
}

void for_each_stored_message(const std::string& path, const std::string& topic, std::int64_t max_id,
                             const StoredMessageFn& f) {
  if (storage_of_file(path) == BagStorage::mcap)
    return for_each_mcap_message(path, topic, max_id, f);
  try {
    for_each_db_message(path, topic, max_id, f);
  } catch (const SqliteError& e) {
    throw StorageError(e.what());
  }
}

void store_metadata(const std::string& path, const std::string& metadata_yaml) {
  if (storage_of_file(path) != BagStorage::sqlite3) return;
  try {
    Database db(path, Database::Mode::read_write);
    db.prepare("INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?)")
        .bind(1, static_cast<std::int64_t>(kMetadataVersion))
        .bind(2, metadata_yaml)
        .run();
  } catch (const SqliteError& e) {
    throw StorageError(e.what());
  }
}

std::unique_ptr<FileWriter> create_file_writer(const std::string& path, BagStorage storage,
                                               BagCompression compression) {
  try {
    if (storage == BagStorage::mcap) return std::make_unique<McapFileWriter>(path, compression);
    return std::make_unique<DbWriter>(path);
  } catch (const mcap::McapError& e) {
    throw StorageError(e.what());
  }
}

}  // namespace corvus::tools::detail
