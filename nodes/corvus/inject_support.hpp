// What `corvus outage inject` and `corvus fault inject` share: the id of an injection (the same
// injection gets the same id, so a repeat or its --cancel names the same event) and a publication
// that reports success only once every matched reader acknowledged the sample.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "nodes/corvus/commands.hpp"

#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"

namespace corvus::cli {

/// FNV-1a of an injection's description, above the ids launch files script (small ones).
inline std::uint32_t injection_id(std::string_view description) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : description) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return 0x10000u + static_cast<std::uint32_t>(h % 0x7fff0000u);
}

struct Injection {
  const char* verb;         ///< "outage inject": the prefix of every line
  const char* participant;  ///< the DDS participant's name, e.g. "corvus-outage"
  const char* event;        ///< "outage", "fault": what the acknowledgement line names
  const char* graph;        ///< "a graph", "a low_thrust graph": the hint when nobody listens
  std::optional<int> domain_id;
  double wait_s = 5.0;
  int min_readers = 1;
};

/// The options every inject verb takes: where (--domain-id) and how long to wait for readers and
/// their acknowledgements (--wait, --min-readers).
inline void add_injection_options(CLI::App& cmd, std::optional<int>& domain_id, double& wait_s,
                                  int& min_readers) {
  cmd.add_option("--domain-id", domain_id, "DDS domain id (else CORVUS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, dds::kMaxDomainId));
  cmd.add_option("--wait", wait_s, "Seconds to wait for readers and acknowledgments")
      ->check(finite_range(0.0, 3600.0))
      ->capture_default_str();
  cmd.add_option("--min-readers", min_readers, "Readers that must be matched")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
}

/// Publishes `message` on `topic` once `min_readers` readers matched and waits until every one
/// acknowledged it, then until `applied(participant, remaining wait)` confirms that the node it
/// is for acted on it (when given). Returns the matched readers, or −1 after one line on stderr
/// (nothing published when too few readers matched).
template <class PubSubT, class Applied = std::nullptr_t>
int publish_confirmed(const dds::Topic<PubSubT>& topic, const typename PubSubT::type& message,
                      std::uint32_t id, const Injection& in, Applied&& applied = nullptr) {
  dds::ParticipantOptions po;
  po.name = in.participant;
  po.domain_id = in.domain_id;
  dds::Participant participant(po);
  dds::Writer writer(participant, topic);
  const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(in.wait_s));
  const std::string topic_name(topic.info.name);
  const char* name = topic_name.c_str();
  if (!writer.wait_for_readers(in.min_readers, wait)) {
    std::fprintf(stderr,
                 "corvus %s: %d reader(s) of %s matched within %.3g s, expected %d (is %s "
                 "running on domain %d?); nothing published\n",
                 in.verb, writer.matched_readers(), name, in.wait_s, in.min_readers, in.graph,
                 participant.domain_id());
    return -1;
  }
  if (!writer.publish(message)) {
    std::fprintf(stderr, "corvus %s: publishing %s failed\n", in.verb, name);
    return -1;
  }
  if (!writer.wait_for_acknowledgments(wait)) {
    std::fprintf(stderr, "corvus %s: not every reader acknowledged %s %u within %.3g s\n", in.verb,
                 in.event, id, in.wait_s);
    return -1;
  }
  const int readers = writer.matched_readers();
  if constexpr (!std::is_same_v<std::decay_t<Applied>, std::nullptr_t>) {
    // The writer stays alive meanwhile: a node that joins late still gets the sample.
    if (!applied(participant, wait)) return -1;
  }
  return readers;
}

}  // namespace corvus::cli
