// The DDS profiles of one host of a multi-host launch (a launch file with `hosts`): text only, no
// DDS here. Each host's nodes get a participant profile "corvus_participant" that
//   - carries user data over shared memory between the nodes of this host and over UDPv4 bound
//     to the host's own address only (interfaceWhiteList), never the stock transports;
//   - discovers over unicast only, on the host's address: either SIMPLE discovery announced to
//     every host of the launch (initial peers), or as a CLIENT of one discovery server;
// and the host that runs the discovery server gets a profile for `fast-discovery-server -x`
// (fastdds-tools): a SERVER on that host's address and port, bound to that address alone.
// Nothing uses multicast; a participant on another interface of the machine hears nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace corvus::launch {

struct HostAddress {
  std::string name;     ///< the launch file's name of the host ("flight")
  std::string address;  ///< dotted IPv4 of the interface it uses for the graph
};

struct DiscoveryServer {
  std::string host;  ///< the host that runs it
  std::string address;
  std::uint16_t port = 11811;
};

/// The GUID prefix of discovery server 0 as `fastdds discovery -i 0` (and ROS_DISCOVERY_SERVER)
/// name it.
inline constexpr const char* kDiscoveryServerPrefix = "44.53.00.5f.45.50.52.4f.53.49.4d.41";

/// The participant profile of `self`'s nodes: SIMPLE discovery announced to every address of
/// `hosts` when `server` is empty, else a client of `server`.
std::string host_participant_profile(const HostAddress& self, const std::vector<HostAddress>& hosts,
                                     const std::optional<DiscoveryServer>& server);

/// The profile of the discovery server (a default participant profile, as
/// `fast-discovery-server -x FILE` takes it).
std::string discovery_server_profile(const DiscoveryServer& server);

/// True for a dotted IPv4 address that a host may name: not 0.0.0.0, not multicast or broadcast.
bool is_unicast_ipv4(const std::string& address);

}  // namespace corvus::launch
