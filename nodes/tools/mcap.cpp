#include "nodes/tools/mcap.hpp"

#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <iterator>

namespace corvus::tools::mcap {
namespace {

// The magic: 0x89 "MCAP" '0' "\r\n" (specification, "Magic").
constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Opcodes (specification, "Records").
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// ---- little-endian serialisation (specification, "Serialization") ------------------------------

template <class T>
void put(std::vector<std::byte>& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<std::byte>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xff));
}
void put_string(std::vector<std::byte>& out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  const auto* p = reinterpret_cast<const std::byte*>(s.data());
  out.insert(out.end(), p, p + s.size());
}
void put_bytes(std::vector<std::byte>& out, std::span<const std::byte> b) {
  out.insert(out.end(), b.begin(), b.end());
}
void put_string_map(std::vector<std::byte>& out, const std::map<std::string, std::string>& m) {
  std::vector<std::byte> entries;
  for (const auto& [k, v] : m) {
    put_string(entries, k);
    put_string(entries, v);
  }
  put<std::uint32_t>(out, static_cast<std::uint32_t>(entries.size()));
  put_bytes(out, entries);
}
std::vector<std::byte> record(std::uint8_t op, const std::vector<std::byte>& body) {
  std::vector<std::byte> r;
  r.reserve(9 + body.size());
  r.push_back(static_cast<std::byte>(op));
  put<std::uint64_t>(r, body.size());
  put_bytes(r, body);
  return r;
}

/// A bounds-checked cursor over a record's bytes.
class Cursor {
 public:
  Cursor(std::span<const std::byte> bytes, const std::string& where)
      : bytes_(bytes), where_(where) {}
  template <class T>
  T get() {
    need(sizeof(T));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(std::to_integer<std::uint8_t>(bytes_[at_ + i])) << (8 * i);
    at_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::span<const std::byte> take(std::uint64_t n) {
    need(n);
    const auto s = bytes_.subspan(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return s;
  }
  std::string string() {
    const auto s = take(get<std::uint32_t>());
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }
  std::map<std::string, std::string> string_map() {
    Cursor entries(take(get<std::uint32_t>()), where_);
    std::map<std::string, std::string> m;
    while (!entries.at_end()) {
      std::string k = entries.string();
      m[std::move(k)] = entries.string();
    }
    return m;
  }
  std::span<const std::byte> rest() { return take(bytes_.size() - at_); }
  bool at_end() const { return at_ == bytes_.size(); }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - at_) throw McapError(where_ + ": a record field runs past its end");
  }
  std::span<const std::byte> bytes_;
  std::string where_;
  std::size_t at_ = 0;
};

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[n] = c;
  }
  return t;
}

// The bodies of the Schema and Channel records (written in the data section, again in the
// summary).
std::vector<std::byte> schema_body(const Schema& s) {
  std::vector<std::byte> b;
  put<std::uint16_t>(b, s.id);
  put_string(b, s.name);
  put_string(b, s.encoding);
  put_string(b, s.data);  // uint32 length-prefixed bytes
  return b;
}
std::vector<std::byte> channel_body(const Channel& c) {
  std::vector<std::byte> b;
  put<std::uint16_t>(b, c.id);
  put<std::uint16_t>(b, c.schema_id);
  put_string(b, c.topic);
  put_string(b, c.message_encoding);
  put_string_map(b, c.metadata);
  return b;
}

}  // namespace

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (const std::byte b : bytes)
    c = table[(c ^ std::to_integer<std::uint8_t>(b)) & 0xffu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

const char* compression_name(Compression c) {
  return c == Compression::zstd ? "zstd" : "";
}

// ---- Writer
// --------------------------------------------------------------------------------------

Writer::Writer(const std::string& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) throw McapError(path + ": already exists");
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw McapError(path + ": cannot create");
  out_.write(reinterpret_cast<const char*>(kMagic.data()), kMagic.size());
  offset_ = kMagic.size();
  data_crc_ = crc32(std::as_bytes(std::span(kMagic)));
  std::vector<std::byte> header;
  put_string(header, options_.profile);
  put_string(header, options_.library);
  put_record(kHeader, header);
}

