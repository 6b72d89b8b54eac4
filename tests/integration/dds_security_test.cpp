// DDS Security on the node graph (issue 17; DESIGN.md, "Security"): `corvus launch --security`
// with a keystore of `corvus security`, against participants of this test's own making.
//   (1) a participant without a certificate from the keystore's CA discovers no endpoint of a
//       secured graph and its writes reach no node (an authenticated reader is the control);
//   (2) a node with a valid identity but no grant to publish /fsw/config gets no writer at all
//       (the executive's identity, the control, gets one matched);
//   (3) an expired or wrongly signed certificate, or a tampered governance, makes the node refuse
//       to start with one line naming the file;
//   (4) the secured earth_imaging and small_body missions fly the trajectory hashes (and every
//       metric) of the unsecured ones;
//   (5) a raw capture of the loopback traffic (AF_PACKET on lo; the graph on UDPv4 only) holds the
//       topic names, type names and an outage's reason in plain text for the unsecured run (the
//       control), and none of them for the secured run outside the signed permissions documents
//       that the authentication handshake carries in the clear by the specification.
// DDS domains 189-195.
#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/ip.h>
#include <netinet/udp.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/security/keystore.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace ctest = corvus::test;
namespace dds = corvus::dds;
namespace sec = corvus::security;
using ctest::read_file;
using ctest::TempDir;
using namespace std::chrono_literals;

constexpr int kUnauthenticatedDomain = 189;
constexpr int kPermissionDomain = 190;
constexpr int kCertificateDomain = 191;
constexpr int kEarthParityDomain = 192;
constexpr int kSmallBodyParityDomain = 193;
constexpr int kWirePlainDomain = 194;
constexpr int kWireSecuredDomain = 195;

const fs::path kSource = CORVUS_SOURCE_DIR;
const std::string kEarth = (kSource / "launch_configs/earth_imaging.yaml").string();
const std::string kSmallBody = (kSource / "launch_configs/small_body.yaml").string();

// This process's environment without any DDS Security or profile of the caller's, on `domain`,
// with `set` added.
std::vector<std::string> env_on(int domain, const std::vector<std::string>& set = {}) {
  std::vector<std::string> env = ctest::environment(
      {"CORVUS_DOMAIN_ID", "CORVUS_DDS_SECURITY", "CORVUS_DDS_PERMISSIONS", "CORVUS_DDS_PROFILE"},
      {"CORVUS_DOMAIN_ID=" + std::to_string(domain)});
  env.insert(env.end(), set.begin(), set.end());
  return env;
}

struct Output {
  int exit_code = -1;
  bool timed_out = false;
  double wall_s = 0.0;
  std::string text;  // stdout and stderr
};

Output run(const std::vector<std::string>& args, const std::vector<std::string>& env,
           const fs::path& log, std::chrono::seconds timeout = 120s) {
  ctest::Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  const ctest::RunResult r = ctest::run(args, env, stdio, timeout, 10s);
  return {r.exit_code, r.timed_out, r.wall_s, read_file(log)};
}

