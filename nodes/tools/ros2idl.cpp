#include "nodes/tools/ros2idl.hpp"

#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "corvus/msg/idl_texts.hpp"

namespace corvus::tools {
namespace {

const msg::IdlFile* file_named(std::string_view name) {
  for (const msg::IdlFile& f : msg::idl_files())
    if (f.name == name) return &f;
  return nullptr;
}

/// The file's text without its #include lines, and the files it includes.
std::string without_includes(std::string_view text, std::vector<std::string>& includes) {
  static const std::regex include(R"(^\s*#include\s+"([^"]+)\"\s*$)");
  std::istringstream in{std::string(text)};
  std::string out, line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, include)) {
      includes.push_back(m[1].str());
      continue;
    }
    out += line + "\n";
  }
  return out;
}

std::string first_struct(std::string_view text) {
  static const std::regex first(R"(struct\s+([A-Za-z_][A-Za-z0-9_]*)\s*\{)");
  std::match_results<std::string_view::const_iterator> m;
  if (std::regex_search(text.begin(), text.end(), m, first)) return m[1].str();
  return {};
}

void append_dependencies(const std::vector<std::string>& includes, std::vector<std::string>& done,
                         std::string& out) {
  for (const std::string& name : includes) {
    if (std::find(done.begin(), done.end(), name) != done.end()) continue;
    done.push_back(name);
    const msg::IdlFile* f = file_named(name);
    if (f == nullptr) throw std::invalid_argument("ros2idl: no IDL file " + name);
    std::vector<std::string> nested;
    const std::string text = without_includes(f->text, nested);
    out += std::string(80, '=') + "\nIDL: corvus/msg/" + first_struct(text) + "\n" + text;
    append_dependencies(nested, done, out);
  }
}

}  // namespace

std::string ros2idl_schema(std::string_view ros_type) {
  const std::size_t slash = ros_type.rfind('/');
  const std::string name(slash == std::string_view::npos ? ros_type : ros_type.substr(slash + 1));
  const std::regex defines("struct\\s+" + name + "\\s*\\{");
  for (const msg::IdlFile& f : msg::idl_files()) {
    if (!std::regex_search(f.text.begin(), f.text.end(), defines)) continue;
    std::vector<std::string> includes;
    // rosbag2's ros2idl encoding (docs/message_definition_encoding.md): every definition, the
    // first one too, after a line of 80 '=' and "IDL: <package resource name>".
    std::string out = std::string(80, '=') + "\nIDL: " + std::string(ros_type) + "\n" +
                      without_includes(f.text, includes);
    std::vector<std::string> done = {std::string(f.name)};
    append_dependencies(includes, done, out);
    return out;
  }
  throw std::invalid_argument("ros2idl: no IDL file defines " + std::string(ros_type));
}

}  // namespace corvus::tools
