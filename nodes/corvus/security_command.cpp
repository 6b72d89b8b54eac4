// corvus security: the DDS Security keystore of a graph (DESIGN.md, "Security";
// nodes/security/keystore.hpp for the files, nodes/launch/security_roles.hpp for who may do what).
//
//   corvus security create-keystore DIR      identity CA, permissions CA, signed governance, and
//                                            the enclaves of corvus's tools
//   corvus security create-enclave DIR NODE  a node's key, certificate and signed permissions:
//                                            --scenario S (its topology row; kind NODE or --kind),
//                                            --role reader|outage|fault, and/or --publish and
//                                            --subscribe TOPIC
//   corvus security check DIR NODE           every file NODE would start from, or one line
//
// `corvus launch --security DIR` does the first two for every node of a launch.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "nodes/corvus/commands.hpp"
#include "nodes/dds/tool_names.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/launch/security_roles.hpp"
#include "nodes/security/keystore.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus::cli {
namespace {

struct SecurityOptions {
  std::string dir;
  std::string node;
  std::string scenario;
  std::string kind;
  std::string role;
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  int days = 365;
  std::string not_before;
  int domain_min = 0;
  int domain_max = 232;
};

// "2026-01-01T00:00:00Z" (UTC).
security::Seconds parse_utc(const std::string& text) {
  std::tm tm{};
  std::istringstream ss(text);
  ss >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  char z = 0;
  if (ss.fail() || !(ss >> z) || z != 'Z' || ss.peek() != std::char_traits<char>::eof())
    throw config::ConfigError("--not-before: '" + text +
                              "' is not a UTC time YYYY-MM-DDTHH:MM:SSZ");
  return security::Seconds(std::chrono::seconds(::timegm(&tm)));
}

void add_topics(std::vector<std::string>& into, const std::vector<std::string>& names,
                const char* option) {
  for (const std::string& n : names) {
    const dds::TopicInfo* t = dds::find_topic(n);
    if (t == nullptr)
      throw config::ConfigError(std::string(option) + ": '" + n + "' is not a corvus topic");
    into.emplace_back(t->wire_name);
  }
}

security::Rights rights_of(const SecurityOptions& o) {
  security::Rights r;
  if (!o.scenario.empty()) {
    const std::string kind = o.kind.empty() ? o.node : o.kind;
    try {
      r = launch::node_rights(kind, o.scenario);
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(std::string("--scenario/--kind: ") + e.what());
    }
  } else if (!o.kind.empty()) {
    throw config::ConfigError("--kind: allowed only with --scenario");
  }
  if (!o.role.empty()) {
    const std::string_view tool = o.role == "reader"   ? dds::tool_names::topic
                                  : o.role == "outage" ? dds::tool_names::outage
                                                       : dds::tool_names::fault;
    for (const launch::ToolEnclave& t : launch::tool_enclaves()) {
      if (t.name != tool) continue;
      r.publish.insert(r.publish.end(), t.rights.publish.begin(), t.rights.publish.end());
      r.subscribe.insert(r.subscribe.end(), t.rights.subscribe.begin(), t.rights.subscribe.end());
    }
  }
  add_topics(r.publish, o.publish, "--publish");
  add_topics(r.subscribe, o.subscribe, "--subscribe");
  if (o.scenario.empty() && o.role.empty() && o.publish.empty() && o.subscribe.empty())
    throw config::ConfigError(
        "create-enclave: name the node's rights: --scenario S (its topology row), --role, or "
        "--publish/--subscribe TOPIC");
  return r;
}

security::DomainRange domains_of(const SecurityOptions& o) {
  if (o.domain_min > o.domain_max)
    throw config::ConfigError("--domain-min " + std::to_string(o.domain_min) +
                              " is above --domain-max " + std::to_string(o.domain_max));
  return {o.domain_min, o.domain_max};
}

int create_keystore(const SecurityOptions& o) {
  security::KeystoreOptions ko;
  ko.validity = security::validity_for_days(o.days);
  ko.domains = domains_of(o);
  security::create_keystore(o.dir, ko);
  launch::create_tool_enclaves(o.dir, o.days);
  const security::KeystorePaths p(o.dir);
  std::printf(
      "created keystore %s: identity CA %s, permissions CA %s, governance %s, %zu tool "
      "enclaves\n",
      p.root().c_str(), p.identity_ca_cert().c_str(), p.permissions_ca_cert().c_str(),
      p.governance().c_str(), launch::tool_enclaves().size());
  return 0;
}

int create_enclave(const SecurityOptions& o) {
  if (auto why = security::node_name_problem(o.node)) throw config::ConfigError("NODE: " + *why);
  security::EnclaveOptions eo;
  eo.rights = rights_of(o);
  const std::optional<security::Seconds> start =
      o.not_before.empty() ? std::nullopt : std::optional(parse_utc(o.not_before));
  eo.validity = security::validity_for_days(o.days, start);
  eo.domains = domains_of(o);
  security::create_enclave(o.dir, o.node, eo);
  const security::KeystorePaths p(o.dir);
  std::printf("created enclave %s: %s (%s), publish %zu topic(s), subscribe %zu\n",
              p.enclave(o.node).c_str(), security::subject_name(o.node).c_str(),
              p.permissions(o.node).c_str(), eo.rights.publish.size(), eo.rights.subscribe.size());
  return 0;
}

int check(const SecurityOptions& o) {
  if (auto why = security::enclave_problem(o.dir, o.node)) {
    std::fprintf(stderr, "corvus security check: %s\n", why->c_str());
    return 1;
  }
  std::printf("%s: every file of enclave %s checks\n", o.dir.c_str(), o.node.c_str());
  return 0;
}

void add_validity_options(CLI::App& cmd, SecurityOptions& o) {
  cmd.add_option("--days", o.days, "Days of validity")
      ->check(CLI::Range(1, 36500))
      ->capture_default_str();
  cmd.add_option("--domain-min", o.domain_min, "Lowest DDS domain id allowed")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd.add_option("--domain-max", o.domain_max, "Highest DDS domain id allowed")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
}

}  // namespace

