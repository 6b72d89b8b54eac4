// A WebSocket server over websocketpp, behind an interface of plain C++17: websocketpp 0.8.2 (the
// Debian 12 package) does not compile as C++20, so ws_server.cpp alone includes it, built as
// C++17 (nodes/CMakeLists.txt). Connections are numbered; every callback and every send runs on
// the server's one thread (run()); other threads hand work to it with post().
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace corvus::tools {

class WsServer {
 public:
  using ConnectionId = std::uint64_t;
  struct Callbacks {
    std::function<void(ConnectionId)> on_open;
    std::function<void(ConnectionId, const std::string&)> on_text;
    std::function<void(ConnectionId, const std::string&)> on_binary;
    std::function<void(ConnectionId)> on_close;
  };
  /// Accepts only connections that offer `subprotocol`, and selects it.
  WsServer(std::string subprotocol, Callbacks callbacks);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  /// Binds and listens; returns the port. Throws std::runtime_error with the reason.
  int listen(const std::string& address, int port);
  void send_text(ConnectionId id, const std::string& text);
  void send_binary(ConnectionId id, const std::string& bytes);
  /// Runs `f` on the server's thread.
  void post(std::function<void()> f);
  /// Calls `f` every `period_ms` on the server's thread until it returns false.
  void every(int period_ms, std::function<bool()> f);
  /// Serves until stop().
  void run();
  /// Closes every connection and ends run(); call on the server's thread.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace corvus::tools
