// Transport choices of the DDS layer (dds::ParticipantOptions::transports, used by `corvus bench
// dds`): each choice yields a participant QoS that passes the confinement check with exactly the
// transports it names, and two processes whose participants both use it exchange a sample (the
// second process is this binary re-run as a child, so no intraprocess shortcut is involved).
//
// This file owns DDS domain ids 182..185: 182 for the QoS checks, 183..185 one per choice for the
// exchanges. Children run DdsTransportChild.Echo (skipped unless CORVUS_DDS_TRANSPORT_CHILD is
// set).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/shm_cleanup.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

using namespace std::chrono_literals;
namespace cdds = corvus::dds;
namespace msg = corvus::msg;
namespace ctest = corvus::test;
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

constexpr int kDomainQos = 182;
constexpr cdds::Transports kChoices[] = {cdds::Transports::loopback_default,
                                         cdds::Transports::shm_only,
                                         cdds::Transports::udp_loopback_only};
constexpr const char* kChildEnv = "CORVUS_DDS_TRANSPORT_CHILD";

int exchange_domain(cdds::Transports t) {
  return 183 + static_cast<int>(t);
}

cdds::ParticipantOptions options(const std::string& name, int domain, cdds::Transports t) {
  cdds::ParticipantOptions o;
  o.name = name;
  o.domain_id = domain;
  o.transports = t;
  return o;
}

std::optional<cdds::Transports> parse_choice(const std::string& text) {
  for (const cdds::Transports t : kChoices) {
    if (cdds::transports_name(t) == text) return t;
  }
  return std::nullopt;
}

// What the transports of a QoS are: counts of each kind, and the UDPv4 whitelists.
struct TransportSet {
  int shm = 0;
  int udp = 0;
  int other = 0;
  std::vector<std::vector<std::string>> whitelists;
};

TransportSet transports_of(const fdds::DomainParticipantQos& qos) {
  TransportSet out;
  for (const auto& t : qos.transport().user_transports) {
    if (dynamic_cast<const SharedMemTransportDescriptor*>(t.get()) != nullptr) {
      ++out.shm;
    } else if (const auto* u = dynamic_cast<const UDPv4TransportDescriptor*>(t.get())) {
      ++out.udp;
      out.whitelists.push_back(u->interfaceWhiteList);
    } else {
      ++out.other;
    }
  }
  return out;
}

// Every locator of the list is of `kind` (and, for UDPv4, on 127.0.0.1).
template <class List>
void expect_all_of_kind(const List& list, std::int32_t kind, const char* what) {
  EXPECT_FALSE(list.empty()) << what;
  for (const Locator_t& l : list) {
    EXPECT_EQ(l.kind, kind) << what;
    if (l.kind == LOCATOR_KIND_UDPv4) {
      EXPECT_EQ(IPLocator::toIPv4string(l), "127.0.0.1") << what;
    }
    if (l.kind == LOCATOR_KIND_SHM) {
      EXPECT_NE(l.address[0], 'M') << what << ": SHM multicast";
    }
  }
}

// UDP sockets (IPv4 or IPv6) this process holds: /proc/self/net/udp{,6} rows whose inode is one of
// this process's socket descriptors.
int own_udp_sockets() {
  std::set<std::string> inodes;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const std::string target = std::filesystem::read_symlink(entry.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) {
      inodes.insert(target.substr(8, target.size() - 9));
    }
  }
  int count = 0;
  for (const char* table : {"/proc/self/net/udp", "/proc/self/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream in_line(line);
      std::vector<std::string> fields;
      for (std::string f; in_line >> f;) fields.push_back(f);
      if (fields.size() > 9 && inodes.count(fields[9]) > 0) ++count;  // field 10: the inode
    }
  }
  return count;
}

// Fast DDS shared-memory files this process maps, not counting unlinked ones (an earlier
// participant's segment can stay mapped, already unlinked, until Fast DDS releases it).
int own_shm_mappings() {
  std::ifstream maps("/proc/self/maps");
  int count = 0;
  for (std::string line; std::getline(maps, line);) {
    if (line.find("/dev/shm/fastrtps_") != std::string::npos &&
        line.find(" (deleted)") == std::string::npos) {
      ++count;
    }
  }
  return count;
}

