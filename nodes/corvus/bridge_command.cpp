// corvus bridge: serve the running graph to Foxglove (and any Foxglove WebSocket protocol client)
// on ws://127.0.0.1:8765 (nodes/tools/bridge.hpp), until SIGINT or SIGTERM.
//
//   corvus bridge [--port 8765] [--address 127.0.0.1] [--publish /ground/outage ...]
//                 [--domain-id D]
//
// A launch file starts it as a node of kind `bridge` (nodes/launch/node_schema.cpp), whose
// parameters are these options.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nodes/corvus/commands.hpp"
#include "nodes/corvus/tool_verb.hpp"
#include "nodes/dds/shutdown.hpp"
#include "nodes/tools/bridge.hpp"

namespace corvus::cli {

Command add_bridge_command(CLI::App& app) {
  auto opts = std::make_shared<tools::BridgeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bridge", "Serve the graph's topics to Foxglove over its WebSocket protocol");
  cmd->add_option("--port", opts->port, "TCP port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--address", opts->address, "Address to bind (default loopback only)")
      ->capture_default_str();
  cmd->add_option("--publish", opts->publish_topics,
                  "A topic clients may publish to (clientPublish), e.g. /ground/outage; "
                  "repeatable");
  cmd->add_option("--domain-id", opts->domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)")
      ->check(non_empty());
  return [opts]() {
    return run_tool_verb("bridge", [&] {
      dds::install_shutdown_handlers();
      opts->log = &std::cerr;
      tools::run_bridge(*opts, [] { return dds::shutdown_requested(); });
    });
  };
}

}  // namespace corvus::cli
