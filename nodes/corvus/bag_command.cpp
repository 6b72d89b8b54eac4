// corvus bag: record topics into a rosbag2-layout sqlite3 bag, describe it, play it back
// (nodes/tools/bag.hpp).
#include <cstdio>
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

namespace corvus::cli {
namespace {

struct BagOptions {
  std::optional<int> domain_id;
  std::string output;
  std::vector<std::string> topics;
  bool all = false;
  bool subscribe_now = false;
  std::string bag;
  double rate = 1.0;
  double wait_for_readers = 1.0;
};

template <class F>
int run_verb(F&& f) {
  return run_tool_verb("bag", std::forward<F>(f));
}

}  // namespace

Command add_bag_command(CLI::App& app) {
  auto opts = std::make_shared<BagOptions>();
  CLI::App* bag = app.add_subcommand("bag", "Record topics into a bag, describe it, play it back");
  bag->require_subcommand(1);

  CLI::App* record = bag->add_subcommand("record", "Record topics until SIGINT/SIGTERM");
  record->add_option("--domain-id", opts->domain_id,
                     "DDS domain id (else CORVUS_DOMAIN_ID, else 0)");
  record->add_option("-o,--output", opts->output,
                     "Bag directory to create (default corvus_bag_YYYY_MM_DD-HH_MM_SS)");
  record->add_flag("-a,--all", opts->all, "Record every corvus topic that has a publisher");
  record->add_flag("--subscribe-now", opts->subscribe_now,
                   "Subscribe at once with the QoS table's profiles, without waiting for "
                   "publishers (what corvus launch --record uses)");
  record->add_option("topics", opts->topics, "Topics to record, e.g. /sim/clock /fsw/config");

  CLI::App* info = bag->add_subcommand("info", "Describe a bag (also one whose recorder died)");
  info->add_option("bag", opts->bag, "Bag directory")->required();

  CLI::App* play = bag->add_subcommand("play", "Republish a bag with its recorded timing");
  play->add_option("--domain-id", opts->domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)");
  play->add_option("bag", opts->bag, "Bag directory")->required();
  play->add_option("-r,--rate", opts->rate, "Playback rate (2 = twice as fast)")
      ->capture_default_str();
  play->add_option("--wait-for-readers", opts->wait_for_readers,
                   "Seconds to wait for subscribers before the first message")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();

  return [opts, record, info]() {
    const BagOptions& o = *opts;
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