TEST(DdsTransports, EachChoiceIsConfinedWithExactlyItsTransports) {
  for (const cdds::Transports t : kChoices) {
    SCOPED_TRACE(std::string(cdds::transports_name(t)));
    cdds::Participant p(options("qos_" + std::string(cdds::transports_name(t)), kDomainQos, t));
    EXPECT_EQ(p.profile_source(), "embedded:corvus_loopback.xml");
    const fdds::DomainParticipantQos qos = p.native().get_qos();
    EXPECT_EQ(cdds::confinement_violation(qos), std::nullopt);
    EXPECT_FALSE(qos.transport().use_builtin_transports);
    const TransportSet set = transports_of(qos);
    EXPECT_EQ(set.other, 0);
    for (const auto& w : set.whitelists) EXPECT_EQ(w, (std::vector<std::string>{"127.0.0.1"}));
    const auto& builtin = qos.wire_protocol().builtin;
    EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
    EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty());
    // What the live participant holds: UDP sockets only with UDPv4, SHM mappings only with SHM.
    const int udp_sockets = own_udp_sockets();
    const int shm_mappings = own_shm_mappings();
    EXPECT_EQ(udp_sockets > 0, t != cdds::Transports::shm_only) << udp_sockets << " UDP sockets";
    EXPECT_EQ(shm_mappings > 0, t != cdds::Transports::udp_loopback_only)
        << shm_mappings << " SHM mappings";
    switch (t) {
      case cdds::Transports::loopback_default:
        EXPECT_EQ(set.shm, 1);
        EXPECT_EQ(set.udp, 1);
        expect_all_of_kind(builtin.metatrafficUnicastLocatorList, LOCATOR_KIND_UDPv4,
                           "metatraffic unicast");
        expect_all_of_kind(builtin.initialPeersList, LOCATOR_KIND_UDPv4, "initial peers");
        break;
      case cdds::Transports::shm_only:
        EXPECT_EQ(set.shm, 1);
        EXPECT_EQ(set.udp, 0);
        expect_all_of_kind(builtin.metatrafficUnicastLocatorList, LOCATOR_KIND_SHM,
                           "metatraffic unicast");
        expect_all_of_kind(builtin.initialPeersList, LOCATOR_KIND_SHM, "initial peers");
        break;
      case cdds::Transports::udp_loopback_only:
        EXPECT_EQ(set.shm, 0);
        EXPECT_EQ(set.udp, 1);
        expect_all_of_kind(builtin.metatrafficUnicastLocatorList, LOCATOR_KIND_UDPv4,
                           "metatraffic unicast");
        expect_all_of_kind(builtin.initialPeersList, LOCATOR_KIND_UDPv4, "initial peers");
        break;
    }
  }
  EXPECT_EQ(cdds::transports_name(cdds::Transports::shm_only), "shm_only");
}

// ---- two processes ------------------------------------------------------------------------------

// fastrtps_port<port>, its lock files (_el, _sl) and its mutex (sem.fastrtps_port<port>_mutex).
bool is_port_file(std::string_view file, std::uint32_t port) {
  if (file.substr(0, 4) == "sem.") file.remove_prefix(4);
  const std::string stem = "fastrtps_port" + std::to_string(port);
  return file.substr(0, stem.size()) == stem &&
         (file.size() == stem.size() || file[stem.size()] == '_');
}

// This binary as a child running DdsTransportChild.Echo for `choice` (its stdout, gtest's banner,
// to /dev/null, its stderr, failures, stays).
pid_t spawn_echo_child(cdds::Transports choice) {
  return ctest::spawn_self("DdsTransportChild.Echo", {std::string(kChildEnv) + "=" +
                                                      std::string(cdds::transports_name(choice))});
}

