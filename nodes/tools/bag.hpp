// `corvus bag record | info | play | export`: recording and replaying topics as one MCAP file (the
// default, as rosbag2's since ROS 2 Iron: DIR/DIR_0.mcap with ros2idl schemas, cdr channels and the
// offered QoS in channel metadata; nodes/tools/mcap.hpp) or in the layout of rosbag2's sqlite3
// storage (`--storage sqlite3`), so a corvus bag is a directory that ROS 2 users recognise:
//
//   DIR/metadata.yaml   rosbag2_bagfile_information (version 9): storage_identifier mcap or
//                       sqlite3, duration, starting_time, message_count, topics_with_message_count,
//                       relative_file_paths, files; written when recording ends
//   DIR/DIR_0.mcap      MCAP: a Schema (ros2idl) and a Channel (cdr, offered_qos_profiles in its
//                       metadata) per topic, Messages in chunks, the summary section and its index
//   DIR/DIR_0.db3       SQLite: topics(id, name, type, serialization_format, offered_qos_profiles)
//                       and messages(id, topic_id, timestamp, data); data is the CDR payload as
//                       received (encapsulation header included), timestamp the reception time
//                       in ns since the Unix epoch; names are user names (/sim/clock), types
//                       ROS 2 names (corvus/msg/Clock)
//
// Crash safety: the database is in WAL mode and the recorder commits at least every
// `commit_interval` (200 ms), so a SIGKILL loses well under a second of data, and the file stays
// consistent. `bag info` reads the database itself, so it works on a bag whose metadata.yaml is
// missing (the recorder died) or stale, and says so.
//
// `bag export` turns one topic of a bag into CSV, decoding each payload with the generated
// deserializer and flattening it through reflection.hpp, so a field added to an IDL struct (and
// its reflect() table) becomes a column with no change here.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "nodes/tools/topic_tools.hpp"
#include "nodes/dds/tool_names.hpp"

namespace corvus::tools {

/// How a bag stores its messages: MCAP (the default, as rosbag2's since ROS 2 Iron), or rosbag2's
/// sqlite3 layout (--storage sqlite3).
enum class BagStorage : std::uint8_t { sqlite3, mcap };
/// MCAP chunk compression.
enum class BagCompression : std::uint8_t { none, zstd };

struct RecordOptions {
  BagStorage storage = BagStorage::mcap;
  BagCompression compression = BagCompression::none;
  std::optional<int> domain_id;
  std::string output;               ///< -o DIR ("": corvus_bag_YYYY_MM_DD-HH_MM_SS here)
  std::vector<std::string> topics;  ///< user names
  bool all = false;                 ///< -a: every corvus topic that has a writer
  /// Subscribe to every wanted topic at once with the QoS table's profile, before any writer is
  /// seen (the launcher's --record: the graph waits for the recorder's readers before step 0).
  bool subscribe_now = false;
  std::chrono::milliseconds commit_interval{200};
  std::int32_t depth = 100;  ///< reader history
  std::ostream* log = nullptr;
  std::string node_name{dds::tool_names::bag_record};
};

struct BagTopic {
  std::int64_t id = 0;
  std::string name;  ///< /sim/clock
  std::string type;  ///< corvus/msg/Clock
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;
  std::uint64_t message_count = 0;
};

struct BagSummary {
  enum class Metadata : std::uint8_t { ok, missing, stale, unreadable };
  std::string directory;
  BagStorage storage = BagStorage::sqlite3;  ///< of its files (a bag has one kind)
  std::vector<std::string> files;            ///< relative to `directory`
  std::uint64_t size_bytes = 0;
  std::int64_t start_ns = 0;  ///< first message, ns since the Unix epoch (0 if empty)
  std::int64_t end_ns = 0;    ///< last message
  std::uint64_t message_count = 0;
  std::vector<BagTopic> topics;
  Metadata metadata = Metadata::ok;
  std::string metadata_note;  ///< why the metadata was not used, if it was not
};

/// Records until `stop()` returns true, then writes metadata.yaml. ArgumentError (before anything
/// is created) for a bad argument: unknown topic, -a with topics, no topics, existing output.
BagSummary record_bag(const RecordOptions& options, const StopFn& stop);

/// Reads a bag: the database is authoritative, metadata.yaml is checked against it.
/// ArgumentError if `directory` is not a bag.
BagSummary read_bag(const std::string& directory);

/// The `ros2 bag info` layout.
std::string format_bag_info(const BagSummary& bag);

/// The metadata.yaml text for a bag.
std::string metadata_yaml(const BagSummary& bag);

struct PlayOptions {
  std::optional<int> domain_id;
  std::string bag;
  double rate = 1.0;  ///< -r: >0; 2 plays twice as fast
  /// Before the first message: wait up to this long for every topic to have a reader.
  std::chrono::milliseconds wait_for_readers{1000};
  /// After the last message: wait up to this long for reliable readers to acknowledge it.
  std::chrono::milliseconds wait_for_acks{2000};
  std::ostream* log = nullptr;
  std::string node_name{dds::tool_names::bag_play};
};

struct PlaySummary {
  std::uint64_t published = 0;
  std::uint64_t failed = 0;
  double wall_seconds = 0;
  bool stopped = false;  ///< stop() ended it early
};

/// Republishes every message with the recorded inter-message timing divided by `rate`, on
/// writers with the topic table's QoS. ArgumentError for a bad rate, a missing bag, or a topic
/// that is not a corvus topic of the recorded type.
PlaySummary play_bag(const PlayOptions& options, const StopFn& stop);

struct BagCsv {
  std::string text;         ///< the CSV: header row, then one row per message, '\n'-terminated
  std::uint64_t rows = 0;   ///< messages exported
  std::size_t columns = 0;  ///< columns, recv_time_ns included
};

/// `corvus bag export BAG --topic T [--fields f1,f2]`: one CSV row per recorded message of `topic`,
/// in the order `bag play` replays them (file by file, then by timestamp and insertion). Columns:
/// recv_time_ns (the recorded reception time, ns since the Unix epoch), then one per leaf field,
/// named by its dotted path (header.step, position_m.0, probabilities.3, landmarks.1.landmark_id).
/// A sequence gets as many columns as its longest instance among the exported messages; a shorter
/// one leaves those cells empty. Numbers are printed as `topic echo` prints them (format_double:
/// shortest round trip), strings are quoted as RFC 4180 requires.
///
/// `fields` (empty: every column) keeps, in the order given, the columns whose path is a field or
/// has it as a dotted prefix ("header" keeps header.step, header.sim_time_ns, header.source).
/// ArgumentError for a missing bag, a topic that is not in the bag (the message lists the bag's
/// topics), a topic that is not a corvus topic of the recorded type, and a field that the topic's
/// type does not have (naming the field and the topic); ToolError for a message that does not
/// decode or an unreadable database.
BagCsv export_bag_csv(const std::string& bag, const std::string& topic,
                      const std::vector<std::string>& fields = {});

}  // namespace corvus::tools
