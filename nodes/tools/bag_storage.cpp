#include "nodes/tools/bag_storage.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <string_view>
#include <utility>

#include "nodes/dds/participant.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "nodes/tools/sqlite.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::tools {

namespace fs = std::filesystem;

namespace detail {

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

}  // namespace detail

namespace {

using detail::kMetadataFile;
using detail::local_time_text;

// ---- reading ------------------------------------------------------------------------------------

struct MetadataFile {
  std::vector<std::string> files;
  std::uint64_t message_count = 0;
  std::map<std::string, std::uint64_t> topic_counts;
};

MetadataFile parse_metadata(const fs::path& path) {
  const YAML::Node root = config::load_yaml_file(path.string());
  const YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) throw std::runtime_error("no rosbag2_bagfile_information");
  MetadataFile m;
  // The files' extensions give the storage (read_bag); the identifier must be one of ours.
  const std::string storage = info["storage_identifier"].as<std::string>();
  if (storage != "mcap" && storage != "sqlite3")
    throw std::runtime_error("storage_identifier is neither sqlite3 nor mcap");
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
      if (e.is_regular_file() && detail::storage_of_file(e.path())) {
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
    throw ArgumentError("bag '" + directory + "': not a bag (no .db3 or .mcap file)");
  }
  bag.storage = *detail::storage_of_file(bag.files.front());
  for (const std::string& f : bag.files) {
    if (detail::storage_of_file(f) != bag.storage)
      throw ArgumentError("bag '" + directory + "': holds both .db3 and .mcap files");
  }

  bool first = true;
  for (const std::string& f : bag.files) {
    const std::string path = (dir / f).string();
    detail::FileContents c;
    try {
      c = detail::read_file_contents(path);
    } catch (const detail::StorageError& e) {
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
  out += label("Storage id") + std::string(detail::storage_identifier(bag.storage)) + "\n";
  if (bag.metadata != BagSummary::Metadata::ok) {
    out += label("Metadata") + bag.metadata_note + "; figures read from the bag's files\n";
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
  y += "  version: " + std::to_string(detail::kMetadataVersion) + "\n";
  y += "  storage_identifier: " + std::string(detail::storage_identifier(bag.storage)) + "\n";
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
    y += "        type_description_hash: \"\"\n";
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
  y += "  custom_data: ~\n";
  y += "  ros_distro: \"\"\n";
  return y;
}

}  // namespace corvus::tools
