// The DDS Security keystore (nodes/security/keystore.hpp) and the rights derived from the
// topology (nodes/launch/security_roles.hpp). The certificates and signed documents are checked by
// the openssl command (an implementation we did not write): chains under -x509_strict, S/MIME
// signatures, and the signed text equal to the document beside it. Every refusal is one line
// naming the file.
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/launch/security_roles.hpp"
#include "nodes/security/keystore.hpp"

namespace {

namespace fs = std::filesystem;
namespace sec = corvus::security;
using Strings = std::vector<std::string>;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "corvus_keystore_XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp");
    path = t;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct Shell {
  int status = -1;
  std::string out;
};

// Runs `command` with /bin/sh; its stdout and stderr.
Shell sh(const std::string& command) {
  Shell r;
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen((command + " 2>&1").c_str(), "r"), ::pclose);
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p.get())) r.out.append(buf, n);
  const int st = ::pclose(p.release());
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string without_cr(std::string s) {
  std::erase(s, '\r');
  return s;
}

sec::EnclaveOptions rights(Strings publish, Strings subscribe) {
  sec::EnclaveOptions o;
  o.rights.publish = std::move(publish);
  o.rights.subscribe = std::move(subscribe);
  return o;
}

Strings sorted(Strings v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(Keystore, OpensslVerifiesTheChainsAndTheSignedDocuments) {
  TempDir dir;
  sec::create_keystore(dir.path);
  sec::create_enclave(dir.path, "executive", rights({"rt/fsw/config"}, {"rt/sim/clock"}));
  const sec::KeystorePaths p(dir.path);
  EXPECT_TRUE(sec::is_keystore(dir.path));
  EXPECT_EQ(sec::enclave_problem(dir.path, "executive"), std::nullopt);

  const Shell chain = sh("openssl verify -x509_strict -CAfile " + p.identity_ca_cert().string() +
                         " " + p.cert("executive").string());
  EXPECT_EQ(chain.status, 0) << chain.out;
  EXPECT_NE(chain.out.find(": OK"), std::string::npos) << chain.out;
  // The identity certificate is not the permissions CA's.
  const Shell other = sh("openssl verify -CAfile " + p.permissions_ca_cert().string() + " " +
                         p.cert("executive").string());
  EXPECT_NE(other.status, 0) << other.out;
  const Shell subject =
      sh("openssl x509 -noout -subject -nameopt RFC2253 -in " + p.cert("executive").string());
  EXPECT_EQ(subject.out, "subject=CN=executive\n");
  const Shell algo = sh("openssl x509 -noout -text -in " + p.cert("executive").string());
  EXPECT_NE(algo.out.find("ecdsa-with-SHA256"), std::string::npos);
  EXPECT_NE(algo.out.find("prime256v1"), std::string::npos);

  for (const auto& [signed_file, text_file] :
       {std::pair{p.governance(), p.governance_xml()},
        std::pair{p.permissions("executive"), p.permissions_xml("executive")}}) {
    const fs::path out = dir.path / "verified.txt";
    const Shell v = sh("openssl smime -verify -text -in " + signed_file.string() + " -CAfile " +
                       p.permissions_ca_cert().string() + " -out " + out.string());
    EXPECT_EQ(v.status, 0) << v.out;
    EXPECT_EQ(without_cr(read(out)), read(text_file)) << signed_file;
  }
  // Private keys are their owner's only.
  for (const fs::path& key : {p.identity_ca_key(), p.permissions_ca_key(), p.key("executive")})
    EXPECT_EQ(fs::status(key).permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write)
        << key;
}

TEST(Keystore, DocumentsFollowTheSchemaOrderAndTheGrantsRights) {
  const std::string g = sec::governance_xml({0, 232});
  const Strings order = {"<domains>",
                         "<allow_unauthenticated_participants>false<",
                         "<enable_join_access_control>true<",
                         "<discovery_protection_kind>ENCRYPT<",
                         "<liveliness_protection_kind>ENCRYPT<",
                         "<rtps_protection_kind>ENCRYPT<",
                         "<topic_access_rules>",
                         "<topic_expression>*<",
                         "<enable_discovery_protection>true<",
                         "<enable_liveliness_protection>true<",
                         "<enable_read_access_control>true<",
                         "<enable_write_access_control>true<",
                         "<metadata_protection_kind>ENCRYPT<",
                         "<data_protection_kind>ENCRYPT<"};
  std::size_t at = 0;
  for (const std::string& e : order) {
    const std::size_t found = g.find(e, at);
    ASSERT_NE(found, std::string::npos) << e << " missing or out of order";
    at = found;
  }
  EXPECT_NE(g.find("<min>0</min><max>232</max>"), std::string::npos);

  const sec::Validity v{sec::Seconds(std::chrono::seconds(1767225600)),   // 2026-01-01
                        sec::Seconds(std::chrono::seconds(1798761600))};  // 2027-01-01
  const std::string doc = sec::permissions_xml(
      "nav", {{"rt/nav/estimate"}, {"rt/sim/clock", "rt/sim/truth"}}, {7, 9}, v);
  EXPECT_NE(doc.find("<subject_name>CN=nav</subject_name>"), std::string::npos);
  EXPECT_NE(doc.find("<not_before>2025-12-31T00:00:00</not_before>"), std::string::npos);
  EXPECT_NE(doc.find("<not_after>2027-01-01T00:00:00</not_after>"), std::string::npos);
  EXPECT_NE(doc.find("<publish>\n          <topics>\n            <topic>rt/nav/estimate</topic>\n"
                     "          </topics>\n        </publish>"),
            std::string::npos)
      << doc;
  EXPECT_NE(doc.find("<subscribe>\n          <topics>\n            <topic>rt/sim/clock</topic>\n"
                     "            <topic>rt/sim/truth</topic>\n"),
            std::string::npos)
      << doc;
  EXPECT_NE(doc.find("<min>7</min><max>9</max>"), std::string::npos);
  EXPECT_NE(doc.find("<default>DENY</default>"), std::string::npos);
  // A read-only grant has no publish element at all.
  EXPECT_EQ(sec::permissions_xml("r", {{}, {"rt/sim/clock"}}, {}, v).find("<publish>"),
            std::string::npos);
}

TEST(Keystore, EveryBadFileIsOneLineNamingIt) {
  TempDir a;
  TempDir b;
  sec::create_keystore(a.path);
  sec::create_keystore(b.path);
  const sec::KeystorePaths pa(a.path);
  const sec::KeystorePaths pb(b.path);
  const auto ok = rights({"rt/ground/outage"}, {});

  // Expired: valid for one day from 2020-01-01.
  auto old = ok;
  old.validity = sec::validity_for_days(1, sec::Seconds(std::chrono::seconds(1577836800)));
  sec::create_enclave(a.path, "old", old);
  auto why = sec::enclave_problem(a.path, "old");
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, pa.cert("old").string() +
                      ": certificate has expired (not after Jan  2 00:00:00 2020 GMT)");

  // Not yet valid.
  auto later = ok;
  later.validity = sec::validity_for_days(1, sec::Seconds(std::chrono::seconds(4102444800)));
  sec::create_enclave(a.path, "later", later);
  why = sec::enclave_problem(a.path, "later");
  ASSERT_TRUE(why);
  EXPECT_EQ(why->rfind(pa.cert("later").string() + ": certificate is not yet valid", 0), 0u)
      << *why;

  // Signed by another keystore's identity CA.
  sec::create_enclave(a.path, "ground", ok);
  sec::create_enclave(b.path, "ground", ok);
  EXPECT_EQ(sec::enclave_problem(a.path, "ground"), std::nullopt);
  fs::copy_file(pb.cert("ground"), pa.cert("ground"), fs::copy_options::overwrite_existing);
  why = sec::enclave_problem(a.path, "ground");
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, pa.cert("ground").string() +
                      ": unable to get local issuer certificate (not signed by " +
                      pa.identity_ca_cert().string() + ")");
  // ... and with its own key too, the chain still fails first.
  fs::copy_file(pb.key("ground"), pa.key("ground"), fs::copy_options::overwrite_existing);
  EXPECT_TRUE(sec::enclave_problem(a.path, "ground"));

  // A key that is not the certificate's.
  sec::create_enclave(a.path, "nav", ok);
  sec::create_enclave(a.path, "policy", ok);
  fs::copy_file(pa.key("policy"), pa.key("nav"), fs::copy_options::overwrite_existing);
  why = sec::enclave_problem(a.path, "nav");
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, pa.key("nav").string() + ": not the private key of " + pa.cert("nav").string());

  // Permissions signed by the other keystore's permissions CA.
  sec::create_enclave(a.path, "shield", ok);
  fs::copy_file(pb.permissions("ground"), pa.permissions("shield"),
                fs::copy_options::overwrite_existing);
  why = sec::enclave_problem(a.path, "shield");
  ASSERT_TRUE(why);
  EXPECT_EQ(why->rfind(pa.permissions("shield").string() + ": signature does not verify against " +
                           pa.permissions_ca_cert().string(),
                       0),
            0u)
      << *why;

  // A tampered grant (one more topic in the signed text).
  sec::create_enclave(a.path, "executive", ok);
  std::string text = read(pa.permissions("executive"));
  const auto at = text.find("rt/ground/outage");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "rt/fsw/config000");
  std::ofstream(pa.permissions("executive"), std::ios::binary | std::ios::trunc) << text;
  why = sec::enclave_problem(a.path, "executive");
  ASSERT_TRUE(why);
  EXPECT_EQ(why->rfind(pa.permissions("executive").string() + ": signature does not verify", 0), 0u)
      << *why;

  // Another node's grant.
  sec::create_enclave(a.path, "sim", ok);
  fs::copy_file(pa.permissions("policy"), pa.permissions("sim"),
                fs::copy_options::overwrite_existing);
  why = sec::enclave_problem(a.path, "sim");
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, pa.permissions("sim").string() +
                      ": grant for 'CN=policy', the certificate is 'CN=sim'");

  // No enclave; no keystore.
  why = sec::enclave_problem(a.path, "nobody");
  ASSERT_TRUE(why);
  EXPECT_EQ(why->rfind(pa.cert("nobody").string() + ": missing", 0), 0u) << *why;
  EXPECT_THROW(sec::create_keystore(a.path), sec::SecurityError);
  EXPECT_THROW(sec::create_enclave(a.path / "nothing", "x", ok), sec::SecurityError);
  EXPECT_THROW(sec::create_enclave(a.path, "a/b", ok), sec::SecurityError);
  for (const std::string& w :
       {*sec::enclave_problem(a.path, "old"), *sec::enclave_problem(a.path, "nobody")})
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
}