Output corvus(const std::vector<std::string>& args, const fs::path& log, int domain = 0,
              const std::vector<std::string>& env = {}) {
  std::vector<std::string> all = {ctest::corvus_exe()};
  all.insert(all.end(), args.begin(), args.end());
  return run(all, env_on(domain, env), log);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

// The no-security environment of this test process itself (its own participants).
struct NoSecurityHere {
  NoSecurityHere() {
    ::unsetenv("CORVUS_DDS_SECURITY");
    ::unsetenv("CORVUS_DDS_PERMISSIONS");
    ::unsetenv("CORVUS_DDS_PROFILE");
  }
};
const NoSecurityHere no_security_here;

// The largest value a counter took.
struct MaxCount {
  std::atomic<int> value{0};
  void see(int v) {
    int cur = value.load();
    while (v > cur && !value.compare_exchange_weak(cur, v)) {
    }
  }
};

// ---- (1) ------------------------------------------------------------------------------------

TEST(DdsSecurity, UnauthenticatedParticipantDiscoversNothingAndReachesNoNode) {
  TempDir dir("corvus_sec_unauth_");
  const fs::path keystore = dir.path / "keystore";
  const fs::path summary = dir.path / "summary.json";
  ctest::Stdio stdio;
  stdio.out = dir.path / "launch.log";
  stdio.err_to_out = true;
  // Paced at 900 x: 90 decision steps in about 18 s, time for the intruder to try and for the
  // topic tools to look.
  ctest::ChildProcess launch({ctest::corvus_exe(), "launch", kEarth, "--security",
                              keystore.string(), "--pace", "900", "--summary", summary.string()},
                             env_on(kUnauthenticatedDomain), stdio, 10s);
  // The launcher makes the keystore (first use) and the tools' enclaves before it starts a node.
  const auto until = ctest::SteadyClock::now() + 30s;
  while (sec::enclave_problem(keystore, "corvus_topic") && ctest::SteadyClock::now() < until)
    std::this_thread::sleep_for(50ms);
  ASSERT_EQ(sec::enclave_problem(keystore, "corvus_topic"), std::nullopt) << launch.out();

  // The intruder: the project's own loopback profile, no security.
  std::atomic<int> intruder_participants{0};
  std::atomic<int> intruder_samples{0};
  MaxCount intruder_writers_matched;
  MaxCount intruder_readers_matched;
  std::atomic<int> authenticated_samples{0};
  {
    dds::ParticipantOptions po;
    po.name = "intruder";
    po.domain_id = kUnauthenticatedDomain;
    po.on_participant = [&](const dds::DiscoveredParticipant& d) {
      if (d.event == dds::DiscoveredParticipant::Event::discovered) ++intruder_participants;
    };
    dds::Participant intruder(po);
    ASSERT_TRUE(intruder.security_dir().empty());
    dds::ReaderOptions<corvus::msg::Clock> ro;
    ro.on_sample = [&](const corvus::msg::Clock&, const auto&) { ++intruder_samples; };
    ro.on_matched = [&](const auto& s) { intruder_writers_matched.see(s.current_count); };
    dds::Reader clock_reader(intruder, dds::topics::sim_clock, ro);
    dds::WriterOptions wo;
    wo.on_matched = [&](const auto& s) { intruder_readers_matched.see(s.current_count); };
    dds::Writer config_writer(intruder, dds::topics::fsw_config, wo);

    // The control: the topic tools' read-only enclave of the same keystore.
    dds::ParticipantOptions ao;
    ao.name = "corvus_topic";
    ao.domain_id = kUnauthenticatedDomain;
    ao.security_dir = keystore.string();
    dds::Participant authenticated(ao);
    dds::ReaderOptions<corvus::msg::Clock> ao_r;
    ao_r.on_sample = [&](const corvus::msg::Clock&, const auto&) { ++authenticated_samples; };
    dds::Reader authenticated_clock(authenticated, dds::topics::sim_clock, ao_r);

    // Forged configurations, every 50 ms, while the mission flies.
    corvus::msg::FswConfig forged;
    forged.header().source() = "intruder";
    const auto stop = ctest::SteadyClock::now() + 6s;
    for (std::int64_t k = 0; ctest::SteadyClock::now() < stop; ++k) {
      forged.header().step(k);
      (void)config_writer.publish(forged);
      std::this_thread::sleep_for(50ms);
    }
  }
  // Discovery through the topic tools (the intruder gone), unsecured and secured: only the
  // authenticated one sees the graph's topics.
  const Output plain_list =
      corvus({"topic", "list", "--spin-time", "2"}, dir.path / "list.log", kUnauthenticatedDomain);
  const Output secured_list =
      corvus({"topic", "list", "--spin-time", "2"}, dir.path / "slist.log", kUnauthenticatedDomain,
             {"CORVUS_DDS_SECURITY=" + keystore.string()});
  EXPECT_EQ(plain_list.exit_code, 0) << plain_list.text;
  EXPECT_EQ(plain_list.text.find("/sim/clock"), std::string::npos) << plain_list.text;
  EXPECT_EQ(plain_list.text.find("/fsw/config"), std::string::npos) << plain_list.text;
  EXPECT_EQ(secured_list.exit_code, 0) << secured_list.text;
  EXPECT_NE(secured_list.text.find("/sim/clock"), std::string::npos) << secured_list.text;
  EXPECT_NE(secured_list.text.find("/fsw/config"), std::string::npos) << secured_list.text;
  const int code = launch.wait(60s);
  const std::string log = launch.out();
  ASSERT_EQ(code, 0) << log;
  EXPECT_NE(log.find("created the DDS Security keystore " + keystore.string()), std::string::npos)
      << log;
  // The intruder matched no endpoint either way and received nothing; its writes had no reader.
  EXPECT_EQ(intruder_writers_matched.value.load(), 0);
  EXPECT_EQ(intruder_readers_matched.value.load(), 0);
  EXPECT_EQ(intruder_samples.load(), 0);
  // The graph was there to be seen: the authenticated reader had its clock.
  EXPECT_GT(authenticated_samples.load(), 10);
  // No node saw a forged configuration (each would be logged as a rejection or flown).
  EXPECT_EQ(log.find("intruder"), std::string::npos) << log;
  const nlohmann::json s = nlohmann::json::parse(read_file(summary));
  EXPECT_EQ(s["graph"]["steps"], 90);
  std::printf(
      "unauthenticated participant: %d participant announcement(s) seen (SPDP is plain by "
      "the DDS Security specification), 0 endpoints matched, 0 samples; the "
      "authenticated reader got %d /sim/clock samples\n",
      intruder_participants.load(), authenticated_samples.load());
}

// ---- (2) ------------------------------------------------------------------------------------

TEST(DdsSecurity, NodeWithoutTheGrantCannotGetAWriterMatched) {
  TempDir dir("corvus_sec_perm_");
  const fs::path keystore = dir.path / "keystore";
  const Output ks = corvus({"security", "create-keystore", keystore.string()}, dir.path / "ks.log");
  ASSERT_EQ(ks.exit_code, 0) << ks.text;
  for (const char* node : {"sim", "executive", "policy"}) {
    const Output en = corvus(
        {"security", "create-enclave", keystore.string(), node, "--scenario", "earth_imaging"},
        dir.path / "en.log");
    ASSERT_EQ(en.exit_code, 0) << en.text;
  }
  const auto participant = [&](const char* name) {
    dds::ParticipantOptions o;
    o.name = name;
    o.domain_id = kPermissionDomain;
    o.security_dir = keystore.string();
    return std::make_unique<dds::Participant>(o);
  };
  auto sim = participant("sim");
  auto executive = participant("executive");
  auto policy = participant("policy");
  dds::Reader config_reader(*sim, dds::topics::fsw_config);

  // The control: the executive's grant publishes /fsw/config.
  dds::Writer exec_writer(*executive, dds::topics::fsw_config);
  EXPECT_TRUE(exec_writer.wait_for_readers(1, 20s));
  EXPECT_TRUE(config_reader.wait_for_writers(1, 20s));

  // The policy has a valid identity and its own grant, which does not publish /fsw/config: Fast
  // DDS refuses the writer, and the sim's reader never sees a second one.
  try {
    dds::Writer forged(*policy, dds::topics::fsw_config);
    ADD_FAILURE() << "the policy got a /fsw/config writer";
  } catch (const dds::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("create_datawriter on /fsw/config"), std::string::npos)
        << e.what();
  }
  // Nor may it read what it does not read (the configuration), while what it writes is granted.
  EXPECT_THROW(dds::Reader(*policy, dds::topics::fsw_config), dds::DdsError);
  dds::Writer request(*policy, dds::topics::policy_request);
  std::this_thread::sleep_for(2s);
  EXPECT_EQ(config_reader.matched_writers(), 1);
}

