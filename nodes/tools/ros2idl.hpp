// The ros2idl definition of a corvus message type, as bags carry it (MCAP schemas of encoding
// "ros2idl", rosbag2's message_definitions): the IDL file that defines the type, its #include
// lines removed, followed by each file it includes (transitively), each after a line of 80 '='
// and a line "IDL: corvus/msg/<first struct of that file>" (the layout of rosbag2's ros2idl
// definitions, which Foxglove's ros2idl parser reads).
#pragma once

#include <string>
#include <string_view>

namespace corvus::tools {

/// `ros_type` as the bags name it ("corvus/msg/Schedule"). Throws std::invalid_argument for a type
/// no IDL file of the message set defines.
std::string ros2idl_schema(std::string_view ros_type);

}  // namespace corvus::tools
