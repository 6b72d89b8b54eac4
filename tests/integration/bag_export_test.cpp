// corvus bag export (nodes/tools/bag.hpp): one CSV row per recorded message of a topic, one column
// per leaf field, sequences widened to their longest instance, numbers as `topic echo` prints them
// (and read back bit for bit), --fields selection by dotted-path prefix, and one clear error for a
// missing bag, a topic the bag does not have and an unknown field.
//
// The bags are written here directly in rosbag2's sqlite3 layout (the schema `bag record` creates,
// payloads serialized by the generated code), without DDS. BagExportCli.WriteBagForCliTests writes
// the bag the command-line tests of tests/CMakeLists.txt export (when CORVUS_BAG_EXPORT_CLI_BAG
// names where).
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "corvus/msg/simPubSubTypes.h"

#include "nodes/tools/bag.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace ct = corvus::tools;
namespace msg = corvus::msg;
namespace fs = std::filesystem;
using corvus::test::TempDir;

// ---- writing a bag ------------------------------------------------------------------------------

template <class PubSubT>
std::vector<std::uint8_t> serialized(const typename PubSubT::type& m) {
  PubSubT type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  auto* data = const_cast<typename PubSubT::type*>(&m);
  if (!type.serialize(data, &payload)) return {};
  return {payload.data, payload.data + payload.length};
}

struct TopicRow {
  std::string name;
  std::string type;
  std::string serialization_format = "cdr";
};

struct MessageRow {
  std::string topic;
  std::int64_t timestamp = 0;
  std::vector<std::uint8_t> data;
};

void check_sqlite(int rc, sqlite3* db, const char* what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE) {
    throw std::runtime_error(std::string(what) + ": " + sqlite3_errmsg(db));
  }
}

// DIR/DIR_0.db3 with rosbag2's tables (the rows in the order given), then metadata.yaml.
void write_bag(const fs::path& dir, const std::vector<TopicRow>& topics,
               const std::vector<MessageRow>& messages) {
  fs::create_directories(dir);
  const fs::path db_path = dir / (dir.filename().string() + "_0.db3");
  sqlite3* db = nullptr;
  check_sqlite(
      sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr),
      db, "open");
  check_sqlite(
      sqlite3_exec(db,
                   "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT "
                   "NULL, serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
                   "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
                   "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
                   "CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
                   nullptr, nullptr, nullptr),
      db, "schema");
  sqlite3_stmt* stmt = nullptr;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    check_sqlite(sqlite3_prepare_v2(db,
                                    "INSERT INTO topics (id, name, type, serialization_format, "
                                    "offered_qos_profiles) VALUES (?, ?, ?, ?, '')",
                                    -1, &stmt, nullptr),
                 db, "prepare");
    sqlite3_bind_int64(stmt, 1, static_cast<sqlite3_int64>(i + 1));
    sqlite3_bind_text(stmt, 2, topics[i].name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(stmt, 3, topics[i].type.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(stmt, 4, topics[i].serialization_format.c_str(), -1, SQLITE_TRANSIENT);
    check_sqlite(sqlite3_step(stmt), db, "insert topic");
    sqlite3_finalize(stmt);
  }
  for (const MessageRow& m : messages) {
    std::int64_t topic_id = 0;
    for (std::size_t i = 0; i < topics.size(); ++i) {
      if (topics[i].name == m.topic) topic_id = static_cast<std::int64_t>(i + 1);
    }
    check_sqlite(
        sqlite3_prepare_v2(db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                           -1, &stmt, nullptr),
        db, "prepare");
    sqlite3_bind_int64(stmt, 1, topic_id);
    sqlite3_bind_int64(stmt, 2, m.timestamp);
    sqlite3_bind_blob(stmt, 3, m.data.data(), static_cast<int>(m.data.size()), SQLITE_TRANSIENT);
    check_sqlite(sqlite3_step(stmt), db, "insert message");
    sqlite3_finalize(stmt);
  }
  sqlite3_close(db);
  std::ofstream(dir / "metadata.yaml") << ct::metadata_yaml(ct::read_bag(dir.string()));
}

// ---- reading the CSV back (RFC 4180) ------------------------------------------------------------