Command add_security_command(CLI::App& app) {
  auto opts = std::make_shared<SecurityOptions>();
  CLI::App* security =
      app.add_subcommand("security", "DDS Security keystores: CAs, node enclaves, permissions");
  security->require_subcommand(1);

  CLI::App* ks = security->add_subcommand(
      "create-keystore", "An identity CA, a permissions CA, the governance and the tool enclaves");
  ks->add_option("dir", opts->dir, "Keystore directory")->required();
  add_validity_options(*ks, *opts);

  CLI::App* en = security->add_subcommand(
      "create-enclave", "A node's key, certificate and permissions (signed by the keystore's CAs)");
  en->add_option("dir", opts->dir, "Keystore directory")->required();
  en->add_option("node", opts->node, "Node (participant) name")->required();
  en->add_option("--scenario", opts->scenario,
                 "Rights of the node's row in this scenario's topology");
  en->add_option("--kind", opts->kind, "The node's kind in the topology (default: NODE)");
  en->add_option("--role", opts->role, "Rights of a tool: reader, outage or fault")
      ->check(CLI::IsMember({"reader", "outage", "fault"}));
  en->add_option("--publish", opts->publish, "A topic the node may publish (repeatable)");
  en->add_option("--subscribe", opts->subscribe, "A topic the node may subscribe (repeatable)");
  en->add_option("--not-before", opts->not_before,
                 "Start of validity, UTC YYYY-MM-DDTHH:MM:SSZ (default: now)");
  add_validity_options(*en, *opts);

  CLI::App* ck =
      security->add_subcommand("check", "Check every file a node would start from, one line");
  ck->add_option("dir", opts->dir, "Keystore directory")->required();
  ck->add_option("node", opts->node, "Node (participant) name")->required();

  return [opts, ks, en, ck]() {
    if (ks->parsed()) return create_keystore(*opts);
    if (en->parsed()) return create_enclave(*opts);
    if (ck->parsed()) return check(*opts);
    return 2;
  };
}

}  // namespace corvus::cli
