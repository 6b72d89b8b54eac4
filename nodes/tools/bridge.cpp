#include "nodes/tools/bridge.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "nodes/dds/qos.hpp"
#include "nodes/tools/graph.hpp"
#include "nodes/tools/raw_endpoint.hpp"
#include "nodes/tools/ros2idl.hpp"
#include "nodes/tools/ws_server.hpp"

namespace corvus::tools {
namespace {

using Handle = WsServer::ConnectionId;
using Json = nlohmann::json;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::uint8_t kMessageData = 0x01;  // server Message Data, client Message Data

// What one client has asked for.
struct Client {
  std::map<std::uint32_t, std::size_t> subscriptions;  // subscription id -> channel index
  std::map<std::uint32_t, std::size_t> advertised;     // client channel id -> topic index
};

template <class T>
void put(std::string& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xff));
}

class Bridge {
 public:
  Bridge(const BridgeOptions& options, Graph& graph)
      : options_(options),
        graph_(graph),
        server_(kSubprotocol, WsServer::Callbacks{
                                  [this](Handle h) { open(h); },
                                  [this](Handle h, const std::string& t) { receive(h, t, true); },
                                  [this](Handle h, const std::string& b) { receive(h, b, false); },
                                  [this](Handle h) { clients_.erase(h); }}) {
    for (const MessageType& t : message_types()) types_.push_back(&t);
    for (const std::string& name : options.publish_topics) {
      const MessageType& t = require_message_type(name);
      for (std::size_t i = 0; i < types_.size(); ++i)
        if (types_[i] == &t) publishable_.insert(i);
    }
    advertise_ = advertise_text();
  }

  void run(const StopFn& stop) {
    int port = 0;
    try {
      port = server_.listen(options_.address, options_.port);
    } catch (const std::runtime_error& e) {
      throw ToolError(std::string("bridge: ") + e.what());
    }
    // Every topic is read from the start with the table's profile; its samples are handed to the
    // server's thread, which alone touches the clients.
    for (std::size_t i = 0; i < types_.size(); ++i) {
      const MessageType& t = *types_[i];
      readers_.push_back(std::make_unique<RawReader>(
          graph_.participant(), t, reader_qos_matching({}, t.topic->qos, 100),
          [this, i](RawSample&& s) {
            auto sample = std::make_shared<RawSample>(std::move(s));
            server_.post([this, i, sample] { forward(i, *sample); });
          }));
    }
    if (options_.log != nullptr)
      *options_.log << "corvus bridge: serving the graph on ws://" << options_.address << ":"
                    << port << " (" << kSubprotocol << ")" << std::endl;
    if (options_.on_listening) options_.on_listening(port);
    server_.every(100, [this, stop] {
      if (!(stop && stop())) return true;
      server_.stop();
      return false;
    });
    server_.run();
    readers_.clear();
  }

 private:
  void open(Handle h) {
    clients_[h];
    send_text(h, Json{{"op", "serverInfo"},
                      {"name", "corvus bridge"},
                      {"capabilities", Json::array({"clientPublish"})},
                      {"supportedEncodings", Json::array({"cdr"})},
                      {"metadata", Json::object()},
                      {"sessionId", std::to_string(session_)}});
    server_.send_text(h, advertise_);
  }

  // The Advertise message every client gets: every topic, with its ros2idl schema.
  std::string advertise_text() const {
    Json channels = Json::array();
    for (std::size_t i = 0; i < types_.size(); ++i) {
      const std::string type = ros_type_name(types_[i]->topic->type_name);
      channels.push_back({{"id", i + 1},
                          {"topic", std::string(types_[i]->topic->name)},
                          {"encoding", "cdr"},
                          {"schemaName", type},
                          {"schema", ros2idl_schema(type)},
                          {"schemaEncoding", "ros2idl"}});
    }
    return Json{{"op", "advertise"}, {"channels", channels}}.dump();
  }

  void forward(std::size_t channel, const RawSample& s) {
    for (auto& [h, client] : clients_) {
      for (const auto& [id, c] : client.subscriptions) {
        if (c != channel) continue;
        std::string frame;
        frame.reserve(13 + s.bytes.size());
        frame.push_back(static_cast<char>(kMessageData));
        put<std::uint32_t>(frame, id);
        put<std::uint64_t>(frame, static_cast<std::uint64_t>(s.reception_ns));
        frame.append(reinterpret_cast<const char*>(s.bytes.data()), s.bytes.size());
        server_.send_binary(h, frame);
      }
    }
  }

  void receive(Handle h, const std::string& payload, bool text) {
    const auto it = clients_.find(h);
    if (it == clients_.end()) return;
    try {
      if (text) {
        text_message(h, it->second, payload);
      } else {
        binary_message(it->second, payload);
      }
    } catch (const std::exception& e) {
      status(h, e.what());
    }
  }