Writer::~Writer() {
  // Not closed: what is written stays (complete chunks are readable); nothing more is added.
  if (!closed_ && out_.is_open()) {
    try {
      flush();
    } catch (...) {
    }
  }
}

void Writer::put_record(std::uint8_t opcode, const std::vector<std::byte>& body) {
  const std::vector<std::byte> r = record(opcode, body);
  // The data section's CRC: every byte from the file's start up to Data End (not included).
  if (opcode != kDataEnd) data_crc_ = crc32(r, data_crc_);
  out_.write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size()));
  if (!out_) throw McapError(path_ + ": write failed");
  offset_ += r.size();
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                                 const std::string& data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  put_record(kSchema, schema_body(s));
  schemas_.push_back(std::move(s));
  ++stats_.schema_count;
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding,
            metadata};
  put_record(kChannel, channel_body(c));
  channels_.push_back(std::move(c));
  ++stats_.channel_count;
  return channels_.back().id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                   std::uint64_t publish_time, std::span<const std::byte> data) {
  if (channel_id == 0 || channel_id > channels_.size())
    throw McapError(path_ + ": message on unknown channel " + std::to_string(channel_id));
  std::vector<std::byte> body;
  body.reserve(22 + data.size());
  put<std::uint16_t>(body, channel_id);
  put<std::uint32_t>(body, sequence);
  put<std::uint64_t>(body, log_time);
  put<std::uint64_t>(body, publish_time);
  put_bytes(body, data);
  if (chunk_.empty() && chunk_index_.empty()) {
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  const std::vector<std::byte> r = record(kMessage, body);
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  if (stats_.message_count == 0) stats_.message_start_time = stats_.message_end_time = log_time;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  std::vector<std::byte> compressed;
  std::span<const std::byte> stored = chunk_;
  if (options_.compression == Compression::zstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), 3);
    if (ZSTD_isError(n) != 0)
      throw McapError(path_ + ": zstd compression failed (" + ZSTD_getErrorName(n) + ")");
    compressed.resize(n);
    stored = compressed;
  }
  std::vector<std::byte> body;
  put<std::uint64_t>(body, chunk_start_time_);
  put<std::uint64_t>(body, chunk_end_time_);
  put<std::uint64_t>(body, chunk_.size());
  put<std::uint32_t>(body, crc32(chunk_));
  put_string(body, compression_name(options_.compression));
  put<std::uint64_t>(body, stored.size());
  put_bytes(body, stored);
  const std::uint64_t chunk_offset = offset_;
  put_record(kChunk, body);
  const std::uint64_t chunk_length = offset_ - chunk_offset;
  // A Message Index record per channel of the chunk, right after it.
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::vector<std::byte> index;
    put<std::uint16_t>(index, channel);
    put<std::uint32_t>(index, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) {
      put<std::uint64_t>(index, time);
      put<std::uint64_t>(index, at);
    }
    index_offsets[channel] = offset_;
    put_record(kMessageIndex, index);
  }
  std::vector<std::byte> ci;
  put<std::uint64_t>(ci, chunk_start_time_);
  put<std::uint64_t>(ci, chunk_end_time_);
  put<std::uint64_t>(ci, chunk_offset);
  put<std::uint64_t>(ci, chunk_length);
  put<std::uint32_t>(ci, static_cast<std::uint32_t>(index_offsets.size() * 10));
  for (const auto& [channel, at] : index_offsets) {
    put<std::uint16_t>(ci, channel);
    put<std::uint64_t>(ci, at);
  }
  put<std::uint64_t>(ci, offset_ - indexes_start);
  put_string(ci, compression_name(options_.compression));
  put<std::uint64_t>(ci, stored.size());
  put<std::uint64_t>(ci, chunk_.size());
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
}

void Writer::flush() {
  close_chunk();
  out_.flush();
  if (!out_) throw McapError(path_ + ": write failed");
}