// ---- (3) ------------------------------------------------------------------------------------

// The command line `corvus launch FILE --print` gives the node `name`.
std::vector<std::string> node_command(const std::string& file, const std::string& name, int domain,
                                      const fs::path& log) {
  const Output p = corvus({"launch", file, "--print"}, log, domain);
  EXPECT_EQ(p.exit_code, 0) << p.text;
  for (const std::string& line : lines_of(p.text)) {
    if (line.rfind(name + ": ", 0) != 0) continue;
    std::vector<std::string> argv;
    std::istringstream in(line.substr(name.size() + 2));
    for (std::string a; in >> a;) argv.push_back(a);
    return argv;
  }
  ADD_FAILURE() << "no node " << name << " in " << p.text;
  return {};
}

TEST(DdsSecurity, ExpiredOrWronglySignedCertificateRefusesToStartNamingTheFile) {
  TempDir dir("corvus_sec_cert_");
  const fs::path a = dir.path / "a";
  const fs::path b = dir.path / "b";
  for (const fs::path& k : {a, b}) {
    const Output ks = corvus({"security", "create-keystore", k.string()}, dir.path / "ks.log");
    ASSERT_EQ(ks.exit_code, 0) << ks.text;
  }
  const sec::KeystorePaths pa(a);
  const std::vector<std::string> ground =
      node_command(kEarth, "ground", kCertificateDomain, dir.path / "print.log");
  ASSERT_FALSE(ground.empty());
  const auto start_ground = [&](const char* tag) {
    return run(ground, env_on(kCertificateDomain, {"CORVUS_DDS_SECURITY=" + a.string()}),
               dir.path / (std::string(tag) + ".log"), 60s);
  };

  // Valid for one day from 2020-01-01.
  Output en = corvus({"security", "create-enclave", a.string(), "ground", "--scenario",
                      "earth_imaging", "--not-before", "2020-01-01T00:00:00Z", "--days", "1"},
                     dir.path / "en.log");
  ASSERT_EQ(en.exit_code, 0) << en.text;
  Output node = start_ground("expired");
  EXPECT_NE(node.exit_code, 0) << node.text;
  ASSERT_EQ(lines_of(node.text).size(), 1u) << node.text;
  EXPECT_NE(node.text.find(pa.cert("ground").string() + ": certificate has expired"),
            std::string::npos)
      << node.text;
  const Output check = corvus({"security", "check", a.string(), "ground"}, dir.path / "ck.log");
  EXPECT_EQ(check.exit_code, 1);
  EXPECT_EQ(check.text, "corvus security check: " + pa.cert("ground").string() +
                            ": certificate has expired (not after Jan  2 00:00:00 2020 GMT)\n");

  // A fresh identity of the other keystore: signed by another identity CA.
  en = corvus({"security", "create-enclave", a.string(), "ground", "--scenario", "earth_imaging"},
              dir.path / "en.log");
  ASSERT_EQ(en.exit_code, 0) << en.text;
  en = corvus({"security", "create-enclave", b.string(), "ground", "--scenario", "earth_imaging"},
              dir.path / "en.log");
  ASSERT_EQ(en.exit_code, 0) << en.text;
  const sec::KeystorePaths pb(b);
  for (const auto& [from, to] : {std::pair{pb.cert("ground"), pa.cert("ground")},
                                 std::pair{pb.key("ground"), pa.key("ground")}})
    fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  node = start_ground("foreign");
  EXPECT_NE(node.exit_code, 0) << node.text;
  ASSERT_EQ(lines_of(node.text).size(), 1u) << node.text;
  EXPECT_NE(node.text.find(pa.cert("ground").string() +
                           ": unable to get local issuer certificate (not signed by " +
                           pa.identity_ca_cert().string() + ")"),
            std::string::npos)
      << node.text;

  // Through the launcher: it renews the node identities (both above are replaced), but a
  // governance signed by another permissions CA stops every node's check: nothing starts.
  fs::copy_file(pb.governance(), pa.governance(), fs::copy_options::overwrite_existing);
  const Output l = corvus({"launch", kEarth, "--security", a.string()}, dir.path / "launch.log",
                          kCertificateDomain);
  EXPECT_EQ(l.exit_code, 2) << l.text;
  EXPECT_NE(l.text.find(pa.governance().string() + ": signature does not verify against " +
                        pa.permissions_ca_cert().string()),
            std::string::npos)
      << l.text;
  EXPECT_NE(l.text.find("nothing was started"), std::string::npos) << l.text;
  EXPECT_EQ(sec::enclave_problem(a, "ground", pa.permissions("ground", "earth_imaging"))
                ->rfind(pa.governance().string(), 0),
            0u);
}

