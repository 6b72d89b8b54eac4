// What a domain looks like from a tool's participant: the participants, writers and readers that
// builtin discovery reports (DomainParticipantListener::on_participant/publisher/subscriber_
// discovery), with each endpoint's topic, type, GUID and offered or requested QoS.
//
// The participant comes from the DDS layer (the project's loopback profile). It is created
// disabled (the factory's autoenable is switched off around its construction, under a mutex),
// given this listener, then enabled, so no discovery event can arrive before the listener is in
// place. The switch is process-wide: a participant another thread creates at that very moment
// would also start disabled, so create Graphs from the thread that creates participants.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/tool_names.hpp"
#include "nodes/dds/qos.hpp"

namespace corvus::tools {

/// A remote writer or reader as discovery announced it.
struct Endpoint {
  enum class Kind : std::uint8_t { publisher, subscription };
  enum class Liveliness : std::uint8_t { automatic, manual_by_participant, manual_by_topic };
  Kind kind = Kind::publisher;
  std::string topic;      ///< wire name, rt/sim/clock
  std::string type_name;  ///< registered type name
  std::string gid;        ///< 16 GUID bytes, "01.0f.ab. ... .03" as ros2 prints a GID
  std::string participant_prefix;
  std::string node;  ///< the participant's name ("" until its announcement is seen)
  bool reliable = false;
  bool transient_local = false;
  std::chrono::nanoseconds deadline{0};  ///< 0: infinite
  std::chrono::nanoseconds lifespan{0};  ///< 0: infinite
  Liveliness liveliness = Liveliness::automatic;
  std::chrono::nanoseconds liveliness_lease{0};  ///< 0: infinite
};

struct TopicSummary {
  std::string name;  ///< user name (/sim/clock), or the wire name for a non-ROS topic
  std::string wire_name;
  std::vector<std::string> types;  ///< registered type names seen (normally one)
  int publishers = 0;
  int subscriptions = 0;
};

class Graph {
 public:
  /// Throws dds::DdsError / ToolError with one line if the participant cannot be created.
  explicit Graph(std::optional<int> domain_id, std::string node_name = std::string(dds::tool_names::graph));
  ~Graph();
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;

  dds::Participant& participant() { return *participant_; }

  /// Topics with at least one endpoint of another participant, sorted by name. Only ROS-style
  /// ("rt/...") topics unless `include_hidden`.
  std::vector<TopicSummary> topics(bool include_hidden = false) const;
  /// The endpoints of other participants on a wire topic, publishers first.
  std::vector<Endpoint> endpoints(std::string_view wire_topic) const;
  /// The writers of other participants on a wire topic.
  std::vector<Endpoint> writers(std::string_view wire_topic) const;

  /// True once a writer of another participant is known on the wire topic, false after timeout
  /// or as soon as `stop()` returns true (polled every 50 ms).
  bool wait_for_writer(std::string_view wire_topic, std::chrono::nanoseconds timeout,
                       const std::function<bool()>& stop = {}) const;

  /// Waits for discovery to settle: at least `min_wait`, then until nothing new has been announced
  /// for `quiet`, at most `max_wait` in all.
  void settle(std::chrono::nanoseconds min_wait, std::chrono::nanoseconds quiet,
              std::chrono::nanoseconds max_wait) const;

  /// Incremented on every discovery event.
  std::uint64_t generation() const;

 private:
  class Listener : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    explicit Listener(Graph& g) : g_(g) {}
    void on_participant_discovery(
        eprosima::fastdds::dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
    void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
    void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                 eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;

   private:
    Graph& g_;
  };

  void upsert(Endpoint e);
  void erase(const std::string& gid);
  void touch();  // mutex_ held
  std::vector<Endpoint> collect(std::string_view wire_topic, bool writers_only) const;

  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  std::string own_prefix_;
  std::map<std::string, Endpoint> endpoints_;        // by gid
  std::map<std::string, std::string> participants_;  // guid prefix -> name
  std::uint64_t generation_ = 0;
  std::chrono::steady_clock::time_point last_event_;
  Listener listener_;
  // Last member: destroyed first, so no callback can reach a destroyed member.
  std::unique_ptr<dds::Participant> participant_;
};

/// The reader QoS that matches the writers: the topic table's row, RELIABLE only if every writer
/// is reliable, TRANSIENT_LOCAL only if every writer offers it, no deadline or liveliness demand,
/// and history `depth`. With no writers, the table's row (history `depth`).
dds::QosSpec reader_qos_matching(const std::vector<Endpoint>& writers, dds::QosKind table_kind,
                                 std::int32_t depth);

/// rosbag2's offered_qos_profiles YAML for the writers (one list item each; empty list "[]").
std::string offered_qos_profiles_yaml(const std::vector<Endpoint>& writers);

}  // namespace corvus::tools
