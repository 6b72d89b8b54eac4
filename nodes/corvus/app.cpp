#include "nodes/corvus/app.hpp"

namespace corvus::cli {

Verbs add_verbs(CLI::App& app) {
  app.require_subcommand(1);
  Verbs verbs;
  verbs.emplace_back("eval", add_eval_command(app));
  verbs.emplace_back("bench", add_bench_command(app));
  verbs.emplace_back("train", add_train_command(app));
  verbs.emplace_back("launch", add_launch_command(app));
  verbs.emplace_back("topic", add_topic_command(app));
  verbs.emplace_back("bag", add_bag_command(app));
  verbs.emplace_back("bridge", add_bridge_command(app));
  verbs.emplace_back("outage", add_outage_command(app));
  verbs.emplace_back("optimize", add_optimize_command(app));
  verbs.emplace_back("fault", add_fault_command(app));
  verbs.emplace_back("security", add_security_command(app));
  return verbs;
}

std::optional<std::string> unknown_verb(CLI::App& app, int argc, const char* const* argv) {
  std::string verbs;
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands({})) {
    verbs += (verbs.empty() ? "" : ", ") + sub->get_name();
    known = known || (argc > 1 && sub->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !known)
    return "unknown verb '" + std::string(argv[1]) + "' (expected one of: " + verbs + ")";
  return std::nullopt;
}

std::string refusal_line(std::string_view what) {
  std::string out = "corvus: ";
  for (const char c : what) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xf];
    }
  }
  return out + "\n";
}

}  // namespace corvus::cli
