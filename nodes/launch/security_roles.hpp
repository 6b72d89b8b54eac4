// Who may publish and subscribe what under DDS Security (DESIGN.md, "Security"), derived from the
// one declaration of the graph's shape (sim/scenarios/topology.hpp) and the topic table
// (nodes/dds/topics.hpp), never listed a second time:
//   - a node of kind K flying scenario S publishes exactly the topics its topology row writes and
//     subscribes exactly those it reads, plus its heartbeat (every corvus node writes one; the
//     kinds that take `peers`, the sim, read them);
//   - the tools (recorder, bridge, topic tools, the launcher's heartbeat monitor) subscribe to
//     every topic and publish none;
//   - `corvus outage inject` publishes /ground/outage only (and reads the /ground/schedule that
//     confirms it), `corvus fault inject` publishes /fault/thruster only.
// Then prepare_launch_security makes the keystore of a launch (on first use) and the enclave of
// each of its nodes and tools.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "nodes/launch/launch_file.hpp"
#include "nodes/security/keystore.hpp"

namespace corvus::launch {

/// The rights of a node of `kind` ("sim", ..., "ground") flying `scenario`, in DDS topic names.
/// Throws std::invalid_argument for a kind or scenario without a topology row.
security::Rights node_rights(std::string_view kind, std::string_view scenario);

/// A tool's enclave: its participant name and rights.
struct ToolEnclave {
  std::string_view name;
  security::Rights rights;
};

/// The enclaves of corvus's own tools (nodes/dds/tool_names.hpp); `corvus bag play`, which writes
/// every topic, has none: a secured graph takes no replay.
std::vector<ToolEnclave> tool_enclaves();

/// Creates every tool enclave in the keystore `dir` (keeping identities that check).
void create_tool_enclaves(const std::filesystem::path& dir, int days);

/// For `corvus launch` with security: the keystore of `desc` (created when `dir` has none yet,
/// `created` set then), the tools' enclaves, and each corvus node's enclave with the rights of
/// its kind and scenario (identities kept when they check, permissions rewritten). `process`
/// nodes get none (their programs' participants need enclaves made with create-enclave).
void prepare_launch_security(const LaunchDescription& desc, bool& created);

}  // namespace corvus::launch