// ---- (4) ------------------------------------------------------------------------------------

struct Mission {
  nlohmann::json summary;
  double wall_s = 0.0;
};

Mission fly(const std::string& file, int domain, const fs::path& dir, const std::string& tag,
            const std::vector<std::string>& extra = {}) {
  const fs::path summary = dir / (tag + ".json");
  std::vector<std::string> args = {"launch", file, "--summary", summary.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const Output o = corvus(args, dir / (tag + ".log"), domain);
  EXPECT_FALSE(o.timed_out) << o.text;
  EXPECT_EQ(o.exit_code, 0) << o.text;
  Mission m;
  m.wall_s = o.wall_s;
  if (fs::exists(summary)) m.summary = nlohmann::json::parse(read_file(summary));
  return m;
}

void expect_parity(const std::string& file, int domain, const char* name) {
  TempDir dir("corvus_sec_parity_");
  const Mission plain = fly(file, domain, dir.path, "plain");
  const Mission secured =
      fly(file, domain, dir.path, "secured", {"--security", (dir.path / "keystore").string()});
  ASSERT_TRUE(plain.summary.contains("episodes"));
  ASSERT_TRUE(secured.summary.contains("episodes"));
  ASSERT_EQ(plain.summary["episodes"].size(), 1u);
  const std::string hash = plain.summary["episodes"][0]["trajectory_hash"];
  EXPECT_EQ(secured.summary["episodes"][0]["trajectory_hash"], hash);
  EXPECT_EQ(secured.summary["episodes"], plain.summary["episodes"]);
  EXPECT_EQ(secured.summary["graph"]["steps"], plain.summary["graph"]["steps"]);
  EXPECT_EQ(secured.summary["graph"]["configs_missing"], 0);
  std::printf(
      "%s: trajectory hash %s unsecured and secured; launch wall %.2f s plain, %.2f s "
      "secured (keystore made on first use)\n",
      name, hash.c_str(), plain.wall_s, secured.wall_s);
}

TEST(DdsSecurity, SecuredEarthImagingFliesTheSameTrajectory) {
  expect_parity(kEarth, kEarthParityDomain, "earth_imaging");
}

TEST(DdsSecurity, SecuredSmallBodyFliesTheSameTrajectory) {
  expect_parity(kSmallBody, kSmallBodyParityDomain, "small_body");
}

// ---- (5) ------------------------------------------------------------------------------------

// Every UDP payload sent on lo to the RTPS ports of one domain (7400 + 250 d .. + 249), captured
// with an AF_PACKET socket while it runs.
class LoopbackCapture {
 public:
  explicit LoopbackCapture(int domain)
      : low_(7400 + 250 * domain), high_(7400 + 250 * domain + 249) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) {
      error_ = std::string("socket(AF_PACKET): ") + std::strerror(errno);
      return;
    }
    int size = 32 << 20;
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size);
    sockaddr_ll addr{};
    addr.sll_family = AF_PACKET;
    addr.sll_protocol = htons(ETH_P_ALL);
    addr.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      error_ = std::string("bind(lo): ") + std::strerror(errno);
      return;
    }
    thread_ = std::thread([this] { loop(); });
  }
  ~LoopbackCapture() { stop(); }
  LoopbackCapture(const LoopbackCapture&) = delete;
  LoopbackCapture& operator=(const LoopbackCapture&) = delete;

  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  const std::string& error() const { return error_; }
  const std::string& bytes() const { return bytes_; }
  int packets() const { return packets_; }

 private:
  void loop() {
    std::vector<unsigned char> buf(70000);
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      sockaddr_ll from{};
      socklen_t len = sizeof from;
      const ssize_t n =
          ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
      // Each packet is seen twice on lo (outgoing and incoming): keep the incoming copy.
      if (n < static_cast<ssize_t>(sizeof(ether_header) + sizeof(iphdr) + sizeof(udphdr)) ||
          from.sll_pkttype == PACKET_OUTGOING)
        continue;
      const auto* ip = reinterpret_cast<const iphdr*>(buf.data() + sizeof(ether_header));
      if (ip->version != 4 || ip->protocol != IPPROTO_UDP) continue;
      const std::size_t ip_len = ip->ihl * 4u;
      const auto* udp = reinterpret_cast<const udphdr*>(buf.data() + sizeof(ether_header) + ip_len);
      const int port = ntohs(udp->dest);
      if (port < low_ || port > high_) continue;
      const std::size_t at = sizeof(ether_header) + ip_len + sizeof(udphdr);
      if (static_cast<std::size_t>(n) <= at) continue;
      ++packets_;
      bytes_.append(reinterpret_cast<const char*>(buf.data() + at), n - at);
    }
  }

  int low_;
  int high_;
  int fd_ = -1;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string bytes_;
  int packets_ = 0;
};