TEST(SecurityRoles, RightsAreTheTopologyRowsPlusHeartbeats) {
  using corvus::launch::node_rights;
  // sim/scenarios/topology.cpp, earth_imaging, read by hand.
  const sec::Rights exec = node_rights("executive", "earth_imaging");
  EXPECT_EQ(sorted(exec.publish), (Strings{"rt/fsw/config", "rt/health/heartbeat"}));
  // Every node reads the heartbeats (its source gate follows the writers' liveness).
  EXPECT_EQ(sorted(exec.subscribe), (Strings{"rt/health/heartbeat", "rt/shield/command",
                                             "rt/sim/clock", "rt/sim/science"}));
  const sec::Rights sim = node_rights("sim", "earth_imaging");
  EXPECT_EQ(sorted(sim.publish),
            (Strings{"rt/health/heartbeat", "rt/sim/clock", "rt/sim/measurement",
                     "rt/sim/resources", "rt/sim/science", "rt/sim/truth"}));
  EXPECT_EQ(sorted(sim.subscribe),
            (Strings{"rt/fsw/config", "rt/health/heartbeat", "rt/policy/request"}));
  // small_body's ground reads the outages it also writes; its policy reads the schedule.
  const sec::Rights ground = node_rights("ground", "small_body");
  EXPECT_EQ(sorted(ground.publish),
            (Strings{"rt/ground/outage", "rt/ground/schedule", "rt/health/heartbeat"}));
  EXPECT_EQ(sorted(ground.subscribe),
            (Strings{"rt/ground/outage", "rt/health/heartbeat", "rt/sim/clock"}));
  const sec::Rights policy = node_rights("policy", "small_body");
  EXPECT_EQ(sorted(policy.subscribe),
            (Strings{"rt/ground/schedule", "rt/health/heartbeat", "rt/nav/estimate", "rt/sim/clock",
                     "rt/sim/resources", "rt/sim/science"}));
  EXPECT_THROW(node_rights("process", "earth_imaging"), std::invalid_argument);
  EXPECT_THROW(node_rights("nav", "no_such_scenario"), std::invalid_argument);

  // Tools: readers publish nothing; the injectors publish their one topic.
  int readers = 0;
  for (const corvus::launch::ToolEnclave& t : corvus::launch::tool_enclaves()) {
    if (t.name == "corvus-outage") {
      EXPECT_EQ(t.rights.publish, Strings{"rt/ground/outage"});
      EXPECT_EQ(t.rights.subscribe, Strings{"rt/ground/schedule"});
    } else if (t.name == "corvus-fault") {
      EXPECT_EQ(t.rights.publish, Strings{"rt/fault/thruster"});
      EXPECT_TRUE(t.rights.subscribe.empty());
    } else {
      ++readers;
      EXPECT_TRUE(t.rights.publish.empty()) << t.name;
      EXPECT_EQ(t.rights.subscribe.size(), 14u) << t.name;
    }
  }
  EXPECT_EQ(readers, 5);  // launch monitor, recorder, topic tools, graph discovery, bridge
}

}  // namespace
