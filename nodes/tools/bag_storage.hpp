// The rosbag2 sqlite3 layout of a corvus bag (bag.hpp describes it) and what record, play and
// export share: the schema, the metadata file's name, the stop() poll, local time as text and the
// --domain-id check. read_bag, format_bag_info and metadata_yaml (bag.hpp) are in bag_storage.cpp.
// Internal to nodes/tools/bag_*.cpp; callers include bag.hpp.
#pragma once

#include <chrono>
#include <ctime>
#include <optional>
#include <string>
#include <string_view>

#include "nodes/tools/bag.hpp"

namespace corvus::tools::detail {

inline constexpr std::string_view kMetadataFile = "metadata.yaml";
/// How long record and play wait between looks at stop().
inline constexpr auto kPoll = std::chrono::milliseconds(50);

/// The tables and index of a bag's database (rosbag2's sqlite3 storage).
inline constexpr std::string_view kSchema =
    "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
    "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
    "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);";

/// `t` in local time as strftime's `format` writes it ("?" if it does not fit).
std::string local_time_text(std::time_t t, const char* format);

/// ArgumentError for a --domain-id outside 0..dds::kMaxDomainId.
void check_domain(const std::optional<int>& domain_id);

}  // namespace corvus::tools::detail
