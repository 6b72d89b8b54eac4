#include "nodes/launch/launch_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <system_error>
#include <tuple>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/launch/host_profile.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/security/keystore.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::launch {

static_assert(kMaxDomainId == dds::kMaxDomainId, "the schema's domain-id range must match DDS");

namespace {

namespace fs = std::filesystem;
using config::ConfigError;
using config::Document;
using config::Section;

bool is_executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(sep, start);
    out.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

fs::path absolute_normal(const fs::path& p, const fs::path& base) {
  fs::path out = p.is_relative() ? base / p : p;
  if (out.is_relative()) out = fs::current_path() / out;
  return out.lexically_normal();
}

std::string format_number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

int domain_from_environment(const std::string& text) {
  int id = -1;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), id);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || id < 0 || id > kMaxDomainId) {
    throw ConfigError("CORVUS_DOMAIN_ID=" + text + ": expected an integer in [0, " +
                      std::to_string(kMaxDomainId) + "]");
  }
  return id;
}

// A node entry of the file, read once (a Section records the keys read through it).
struct NodeEntry {
  std::string name;
  Section section;
  const NodeKind* kind;
  std::string host;  ///< of a multi-host launch; empty otherwise
};

// A program named without a '/', searched in PATH; empty if it is not there.
std::string find_in_path(const std::string& program, const LaunchOptions& options) {
  for (const std::string& dir : split(options.search_path, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / program;
    if (is_executable_file(candidate)) return absolute_normal(candidate, fs::current_path());
  }
  return "";
}

// The executable of a kind, searched in the node path.
fs::path find_node_executable(const NodeKind& kind, const LaunchOptions& options,
                              const Section& node) {
  for (const std::string& dir : options.node_path) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / std::string(kind.executable);
    if (is_executable_file(candidate)) return absolute_normal(candidate, fs::current_path());
  }
  node.fail("node",
            "cannot find the executable " + std::string(kind.executable) + " in " +
                (options.node_path.empty() ? "<no directory>" : join(options.node_path, ":")) +
                " (set CORVUS_NODE_PATH)");
}

// A `process` command's program: a path if it has a '/', else searched in PATH.
std::string resolve_program(const std::string& program, const fs::path& base,
                            const LaunchOptions& options, const Section& params) {
  if (program.find('/') != std::string::npos) {
    const fs::path p = absolute_normal(program, base);
    if (!is_executable_file(p)) params.fail("command", "not an executable file: " + p.string());
    return p.string();
  }
  if (std::string found = find_in_path(program, options); !found.empty()) return found;
  params.fail("command", "cannot find the program " + config::quote(program) + " in PATH");
}

// Every input of the launch's corvus nodes has a writer among them (the scenario's topology,
// sim/scenarios/topology.hpp), or is declared written from outside the launch (`external_topics`:
// a hardware-in-the-loop rig, another host). An optional (observed) input needs none. `nodes`
// pairs each node's name with its kind and scenario; kinds outside the topology (process) are
// opaque and write nothing the check can know of.
void check_inputs_written(
    const std::string& file,
    const std::vector<std::tuple<std::string, std::string, std::string>>& nodes,
    const std::set<std::string>& external) {
  for (const auto& [name, kind, scenario] : nodes) {
    if (scenario.empty()) continue;
    const sim::Topology* topology = nullptr;
    try {
      topology = &sim::scenario_topology(scenario);
    } catch (const std::invalid_argument&) {
      continue;  // a scenario without a graph: its nodes refuse it themselves
    }
    const sim::Participant* participant = topology->find(kind);
    if (participant == nullptr) continue;
    for (const sim::TopicRead& r : participant->reads) {
      if (r.topic.empty() || r.kind == sim::ReadKind::observed) continue;
      const std::string topic(r.topic);
      if (external.count(topic)) continue;
      const bool written = std::any_of(nodes.begin(), nodes.end(), [&](const auto& other) {
        const sim::Participant* w = topology->find(std::get<1>(other));
        return std::get<2>(other) == scenario && w != nullptr && w->writes_topic(r.topic);
      });
      if (!written) {
        const std::vector<std::string_view> writers = topology->writers(r.topic);
        throw ConfigError(file + ": nodes." + name + ": reads " + topic +
                          ", which no node of this launch writes (add its writer, the " +
                          (writers.empty() ? std::string("?") : std::string(writers.front())) +
                          " node, or list the topic in external_topics)");
      }
    }
  }
}

}  // namespace