// The embedded profile with UDPv4 only (no shared memory): every sample crosses lo.
std::string udp_only_profile() {
  std::string xml(dds::embedded_profile_text());
  const std::string shm = "<transport_id>corvus_shm</transport_id>";
  const std::size_t user = xml.find("<userTransports>");
  const std::size_t at = xml.find(shm, user);
  EXPECT_NE(user, std::string::npos);
  EXPECT_NE(at, std::string::npos);
  xml.erase(at, shm.size());
  return xml;
}

// `bytes` with every "<permissions> ... </permissions>" span cut out, and how many there were.
std::pair<std::string, int> without_permission_documents(const std::string& bytes) {
  const std::string open = "<permissions>";
  const std::string close = "</permissions>";
  std::string out;
  int count = 0;
  std::size_t at = 0;
  while (true) {
    const std::size_t a = bytes.find(open, at);
    const std::size_t b = a == std::string::npos ? a : bytes.find(close, a);
    if (b == std::string::npos) break;
    out.append(bytes, at, a - at);
    at = b + close.size();
    ++count;
  }
  out.append(bytes, at, std::string::npos);
  return {out, count};
}

struct Capture {
  std::string bytes;
  int packets = 0;
  std::string launch_log;
  std::string inject_log;
  int inject_exit = -1;
};

