// A corvus DDS participant (RAII): created from the project's participant profile, never from
// Fast DDS defaults (DESIGN.md, "Network confinement").
//
// Profile: the file given in ParticipantOptions::profile_path, else the file named by the
// CORVUS_DDS_PROFILE environment variable, else the profile compiled into the library
// (nodes/dds/profiles/corvus_loopback.xml: shared memory + UDPv4 on 127.0.0.1 only). Every source
// must define the participant profile "corvus_participant". One source per process: Fast DDS keeps
// loaded profiles for the life of the process. The embedded profile is checked for confinement
// before use, and is refused while ROS_DISCOVERY_SERVER is set (Fast DDS would otherwise turn
// the participant into a discovery-server client of whatever address it names).
//
// Domain id: ParticipantOptions::domain_id, else CORVUS_DOMAIN_ID, else 0.
//
// DDS Security (DESIGN.md, "Security"): on when ParticipantOptions::security_dir, else the
// CORVUS_DDS_SECURITY environment variable, names a keystore (nodes/security/keystore.hpp). The
// participant then authenticates with the enclave named after it (or ParticipantOptions::enclave)
// by PKI-DH, is held to that enclave's permissions by Access-Permissions, and encrypts with
// AES-GCM-GMAC as the keystore's governance asks. Its files are checked before Fast DDS sees them:
// a missing, expired or wrongly signed one refuses the participant with one line naming the file.
//
// The participant owns one Publisher and one Subscriber and the topics its endpoints use. Its
// destructor deletes every contained entity, then the participant. Writers and readers
// (typed_endpoint.hpp) should be destroyed first; one that outlives its participant is inert.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "nodes/dds/status.hpp"
#include "nodes/dds/topics.hpp"