// Child: takes one /sim/clock from the parent and answers with /fsw/config of the same step.
TEST(DdsTransportChild, Echo) {
  const char* role = std::getenv(kChildEnv);
  if (role == nullptr) GTEST_SKIP() << "child process of DdsTransports.TwoProcessesExchange...";
  const std::optional<cdds::Transports> choice = parse_choice(role);
  ASSERT_TRUE(choice.has_value()) << role;
  cdds::Participant p(options("echo_child", exchange_domain(*choice), *choice));
  cdds::Reader clock_reader(p, cdds::topics::sim_clock);
  cdds::Writer config_writer(p, cdds::topics::fsw_config);
  ASSERT_TRUE(clock_reader.wait_for_data(30s));
  msg::Clock clock;
  ASSERT_TRUE(clock_reader.take(clock));
  msg::FswConfig config;
  config.header().step(clock.header().step());
  config.header().sim_time_ns(clock.header().sim_time_ns());
  config.header().source("echo_child");
  ASSERT_TRUE(config_writer.wait_for_readers(1, 30s));
  ASSERT_TRUE(config_writer.publish(config));
  ASSERT_TRUE(config_writer.wait_for_acknowledgments(30s));
}

TEST(DdsTransports, TwoProcessesExchangeASampleOverEachChoice) {
  for (const cdds::Transports t : kChoices) {
    const std::string name(cdds::transports_name(t));
    SCOPED_TRACE(name);
    const int domain = exchange_domain(t);

    // What the child announces: its locators must be of the choice's kinds.
    std::mutex m;
    std::condition_variable cv;
    std::optional<cdds::DiscoveredParticipant> child_seen;
    cdds::ParticipantOptions po = options("exchange_parent", domain, t);
    po.on_participant = [&](const cdds::DiscoveredParticipant& d) {
      if (d.name != "echo_child" || d.event != cdds::DiscoveredParticipant::Event::discovered) {
        return;
      }
      std::lock_guard lock(m);
      child_seen = d;
      cv.notify_all();
    };
    {
      cdds::Participant p(po);
      cdds::Writer clock_writer(p, cdds::topics::sim_clock);
      cdds::Reader config_reader(p, cdds::topics::fsw_config);
      const pid_t child = spawn_echo_child(t);
      ASSERT_GT(child, 0);
      ASSERT_TRUE(clock_writer.wait_for_readers(1, 20s));
      msg::Clock clock;
      clock.header().step(4242);
      clock.header().sim_time_ns(4242LL * 180'000'000'000LL);
      clock.header().source("exchange_parent");
      ASSERT_TRUE(clock_writer.publish(clock));
      ASSERT_TRUE(config_reader.wait_for_data(20s));
      msg::FswConfig config;
      ASSERT_TRUE(config_reader.take(config));
      EXPECT_EQ(config.header().step(), 4242);
      EXPECT_EQ(config.header().source().to_string(), "echo_child");
      const std::optional<int> status = ctest::wait_status(child, 30s, ctest::OnTimeout::kill);
      ASSERT_TRUE(status.has_value()) << "child did not exit";
      EXPECT_TRUE(WIFEXITED(*status) && WEXITSTATUS(*status) == 0);

      std::unique_lock lock(m);
      ASSERT_TRUE(cv.wait_for(lock, 5s, [&] { return child_seen.has_value(); }));
      int shm = 0;
      int udp = 0;
      for (const auto* list : {&child_seen->metatraffic_unicast, &child_seen->default_unicast}) {
        for (const cdds::LocatorInfo& l : *list) {
          EXPECT_EQ(cdds::locator_violation(l), std::nullopt) << l.text;
          if (l.kind == cdds::LocatorInfo::Kind::shm) ++shm;
          if (l.kind == cdds::LocatorInfo::Kind::udpv4) ++udp;
        }
      }
      EXPECT_TRUE(child_seen->metatraffic_multicast.empty());
      EXPECT_TRUE(child_seen->default_multicast.empty());
      EXPECT_EQ(shm > 0, t != cdds::Transports::udp_loopback_only) << shm << " SHM locators";
      EXPECT_EQ(udp > 0, t != cdds::Transports::shm_only) << udp << " UDPv4 locators";
    }
    // Nothing of this exchange is left in /dev/shm: the child has exited, the parent's
    // participant is gone, and neither left a port file of this domain behind.
    for (const std::string& file : cdds::list_fastdds_shm_files()) {
      for (const std::uint32_t port : cdds::shm_ports_of_domain(domain)) {
        EXPECT_FALSE(is_port_file(file, port)) << "left behind: /dev/shm/" << file;
      }
    }
  }
}

}  // namespace
