// The `corvus` command line without its main(): every verb registered on one CLI11 app, and the
// refusal of an unknown verb, so that tests/fuzz/cli_fuzz.cpp parses exactly the command line
// main.cpp parses without running a command.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nodes/corvus/commands.hpp"

namespace corvus::cli {

/// The verbs, in registration order: name and what runs it.
using Verbs = std::vector<std::pair<std::string, Command>>;

/// Registers every verb (eval, bench, train, launch, topic, bag, outage, optimize, fault) on
/// `app` and requires one.
Verbs add_verbs(CLI::App& app);

/// "unknown verb 'x' (expected one of: ...)" when argv[1] is neither an option nor a verb of
/// `app`, else nullopt.
std::optional<std::string> unknown_verb(CLI::App& app, int argc, const char* const* argv);

/// What main() prints on stderr for a refusal: "corvus: <what>\n", one line whatever `what`
/// quotes (an argument holding a line break or another control character is written with
/// escapes: \n, \r, \t, \xNN).
std::string refusal_line(std::string_view what);

}  // namespace corvus::cli