std::string current_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("/proc/self/exe: " + ec.message());
  return p.string();
}

std::vector<std::string> default_node_path() {
  if (const char* env = std::getenv("CORVUS_NODE_PATH"); env != nullptr && *env != '\0') {
    return split(env, ':');
  }
  return {fs::path(current_executable()).parent_path().string()};
}

std::string command_line_text(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) {
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789_-./=:,+@%") == std::string::npos;
    std::string quoted = a;
    if (!plain) {
      quoted = "'";
      for (const char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      quoted += "'";
    }
    out += (out.empty() ? "" : " ") + quoted;
  }
  return out;
}

LaunchDescription load_launch_description(const std::string& file, const LaunchOptions& options) {
  Document doc = Document::load_file(file);
  for (const std::string& s : options.sets) doc.apply_set(s);

  LaunchDescription out;
  out.file = absolute_normal(file, fs::current_path()).string();
  const fs::path base = fs::path(out.file).parent_path();
  const Section root(doc, doc.root(), "");

  out.name = root.string("launch");
  if (!is_valid_node_name(out.name))
    root.fail("launch", "expected a letter, then letters, digits, '_' or '-'");

  if (root.has("domain_id")) {
    out.domain_id = static_cast<int>(root.integer("domain_id", 0, kMaxDomainId));
  } else if (options.environment_domain_id) {
    out.domain_id = domain_from_environment(*options.environment_domain_id);
  }

  if (root.has("profile")) {
    const std::string profile = root.string("profile");
    if (!profile.empty()) {
      const fs::path p = absolute_normal(profile, base);
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) root.fail("profile", "no such file: " + p.string());
      out.profile = p.string();
    }
  }

  // Hosts (a multi-host launch): each node names its host; this machine starts the share that
  // --host names, with a profile written for it (nodes/launch/host_profile.hpp).
  std::vector<HostAddress> hosts;
  std::optional<DiscoveryServer> discovery_server;
  if (root.has("hosts")) {
    if (!out.profile.empty())
      root.fail("hosts", "a launch with hosts writes each host's DDS profile: remove `profile`");
    const Section hs = root.section("hosts");
    for (const std::string& name : hs.keys()) {
      if (!is_valid_node_name(name))
        hs.fail(name, "bad host name (expected a letter, then letters, digits, '_' or '-')");
      const Section h = hs.section(name);
      const std::string address = h.string("address");
      if (!is_unicast_ipv4(address))
        h.fail("address", "expected a unicast IPv4 address, got " + config::quote(address));
      for (const HostAddress& other : hosts) {
        if (other.address == address)
          h.fail("address", address + " is also host " + other.name + "'s");
      }
      h.finish();
      hosts.push_back(HostAddress{name, address});
    }
    if (hosts.empty()) root.fail("hosts", "expected at least one host");
    const auto host_names = [&] {
      std::vector<std::string> names;
      for (const HostAddress& h : hosts) names.push_back(h.name);
      return join(names, ", ");
    };
    const auto find_host = [&](const std::string& name) -> const HostAddress* {
      for (const HostAddress& h : hosts)
        if (h.name == name) return &h;
      return nullptr;
    };
    if (root.has("discovery")) {
      const Section d = root.section("discovery");
      if (d.choice("mode", {"peers", "server"}) == "server") {
        const std::string host = d.string("host");
        const HostAddress* h = find_host(host);
        if (h == nullptr)
          d.fail("host",
                 config::quote(host) + " is not a host of this launch (" + host_names() + ")");
        DiscoveryServer server{host, h->address, 11811};
        if (d.has("port")) server.port = static_cast<std::uint16_t>(d.integer("port", 1, 65535));
        discovery_server = server;
      } else if (d.has("host") || d.has("port")) {
        d.fail(d.has("host") ? "host" : "port", "allowed only with mode: server");
      }
      d.finish();
    }
    if (options.host.empty())
      throw ConfigError(out.file + ": hosts: name this machine's share with --host (one of: " +
                        host_names() + ")");
    const HostAddress* self = find_host(options.host);
    if (self == nullptr)
      throw ConfigError("--host " + options.host + ": " + out.file + " has no such host (" +
                        host_names() + ")");
    if (options.generated_dir.empty())
      throw ConfigError("--host " + options.host + ": no directory for the host's DDS profile");
    out.host = self->name;
    out.profile = (fs::path(options.generated_dir) / ("corvus_" + self->name + ".xml")).string();
    out.generated_files.push_back(
        GeneratedFile{out.profile, host_participant_profile(*self, hosts, discovery_server)});
  } else {
    if (root.has("discovery")) root.fail("discovery", "allowed only with hosts");
    if (!options.host.empty())
      throw ConfigError("--host " + options.host + ": " + out.file + " names no hosts");
  }

  if (options.security_dir) {
    if (!options.security_dir->empty())
      out.security_dir = absolute_normal(*options.security_dir, fs::current_path()).string();
    if (root.has("security")) (void)root.string("security");
  } else if (root.has("security")) {
    const std::string dir = root.string("security");
    if (!dir.empty()) out.security_dir = absolute_normal(dir, base).string();
  }
  if (!out.security_dir.empty()) {
    const std::string key = options.security_dir ? std::string("--security") : out.file + ": security";
    std::error_code ec;
    if (fs::exists(out.security_dir, ec) && !fs::is_directory(out.security_dir, ec))
      throw ConfigError(key + ": " + out.security_dir + " is not a directory");
    // Fast DDS 2.9's secured clients abort on an assertion (SecurityManager::encode_rtps_message)
    // with a discovery server, secured or not (docs/node_graph.md, "Two machines").
    if (discovery_server)
      throw ConfigError(key +
                        ": DDS Security cannot go through a discovery server with Fast DDS 2.9 "
                        "(its secured clients abort); use discovery: {mode: peers}");
  }

  if (root.has("shutdown")) {
    const Section s = root.section("shutdown");
    if (s.has("sigint_grace_s")) out.sigint_grace_s = s.number("sigint_grace_s", 0.0, 3600.0);
    if (s.has("sigterm_grace_s")) out.sigterm_grace_s = s.number("sigterm_grace_s", 0.0, 3600.0);
    s.finish();
  }
  if (options.sigint_grace_s) out.sigint_grace_s = *options.sigint_grace_s;
  if (options.sigterm_grace_s) out.sigterm_grace_s = *options.sigterm_grace_s;

  std::optional<Section> shared;
  if (root.has("parameters")) shared.emplace(root.section("parameters"));
  // Topics written from outside the launch (a hardware-in-the-loop rig, another host): the
  // nodes that read them are not refused for want of a writer.
  std::set<std::string> external_topics;
  if (root.has("external_topics")) {
    for (const std::string& t : root.strings("external_topics")) {
      if (!dds::find_topic(t)) root.fail("external_topics", "unknown topic " + config::quote(t));
      external_topics.insert(t);
    }
  }

  // The nodes: a mapping from name to entry, in start order. YAML lets a key repeat; the launcher
  // does not.
  if (root.has("nodes") && doc.root()["nodes"].IsSequence()) {
    root.fail("nodes",
              "expected a mapping from node name to node (e.g. sim: {node: sim}), got a "
              "list");
  }
  const Section nodes = root.section("nodes");
  const YAML::Node nodes_yaml = doc.root()["nodes"];
  if (nodes_yaml.size() == 0) root.fail("nodes", "expected at least one node");
  std::map<std::string, int> first_line;
  for (const auto& kv : nodes_yaml) {
    if (!kv.first.IsScalar()) nodes.fail("?", "expected node names as keys");
    const std::string name = kv.first.Scalar();
    const int line = kv.first.Mark().line + 1;
    if (const auto it = first_line.find(name); it != first_line.end()) {
      nodes.fail(name,
                 "duplicate node name (first defined on line " + std::to_string(it->second) + ")");
    }
    first_line.emplace(name, line);
  }
  std::vector<NodeEntry> entries;
  for (const std::string& name : nodes.keys()) {
    if (!is_valid_node_name(name))
      nodes.fail(name, "bad node name (expected a letter, then letters, digits, '_' or '-')");
    Section node = nodes.section(name);
    const std::string kind_name = node.string("node");
    const NodeKind* kind = find_node_kind(kind_name);
    if (kind == nullptr) {
      node.fail("node", "unknown node kind " + config::quote(kind_name) +
                            " (expected one of: " + node_kind_names() + ")");
    }
    std::string host;
    if (!hosts.empty()) {
      host = node.string("host");
      if (std::none_of(hosts.begin(), hosts.end(),
                       [&](const HostAddress& h) { return h.name == host; })) {
        std::vector<std::string> names;
        for (const HostAddress& h : hosts) names.push_back(h.name);
        node.fail("host", config::quote(host) + " is not a host of this launch (" +
                              join(names, ", ") + ")");
      }
    } else if (node.has("host")) {
      node.fail("host", "allowed only in a launch file with hosts");
    }
    entries.push_back(NodeEntry{name, std::move(node), kind, std::move(host)});
  }

  std::vector<std::string> sims;
  for (const NodeEntry& e : entries) {
    if (e.kind->name == "sim") sims.push_back(e.name);
  }
  const auto need_one_sim = [&](const std::string& option) {
    if (sims.size() != 1) {
      throw ConfigError(option + ": " + out.file + " has " + std::to_string(sims.size()) +
                        " sim nodes" + (sims.empty() ? "" : " (" + join(sims, ", ") + ")") +
                        "; expected one");
    }
  };
  // Of a multi-host launch, only the nodes of this host start here.
  const auto local = [&](const NodeEntry& e) { return hosts.empty() || e.host == out.host; };
  std::string summary_abs;
  if (!options.summary_path.empty()) {
    need_one_sim("--summary " + options.summary_path);
    for (const NodeEntry& e : entries) {
      if (e.kind->name == "sim" && !local(e))
        throw ConfigError("--summary " + options.summary_path + ": the sim runs on host " + e.host +
                          ", not " + out.host + ": give --summary there");
    }
    const fs::path p = absolute_normal(options.summary_path, fs::current_path());
    std::error_code ec;
    if (!fs::is_directory(p.parent_path(), ec)) {
      throw ConfigError("--summary " + options.summary_path +
                        ": no such directory: " + p.parent_path().string());
    }
    if (fs::is_directory(p, ec))
      throw ConfigError("--summary " + options.summary_path + ": is a directory");
    summary_abs = p.string();
  }
  if (options.pace) {
    if (sims.empty()) throw ConfigError("--pace: " + out.file + " has no sim node");
    if (!(*options.pace > 0.0)) throw ConfigError("--pace: the rate must be positive");
  }

  std::set<std::string> taken_keys;  // parameter keys some node of this launch takes
  if (!options.record_dir.empty()) {
    if (first_line.count("record")) {
      throw ConfigError("--record: " + out.file + " already has a node named 'record'");
    }
    if (options.corvus_executable.empty())
      throw ConfigError("--record: the corvus executable is unknown");
    NodeSpec rec;
    rec.name = "record";
    rec.kind = "process";
    rec.argv = {options.corvus_executable,
                "bag",
                "record",
                "-a",
                "--subscribe-now",
                "-s",
                options.record_storage,
                "-o",
                absolute_normal(options.record_dir, fs::current_path()).string()};
    rec.serves_others = true;
    out.nodes.push_back(std::move(rec));
  }
  if (discovery_server && discovery_server->host == out.host) {
    // The discovery server of the launch (fastdds-tools' server), first to start, bound to its
    // host's address alone by its profile.
    if (first_line.count("discovery"))
      throw ConfigError("discovery: " + out.file + " already has a node named 'discovery'");
    const std::string program = find_in_path("fast-discovery-server", options);
    if (program.empty())
      throw ConfigError(out.file +
                        ": discovery: cannot find fast-discovery-server in PATH (Debian's "
                        "fastdds-tools)");
    GeneratedFile server{(fs::path(options.generated_dir) / "corvus_discovery_server.xml").string(),
                         discovery_server_profile(*discovery_server)};
    NodeSpec ds;
    ds.name = "discovery";
    ds.kind = "process";
    ds.argv = {program, "-x", server.path};
    ds.serves_others = true;
    out.generated_files.push_back(std::move(server));
    out.nodes.insert(out.nodes.begin(), std::move(ds));
  }

  // Every key of the file is checked before anything outside it (executables, programs).
  struct Checked {
    const NodeEntry* entry;
    NodeSpec spec;
    ParameterSet values;
    Section params;
  };
  std::vector<Checked> checked;
  // The sim starts step 0 once every other corvus node of the launch runs (a `process` node
  // publishes no heartbeat); a launch file may name fewer, of this launch's nodes.
  std::vector<std::string> heartbeat_nodes;
  for (const NodeEntry& e : entries) {
    if (e.kind->name != "sim" && e.kind->name != "process" && e.kind->corvus_verb.empty())
      heartbeat_nodes.push_back(e.name);
  }
  // The launch's node of each kind: every node accepts a topic's samples only from the node of
  // the kind that writes it (nodes/graph/source_gate.hpp).
  std::vector<std::string> writer_names;
  for (const NodeEntry& e : entries) {
    if (e.kind->find("writers") != nullptr)
      writer_names.push_back(std::string(e.kind->name) + ":" + e.name);
  }
  for (NodeEntry& e : entries) {
    const Section& node = e.section;
    NodeSpec spec;
    spec.name = e.name;
    spec.kind = std::string(e.kind->name);
    if (node.has("on_exit"))
      spec.shutdown_on_exit = node.choice("on_exit", {"continue", "shutdown"}) == "shutdown";
    if (node.has("respawn")) spec.respawn = node.boolean("respawn");
    // The sim owns the episode's state: a respawned one would fly from step 0 again, which the
    // other nodes reject as stale, and the launch would report a mission nobody flew whole.
    if (spec.respawn && e.kind->name == "sim")
      node.fail("respawn", "a sim cannot rejoin its episode (a respawned sim restarts at step 0)");
    for (const char* key : {"respawn_delay", "respawn_max_retries"}) {
      if (node.has(key) && !spec.respawn) node.fail(key, "allowed only with respawn: true");
    }
    if (node.has("respawn_delay"))
      spec.respawn_delay_s = node.number("respawn_delay", 0.0, 86400.0);
    if (node.has("respawn_max_retries"))
      spec.respawn_max_retries = static_cast<int>(node.integer("respawn_max_retries", -1, 1000000));
    if (node.has("start_delay")) spec.start_delay_s = node.number("start_delay", 0.0, 86400.0);
    if (node.has("on_hang")) {
      if (e.kind->name == "process" || !e.kind->corvus_verb.empty())
        node.fail("on_hang",
                  "a " + std::string(e.kind->name) + " node publishes no heartbeat to watch");
      spec.restart_on_hang = node.choice("on_hang", {"warn", "restart"}) == "restart";
    }

    // The node's own parameters, with what the command line imposes. The document's nodes are
    // handles into it, so these edits are what the checks below (and resolved_yaml) see.
    YAML::Node node_yaml = doc.root()["nodes"][e.name];
    if (!node.has("parameters")) node_yaml["parameters"] = YAML::Node(YAML::NodeType::Map);
    Section params = node.section("parameters");
    YAML::Node params_yaml = node_yaml["parameters"];
    // The recorder of --record is one more reader of every topic: the nodes wait for it too.
    if (!options.record_dir.empty() && e.kind->find("observers") != nullptr)
      params_yaml["observers"] = "1";
    if (e.kind->find("writers") != nullptr && !params.has("writers") && !writer_names.empty())
      params_yaml["writers"] = join(writer_names, ",");
    if (e.kind->name == "sim") {
      if (!summary_abs.empty()) params_yaml["summary"] = summary_abs;
      if (!params.has("peers") && !heartbeat_nodes.empty())
        params_yaml["peers"] = join(heartbeat_nodes, ",");
      if (options.pace) {
        params_yaml["mode"] = "paced";
        params_yaml["rate"] = format_number(*options.pace);
      }
    }
    ParameterSet values = validate_parameters(*e.kind, params, shared ? &*shared : nullptr, base);
    if (values.has("peers")) {
      for (const std::string& peer : split_node_names(values.text("peers"))) {
        if (std::find(heartbeat_nodes.begin(), heartbeat_nodes.end(), peer) ==
            heartbeat_nodes.end())
          params.fail("peers", config::quote(peer) + " is not a corvus node of this launch (" +
                                   (heartbeat_nodes.empty() ? std::string("none")
                                                            : join(heartbeat_nodes, ", ")) +
                                   ")");
      }
    }
    // Scenario overrides are checked here, before anything starts, not by each node at start-up.
    if (values.has("scenario")) {
      const std::string scenario = values.text("scenario");
      const std::vector<std::string> sets =
          values.has("set") ? values.strings("set") : std::vector<std::string>{};
      // The scenario layer's own checks (small_body: policy/) come through the options' hook.
      try {
        if (scenario == "earth_imaging") {
          if (!sets.empty()) (void)sim::load_earth_imaging_scenario("", sets);
        } else if (options.check_scenario_node) {
          options.check_scenario_node(std::string(e.kind->name), values, sets, scenario);
        }
      } catch (const ScenarioParameterError& err) {
        throw ConfigError(out.file + ": nodes." + e.name + ".parameters." + err.what());
      } catch (const ConfigError& err) {
        const std::string where = params.has("set") ? "nodes." + e.name + ".parameters.set"
                                                    : std::string("parameters.set");
        throw ConfigError(out.file + ": " + where + ": " + err.what());
      }
    }
    if (values.has("scenario")) spec.scenario = values.text("scenario");
    for (const ParamSpec& p : e.kind->parameters) taken_keys.insert(std::string(p.name));
    if (e.kind->name == "sim" && values.has("summary")) out.summary_path = values.text("summary");
    spec.serves_others = !e.kind->corvus_verb.empty();  // the bridge
    node.finish();
    checked.push_back(Checked{&e, std::move(spec), std::move(values), std::move(params)});
  }
  if (shared) {
    for (const std::string& key : shared->keys()) {
      if (!taken_keys.count(key)) shared->fail(key, "unknown key: no node of this launch takes it");
    }
  }
  root.finish();

  for (Checked& c : checked) {
    if (!local(*c.entry)) continue;  // another host's: checked above, started there
    const NodeKind& kind = *c.entry->kind;
    NodeSpec& spec = c.spec;
    if (!kind.corvus_verb.empty()) {
      // A tool as a node: `corvus VERB --key value ...`, on the launch's domain and profile (the
      // environment below).
      if (options.corvus_executable.empty())
        c.entry->section.fail("node", "the corvus executable is unknown");
      spec.argv = {options.corvus_executable, std::string(kind.corvus_verb)};
      for (const std::string& p : c.values.to_param_arguments()) {  // key=value: --key value
        const std::size_t eq = p.find('=');
        spec.argv.push_back("--" + p.substr(0, eq));
        spec.argv.push_back(p.substr(eq + 1));
      }
    } else if (kind.executable.empty()) {
      spec.argv = c.values.strings("command");
      spec.argv.front() = resolve_program(spec.argv.front(), base, options, c.params);
    } else {
      spec.argv = {find_node_executable(kind, options, c.entry->section).string(), "--name",
                   spec.name, "--domain-id", std::to_string(out.domain_id)};
      spec.checkable = true;
      if (!out.profile.empty()) {
        spec.argv.push_back("--profile");
        spec.argv.push_back(out.profile);
      }
      for (std::string& p : c.values.to_param_arguments()) {
        spec.argv.push_back("--param");
        spec.argv.push_back(std::move(p));
      }
    }
    out.nodes.push_back(std::move(spec));
  }

  // Last, the graph itself: every input of its nodes has a writer.
  {
    std::vector<std::tuple<std::string, std::string, std::string>> graph_nodes;
    for (const Checked& c : checked) {
      graph_nodes.emplace_back(c.entry->name, std::string(c.entry->kind->name),
                               c.values.has("scenario") ? c.values.text("scenario") : "");
    }
    check_inputs_written(out.file, graph_nodes, external_topics);
  }

  for (NodeSpec& n : out.nodes) {
    n.environment.push_back("CORVUS_DOMAIN_ID=" + std::to_string(out.domain_id));
    n.environment.push_back("CORVUS_NODE_NAME=" + n.name);
    if (!out.profile.empty()) n.environment.push_back("CORVUS_DDS_PROFILE=" + out.profile);
    if (!out.security_dir.empty()) {
      n.environment.push_back("CORVUS_DDS_SECURITY=" + out.security_dir);
      if (n.checkable)
        n.environment.push_back(
            "CORVUS_DDS_PERMISSIONS=" +
            security::KeystorePaths(out.security_dir).permissions(n.name, n.scenario).string());
    }
  }
  out.resolved_yaml = doc.dump();
  return out;
}

}  // namespace corvus::launch