void Writer::close() {
  if (closed_) return;
  close_chunk();
  {
    std::vector<std::byte> end;
    put<std::uint32_t>(end, data_crc_);
    put_record(kDataEnd, end);
  }
  // The summary section, grouped by opcode, each group located by a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  std::vector<std::byte> summary;  // for the footer's CRC
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start;
    std::uint64_t length;
  };
  std::vector<Group> groups;
  const auto group = [&](std::uint8_t opcode, const std::vector<std::vector<std::byte>>& bodies) {
    if (bodies.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& b : bodies) {
      const std::vector<std::byte> r = record(opcode, b);
      summary.insert(summary.end(), r.begin(), r.end());
      out_.write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size()));
      offset_ += r.size();
    }
    groups.push_back({opcode, start, offset_ - start});
  };
  std::vector<std::vector<std::byte>> bodies;
  for (const Schema& s : schemas_) bodies.push_back(schema_body(s));
  group(kSchema, bodies);
  bodies.clear();
  for (const Channel& c : channels_) bodies.push_back(channel_body(c));
  group(kChannel, bodies);
  group(kChunkIndex, chunk_indexes_);
  {
    std::vector<std::byte> b;
    put<std::uint64_t>(b, stats_.message_count);
    put<std::uint16_t>(b, stats_.schema_count);
    put<std::uint32_t>(b, stats_.channel_count);
    put<std::uint32_t>(b, 0);  // attachments
    put<std::uint32_t>(b, 0);  // metadata
    put<std::uint32_t>(b, stats_.chunk_count);
    put<std::uint64_t>(b, stats_.message_start_time);
    put<std::uint64_t>(b, stats_.message_end_time);
    put<std::uint32_t>(b, static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [channel, n] : stats_.channel_message_counts) {
      put<std::uint16_t>(b, channel);
      put<std::uint64_t>(b, n);
    }
    group(kStatistics, {b});
  }
  const std::uint64_t summary_offset_start = offset_;
  for (const Group& g : groups) {
    std::vector<std::byte> b;
    put<std::uint8_t>(b, g.opcode);
    put<std::uint64_t>(b, g.start);
    put<std::uint64_t>(b, g.length);
    const std::vector<std::byte> r = record(kSummaryOffset, b);
    summary.insert(summary.end(), r.begin(), r.end());
    out_.write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size()));
    offset_ += r.size();
  }
  // Footer: its CRC covers the summary (and summary offsets) through summary_offset_start.
  std::vector<std::byte> footer;
  put<std::uint64_t>(footer, summary_start);
  put<std::uint64_t>(footer, summary_offset_start);
  std::vector<std::byte> covered = summary;
  covered.push_back(static_cast<std::byte>(kFooter));
  put<std::uint64_t>(covered, 20);
  put<std::uint64_t>(covered, summary_start);
  put<std::uint64_t>(covered, summary_offset_start);
  put<std::uint32_t>(footer, crc32(covered));
  const std::vector<std::byte> r = record(kFooter, footer);
  out_.write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size()));
  out_.write(reinterpret_cast<const char*>(kMagic.data()), kMagic.size());
  out_.close();
  if (!out_) throw McapError(path_ + ": write failed");
  closed_ = true;
}

// ---- Reader
// --------------------------------------------------------------------------------------

Reader::Reader(const std::string& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open");
  std::vector<std::byte> file;
  {
    std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    file.resize(raw.size());
    std::memcpy(file.data(), raw.data(), raw.size());
  }
  buffers_.push_back(std::move(file));
  const auto magic_at = [this](std::size_t at) {
    const std::vector<std::byte>& bytes = buffers_[0];  // buffers_ grows: no reference kept
    return bytes.size() >= at + kMagic.size() &&
           std::equal(
               kMagic.begin(), kMagic.end(), bytes.begin() + static_cast<std::ptrdiff_t>(at),
               [](std::uint8_t m, std::byte b) { return std::to_integer<std::uint8_t>(b) == m; });
  };
  if (!magic_at(0)) throw McapError(path + ": not an MCAP file (no magic at the start)");
  const std::span<const std::byte> all = buffers_[0];
  // Records after the leading magic; a trailing magic ends the file.
  scan_records(all.subspan(kMagic.size()), 0, false, kMagic.size());
  if (!data_end_seen_) truncated_ = true;
  if (!statistics_seen_) {  // no summary (a crashed writer's file): the counts as found
    stats_.message_count = messages_.size();
    for (const Stored& m : messages_) ++stats_.channel_message_counts[m.channel_id];
  }
  if (!truncated_ && !magic_at(all.size() - kMagic.size()))
    throw McapError(path + ": no magic at the end");
  // The statistics, when the file has them, against what was found.
  if (!truncated_ && stats_.message_count != messages_.size())
    throw McapError(path + ": the statistics count " + std::to_string(stats_.message_count) +
                    " messages, the file holds " + std::to_string(messages_.size()));
}

