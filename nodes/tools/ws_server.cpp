#include "nodes/tools/ws_server.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace corvus::tools {

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

struct WsServer::Impl {
  std::string subprotocol;
  Callbacks callbacks;
  Server server;
  std::map<Handle, ConnectionId, std::owner_less<Handle>> ids;
  std::map<ConnectionId, Handle> handles;
  ConnectionId next = 1;

  void every(int period_ms, std::function<bool()> f) {
    server.set_timer(period_ms, [this, period_ms, f](const websocketpp::lib::error_code& ec) {
      if (ec) return;
      if (f()) every(period_ms, f);
    });
  }
};

WsServer::WsServer(std::string subprotocol, Callbacks callbacks) : impl_(std::make_unique<Impl>()) {
  impl_->subprotocol = std::move(subprotocol);
  impl_->callbacks = std::move(callbacks);
  Server& s = impl_->server;
  s.clear_access_channels(websocketpp::log::alevel::all);
  s.clear_error_channels(websocketpp::log::elevel::all);
  s.init_asio();
  s.set_reuse_addr(true);
  Impl* impl = impl_.get();
  s.set_validate_handler([impl](Handle h) {
    const Server::connection_ptr c = impl->server.get_con_from_hdl(h);
    for (const std::string& p : c->get_requested_subprotocols()) {
      if (p == impl->subprotocol) {
        c->select_subprotocol(p);
        return true;
      }
    }
    return false;
  });
  s.set_open_handler([impl](Handle h) {
    const ConnectionId id = impl->next++;
    impl->ids[h] = id;
    impl->handles[id] = h;
    if (impl->callbacks.on_open) impl->callbacks.on_open(id);
  });
  s.set_close_handler([impl](Handle h) {
    const auto it = impl->ids.find(h);
    if (it == impl->ids.end()) return;
    const ConnectionId id = it->second;
    impl->handles.erase(id);
    impl->ids.erase(it);
    if (impl->callbacks.on_close) impl->callbacks.on_close(id);
  });
  s.set_message_handler([impl](Handle h, Server::message_ptr m) {
    const auto it = impl->ids.find(h);
    if (it == impl->ids.end()) return;
    if (m->get_opcode() == websocketpp::frame::opcode::text) {
      if (impl->callbacks.on_text) impl->callbacks.on_text(it->second, m->get_payload());
    } else if (impl->callbacks.on_binary) {
      impl->callbacks.on_binary(it->second, m->get_payload());
    }
  });
}

WsServer::~WsServer() = default;

int WsServer::listen(const std::string& address, int port) {
  Server& s = impl_->server;
  websocketpp::lib::asio::error_code aec;
  const auto a = websocketpp::lib::asio::ip::address::from_string(address, aec);
  if (aec) throw std::runtime_error("address " + address + ": " + aec.message());
  websocketpp::lib::error_code ec;
  s.listen(websocketpp::lib::asio::ip::tcp::endpoint(a, static_cast<unsigned short>(port)), ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + address + ":" + std::to_string(port) + " (" +
                             ec.message() + ")");
  s.start_accept(ec);
  if (ec) throw std::runtime_error("cannot accept connections (" + ec.message() + ")");
  return s.get_local_endpoint(aec).port();
}

void WsServer::send_text(ConnectionId id, const std::string& text) {
  const auto it = impl_->handles.find(id);
  if (it == impl_->handles.end()) return;
  websocketpp::lib::error_code ec;
  impl_->server.send(it->second, text, websocketpp::frame::opcode::text, ec);
}

void WsServer::send_binary(ConnectionId id, const std::string& bytes) {
  const auto it = impl_->handles.find(id);
  if (it == impl_->handles.end()) return;
  websocketpp::lib::error_code ec;
  impl_->server.send(it->second, bytes, websocketpp::frame::opcode::binary, ec);
}

void WsServer::post(std::function<void()> f) {
  impl_->server.get_io_service().post(std::move(f));
}

void WsServer::every(int period_ms, std::function<bool()> f) {
  impl_->every(period_ms, std::move(f));
}

void WsServer::run() {
  impl_->server.run();
}

void WsServer::stop() {
  websocketpp::lib::error_code ec;
  impl_->server.stop_listening(ec);
  std::vector<Handle> open;
  for (const auto& [id, h] : impl_->handles) open.push_back(h);
  for (const Handle& h : open)
    impl_->server.close(h, websocketpp::close::status::going_away, "server stopping", ec);
  impl_->server.stop();
}

}  // namespace corvus::tools
