// corvus bag: record topics into a bag (MCAP, or rosbag2's sqlite3 layout), describe it, play it
// back, export a topic as CSV (nodes/tools/bag.hpp).
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nodes/corvus/commands.hpp"
#include "nodes/corvus/tool_verb.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/tools/bag.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "sim/base/atomic_file.hpp"

namespace corvus::cli {
namespace {

struct BagOptions {
  std::optional<int> domain_id;
  std::string output;
  std::vector<std::string> topics;
  bool all = false;
  bool subscribe_now = false;
  std::string storage = "mcap";
  std::string compression = "none";
  std::string bag;
  double rate = 1.0;
  double wait_for_readers = 1.0;
  std::string topic;                ///< export --topic
  std::vector<std::string> fields;  ///< export --fields
  std::string csv_output;           ///< export -o
};

template <class F>
int run_verb(F&& f) {
  return run_tool_verb("bag", std::forward<F>(f));
}

// `bag export`: every failure, not only a bad argument, is one "corvus bag export: ..." line (a
// message that does not decode, an unwritable -o: exit 1).
template <class F>
int run_export(F&& f) {
  try {
    return run_tool_verb("bag export", std::forward<F>(f));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "corvus bag export: %s\n", e.what());
    return 1;
  }
}

}  // namespace

Command add_bag_command(CLI::App& app) {
  auto opts = std::make_shared<BagOptions>();
  CLI::App* bag = app.add_subcommand("bag", "Record topics into a bag, describe it, play it back");
  bag->require_subcommand(1);

  CLI::App* record = bag->add_subcommand("record", "Record topics until SIGINT/SIGTERM");
  record
      ->add_option("--domain-id", opts->domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)")
      ->check(non_empty());
  record->add_option("-o,--output", opts->output,
                     "Bag directory to create (default corvus_bag_YYYY_MM_DD-HH_MM_SS)");
  record->add_flag("-a,--all", opts->all, "Record every corvus topic that has a publisher");
  record->add_flag("--subscribe-now", opts->subscribe_now,
                   "Subscribe at once with the QoS table's profiles, without waiting for "
                   "publishers (what corvus launch --record uses)");
  record->add_option("topics", opts->topics, "Topics to record, e.g. /sim/clock /fsw/config");
  record
      ->add_option("-s,--storage", opts->storage,
                   "mcap (chunked, indexed, with each type's ros2idl definition) or sqlite3 "
                   "(rosbag2's database)")
      ->check(CLI::IsMember({"sqlite3", "mcap"}))
      ->capture_default_str();
  record->add_option("--compression", opts->compression, "MCAP chunk compression: none or zstd")
      ->check(CLI::IsMember({"none", "zstd"}))
      ->capture_default_str();

  CLI::App* info = bag->add_subcommand("info", "Describe a bag (also one whose recorder died)");
  info->add_option("bag", opts->bag, "Bag directory")->required();

  CLI::App* play = bag->add_subcommand("play", "Republish a bag with its recorded timing");
  play->add_option("--domain-id", opts->domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)")
      ->check(non_empty());
  play->add_option("bag", opts->bag, "Bag directory")->required();
  play->add_option("-r,--rate", opts->rate, "Playback rate (2 = twice as fast)")
      ->check(finite_range(1e-6, 1e6))
      ->capture_default_str();
  play->add_option("--wait-for-readers", opts->wait_for_readers,
                   "Seconds to wait for subscribers before the first message")
      ->check(finite_range(0.0, 60.0))
      ->capture_default_str();

  CLI::App* export_csv =
      bag->add_subcommand("export", "Write one CSV row per recorded message of a topic");
  export_csv->add_option("bag", opts->bag, "Bag directory")->required();
  export_csv->add_option("--topic", opts->topic, "Topic to export, e.g. /sim/resources")
      ->required();
  export_csv
      ->add_option("--fields", opts->fields,
                   "Columns to keep, by dotted-path prefix, e.g. header.step,probabilities "
                   "(default: all)")
      ->delimiter(',');
  export_csv->add_option("-o,--output", opts->csv_output,
                         "CSV file to write, whole or not at all (default: stdout)");

  return [opts, record, info, export_csv]() {
    const BagOptions& o = *opts;
    if (export_csv->parsed()) {
      return run_export([&] {
        const tools::BagCsv csv = tools::export_bag_csv(o.bag, o.topic, o.fields);
        if (o.csv_output.empty()) {
          std::cout << csv.text << std::flush;
          if (!std::cout) throw tools::ToolError("cannot write the CSV to stdout");
          return;
        }
        write_file_atomically(o.csv_output, csv.text);
        std::printf("exported %llu messages of %s (%zu columns) to %s\n",
                    static_cast<unsigned long long>(csv.rows), o.topic.c_str(), csv.columns,
                    o.csv_output.c_str());
      });
    }
    if (info->parsed()) {
      return run_verb([&] { std::cout << tools::format_bag_info(tools::read_bag(o.bag)); });
    }
    dds::install_shutdown_handlers();
    const tools::StopFn stop = [] { return dds::shutdown_requested(); };
    if (record->parsed()) {
      return run_verb([&] {
        tools::RecordOptions ro;
        ro.domain_id = o.domain_id;
        ro.output = o.output;
        ro.topics = o.topics;
        ro.all = o.all;
        ro.subscribe_now = o.subscribe_now;
        ro.storage = o.storage == "mcap" ? tools::BagStorage::mcap : tools::BagStorage::sqlite3;
        if (o.compression == "zstd" && ro.storage != tools::BagStorage::mcap)
          throw tools::ArgumentError("--compression zstd: only for --storage mcap");
        ro.compression =
            o.compression == "zstd" ? tools::BagCompression::zstd : tools::BagCompression::none;
        ro.log = &std::cerr;
        const tools::BagSummary bag = tools::record_bag(ro, stop);
        std::printf("recorded %llu messages on %zu topics to %s\n",
                    static_cast<unsigned long long>(bag.message_count), bag.topics.size(),
                    bag.directory.c_str());
      });
    }
    return run_verb([&] {
      tools::PlayOptions po;
      po.domain_id = o.domain_id;
      po.bag = o.bag;
      po.rate = o.rate;
      po.wait_for_readers =
          std::chrono::milliseconds(static_cast<long long>(o.wait_for_readers * 1000.0));
      po.log = &std::cerr;
      const tools::PlaySummary s = tools::play_bag(po, stop);
      std::printf("played %llu messages in %.3f s%s\n",
                  static_cast<unsigned long long>(s.published), s.wall_seconds,
                  s.stopped ? " (stopped)" : "");
      if (s.failed > 0) {
        throw tools::ToolError(std::to_string(s.failed) + " messages could not be published");
      }
    });
  };
}

}  // namespace corvus::cli