void Reader::scan_records(std::span<const std::byte> records, std::size_t buffer, bool in_chunk,
                          std::uint64_t base_offset) {
  std::size_t at = 0;
  bool in_summary = false;
  std::uint32_t data_crc = crc32(std::as_bytes(std::span(kMagic)));
  while (at < records.size()) {
    // The trailing magic (outside chunks) ends the records.
    if (!in_chunk && records.size() - at == kMagic.size()) break;
    if (records.size() - at < 9) {
      if (in_chunk) throw McapError(path_ + ": a chunk's records end inside a record header");
      truncated_ = true;
      return;
    }
    const auto op = std::to_integer<std::uint8_t>(records[at]);
    std::uint64_t length = 0;
    for (int i = 0; i < 8; ++i)
      length |= static_cast<std::uint64_t>(std::to_integer<std::uint8_t>(records[at + 1 + i]))
                << (8 * i);
    if (length > records.size() - at - 9) {
      if (in_chunk) throw McapError(path_ + ": a record of a chunk runs past the chunk's end");
      truncated_ = true;  // a crashed writer's last record
      return;
    }
    const std::span<const std::byte> whole =
        records.subspan(at, 9 + static_cast<std::size_t>(length));
    const std::string where = path_ + ": record at byte " + std::to_string(base_offset + at) +
                              " (opcode " + std::to_string(op) + ")";
    Cursor c(whole.subspan(9), where);
    const std::size_t body_offset = at + 9;
    at += whole.size();
    if (!in_chunk && !in_summary && op != kDataEnd) data_crc = crc32(whole, data_crc);
    switch (op) {
      case kHeader:
        profile_ = c.string();
        break;
      case kSchema: {
        Schema s;
        s.id = c.get<std::uint16_t>();
        s.name = c.string();
        s.encoding = c.string();
        s.data = c.string();
        if (s.id != 0 && std::none_of(schemas_.begin(), schemas_.end(),
                                      [&](const Schema& x) { return x.id == s.id; }))
          schemas_.push_back(std::move(s));
        break;
      }
      case kChannel: {
        Channel ch;
        ch.id = c.get<std::uint16_t>();
        ch.schema_id = c.get<std::uint16_t>();
        ch.topic = c.string();
        ch.message_encoding = c.string();
        ch.metadata = c.string_map();
        if (std::none_of(channels_.begin(), channels_.end(),
                         [&](const Channel& x) { return x.id == ch.id; }))
          channels_.push_back(std::move(ch));
        break;
      }
      case kMessage: {
        Stored m{};
        m.channel_id = c.get<std::uint16_t>();
        m.sequence = c.get<std::uint32_t>();
        m.log_time = c.get<std::uint64_t>();
        m.publish_time = c.get<std::uint64_t>();
        m.buffer = buffer;
        m.offset =
            static_cast<std::size_t>((records.data() - buffers_[buffer].data()) + body_offset + 22);
        m.size = whole.size() - 9 - 22;
        if (std::none_of(channels_.begin(), channels_.end(),
                         [&](const Channel& x) { return x.id == m.channel_id; }))
          throw McapError(where + ": a message on channel " + std::to_string(m.channel_id) +
                          " before its Channel record");
        messages_.push_back(m);
        break;
      }
      case kChunk: {
        c.get<std::uint64_t>();  // message_start_time
        c.get<std::uint64_t>();  // message_end_time
        const auto uncompressed_size = c.get<std::uint64_t>();
        const auto uncompressed_crc = c.get<std::uint32_t>();
        const std::string compression = c.string();
        const std::span<const std::byte> stored = c.take(c.get<std::uint64_t>());
        std::vector<std::byte> plain;
        if (compression.empty()) {
          plain.assign(stored.begin(), stored.end());
        } else if (compression == "zstd") {
          plain.resize(static_cast<std::size_t>(uncompressed_size));
          const std::size_t n =
              ZSTD_decompress(plain.data(), plain.size(), stored.data(), stored.size());
          if (ZSTD_isError(n) != 0 || n != plain.size())
            throw McapError(where + ": the zstd chunk does not decompress to its size");
        } else {
          throw McapError(where + ": chunk compression '" + compression + "' is not supported");
        }
        if (plain.size() != uncompressed_size)
          throw McapError(where + ": the chunk's records are not its uncompressed_size");
        if (uncompressed_crc != 0 && crc32(plain) != uncompressed_crc)
          throw McapError(where + ": the chunk's CRC does not match its records");
        buffers_.push_back(std::move(plain));
        const std::size_t b = buffers_.size() - 1;
        scan_records(buffers_[b], b, true, 0);
        ++stats_.chunk_count;
        break;
      }
      case kDataEnd: {
        const auto crc = c.get<std::uint32_t>();
        if (crc != 0 && crc != data_crc)
          throw McapError(where + ": the data section's CRC does not match (Data End)");
        data_end_seen_ = true;
        in_summary = true;
        break;
      }
      case kStatistics: {
        Statistics s;
        s.message_count = c.get<std::uint64_t>();
        s.schema_count = c.get<std::uint16_t>();
        s.channel_count = c.get<std::uint32_t>();
        c.get<std::uint32_t>();
        c.get<std::uint32_t>();
        s.chunk_count = c.get<std::uint32_t>();
        s.message_start_time = c.get<std::uint64_t>();
        s.message_end_time = c.get<std::uint64_t>();
        Cursor counts(c.take(c.get<std::uint32_t>()), where);
        while (!counts.at_end()) {
          const auto channel = counts.get<std::uint16_t>();
          s.channel_message_counts[channel] = counts.get<std::uint64_t>();
        }
        const std::uint32_t chunks_seen = stats_.chunk_count;
        stats_ = s;
        statistics_seen_ = true;
        if (s.chunk_count != chunks_seen)
          throw McapError(where + ": the statistics count " + std::to_string(s.chunk_count) +
                          " chunks, the file holds " + std::to_string(chunks_seen));
        break;
      }
      case kFooter: {
        const auto summary_start = c.get<std::uint64_t>();
        c.get<std::uint64_t>();
        const auto summary_crc = c.get<std::uint32_t>();
        if (summary_crc != 0 && summary_start != 0) {
          const std::uint64_t from = summary_start - base_offset;
          const std::uint64_t to = body_offset + 16;  // through summary_offset_start
          if (from > to) throw McapError(where + ": summary_start past the footer");
          if (crc32(records.subspan(static_cast<std::size_t>(from),
                                    static_cast<std::size_t>(to - from))) != summary_crc)
            throw McapError(where + ": the summary's CRC does not match (Footer)");
        }
        break;
      }
      default:
        break;  // message indexes, chunk indexes, summary offsets, others: not needed to read
    }
  }
}

void Reader::for_each_message(const std::function<void(const MessageView&)>& visit) const {
  for (const Stored& m : messages_) {
    const auto it = std::find_if(channels_.begin(), channels_.end(),
                                 [&](const Channel& c) { return c.id == m.channel_id; });
    visit(MessageView{&*it, m.sequence, m.log_time, m.publish_time,
                      std::span<const std::byte>(buffers_[m.buffer]).subspan(m.offset, m.size)});
  }
}

}  // namespace corvus::tools::mcap
