// The participant names of corvus's own tools. A participant's DDS Security enclave is named after
// it (nodes/dds/participant.hpp), so these are also the enclaves every keystore gets for the tools
// (nodes/launch/security_roles.hpp): the recorder, the bridge, the topic tools and the launcher's
// heartbeat monitor read only; each fault injector writes its one topic.
#pragma once

#include <string_view>

namespace corvus::dds::tool_names {

inline constexpr std::string_view launch_monitor = "launch_monitor";
inline constexpr std::string_view bag_record = "corvus_bag_record";
inline constexpr std::string_view bag_play = "corvus_bag_play";
inline constexpr std::string_view topic = "corvus_topic";
inline constexpr std::string_view graph = "corvus_cli";
inline constexpr std::string_view bridge = "corvus_bridge";
inline constexpr std::string_view outage = "corvus-outage";
inline constexpr std::string_view fault = "corvus-fault";

}  // namespace corvus::dds::tool_names