namespace corvus::dds {

inline constexpr std::string_view kParticipantProfileName = "corvus_participant";
inline constexpr std::string_view kEmbeddedProfileFile = "corvus_loopback.xml";
inline constexpr int kMaxDomainId = 232;  // largest id whose RTPS ports fit in 16 bits

/// A locator as announced in discovery.
struct LocatorInfo {
  enum class Kind : std::uint8_t { udpv4, udpv6, tcpv4, tcpv6, shm, other };
  Kind kind = Kind::other;
  std::string address;  ///< dotted IPv4, or Fast DDS's text for other kinds
  std::uint32_t port = 0;
  bool multicast = false;
  std::string text;  ///< Fast DDS's own rendering, e.g. "UDPv4:[127.0.0.1]:7410"
};

/// What discovery tells about another participant (also this process's other participants).
struct DiscoveredParticipant {
  enum class Event : std::uint8_t { discovered, changed, removed, dropped };
  Event event = Event::discovered;
  std::string name;
  std::string guid_prefix;
  std::int32_t pid = 0;  ///< its process, if it is a corvus participant (0: not announced)
  std::string host;      ///< the host name of that process
  std::vector<LocatorInfo> metatraffic_unicast;
  std::vector<LocatorInfo> metatraffic_multicast;
  std::vector<LocatorInfo> default_unicast;
  std::vector<LocatorInfo> default_multicast;
};

/// What discovery tells about a writer of another participant (or of this process's others).
struct DiscoveredWriter {
  enum class Event : std::uint8_t { discovered, changed, removed, ignored };
  Event event = Event::discovered;
  std::string topic;        ///< the DDS topic name, e.g. "rt/shield/command"
  std::string guid_prefix;  ///< of the writer's participant, as DiscoveredParticipant's
};

/// A remote participant's DDS Security authentication as this participant's plugins judged it
/// (only with security on): authorized, or refused (no identity, a bad one, a failed handshake).
struct ParticipantAuthentication {
  std::string guid_prefix;
  bool authorized = false;
};

/// The text of a GUID prefix as DiscoveredParticipant::guid_prefix gives it, from its 12 bytes.
std::string guid_prefix_text(const std::uint8_t (&prefix)[12]);
/// This machine's host name (gethostname), as a participant announces it.
std::string local_host_name();

/// The transports of a participant made from the embedded profile (benchmarks compare them). Every
/// choice is confined to this host: nothing is sent beyond 127.0.0.1 and shared memory.
enum class Transports : std::uint8_t {
  loopback_default,   ///< the profile as written: SHM + UDPv4 on 127.0.0.1 (discovery on UDPv4)
  shm_only,           ///< shared memory only, discovery included (SHM unicast locators and peers)
  udp_loopback_only,  ///< UDPv4 on 127.0.0.1 only
};

/// "loopback_default", "shm_only", "udp_loopback_only".
std::string_view transports_name(Transports transports);

struct ParticipantOptions {
  std::string name = "corvus";   ///< node name: participant name, heartbeat source
  std::optional<int> domain_id;  ///< else CORVUS_DOMAIN_ID, else 0
  /// RTPS participant id (it fixes the participant's ports); else CORVUS_DDS_PARTICIPANT_ID, else
  /// the first free one. `corvus launch` gives a respawned node a fresh id: Fast DDS 2.9 recreates
  /// the shared-memory port of a killed participant that a new one takes over, while its peers
  /// keep writing into the old segment, so a respawn on the same id may never hear them.
  std::optional<int> participant_id;
  std::string profile_path;  ///< else CORVUS_DDS_PROFILE, else the embedded profile
  /// Applied to the embedded profile's QoS (and checked for confinement again); a profile file
  /// takes only loopback_default.
  Transports transports = Transports::loopback_default;
  /// Called on a Fast DDS thread for each discovery event of another participant.
  std::function<void(const DiscoveredParticipant&)> on_participant;
  /// Called on a Fast DDS thread for each discovery event of another participant's writer.
  std::function<void(const DiscoveredWriter&)> on_writer;
  /// Called on a Fast DDS thread when security judged a remote participant (security on only).
  std::function<void(const ParticipantAuthentication&)> on_authentication;
  /// The DDS Security keystore; else CORVUS_DDS_SECURITY; empty: no security.
  std::string security_dir;
  /// The enclave of the keystore this participant authenticates as; empty: its name.
  std::string enclave;
  /// The signed grant it is held to; else CORVUS_DDS_PERMISSIONS; empty: the enclave's
  /// permissions.p7s (`corvus launch` names the grant of the scenario a node flies).
  std::string permissions;
};

/// The keystore a participant of this process would use: `explicit_dir`, else CORVUS_DDS_SECURITY,
/// else empty (no security).
std::string resolve_security_dir(const std::string& explicit_dir);

/// The grant a participant of this process would be held to: `explicit_path`, else
/// CORVUS_DDS_PERMISSIONS, else empty (its enclave's permissions.p7s).
std::string resolve_permissions(const std::string& explicit_path);

/// The Fast DDS properties that turn on the builtin security plugins for the enclave `enclave` of
/// keystore `dir` (file:// URIs of its CAs, certificate, key, governance and permissions: the
/// `permissions` file, or the enclave's own when empty).
std::vector<std::pair<std::string, std::string>> security_properties(
    const std::string& dir, const std::string& enclave, const std::string& permissions = {});

/// Without creating a participant: with security on (see resolve_security_dir), checks every
/// file of the enclave `enclave` (and its grant, see resolve_permissions). Throws DdsError with
/// one line naming the file.
void check_security(const std::string& explicit_dir, const std::string& enclave,
                    const std::string& explicit_permissions = {});

/// Domain id from the option, CORVUS_DOMAIN_ID or 0. Throws DdsError naming the bad value.
int resolve_domain_id(std::optional<int> explicit_id);

/// Largest participant id whose ports fit in 16 bits on `domain_id` (RTPS 2.2 Sec. 9.6.1.1 well-
/// known ports: the user unicast port is PB + DG·domain + d3 + PG·participant = 7400 + 250 d +
/// 11 + 2 p), and at most 119, where the domain's 250 ports end.
int max_participant_id(int domain_id);

/// Participant id from the option, CORVUS_DDS_PARTICIPANT_ID, or nullopt (the first free one).
/// Throws DdsError naming the bad value.
std::optional<int> resolve_participant_id(std::optional<int> explicit_id, int domain_id);

/// Why `qos` could send or listen beyond loopback, or nullopt if it cannot: builtin transports,
/// a transport other than SHM/UDPv4, a UDPv4 transport without a whitelist of 127.x addresses,
/// any multicast locator, a non-loopback unicast locator or initial peer, or discovery other than
/// SIMPLE.
std::optional<std::string> confinement_violation(
    const eprosima::fastdds::dds::DomainParticipantQos& qos);

/// Why an announced locator is not loopback/SHM, or nullopt if it is.
std::optional<std::string> locator_violation(const LocatorInfo& locator);

/// The text of the embedded profile (nodes/dds/profiles/corvus_loopback.xml).
std::string_view embedded_profile_text();

/// Loads the DDS profile a participant of this process would use (`explicit_path`, else
/// CORVUS_DDS_PROFILE, else the embedded one) and finds its participant profile, without creating
/// a participant. Throws DdsError with one line naming the file.
void check_profile(const std::string& explicit_path);

namespace detail {

/// Shared state of a participant. Endpoints keep it alive, so a late endpoint destructor never
/// touches freed memory; after close() every entity is gone and endpoints are inert.
class ParticipantCore {
 public:
  explicit ParticipantCore(ParticipantOptions options);
  ~ParticipantCore();
  ParticipantCore(const ParticipantCore&) = delete;
  ParticipantCore& operator=(const ParticipantCore&) = delete;

