// MCAP files (the container of ROS 2 bags since Iron), written and read after the MCAP format
// specification, major version 0 (mcap.dev/spec): magic, Header, a data section of Schema and
// Channel records and Chunks of Message records each followed by its Message Index records, Data
// End with the data section's CRC-32, then a summary section (Schemas, Channels, Chunk Indexes,
// Statistics, grouped by opcode), Summary Offset records, the Footer with the summary's CRC-32, and
// the magic again. Chunks are uncompressed or zstd-compressed (libzstd), each with the CRC-32 of
// its uncompressed records. Debian has no MCAP library; the tests read what this writes with
// @mcap/core (npm), which nobody here wrote.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace corvus::tools::mcap {

/// A malformed or unreadable file; what() names the file and the problem.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CRC-32 (ISO-HDLC: reflected polynomial 0xEDB88320, the zlib CRC the specification uses),
/// continued from `crc` over `bytes`.
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0);

enum class Compression : std::uint8_t { none, zstd };
/// "" or "zstd", as the Chunk record names them.
const char* compression_name(Compression c);

struct Schema {
  std::uint16_t id = 0;
  std::string name;      ///< corvus/msg/Clock
  std::string encoding;  ///< ros2idl
  std::string data;      ///< the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;             ///< /sim/clock
  std::string message_encoding;  ///< cdr
  std::map<std::string, std::string> metadata;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "corvus";
  Compression compression = Compression::none;
  std::size_t chunk_size = 768 * 1024;  ///< uncompressed records before a chunk is closed
};

/// Writes one MCAP file. Schemas and channels may be added at any time before their first
/// message. `close()` writes the summary and the footer; a writer destroyed without it leaves a
/// file with no footer (what a crash leaves: readers can still scan its complete chunks).
class Writer {
 public:
  /// Creates `path` (which must not exist); throws McapError naming it.
  Writer(const std::string& path, WriterOptions options);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata);
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, std::span<const std::byte> data);
  /// Closes the open chunk (if any) and flushes the file to the OS.
  void flush();
  /// Writes the rest of the file (data end, summary, footer) and closes it.
  void close();

 private:
  void put_record(std::uint8_t opcode, const std::vector<std::byte>& body);
  void close_chunk();

  std::string path_;
  WriterOptions options_;
  std::ofstream out_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // The open chunk: its records, the message indexes and the times.
  std::vector<std::byte> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  std::vector<std::vector<std::byte>> chunk_indexes_;  // the Chunk Index records' bodies
  Statistics stats_;
};

/// One message as read.
struct MessageView {
  const Channel* channel = nullptr;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::span<const std::byte> data;
};

/// A whole MCAP file, read and checked: the magic at both ends, every record's length, the CRC of
/// every chunk, of the data section and of the summary where the file gives them, and the
/// statistics against the messages found. A file that ends without a footer (a crashed recorder)
/// is read up to its last complete record and reported as `truncated`.
class Reader {
 public:
  /// Throws McapError naming the file and the problem.
  explicit Reader(const std::string& path);

  const std::vector<Schema>& schemas() const { return schemas_; }
  const std::vector<Channel>& channels() const { return channels_; }
  const Statistics& statistics() const { return stats_; }
  bool truncated() const { return truncated_; }
  const std::string& profile() const { return profile_; }
  /// Every message in file order.
  void for_each_message(const std::function<void(const MessageView&)>& visit) const;

 private:
  struct Stored {
    std::uint16_t channel_id;
    std::uint32_t sequence;
    std::uint64_t log_time;
    std::uint64_t publish_time;
    std::size_t buffer;  // index in buffers_ (0: the file)
    std::size_t offset;
    std::size_t size;
  };
  void scan_records(std::span<const std::byte> records, std::size_t buffer, bool in_chunk,
                    std::uint64_t base_offset);

  std::string path_;
  std::string profile_;
  std::vector<std::vector<std::byte>> buffers_;  // [0] the file, then decompressed chunks
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<Stored> messages_;
  Statistics stats_;
  bool truncated_ = false;
  bool data_end_seen_ = false;
  bool statistics_seen_ = false;
};

}  // namespace corvus::tools::mcap