// small_body on `domain`, paced, on UDPv4 only, with an outage injected by `corvus outage
// inject` whose reason is `marker`, captured on lo.
Capture capture_run(int domain, const fs::path& dir, const std::string& marker,
                    const std::string& keystore) {
  const fs::path profile = dir / "udp_only.xml";
  std::ofstream(profile) << udp_only_profile();
  std::vector<std::string> env = {"CORVUS_DDS_PROFILE=" + profile.string()};
  std::vector<std::string> args = {ctest::corvus_exe(), "launch", kSmallBody, "--pace", "2000"};
  if (!keystore.empty()) {
    args.insert(args.end(), {"--security", keystore});
    env.push_back("CORVUS_DDS_SECURITY=" + keystore);
  }
  Capture c;
  LoopbackCapture cap(domain);
  EXPECT_EQ(cap.error(), "");
  {
    ctest::Stdio stdio;
    stdio.out = dir / ("launch_" + std::to_string(domain) + ".log");
    stdio.err_to_out = true;
    ctest::ChildProcess launch(args, env_on(domain, env), stdio, 10s);
    const Output inject = corvus({"outage", "inject", "--station", "goldstone", "--start", "0",
                                  "--duration", "60", "--reason", marker, "--wait", "30"},
                                 dir / ("inject_" + std::to_string(domain) + ".log"), domain, env);
    c.inject_exit = inject.exit_code;
    c.inject_log = inject.text;
    std::this_thread::sleep_for(2s);
    launch.interrupt();
    (void)launch.wait(30s);
    c.launch_log = launch.out();
  }
  cap.stop();
  c.bytes = cap.bytes();
  c.packets = cap.packets();
  return c;
}

TEST(DdsSecurity, NothingReadableOnTheWire) {
  TempDir dir("corvus_sec_wire_");
  const fs::path keystore = dir.path / "keystore";
  const Output ks = corvus({"security", "create-keystore", keystore.string()}, dir.path / "ks.log");
  ASSERT_EQ(ks.exit_code, 0) << ks.text;
  const std::string marker = "corvus-wire-marker-" + std::to_string(::getpid());
  std::vector<std::string> secrets = {marker};
  for (const dds::TopicInfo& t : dds::all_topics) {
    secrets.emplace_back(t.wire_name);
    secrets.emplace_back(t.type_name);
  }

  // The control: the same run unsecured shows every secret the graph sends.
  const Capture plain = capture_run(kWirePlainDomain, dir.path, marker, "");
  ASSERT_EQ(plain.inject_exit, 0) << plain.inject_log << plain.launch_log;
  EXPECT_GT(plain.packets, 100);
  for (const char* seen : {"rt/sim/clock", "rt/ground/outage", "corvus::msg::dds_::Clock_"})
    EXPECT_NE(plain.bytes.find(seen), std::string::npos) << seen;
  EXPECT_NE(plain.bytes.find(marker), std::string::npos);

  const Capture secured = capture_run(kWireSecuredDomain, dir.path, marker, keystore.string());
  ASSERT_EQ(secured.inject_exit, 0) << secured.inject_log << secured.launch_log;
  EXPECT_GT(secured.packets, 100);
  // The authentication handshake carries each participant's signed permissions document in the
  // clear (DDS Security 1.1, 9.3.2.5: c.perm of the handshake tokens), and a grant names its
  // topics: those documents are cut out, and everything else must be opaque.
  const auto [opaque, documents] = without_permission_documents(secured.bytes);
  EXPECT_GT(documents, 0);
  int found = 0;
  for (const std::string& s : secrets) {
    if (opaque.find(s) != std::string::npos) {
      ++found;
      ADD_FAILURE() << "'" << s << "' in plain text on the wire of the secured run";
    }
  }
  std::printf(
      "loopback capture: unsecured %d packets (%zu bytes), secured %d packets (%zu bytes, %d "
      "permissions documents of the handshakes cut out); %zu secrets (topic names, type names, "
      "the outage's reason) looked for, %d found in the secured run\n",
      plain.packets, plain.bytes.size(), secured.packets, secured.bytes.size(), documents,
      secrets.size(), found);
}

}  // namespace