  /// Deletes all contained entities (endpoints, publisher, subscriber, topics), then the
  /// participant. Idempotent.
  void close();
  bool closed() const { return closed_.load(std::memory_order_acquire); }

  /// The topic for `info`, creating it (and registering `make_type()` as its type) on first use.
  /// Throws DdsError if the generated type's name differs from the table's, or on failure.
  eprosima::fastdds::dds::Topic& topic(const TopicInfo& info,
                                       eprosima::fastdds::dds::TopicDataType* (*make_type)());

  eprosima::fastdds::dds::DomainParticipant& native() { return *participant_; }
  eprosima::fastdds::dds::Publisher& publisher() { return *publisher_; }
  eprosima::fastdds::dds::Subscriber& subscriber() { return *subscriber_; }
  std::mutex& mutex() { return mutex_; }

  const std::string& name() const { return options_.name; }
  int domain_id() const { return domain_id_; }
  const std::string& profile_source() const { return profile_source_; }
  const std::string& security_dir() const { return security_dir_; }

 private:
  class Listener : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    explicit Listener(const ParticipantOptions& o)
        : cb_(o.on_participant), writer_cb_(o.on_writer), auth_cb_(o.on_authentication) {}
    void on_participant_discovery(
        eprosima::fastdds::dds::DomainParticipant* participant,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
    void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
#if HAVE_SECURITY
    void onParticipantAuthentication(
        eprosima::fastdds::dds::DomainParticipant* participant,
        eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif

   private:
    std::function<void(const DiscoveredParticipant&)> cb_;
    std::function<void(const DiscoveredWriter&)> writer_cb_;
    std::function<void(const ParticipantAuthentication&)> auth_cb_;
  };

  ParticipantOptions options_;
  int domain_id_ = 0;
  std::string profile_source_;
  std::string security_dir_;
  std::shared_ptr<eprosima::fastdds::dds::DomainParticipantFactory> factory_;
  Listener listener_;
  std::mutex mutex_;
  std::atomic<bool> closed_{false};
  // Owned by the factory / the participant; deleted in close().
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*, std::less<>> topics_;
};

}  // namespace detail

class Participant {
 public:
  /// Throws DdsError with one line (bad domain id, unreadable or unconfined profile, Fast DDS
  /// refusal).
  explicit Participant(ParticipantOptions options = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& name() const { return core_->name(); }
  int domain_id() const { return core_->domain_id(); }
  /// "embedded:corvus_loopback.xml" or the path of the file the profile came from.
  const std::string& profile_source() const { return core_->profile_source(); }
  /// The keystore the participant authenticates from; empty without security.
  const std::string& security_dir() const { return core_->security_dir(); }

  /// The underlying Fast DDS participant (for queries; do not delete it).
  eprosima::fastdds::dds::DomainParticipant& native() { return core_->native(); }
  const std::shared_ptr<detail::ParticipantCore>& core() const { return core_; }

 private:
  std::shared_ptr<detail::ParticipantCore> core_;
};

}  // namespace corvus::dds
