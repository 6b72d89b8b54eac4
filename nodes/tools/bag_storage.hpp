// The rosbag2 sqlite3 layout of a corvus bag (bag.hpp describes it) and what record, play and
// export share: the schema, the metadata file's name, the stop() poll, local time as text and the
// --domain-id check. read_bag, format_bag_info and metadata_yaml (bag.hpp) are in bag_storage.cpp.
// Internal to nodes/tools/bag_*.cpp; callers include bag.hpp.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/tools/bag.hpp"
#include "nodes/tools/raw_endpoint.hpp"

namespace corvus::tools::detail {

// ---- the storage files of a bag: rosbag2's sqlite3 (.db3) or MCAP (.mcap)
// ------------------------

/// A storage file that cannot be read or written (what() names the file); callers add the bag.
class StorageError : public ToolError {
 public:
  using ToolError::ToolError;
};

/// The storage of a file by its extension (nullopt: neither).
std::optional<BagStorage> storage_of_file(const std::filesystem::path& path);
/// "sqlite3" / "mcap": metadata.yaml's storage_identifier, rosbag2's names.
std::string_view storage_identifier(BagStorage storage);
/// ".db3" / ".mcap".
std::string_view storage_extension(BagStorage storage);

/// One storage file's topics (ids as the file numbers them) and message counts and times.
struct FileContents {
  std::vector<BagTopic> topics;
  std::uint64_t messages = 0;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
};
/// Throws ToolError naming the file for one that cannot be read.
FileContents read_file_contents(const std::string& path);

/// Calls f(id, topic, timestamp_ns, payload) for every message of one storage file (of `topic`
/// only when it is not empty, and with an id up to `max_id`), in play order: by timestamp, then
/// as stored. `f` returns false to stop. Throws ToolError naming the file.
using StoredMessageFn =
    std::function<bool(std::int64_t id, const std::string& topic, std::int64_t timestamp_ns,
                       const std::vector<std::uint8_t>& payload)>;
void for_each_stored_message(const std::string& path, const std::string& topic, std::int64_t max_id,
                             const StoredMessageFn& f);

/// Writes one storage file as the recorder fills it.
class FileWriter {
 public:
  virtual ~FileWriter() = default;
  /// A topic of the bag; returns its id in the file.
  virtual std::int64_t add_topic(const BagTopic& topic) = 0;
  /// The QoS its writers offer, learnt after add_topic (a writer that appeared later). MCAP
  /// writes a channel with its first message (or at close), so this must come before that.
  virtual void set_offered_qos(std::int64_t topic_id, const std::string& offered_qos_profiles) = 0;
  virtual void write(std::int64_t topic_id, std::int64_t timestamp_ns,
                     const std::vector<std::uint8_t>& payload) = 0;
  /// Makes what was written durable (a transaction, a chunk).
  virtual void commit() = 0;
  /// Commits and closes the file (a self-contained file from then on).
  virtual void close() = 0;
};
/// Stores metadata.yaml's text in a sqlite3 file's metadata table, as rosbag2 does when a
/// recording ends (nothing for MCAP). Throws StorageError naming the file.
void store_metadata(const std::string& path, const std::string& metadata_yaml);

/// Creates `path`; throws ToolError naming it.
std::unique_ptr<FileWriter> create_file_writer(const std::string& path, BagStorage storage,
                                               BagCompression compression);

inline constexpr std::string_view kMetadataFile = "metadata.yaml";
/// How long record and play wait between looks at stop().
inline constexpr auto kPoll = std::chrono::milliseconds(50);

/// The tables and index of a bag's database: rosbag2's sqlite3 storage at its schema version 4
/// (ROS 2 Iron and later: the schema and metadata tables, each type's definition in
/// message_definitions, topics with type_description_hash). corvus computes no RIHS01 type
/// hashes: the hash columns are empty, as rosbag2 writes them when it has none.
inline constexpr std::string_view kSchema =
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
    "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, "
    "metadata TEXT NOT NULL);"
    "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
    "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL, "
    "type_description_hash TEXT NOT NULL);"
    "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, "
    "encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL, "
    "type_description_hash TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
    "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
    "INSERT INTO schema (schema_version, ros_distro) VALUES (4, '');";
/// metadata.yaml's version (rosbag2's metadata version 9: type_description_hash per topic,
/// ros_distro, custom_data), also stored in the database's metadata table.
inline constexpr int kMetadataVersion = 9;

/// `t` in local time as strftime's `format` writes it ("?" if it does not fit).
std::string local_time_text(std::time_t t, const char* format);

/// ArgumentError for a --domain-id outside 0..dds::kMaxDomainId.
void check_domain(const std::optional<int>& domain_id);

}  // namespace corvus::tools::detail