using Rows = std::vector<std::vector<std::string>>;

Rows parse_csv(const std::string& text) {
  Rows rows;
  std::vector<std::string> row;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(std::move(cell));
      cell.clear();
    } else if (c == '\n') {
      row.push_back(std::move(cell));
      cell.clear();
      rows.push_back(std::move(row));
      row.clear();
    } else {
      cell += c;
    }
  }
  EXPECT_FALSE(quoted) << "unterminated quote";
  EXPECT_TRUE(cell.empty() && row.empty()) << "the CSV does not end in a newline";
  return rows;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::string cell;
  for (char c : s) {
    if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// The cell read back with strtod is the same double, bit for bit, and reads as topic echo prints.
void expect_exact(const std::string& cell, double expected, const std::string& what) {
  EXPECT_EQ(cell, ct::format_double(expected)) << what;
  char* end = nullptr;
  const double parsed = std::strtod(cell.c_str(), &end);
  EXPECT_EQ(*end, '\0') << what << ": '" << cell << "'";
  EXPECT_EQ(std::bit_cast<std::uint64_t>(parsed), std::bit_cast<std::uint64_t>(expected))
      << what << ": '" << cell << "' reads back as " << parsed;
}

std::string error_of(const std::string& bag, const std::string& topic,
                     const std::vector<std::string>& fields = {}) {
  try {
    ct::export_bag_csv(bag, topic, fields);
  } catch (const ct::ArgumentError& e) {
    return e.what();
  }
  ADD_FAILURE() << "export of " << topic << " from " << bag << " was accepted";
  return {};
}

// ---- the messages -------------------------------------------------------------------------------

constexpr std::int64_t kT0 = 1'700'000'000'123'456'789;  // ns since the Unix epoch

msg::Resources resources_at(std::int64_t step) {
  const double k = static_cast<double>(step);
  msg::Resources r;
  r.header().step(step);
  r.header().sim_time_ns(step * 180'000'000'000);
  r.header().source("sim");
  r.charge_wh((k + 1.0) / 3.0);        // 0.3333333333333333 ...
  r.charge_fraction(0.1 * k);          // 0.30000000000000004 at step 3
  r.eclipse_factor(1e-7 * (k + 1.0));  // scientific notation
  r.min_charge_fraction_step(-2.5e-5 * k);
  r.wheel_momentum_b_nms({0.1 * k, -1.0 / 7.0, 6.02214076e23});
  r.stored_data_bits(1.5e9);
  r.data_capacity_bits(4e16);
  r.wheel_overspeed(step == 2);
  return r;
}

msg::Request request_with(std::int64_t step, std::size_t n_probabilities, const char* policy) {
  msg::Request r;
  r.header().step(step);
  r.header().source("policy");
  r.mode(static_cast<std::int32_t>(step % 3));
  r.delta_v_m_s({0.5, 0.0, -0.5});
  std::vector<double> p;
  for (std::size_t i = 0; i < n_probabilities; ++i) {
    p.push_back(1.0 / static_cast<double>(i + 3) + 1e-3 * static_cast<double>(step));
  }
  r.probabilities(p);
  r.value(-12.125 + static_cast<double>(step));
  r.policy(policy);
  return r;
}

const std::vector<std::size_t> kProbabilityCounts = {13, 5, 0, 13, 2};
const char* const kPolicies[] = {"ppo", "ppo, \"v2\"", "", "a\nb", "plain"};

// /sim/resources at steps 0..4 and /policy/request at steps 0..4 (13, 5, 0, 13, 2 probabilities),
// interleaved, 10 ms apart.
void write_mission_bag(const fs::path& dir) {
  std::vector<MessageRow> rows;
  for (std::int64_t k = 0; k < 5; ++k) {
    rows.push_back({"/sim/resources", kT0 + k * 10'000'000,
                    serialized<msg::ResourcesPubSubType>(resources_at(k))});
    rows.push_back({"/policy/request", kT0 + k * 10'000'000 + 1'000,
                    serialized<msg::RequestPubSubType>(request_with(
                        k, kProbabilityCounts[static_cast<std::size_t>(k)], kPolicies[k]))});
  }
  write_bag(dir,
            {{"/sim/resources", "corvus/msg/Resources"}, {"/policy/request", "corvus/msg/Request"}},
            rows);
}

// ---- exports ------------------------------------------------------------------------------------

TEST(BagExport, EveryFieldOfEveryMessageWithExactNumbers) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "mission";
  write_mission_bag(bag);

  const ct::BagCsv csv = ct::export_bag_csv(bag.string(), "/sim/resources");
  EXPECT_EQ(csv.rows, 5u);
  const Rows rows = parse_csv(csv.text);
  ASSERT_EQ(rows.size(), 6u) << csv.text;  // header + 5
  // The header: recv_time_ns, then the leaves as `topic echo --csv` names them (Resources has
  // structs and fixed arrays only, so the two flattenings agree column for column).
  const std::vector<std::string>& header = rows[0];
  EXPECT_EQ(header, split("recv_time_ns," + ct::csv_header(ct::to_value(msg::Resources{}))));
  EXPECT_EQ(csv.columns, header.size());
  ASSERT_GE(header.size(), 5u);
  EXPECT_EQ(header[0], "recv_time_ns");
  EXPECT_EQ(header[1], "header.step");
  EXPECT_EQ(header[2], "header.sim_time_ns");
  EXPECT_EQ(header[3], "header.source");
  EXPECT_EQ(column(header, "wheel_momentum_b_nms.1") + 1, column(header, "wheel_momentum_b_nms.2"));

  for (std::int64_t k = 0; k < 5; ++k) {
    const std::vector<std::string>& row = rows[static_cast<std::size_t>(k) + 1];
    const std::string at = "step " + std::to_string(k);
    ASSERT_EQ(row.size(), header.size()) << at;
    const msg::Resources r = resources_at(k);
    EXPECT_EQ(row[0], std::to_string(kT0 + k * 10'000'000)) << at;
    EXPECT_EQ(row[column(header, "header.step")], std::to_string(k));
    EXPECT_EQ(row[column(header, "header.sim_time_ns")], std::to_string(k * 180'000'000'000));
    EXPECT_EQ(row[column(header, "header.source")], "sim");
    EXPECT_EQ(row[column(header, "stored_data_bits")], "1500000000.0") << at;
    expect_exact(row[column(header, "stored_data_bits")], 1.5e9, at);
    EXPECT_EQ(row[column(header, "data_capacity_bits")], "4e+16") << at;
    expect_exact(row[column(header, "data_capacity_bits")], 4e16, at);
    expect_exact(row[column(header, "charge_wh")], r.charge_wh(), at + " charge_wh");
    expect_exact(row[column(header, "charge_fraction")], r.charge_fraction(), at + " fraction");
    expect_exact(row[column(header, "eclipse_factor")], r.eclipse_factor(), at + " eclipse");
    expect_exact(row[column(header, "min_charge_fraction_step")], r.min_charge_fraction_step(),
                 at + " min charge");
    for (std::size_t i = 0; i < 3; ++i) {
      expect_exact(row[column(header, "wheel_momentum_b_nms." + std::to_string(i))],
                   r.wheel_momentum_b_nms()[i], at + " momentum");
    }
    EXPECT_EQ(row[column(header, "wheel_overspeed")], k == 2 ? "true" : "false");
  }
  EXPECT_EQ(rows[4][column(header, "charge_fraction")], "0.30000000000000004");
  EXPECT_EQ(rows[1][column(header, "eclipse_factor")], "1e-07");
  EXPECT_EQ(rows[1][column(header, "wheel_momentum_b_nms.2")], "6.02214076e+23");
}

TEST(BagExport, SequencesGetTheLongestInstancesColumnsAndShorterOnesLeaveEmptyCells) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "mission";
  write_mission_bag(bag);

  const ct::BagCsv csv = ct::export_bag_csv(bag.string(), "/policy/request");
  EXPECT_EQ(csv.rows, 5u);
  const Rows rows = parse_csv(csv.text);
  ASSERT_EQ(rows.size(), 6u) << csv.text;
  const std::vector<std::string>& header = rows[0];
  // topic echo --csv keeps the sequence in one cell; the export gives it 13 columns in its place.
  std::string expected = "recv_time_ns," + ct::csv_header(ct::to_value(msg::Request{}));
  std::string probabilities;
  for (int i = 0; i < 13; ++i) probabilities += ",probabilities." + std::to_string(i);
  const std::size_t at = expected.find(",probabilities,");
  ASSERT_NE(at, std::string::npos) << expected;
  expected.replace(at, std::string(",probabilities,").size(), probabilities + ",");
  EXPECT_EQ(header, split(expected));
  EXPECT_EQ(csv.text.substr(0, csv.text.find('\n')), expected);
  EXPECT_EQ(std::count(header.begin(), header.end(), "probabilities.13"), 0);

  const std::size_t p0 = column(header, "probabilities.0");
  for (std::int64_t k = 0; k < 5; ++k) {
    const std::vector<std::string>& row = rows[static_cast<std::size_t>(k) + 1];
    ASSERT_EQ(row.size(), header.size());
    const std::size_t n = kProbabilityCounts[static_cast<std::size_t>(k)];
    const msg::Request r = request_with(k, n, kPolicies[k]);
    EXPECT_EQ(row[0], std::to_string(kT0 + k * 10'000'000 + 1'000));
    EXPECT_EQ(row[column(header, "header.step")], std::to_string(k));
    for (std::size_t i = 0; i < 13; ++i) {
      const std::string what = "step " + std::to_string(k) + " probabilities." + std::to_string(i);
      EXPECT_EQ(header[p0 + i], "probabilities." + std::to_string(i));
      if (i < n) {
        expect_exact(row[p0 + i], r.probabilities()[i], what);
      } else {
        EXPECT_EQ(row[p0 + i], "") << what;
      }
    }
    expect_exact(row[column(header, "value")], r.value(), "value");
    expect_exact(row[column(header, "delta_v_m_s.2")], -0.5, "delta_v_m_s.2");
    // Strings read back as they were sent (quoted in the file where RFC 4180 needs it).
    EXPECT_EQ(row[column(header, "policy")], kPolicies[k]);
  }
  EXPECT_NE(csv.text.find(",\"ppo, \"\"v2\"\"\"\n"), std::string::npos) << csv.text;
  EXPECT_NE(csv.text.find(",\"a\nb\"\n"), std::string::npos) << csv.text;
  EXPECT_NE(csv.text.find(",plain\n"), std::string::npos) << csv.text;
  // Step 2 has no probabilities: 13 empty cells in a row.
  EXPECT_NE(csv.text.find(",-0.5" + std::string(14, ',') + "-10.125,"), std::string::npos)
      << csv.text;
}

TEST(BagExport, SequencesOfStructsFlattenPerElement) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "nav";
  std::vector<MessageRow> rows;
  for (std::int64_t k = 0; k < 3; ++k) {
    msg::Measurement m;
    m.header().step(k);
    std::vector<msg::LandmarkObservation> seen;
    for (std::int64_t i = 0; i < 2 - k; ++i) {
      msg::LandmarkObservation o;
      o.landmark_id(static_cast<std::uint32_t>(100 * k + i));
      o.line_of_sight_b({0.6, -0.8, 1.0 / 3.0});
      seen.push_back(o);
    }
    m.landmarks(seen);
    m.wheel_speed_rad_s(std::vector<double>(static_cast<std::size_t>(k) + 1, 0.25));
    rows.push_back({"/sim/measurement", kT0 + k, serialized<msg::MeasurementPubSubType>(m)});
  }
  write_bag(bag, {{"/sim/measurement", "corvus/msg/Measurement"}}, rows);

  const Rows csv = parse_csv(ct::export_bag_csv(bag.string(), "/sim/measurement").text);
  ASSERT_EQ(csv.size(), 4u);
  const std::vector<std::string>& header = csv[0];
  const std::size_t l0 = column(header, "landmarks.0.landmark_id");
  const std::vector<std::string> expected = {
      "landmarks.0.landmark_id",       "landmarks.0.line_of_sight_b.0",
      "landmarks.0.line_of_sight_b.1", "landmarks.0.line_of_sight_b.2",
      "landmarks.1.landmark_id",       "landmarks.1.line_of_sight_b.0",
      "landmarks.1.line_of_sight_b.1", "landmarks.1.line_of_sight_b.2"};
  ASSERT_LE(l0 + expected.size(), header.size());
  EXPECT_EQ(std::vector<std::string>(header.begin() + static_cast<std::ptrdiff_t>(l0),
                                     header.begin() + static_cast<std::ptrdiff_t>(l0) + 8),
            expected);
  EXPECT_EQ(column(header, "wheel_speed_rad_s.2") + 1, l0);
  EXPECT_EQ(csv[1][l0], "0");
  EXPECT_EQ(csv[1][l0 + 4], "1");
  expect_exact(csv[1][l0 + 7], 1.0 / 3.0, "line of sight");
  EXPECT_EQ(csv[2][l0], "100");
  EXPECT_EQ(csv[2][l0 + 4], "");
  EXPECT_EQ(csv[2][l0 + 7], "");
  EXPECT_EQ(csv[3][l0], "");
  EXPECT_EQ(csv[3][column(header, "wheel_speed_rad_s.2")], "0.25");
  EXPECT_EQ(csv[1][column(header, "wheel_speed_rad_s.1")], "");
}

TEST(BagExport, FieldsSelectColumnsByDottedPrefixInTheOrderGiven) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "mission";
  write_mission_bag(bag);

  std::string probabilities;
  for (int i = 0; i < 13; ++i) probabilities += ",probabilities." + std::to_string(i);
  ct::BagCsv csv =
      ct::export_bag_csv(bag.string(), "/policy/request", {"header.step", "probabilities"});
  Rows rows = parse_csv(csv.text);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0], split("recv_time_ns,header.step" + probabilities));
  EXPECT_EQ(csv.columns, 15u);
  EXPECT_EQ(rows[2],
            split(std::to_string(kT0 + 10'000'000 + 1'000) + ",1," +
                  ct::format_double(1.0 / 3 + 1e-3) + "," + ct::format_double(0.25 + 1e-3) + "," +
                  ct::format_double(0.2 + 1e-3) + "," + ct::format_double(1.0 / 6 + 1e-3) + "," +
                  ct::format_double(1.0 / 7 + 1e-3) + ",,,,,,,,"));
  EXPECT_EQ(rows[3], split(std::to_string(kT0 + 20'000'000 + 1'000) + ",2" + std::string(13, ',')));

  // A struct prefix keeps all its leaves; an element index keeps that element; a column named
  // twice appears once, where it is first selected.
  csv = ct::export_bag_csv(bag.string(), "/policy/request",
                           {"probabilities.3", "header", "header.step", "delta_v_m_s.2"});
  rows = parse_csv(csv.text);
  EXPECT_EQ(rows[0], split("recv_time_ns,probabilities.3,header.step,header.sim_time_ns,"
                           "header.source,delta_v_m_s.2"));
  EXPECT_EQ(rows[1], split(std::to_string(kT0 + 1'000) + "," + ct::format_double(1.0 / 6) +
                           ",0,0,policy,-0.5"));
  EXPECT_EQ(rows[5][1], "");  // step 4 has 2 probabilities

  // Prefixes stop at dots: "header.s" is not a prefix of header.step.
  EXPECT_NE(error_of(bag.string(), "/policy/request", {"header.s"}).find("no field 'header.s'"),
            std::string::npos);
}

TEST(BagExport, ATopicWithoutMessagesIsAHeaderRow) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "quiet";
  write_bag(bag, {{"/policy/request", "corvus/msg/Request"}}, {});
  const ct::BagCsv csv = ct::export_bag_csv(bag.string(), "/policy/request", {"header.step"});
  EXPECT_EQ(csv.text, "recv_time_ns,header.step\n");
  EXPECT_EQ(csv.rows, 0u);
  // No message has a probability: the sequence is a field, with no columns.
  EXPECT_EQ(ct::export_bag_csv(bag.string(), "/policy/request", {"probabilities"}).text,
            "recv_time_ns\n");
}

// ---- errors -------------------------------------------------------------------------------------

TEST(BagExportErrors, OneClearLineForEachBadArgument) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "mission";
  write_mission_bag(bag);

  EXPECT_EQ(error_of((tmp.path / "nope").string(), "/sim/resources"),
            "bag '" + (tmp.path / "nope").string() + "': no such directory");
  EXPECT_EQ(error_of(tmp.path.string(), "/sim/resources"),
            "bag '" + tmp.path.string() + "': not a bag (no .db3 or .mcap file)");
  EXPECT_EQ(error_of(bag.string(), "/sim/clock"),
            "--topic /sim/clock: not in bag '" + bag.string() +
                "' (its topics: /sim/resources, /policy/request)");
  EXPECT_EQ(error_of(bag.string(), "/sim/clok"),
            "--topic /sim/clok: not in bag '" + bag.string() +
                "' (its topics: /sim/resources, /policy/request)");

  EXPECT_EQ(error_of(bag.string(), "/sim/resources", {"header.nope"}),
            "--fields header.nope: /sim/resources (corvus/msg/Resources) has no field "
            "'header.nope' ('header' has: step, sim_time_ns, source)");
  const std::string nope = error_of(bag.string(), "/sim/resources", {"header.step", "nope"});
  EXPECT_EQ(nope.rfind("--fields nope: /sim/resources (corvus/msg/Resources) has no field 'nope' "
                       "(fields: header, charge_wh, ",
                       0),
            0u)
      << nope;
  EXPECT_EQ(error_of(bag.string(), "/sim/resources", {"wheel_momentum_b_nms.3"}),
            "--fields wheel_momentum_b_nms.3: /sim/resources (corvus/msg/Resources) has no field "
            "'wheel_momentum_b_nms.3' ('wheel_momentum_b_nms' is an array of 3 elements)");
  EXPECT_EQ(error_of(bag.string(), "/sim/resources", {"header.step.x"}),
            "--fields header.step.x: /sim/resources (corvus/msg/Resources) has no field "
            "'header.step.x' ('header.step' is not a struct)");
  EXPECT_EQ(error_of(bag.string(), "/sim/resources", {"header."}),
            "--fields header.: /sim/resources (corvus/msg/Resources) has no field 'header.' "
            "('header' has: step, sim_time_ns, source)");
  EXPECT_EQ(error_of(bag.string(), "/policy/request", {"probabilities.13"}),
            "--fields probabilities.13: /policy/request (corvus/msg/Request) has no column "
            "'probabilities.13' (the longest 'probabilities' in the bag has 13 elements)");
  EXPECT_EQ(error_of(bag.string(), "/policy/request", {"probabilities.first"}),
            "--fields probabilities.first: /policy/request (corvus/msg/Request) has no field "
            "'probabilities.first' ('probabilities' is a sequence: expected an index)");
  const std::string empty = error_of(bag.string(), "/policy/request", {""});
  EXPECT_EQ(empty.rfind("--fields : /policy/request (corvus/msg/Request) has no field ''", 0), 0u)
      << empty;
}

TEST(BagExportErrors, TopicsThatCannotBeDecodedAreRefused) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "foreign";
  write_bag(bag,
            {{"/sim/resources", "corvus/msg/Clock"},
             {"/rosout", "rcl_interfaces/msg/Log"},
             {"/policy/request", "corvus/msg/Request", "json"}},
            {{"/rosout", kT0, {0, 1, 0, 0}}});
  EXPECT_EQ(error_of(bag.string(), "/sim/resources"),
            "bag '" + bag.string() +
                "': topic /sim/resources has type corvus/msg/Clock, corvus's /sim/resources is "
                "corvus/msg/Resources");
  EXPECT_EQ(
      error_of(bag.string(), "/rosout"),
      "bag '" + bag.string() + "': topic /rosout (rcl_interfaces/msg/Log) is not a corvus topic");
  EXPECT_EQ(error_of(bag.string(), "/policy/request"),
            "bag '" + bag.string() + "': topic /policy/request is serialized as json, not cdr");
}

TEST(BagExportErrors, AMessageThatDoesNotDecodeIsARunTimeError) {
  TempDir tmp("corvus_bag_export_test_");
  const fs::path bag = tmp.path / "torn";
  std::vector<std::uint8_t> torn = serialized<msg::RequestPubSubType>(request_with(1, 13, "ppo"));
  torn.resize(20);
  write_bag(bag, {{"/policy/request", "corvus/msg/Request"}},
            {{"/policy/request", kT0, serialized<msg::RequestPubSubType>(request_with(0, 2, "x"))},
             {"/policy/request", kT0 + 1, torn}});
  // A field the type does not have is refused before any payload is decoded.
  EXPECT_EQ(error_of(bag.string(), "/policy/request", {"header.nope"}),
            "--fields header.nope: /policy/request (corvus/msg/Request) has no field "
            "'header.nope' ('header' has: step, sim_time_ns, source)");
  try {
    ct::export_bag_csv(bag.string(), "/policy/request");
    FAIL() << "a torn payload was exported";
  } catch (const ct::ToolError& e) {
    EXPECT_EQ(std::string(e.what()), "bag '" + bag.string() +
                                         "': torn_0.db3 message 2 (/policy/request): a "
                                         "corvus/msg/Request payload of 20 bytes does not decode");
  }
}

// `bag play` decodes every payload before it publishes anything: a torn one, or one longer than its
// type can hold (a 100 kB /sim/clock), refuses the whole bag naming the topic and the message.
TEST(BagPlayErrors, ABagWithAPayloadThatDoesNotDecodeIsRefusedBeforeAnythingIsPublished) {
  TempDir tmp("corvus_bag_play_test_");
  const fs::path torn_bag = tmp.path / "torn";
  std::vector<std::uint8_t> torn = serialized<msg::RequestPubSubType>(request_with(1, 13, "ppo"));
  torn.resize(20);
  write_bag(torn_bag, {{"/policy/request", "corvus/msg/Request"}},
            {{"/policy/request", kT0, serialized<msg::RequestPubSubType>(request_with(0, 2, "x"))},
             {"/policy/request", kT0 + 1, torn}});
  const fs::path long_bag = tmp.path / "long";
  std::vector<std::uint8_t> huge = serialized<msg::ClockPubSubType>(msg::Clock{});
  huge.resize(100000, 0x5a);
  write_bag(long_bag, {{"/sim/clock", "corvus/msg/Clock"}}, {{"/sim/clock", kT0, huge}});
  const auto refusal = [](const fs::path& bag) {
    ct::PlayOptions o;
    o.bag = bag.string();
    o.domain_id = 208;
    o.wait_for_readers = std::chrono::milliseconds(0);
    try {
      ct::play_bag(o, {});
    } catch (const ct::ArgumentError& e) {
      return std::string(e.what());
    }
    return std::string("played");
  };
  EXPECT_EQ(refusal(torn_bag), "bag '" + torn_bag.string() +
                                   "' (torn_0.db3): /policy/request message 1: a "
                                   "corvus/msg/Request payload of 20 bytes does not decode; "
                                   "nothing published");
  const std::string too_long = refusal(long_bag);
  EXPECT_NE(too_long.find("/sim/clock message 0: a corvus/msg/Clock payload of 100000 bytes is "
                          "longer than the type's"),
            std::string::npos)
      << too_long;
}

// ---- the bag of the command-line tests ----------------------------------------------------------

TEST(BagExportCli, WriteBagForCliTests) {
  const char* dir = std::getenv("CORVUS_BAG_EXPORT_CLI_BAG");
  if (dir == nullptr) GTEST_SKIP() << "writes the bag of the cli.bag_export_* tests";
  fs::remove_all(dir);
  std::vector<MessageRow> rows;
  for (std::int64_t k = 0; k < 3; ++k) {
    rows.push_back(
        {"/sim/resources", 1000 + 2 * k, serialized<msg::ResourcesPubSubType>(resources_at(k))});
  }
  rows.push_back({"/policy/request", 1001,
                  serialized<msg::RequestPubSubType>(request_with(0, 2, "ppo, \"v2\""))});
  rows.push_back(
      {"/policy/request", 1003, serialized<msg::RequestPubSubType>(request_with(1, 3, "ppo"))});
  write_bag(dir,
            {{"/sim/resources", "corvus/msg/Resources"}, {"/policy/request", "corvus/msg/Request"}},
            rows);
}

}  // namespace