  void text_message(Handle /*h*/, Client& client, const std::string& text) {
    const Json j = Json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string())
      throw std::runtime_error("not a JSON object with an op: ignored");
    const std::string op = j["op"];
    if (op == "subscribe") {
      for (const Json& s : array_field(j, "subscriptions")) {
        const auto id = number_field(s, "id");
        const auto channel = number_field(s, "channelId");
        if (channel < 1 || channel > types_.size())
          throw std::runtime_error("subscribe: no channel " + std::to_string(channel));
        if (client.subscriptions.count(id) > 0)
          throw std::runtime_error("subscribe: subscription id " + std::to_string(id) +
                                   " is in use");
        client.subscriptions[id] = channel - 1;
      }
    } else if (op == "unsubscribe") {
      for (const Json& id : array_field(j, "subscriptionIds")) {
        if (!id.is_number_unsigned() || client.subscriptions.erase(id.get<std::uint32_t>()) == 0)
          throw std::runtime_error("unsubscribe: no subscription " + id.dump());
      }
    } else if (op == "advertise") {
      for (const Json& c : array_field(j, "channels")) {
        const auto id = number_field(c, "id");
        const std::string topic = string_field(c, "topic");
        const std::string encoding = string_field(c, "encoding");
        const std::string schema = string_field(c, "schemaName");
        std::size_t index = types_.size();
        for (std::size_t i = 0; i < types_.size(); ++i)
          if (types_[i]->topic->name == topic) index = i;
        if (index == types_.size() || publishable_.count(index) == 0)
          throw std::runtime_error("advertise: clients may not publish to " + topic);
        const std::string type = ros_type_name(types_[index]->topic->type_name);
        if (encoding != "cdr" || schema != type)
          throw std::runtime_error("advertise: " + topic + " takes encoding cdr and schema " +
                                   type + ", not " + encoding + " and " + schema);
        client.advertised[id] = index;
        if (writers_.count(index) == 0)
          writers_[index] = std::make_unique<RawWriter>(
              graph_.participant(), *types_[index], dds::resolve_qos(types_[index]->topic->qos));
      }
    } else if (op == "unadvertise") {
      for (const Json& id : array_field(j, "channelIds")) {
        if (!id.is_number_unsigned() || client.advertised.erase(id.get<std::uint32_t>()) == 0)
          throw std::runtime_error("unadvertise: no client channel " + id.dump());
      }
    } else {
      throw std::runtime_error("op '" + op + "' is not supported");
    }
  }

  void binary_message(Client& client, const std::string& bytes) {
    if (bytes.size() < 5 || static_cast<std::uint8_t>(bytes[0]) != kMessageData)
      throw std::runtime_error("binary message: expected Client Message Data (opcode 0x01)");
    std::uint32_t id = 0;
    for (int i = 0; i < 4; ++i)
      id |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[1 + i])) << (8 * i);
    const auto it = client.advertised.find(id);
    if (it == client.advertised.end())
      throw std::runtime_error("message data: client channel " + std::to_string(id) +
                               " was not advertised");
    const std::vector<std::uint8_t> payload(bytes.begin() + 5, bytes.end());
    const MessageType& type = *types_[it->second];
    try {
      (void)type.decode(payload);
    } catch (const ToolError& e) {
      throw std::runtime_error("message data on " + std::string(type.topic->name) +
                               ": does not decode (" + e.what() + "): not published");
    }
    if (!writers_.at(it->second)->publish(payload))
      throw std::runtime_error("message data on " + std::string(type.topic->name) +
                               ": publishing failed");
  }

  static const Json& array_field(const Json& j, const char* name) {
    if (!j.contains(name) || !j[name].is_array())
      throw std::runtime_error(j.value("op", std::string()) + ": expected an array '" + name + "'");
    return j[name];
  }
  static std::uint32_t number_field(const Json& j, const char* name) {
    if (!j.is_object() || !j.contains(name) || !j[name].is_number_unsigned() ||
        j[name].get<std::uint64_t>() > 0xffffffffULL)
      throw std::runtime_error("expected a uint32 '" + std::string(name) + "'");
    return j[name].get<std::uint32_t>();
  }
  static std::string string_field(const Json& j, const char* name) {
    if (!j.is_object() || !j.contains(name) || !j[name].is_string())
      throw std::runtime_error("expected a string '" + std::string(name) + "'");
    return j[name];
  }

  void status(Handle h, const std::string& message) {
    send_text(h, Json{{"op", "status"}, {"level", 2}, {"message", message}});
  }
  void send_text(Handle h, const Json& j) { server_.send_text(h, j.dump()); }

  const BridgeOptions& options_;
  Graph& graph_;
  WsServer server_;
  std::vector<const MessageType*> types_;
  std::set<std::size_t> publishable_;
  std::string advertise_;  // built once: the schemas do not change while it runs
  std::map<Handle, Client> clients_;
  std::vector<std::unique_ptr<RawReader>> readers_;
  std::map<std::size_t, std::unique_ptr<RawWriter>> writers_;
  const std::int64_t session_ = std::chrono::system_clock::now().time_since_epoch().count();
};

}  // namespace

void run_bridge(const BridgeOptions& options, const StopFn& stop) {
  if (options.port < 0 || options.port > 65535)
    throw ArgumentError("--port " + std::to_string(options.port) + ": expected 0..65535");
  for (const std::string& t : options.publish_topics) require_message_type(t);
  Graph graph(options.domain_id, options.node_name);
  Bridge bridge(options, graph);
  bridge.run(stop);
}

}  // namespace corvus::tools
