// `corvus outage inject` on a live domain: the outage reaches a /ground/outage reader with the
// station, the sim-time interval and the reason given on the command line, and the same injection
// names the same outage (so --cancel can revoke it).
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
// One domain per test: ctest runs the two tests of this file at once, and an outage injected for
// one must not reach the other's reader.
constexpr int kOutageDomain = 188;
constexpr int kUntilFurtherNoticeDomain = 150;

std::string corvus() {
  return (fs::read_symlink("/proc/self/exe").parent_path() / "corvus").string();
}

int run(const std::string& args, int domain = kOutageDomain) {
  const std::string cmd = corvus() + " outage inject --domain-id " + std::to_string(domain) + " " +
                          args + " > /dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(OutageInject, ReachesAReaderWithWhatTheCommandLineSaid) {
  corvus::dds::ParticipantOptions po;
  po.name = "outage_reader";
  po.domain_id = kOutageDomain;
  corvus::dds::Participant participant(po);
  corvus::dds::Reader reader(participant, corvus::dds::topics::ground_outage);

  ASSERT_EQ(run("--station madrid --start 3600 --duration 10000.5 --reason drill"), 0);
  ASSERT_EQ(run("--station madrid --start 3600 --duration 10000.5 --cancel"), 0);
  std::vector<corvus::msg::Outage> got;
  corvus::msg::Outage o;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (got.size() < 2 && std::chrono::steady_clock::now() < until) {
    while (reader.take(o)) got.push_back(o);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].station().to_string(), "madrid");
  EXPECT_EQ(got[0].start_ns(), 3'600'000'000'000LL);
  EXPECT_EQ(got[0].end_ns(), 13'600'500'000'000LL);
  EXPECT_FALSE(got[0].cancelled());
  EXPECT_EQ(got[0].reason().to_string(), "drill");
  EXPECT_TRUE(got[1].cancelled());
  EXPECT_EQ(got[1].outage_id(), got[0].outage_id());
  EXPECT_GE(got[0].outage_id(), 0x10000u);  // above a launch file's scripted ids 1..n
}

TEST(OutageInject, UntilFurtherNoticeWithoutADuration) {
  corvus::dds::ParticipantOptions po;
  po.name = "outage_reader";
  po.domain_id = kUntilFurtherNoticeDomain;
  corvus::dds::Participant participant(po);
  corvus::dds::Reader reader(participant, corvus::dds::topics::ground_outage);
  ASSERT_EQ(run("--station all --start 0", kUntilFurtherNoticeDomain), 0);
  corvus::msg::Outage o;
  bool have = false;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (!have && std::chrono::steady_clock::now() < until) {
    have = reader.take(o);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(have);
  EXPECT_EQ(o.station().to_string(), "all");
  EXPECT_EQ(o.end_ns(), -1);
}

}  // namespace
