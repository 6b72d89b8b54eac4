// The ros2idl definition of a corvus message type, as bags carry it (MCAP schemas of encoding
// "ros2idl", rosbag2's message_definitions), in rosbag2's ros2idl encoding
// (rosbag2 docs/message_definition_encoding.md): each definition after a line of 80 '=' and a line
// "IDL: <package resource name>": first the IDL file that defines the type (as "IDL: corvus/msg/
// <Type>"), its #include lines removed, then each file it includes, transitively (named after
// the first struct it defines). Foxglove's ros2idl parser reads this.
#pragma once

#include <string>
#include <string_view>

namespace corvus::tools {

/// `ros_type` as the bags name it ("corvus/msg/Schedule"). Throws std::invalid_argument for a type
/// no IDL file of the message set defines.
std::string ros2idl_schema(std::string_view ros_type);

}  // namespace corvus::tools
