// The IDL files of the message set as text, compiled in (idl/CMakeLists.txt writes the table from
// idl/*.idl), so a bag can carry each type's definition.
#pragma once

#include <span>
#include <string_view>

namespace corvus::msg {

struct IdlFile {
  std::string_view name;  ///< "ground.idl"
  std::string_view text;  ///< the file as written, #include lines and comments included
};

/// Every .idl file of the message set, in build order.
std::span<const IdlFile> idl_files();

}  // namespace corvus::msg
