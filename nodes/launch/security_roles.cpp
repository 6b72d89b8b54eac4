#include "nodes/launch/security_roles.hpp"

#include <fcntl.h>
#include <sys/file.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "nodes/dds/tool_names.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/launch/unique_fd.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::launch {
namespace {

void add(std::vector<std::string>& names, std::string_view user_name) {
  std::string wire = dds::to_wire_name(user_name);
  if (std::find(names.begin(), names.end(), wire) == names.end()) names.push_back(std::move(wire));
}

security::Rights every_topic_read() {
  security::Rights r;
  for (const dds::TopicInfo& t : dds::all_topics) r.subscribe.emplace_back(t.wire_name);
  return r;
}

}  // namespace

security::Rights node_rights(std::string_view kind, std::string_view scenario) {
  const NodeKind* k = find_node_kind(kind);
  if (k == nullptr || k->executable.empty())
    throw std::invalid_argument("no DDS rights for node kind '" + std::string(kind) + "'");
  const sim::Participant* p = sim::scenario_topology(scenario).find(kind);
  if (p == nullptr)
    throw std::invalid_argument("the topology of " + std::string(scenario) + " has no " +
                                std::string(kind));
  security::Rights r;
  for (const std::string_view w : p->writes)
    if (!w.empty()) add(r.publish, w);
  for (const sim::TopicRead& t : p->reads)
    if (!t.topic.empty()) add(r.subscribe, t.topic);
  const std::string_view heartbeat = dds::topics::health_heartbeat.info.name;
  add(r.publish, heartbeat);
  // Every node follows the heartbeats: its source gate lets a respawn take over from a writer
  // whose heartbeat was lost (nodes/graph/source_gate.hpp).
  add(r.subscribe, heartbeat);
  return r;
}

std::vector<ToolEnclave> tool_enclaves() {
  namespace n = dds::tool_names;
  std::vector<ToolEnclave> out;
  for (const std::string_view reader :
       {n::launch_monitor, n::bag_record, n::topic, n::graph, n::bridge})
    out.push_back({reader, every_topic_read()});
  security::Rights outage;
  add(outage.publish, dds::topics::ground_outage.info.name);
  add(outage.subscribe, dds::topics::ground_schedule.info.name);
  out.push_back({n::outage, outage});
  security::Rights fault;
  add(fault.publish, dds::topics::fault_thruster.info.name);
  out.push_back({n::fault, fault});
  return out;
}

void create_tool_enclaves(const std::filesystem::path& dir, int days) {
  for (const ToolEnclave& t : tool_enclaves()) {
    security::EnclaveOptions o;
    o.rights = t.rights;
    o.validity = security::validity_for_days(days);
    o.keep_identity = true;
    security::create_enclave(dir, t.name, o);
  }
}

void prepare_launch_security(const LaunchDescription& desc, bool& created) {
  created = false;
  const std::filesystem::path dir = desc.security_dir;
  // Launches sharing a keystore (the default one under build/) make it and rewrite grants one
  // at a time.
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const int lock = ::open((dir / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (lock < 0)
    throw security::SecurityError((dir / ".lock").string() + ": cannot open (" +
                                  std::strerror(errno) + ")");
  const UniqueFd lock_fd(lock);
  while (::flock(lock, LOCK_EX) != 0) {
    if (errno != EINTR)
      throw security::SecurityError((dir / ".lock").string() + ": cannot lock (" +
                                    std::strerror(errno) + ")");
  }
  if (!security::is_keystore(dir)) {
    security::create_keystore(dir);
    created = true;
  }
  constexpr int kDays = 365;
  create_tool_enclaves(dir, kDays);
  for (const NodeSpec& n : desc.nodes) {
    if (!n.checkable) continue;
    security::EnclaveOptions o;
    o.rights = node_rights(n.kind, n.scenario);
    o.validity = security::validity_for_days(kDays);
    o.keep_identity = true;
    o.variant = n.scenario;
    security::create_enclave(dir, n.name, o);
  }
}

}  // namespace corvus::launch
