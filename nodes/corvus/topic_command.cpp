// corvus topic: inspect a domain's topics, as `ros2 topic` does (nodes/tools/topic_tools.hpp).
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "nodes/corvus/commands.hpp"
#include "nodes/corvus/tool_verb.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "nodes/tools/topic_tools.hpp"

namespace corvus::cli {
namespace {

struct TopicOptions {
  std::optional<int> domain_id;
  double spin_time = 2.5;
  bool show_types = false;
  bool verbose = false;
  std::string topic;
  bool once = false;
  std::string field;
  bool csv = false;
  std::size_t window = 10000;
};

void add_domain_option(CLI::App* cmd, TopicOptions& o) {
  cmd->add_option("--domain-id", o.domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)")
      ->check(non_empty());
}

tools::DiscoveryOptions discovery(const TopicOptions& o) {
  tools::DiscoveryOptions d;
  d.domain_id = o.domain_id;
  d.spin_time = std::chrono::milliseconds(static_cast<long long>(o.spin_time * 1000.0));
  return d;
}

// Runs one verb: a bad argument is one line and exit code 2.
template <class F>
int run_verb(F&& f) {
  return run_tool_verb("topic", std::forward<F>(f));
}

}  // namespace

Command add_topic_command(CLI::App& app) {
  auto opts = std::make_shared<TopicOptions>();
  CLI::App* topic = app.add_subcommand("topic", "Inspect topics: list, info, echo, hz");
  topic->require_subcommand(1);

  CLI::App* list = topic->add_subcommand("list", "Topics seen on the domain");
  add_domain_option(list, *opts);
  list->add_flag("-t,--show-types", opts->show_types, "Append each topic's type");
  list->add_option("--spin-time", opts->spin_time, "Seconds to listen to discovery")
      ->check(finite_range(0.1, 60.0))
      ->capture_default_str();

  CLI::App* info = topic->add_subcommand("info", "Type, publishers and subscriptions of a topic");
  add_domain_option(info, *opts);
  info->add_option("topic", opts->topic, "Topic name, e.g. /sim/clock")->required();
  info->add_flag("-v,--verbose", opts->verbose, "Each endpoint's node, GID and QoS");
  info->add_option("--spin-time", opts->spin_time, "Seconds to listen to discovery")
      ->check(finite_range(0.1, 60.0))
      ->capture_default_str();

  CLI::App* echo = topic->add_subcommand("echo", "Print the messages of a topic");
  add_domain_option(echo, *opts);
  echo->add_option("topic", opts->topic, "Topic name, e.g. /sim/clock")->required();
  echo->add_flag("--once", opts->once, "Exit after the first message");
  echo->add_option("--field", opts->field, "Print only this field, e.g. header.step");
  echo->add_flag("--csv", opts->csv, "One comma-separated line per message (header first)");

  CLI::App* hz = topic->add_subcommand("hz", "Publication rate of a topic");
  add_domain_option(hz, *opts);
  hz->add_option("topic", opts->topic, "Topic name, e.g. /sim/clock")->required();
  hz->add_option("-w,--window", opts->window, "Intervals in the statistics window")
      // Bounded: the window holds one time per interval (80 MB at the bound), and 2^64 − 1
      // (what "-1" wraps to) would overflow window + 1.
      ->check(CLI::Range(std::size_t{1}, std::size_t{10'000'000}))
      ->capture_default_str();

  return [opts, list, info, echo, hz]() {
    const TopicOptions& o = *opts;
    // SIGINT/SIGTERM end every verb cleanly (entities deleted, no /dev/shm file left).
    dds::install_shutdown_handlers();
    const tools::StopFn stop = [] { return dds::shutdown_requested(); };
    if (list->parsed()) {
      return run_verb([&] {
        tools::ListOptions lo;
        lo.discovery = discovery(o);
        lo.show_types = o.show_types;
        tools::topic_list(lo, std::cout, stop);
      });
    }
    if (info->parsed()) {
      return run_verb([&] {
        tools::InfoOptions io;
        io.discovery = discovery(o);
        io.topic = o.topic;
        io.verbose = o.verbose;
        tools::topic_info(io, std::cout, stop);
      });
    }
    if (echo->parsed()) {
      return run_verb([&] {
        tools::EchoOptions eo;
        eo.discovery = discovery(o);
        eo.topic = o.topic;
        eo.field = o.field;
        eo.csv = o.csv;
        eo.max_messages = o.once ? 1 : 0;
        eo.log = &std::cerr;
        tools::topic_echo(eo, std::cout, stop);
      });
    }
    return run_verb([&] {
      tools::HzOptions ho;
      ho.discovery = discovery(o);
      ho.topic = o.topic;
      ho.window = o.window;
      ho.log = &std::cerr;
      tools::topic_hz(ho, std::cout, stop);
    });
  };
}

}  // namespace corvus::cli
