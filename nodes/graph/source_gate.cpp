#include "nodes/graph/source_gate.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <utility>

#include "nodes/dds/tool_names.hpp"
#include "nodes/dds/topics.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/topology.hpp"

namespace corvus::graph {
namespace {

// "kind:name,kind:name" -> kind -> names.
std::map<std::string, std::vector<std::string>, std::less<>> parse_writers(std::string_view text) {
  std::map<std::string, std::vector<std::string>, std::less<>> out;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    const std::size_t colon = item.find(':');
    if (colon == std::string_view::npos || colon == 0 || colon + 1 == item.size())
      throw config::ConfigError("parameter writers: '" + std::string(item) + "' is not kind:name");
    out[std::string(item.substr(0, colon))].emplace_back(item.substr(colon + 1));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return out;
}

// "rt/shield/command" -> "/shield/command" (the ROS 2 mangling of the topic table).
std::string user_topic(std::string_view wire) {
  if (wire.starts_with("rt/")) return std::string(wire.substr(2));
  return std::string(wire);
}

}  // namespace

SourceGate::SourceGate(std::string_view scenario, const launch::ParameterSet& parameters,
                       std::string self)
    : self_(std::move(self)), host_(dds::local_host_name()) {
  const auto names = parameters.has("writers") ? parse_writers(parameters.text("writers"))
                                               : decltype(parse_writers("")){};
  const sim::Topology& topology = sim::scenario_topology(scenario);
  for (const std::string_view topic : topology.written_topics()) {
    std::vector<std::string>& allowed = allowed_[std::string(topic)];
    for (const std::string_view kind : topology.writers(topic)) {
      const auto n = names.find(kind);
      if (n == names.end()) {
        allowed.emplace_back(kind);
      } else {
        allowed.insert(allowed.end(), n->second.begin(), n->second.end());
      }
    }
  }
  // The tools that publish a fault or an outage into a running graph (grants of their own).
  allowed_[std::string(dds::topics::ground_outage.info.name)].emplace_back(dds::tool_names::outage);
  // The bridge publishes what its Foxglove clients advertise on the topics its --publish names;
  // only /ground/outage is a node's input among those a ground console sends.
  allowed_[std::string(dds::topics::ground_outage.info.name)].emplace_back(dds::tool_names::bridge);
  allowed_[std::string(dds::topics::fault_thruster.info.name)].emplace_back(dds::tool_names::fault);
}

void SourceGate::attach(dds::ParticipantOptions& options) {
  options.on_participant = [this](const dds::DiscoveredParticipant& p) { on_participant(p); };
  options.on_writer = [this](const dds::DiscoveredWriter& w) { on_writer(w); };
  options.on_authentication = [this](const dds::ParticipantAuthentication& a) {
    on_authentication(a);
  };
}

void SourceGate::on_participant(const dds::DiscoveredParticipant& p) {
  const std::lock_guard lock(mutex_);
  using E = dds::DiscoveredParticipant::Event;
  if (p.event == E::discovered || p.event == E::changed) {
    known_[p.guid_prefix] = p.name;
    if (p.pid > 0) processes_[p.guid_prefix] = {p.pid, p.host};
    return;
  }
  // Its name stays known: a sample it wrote may still wait in a reader (a tool that published a
  // fault and left before the sim's step took it).
  const auto b = bound_.find(p.name);
  if (b != bound_.end() && b->second == p.guid_prefix) {
    bound_.erase(b);
    bound_pid_.erase(p.name);
    lost_.erase(p.name);
  }
}

void SourceGate::on_health(const dds::NodeHealth& h) {
  const std::lock_guard lock(mutex_);
  if (!h.alive) {
    if (bound_.count(h.node) > 0) lost_.insert(h.node);
    return;
  }
  const auto [pid, first] = bound_pid_.try_emplace(h.node, h.pid);
  if (first) return;
  if (pid->second == h.pid) {
    // The process the gate bound is back (a stall, not a death): it stays the writer.
    lost_.erase(h.node);
  } else if (bound_.count(h.node) > 0) {
    // Another process of that name beats (a respawn, whose heartbeat keeps the node's instance
    // alive before the dead one's liveliness could lapse): it may take over.
    lost_.insert(h.node);
  }
}

void SourceGate::on_writer(const dds::DiscoveredWriter& w) {
  if (w.event != dds::DiscoveredWriter::Event::discovered) return;
  const std::string topic = user_topic(w.topic);
  const std::lock_guard lock(mutex_);
  if (allowed_.count(topic) == 0) return;  // not a topic of this graph
  // This participant's own writers are announced too, and only its own are never discovered as a
  // participant (discovery announces a remote participant before its endpoints).
  const auto l = known_.find(w.guid_prefix);
  if (l == known_.end()) return;
  const std::string& name = l->second;
  if (allowed(topic, name)) return;
  const bool known = std::any_of(
      stranger_writers_.begin(), stranger_writers_.end(),
      [&](const StrangerWriter& s) { return s.topic == topic && s.guid_prefix == w.guid_prefix; });
  if (!known) stranger_writers_.push_back({topic, name, w.guid_prefix});
}

void SourceGate::on_authentication(const dds::ParticipantAuthentication& a) {
  if (a.authorized) return;
  const std::lock_guard lock(mutex_);
  unauthenticated_.insert(a.guid_prefix);
}

bool SourceGate::allowed(std::string_view topic, std::string_view name) const {
  const auto a = allowed_.find(topic);
  if (a == allowed_.end()) return false;
  return std::find(a->second.begin(), a->second.end(), name) != a->second.end();
}

std::vector<std::string> SourceGate::writers_of(std::string_view topic) const {
  const auto a = allowed_.find(topic);
  return a == allowed_.end() ? std::vector<std::string>{} : a->second;
}

std::string SourceGate::count(std::string_view topic, const std::string& prefix,
                              const std::string& name, std::string why) {
  const auto r = std::find_if(rejected_.begin(), rejected_.end(), [&](const Rejected& x) {
    return x.topic == topic && x.guid_prefix == prefix;
  });
  if (r == rejected_.end()) {
    rejected_.push_back({std::string(topic), name, prefix, 1});
  } else {
    ++r->samples;
  }
  return why;
}

std::optional<std::string> SourceGate::check(std::string_view topic,
                                             const eprosima::fastdds::dds::SampleInfo& info) {
  std::uint8_t bytes[12];
  const auto& guid_prefix = info.sample_identity.writer_guid().guidPrefix;
  std::copy(std::begin(guid_prefix.value), std::end(guid_prefix.value), std::begin(bytes));
  const std::string prefix = dds::guid_prefix_text(bytes);

  const std::lock_guard lock(mutex_);
  const auto l = known_.find(prefix);
  if (l == known_.end())
    return count(topic, prefix, "", "from participant " + prefix + ", unknown to discovery");
  const std::string& name = l->second;
  const auto source = "participant '" + name + "' (" + prefix + ")";
  if (!allowed(topic, name)) {
    std::string expected;
    for (const std::string& w : writers_of(topic)) expected += (expected.empty() ? "" : ", ") + w;
    return count(topic, prefix, name,
                 "from " + source + ", not the launch's writer of the topic (" + expected + ")");
  }
  if (retired_.count(prefix) > 0)
    return count(topic, prefix, name, "from " + source + ", which a respawn replaced");
  const auto b = bound_.find(name);
  if (b == bound_.end()) {
    bound_.emplace(name, prefix);
    return std::nullopt;
  }
  if (b->second == prefix) return std::nullopt;
  if (lost_.count(name) > 0 || process_gone(b->second)) {  // its respawn takes over
    retired_.insert(b->second);
    b->second = prefix;
    lost_.erase(name);
    bound_pid_.erase(name);
    return std::nullopt;
  }
  return count(topic, prefix, name,
               "from " + source + ", a second participant of that name while the launch's (" +
                   b->second + ") lives");
}

bool SourceGate::process_gone(const std::string& guid_prefix) const {
  const auto p = processes_.find(guid_prefix);
  if (p == processes_.end() || p->second.host != host_) return false;  // not to be told here
  return ::kill(p->second.pid, 0) != 0 && errno == ESRCH;
}

bool SourceGate::was_bound(std::string_view guid_prefix) const {
  const std::lock_guard lock(mutex_);
  if (retired_.count(guid_prefix) > 0) return true;
  return std::any_of(bound_.begin(), bound_.end(),
                     [&](const auto& b) { return b.second == guid_prefix; });
}

std::vector<SourceGate::Rejected> SourceGate::rejected() const {
  const std::lock_guard lock(mutex_);
  return rejected_;
}

std::uint64_t SourceGate::rejected_samples() const {
  const std::lock_guard lock(mutex_);
  std::uint64_t n = 0;
  for (const Rejected& r : rejected_) n += r.samples;
  return n;
}

std::vector<SourceGate::StrangerWriter> SourceGate::stranger_writers() const {
  const std::lock_guard lock(mutex_);
  return stranger_writers_;
}

std::uint64_t SourceGate::unauthenticated_participants() const {
  const std::lock_guard lock(mutex_);
  return unauthenticated_.size();
}

void SourceGate::log_totals(NodeLog& log) const {
  for (const Rejected& r : rejected()) {
    log.info("rejected " + std::to_string(r.samples) + " sample(s) of " + r.topic + " from " +
             (r.participant.empty() ? std::string("an undiscovered participant")
                                    : "participant '" + r.participant + "'") +
             " (" + r.guid_prefix + ")");
  }
}

}  // namespace corvus::graph
