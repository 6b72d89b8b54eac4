// `corvus bridge`: a live view of the graph for Foxglove and other clients of the Foxglove
// WebSocket protocol v1 (subprotocol foxglove.websocket.v1, the protocol of foxglove_bridge; spec
// in foxglove/ws-protocol docs/spec.md), served with websocketpp (Debian's libwebsocketpp-dev).
//
// - On connection: Server Info (capability clientPublish, encoding cdr), then one Advertise with
//   every corvus topic as a channel (encoding cdr, schemaEncoding ros2idl, the type's ros2idl
//   definition: nodes/tools/ros2idl.hpp). Channel ids are the topic table's order, from 1.
// - Subscribe / Unsubscribe: the payloads of a subscribed channel (CDR with its encapsulation
//   header, as on the wire) are streamed as binary Message Data with the reception time.
// - Client Advertise / Client Message Data: a client may publish only to the topics the bridge
//   was started with (`--publish /ground/outage`), with encoding cdr and the topic's own schema
//   name; each payload must decode as that type before it is published.
// - Anything else a client sends (not JSON, an unknown op, a subscription to a channel that does
//   not exist, a reused id, a publication to a topic it may not publish, a payload that does not
//   decode) gets one Status message of level error naming the problem and changes nothing.
//
// It binds to 127.0.0.1 unless told otherwise. Every topic is read with the QoS table's profile
// from the start, so a late subscriber sees the TRANSIENT_LOCAL history of the readers it has.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "nodes/tools/topic_tools.hpp"
#include "nodes/dds/tool_names.hpp"

namespace corvus::tools {

struct BridgeOptions {
  std::optional<int> domain_id;
  std::string address = "127.0.0.1";
  int port = 8765;                          ///< 0: any free port (reported to on_listening)
  std::vector<std::string> publish_topics;  ///< topics clients may publish to
  std::ostream* log = nullptr;
  std::string node_name{dds::tool_names::bridge};
  /// Called once the server listens, with its port.
  std::function<void(int port)> on_listening;
};

/// Serves until `stop()` returns true (polled every 100 ms). ArgumentError for a bad option (an
/// unknown --publish topic, a port out of range) before anything is opened; ToolError if the
/// address cannot be bound.
void run_bridge(const BridgeOptions& options, const StopFn& stop);

}  // namespace corvus::tools
