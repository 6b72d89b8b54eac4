#include "nodes/launch/host_profile.hpp"

#include <arpa/inet.h>

#include <string_view>

namespace corvus::launch {
namespace {

std::string udpv4_locator(std::string_view address, std::optional<std::uint16_t> port) {
  std::string out = "<locator><udpv4><address>" + std::string(address) + "</address>";
  if (port) out += "<port>" + std::to_string(*port) + "</port>";
  return out + "</udpv4></locator>";
}

// SHM (this host's nodes) and UDPv4 on `address` alone; the stock transports are never made.
std::string transports(std::string_view address, bool shm) {
  std::string out = "    <transport_descriptors>\n";
  if (shm)
    out +=
        "      <transport_descriptor><transport_id>corvus_shm</transport_id><type>SHM</type>"
        "</transport_descriptor>\n";
  out +=
      "      <transport_descriptor><transport_id>corvus_udp_host</transport_id><type>UDPv4</type>"
      "<maxInitialPeersRange>32</maxInitialPeersRange><interfaceWhiteList><address>" +
      std::string(address) + "</address></interfaceWhiteList></transport_descriptor>\n";
  return out + "    </transport_descriptors>\n";
}

std::string user_transports(bool shm) {
  return std::string("<useBuiltinTransports>false</useBuiltinTransports><userTransports>") +
         (shm ? "<transport_id>corvus_shm</transport_id>" : "") +
         "<transport_id>corvus_udp_host</transport_id></userTransports>";
}

constexpr const char* kHead =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<!-- Written by corvus launch for a multi-host launch (nodes/launch/host_profile.hpp). -->\n"
    "<dds>\n  <profiles xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n";
constexpr const char* kTail = "  </profiles>\n</dds>\n";

// As the embedded loopback profile: a participant that stops announcing is dropped after 10 s.
constexpr const char* kLease =
    "<leaseDuration><sec>10</sec></leaseDuration><leaseAnnouncement><sec>2</sec>"
    "</leaseAnnouncement>";

}  // namespace

std::string host_participant_profile(const HostAddress& self, const std::vector<HostAddress>& hosts,
                                     const std::optional<DiscoveryServer>& server) {
  std::string out = kHead + transports(self.address, true);
  out += "    <participant profile_name=\"corvus_participant\">\n      <rtps><name>corvus</name>" +
         user_transports(true) + "\n        <builtin><discovery_config>";
  if (server) {
    out += std::string("<discoveryProtocol>CLIENT</discoveryProtocol><discoveryServersList>") +
           "<RemoteServer prefix=\"" + kDiscoveryServerPrefix +
           "\"><metatrafficUnicastLocatorList>" + udpv4_locator(server->address, server->port) +
           "</metatrafficUnicastLocatorList></RemoteServer></discoveryServersList>";
  } else {
    out += "<discoveryProtocol>SIMPLE</discoveryProtocol>";
  }
  out += std::string(kLease) + "</discovery_config>\n          <metatrafficUnicastLocatorList>" +
         udpv4_locator(self.address, std::nullopt) + "</metatrafficUnicastLocatorList>\n";
  if (!server) {
    out += "          <initialPeersList>";
    for (const HostAddress& h : hosts) out += udpv4_locator(h.address, std::nullopt);
    out += "</initialPeersList>\n";
  }
  out += "        </builtin>\n      </rtps>\n    </participant>\n";
  return out + kTail;
}

std::string discovery_server_profile(const DiscoveryServer& server) {
  std::string out = kHead + transports(server.address, false);
  out +=
      std::string(
          "    <participant profile_name=\"corvus_discovery_server\" "
          "is_default_profile=\"true\">\n      <rtps><name>corvus_discovery_server</name>"
          "<prefix>") +
      kDiscoveryServerPrefix + "</prefix>" + user_transports(false) +
      "\n        <builtin><discovery_config><discoveryProtocol>SERVER</discoveryProtocol>" +
      kLease + "</discovery_config>\n          <metatrafficUnicastLocatorList>" +
      udpv4_locator(server.address, server.port) +
      "</metatrafficUnicastLocatorList>\n        </builtin>\n      </rtps>\n    </participant>\n";
  return out + kTail;
}

bool is_unicast_ipv4(const std::string& address) {
  in_addr a{};
  if (::inet_pton(AF_INET, address.c_str(), &a) != 1) return false;
  const std::uint32_t v = ntohl(a.s_addr);
  if (v == 0 || v == 0xffffffffu) return false;
  return (v >> 28) != 0xe;  // 224.0.0.0/4
}

}  // namespace corvus::launch
