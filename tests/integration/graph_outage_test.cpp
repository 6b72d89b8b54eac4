// `corvus outage inject` on a live domain (issue 16, "smaller breaks"). A ground node of the
// small_body scenario (corvus-ground) and a plain /ground/outage reader (a stand-in for a recorder
// or `topic echo`) are on the domain. The reader gets the station, the sim-time interval and the
// reason given on the command line. The command reports success only once the ground's
// /ground/schedule lists the outage among those in force, or, for --cancel, no longer lists it.
// With a reader but no ground, it fails in one line: an acknowledgement from a reader that is not
// the ground is no confirmation.
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace ctest = corvus::test;
namespace msg = corvus::msg;
using namespace std::chrono_literals;
// One domain per test: ctest runs the tests of this file at once, and an outage injected for one
// must not reach another's reader.
constexpr int kOutageDomain = 188;
constexpr int kUntilFurtherNoticeDomain = 150;
constexpr int kNoGroundDomain = 184;

struct InjectRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

InjectRun inject(const std::string& args, int domain) {
  const std::string cmd = ctest::corvus_exe() + " outage inject --domain-id " +
                          std::to_string(domain) + " " + args + " 2>&1";
  InjectRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), p) != nullptr) r.output += buffer.data();
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

ctest::ChildProcess start_ground(int domain, const fs::path& log) {
  ctest::Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  return ctest::ChildProcess(
      {(ctest::bin_dir() / "corvus-ground").string(), "--name", "ground", "--domain-id",
       std::to_string(domain), "--param", "scenario=small_body"},
      ctest::domain_environment(domain), stdio, 5s);
}

/// The newest /ground/schedule once one satisfies `done`, within 10 s.
template <class Done>
std::optional<msg::Schedule> schedule_where(corvus::dds::Reader<msg::SchedulePubSubType>& reader,
                                            Done done) {
  msg::Schedule s;
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < until) {
    while (reader.take(s))
      if (done(s)) return s;
    reader.wait_for_data(100ms);
  }
  return std::nullopt;
}

std::vector<msg::Outage> take_outages(corvus::dds::Reader<msg::OutagePubSubType>& reader,
                                      std::size_t count) {
  std::vector<msg::Outage> got;
  msg::Outage o;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (got.size() < count && std::chrono::steady_clock::now() < until) {
    while (reader.take(o)) got.push_back(o);
    std::this_thread::sleep_for(10ms);
  }
  return got;
}

TEST(OutageInject, ConfirmedOnlyOnceTheGroundsScheduleListsIt) {
  ctest::TempDir dir("corvus_outage_");
  ctest::ChildProcess ground = start_ground(kOutageDomain, dir.path / "ground.log");
  corvus::dds::ParticipantOptions po;
  po.name = "outage_reader";
  po.domain_id = kOutageDomain;
  corvus::dds::Participant participant(po);
  corvus::dds::Reader reader(participant, corvus::dds::topics::ground_outage);
  corvus::dds::Reader schedules(participant, corvus::dds::topics::ground_schedule);

  const InjectRun applied =
      inject("--min-readers 2 --station madrid --start 3600 --duration 10000.5 --reason drill", kOutageDomain);
  ASSERT_EQ(applied.exit_code, 0) << applied.output << ground.out();
  EXPECT_NE(applied.output.find("the ground's schedule revision 1 lists it"), std::string::npos)
      << applied.output;
  // What the ground published: the outage in force, with the command line's interval.
  const std::optional<msg::Schedule> with =
      schedule_where(schedules, [](const msg::Schedule& s) { return s.outages().size() == 1; });
  ASSERT_TRUE(with.has_value()) << ground.out();
  EXPECT_EQ(with->outages()[0].station_mask(), 4u);  // Madrid: bit 2 (Canberra 0, Goldstone 1)
  EXPECT_EQ(with->outages()[0].start_ns(), 3'600'000'000'000LL);
  EXPECT_EQ(with->outages()[0].end_ns(), 13'600'500'000'000LL);
  EXPECT_EQ(with->outages_applied(), 1u);

  const InjectRun cancelled =
      inject("--min-readers 2 --station madrid --start 3600 --duration 10000.5 --cancel", kOutageDomain);
  ASSERT_EQ(cancelled.exit_code, 0) << cancelled.output << ground.out();
  EXPECT_NE(cancelled.output.find("the ground's schedule revision 2 no longer lists it"),
            std::string::npos)
      << cancelled.output;
  const std::optional<msg::Schedule> without =
      schedule_where(schedules, [](const msg::Schedule& s) { return s.revision() == 2; });
  ASSERT_TRUE(without.has_value()) << ground.out();
  EXPECT_TRUE(without->outages().empty());

  // The other reader got both, as the command line said (--min-readers 2: the verb waited for it
  // too, so it cannot have left before this reader matched its writer).
  const std::vector<msg::Outage> got = take_outages(reader, 2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].station().to_string(), "madrid");
  EXPECT_EQ(got[0].start_ns(), 3'600'000'000'000LL);
  EXPECT_EQ(got[0].end_ns(), 13'600'500'000'000LL);
  EXPECT_FALSE(got[0].cancelled());
  EXPECT_EQ(got[0].reason().to_string(), "drill");
  EXPECT_TRUE(got[1].cancelled());
  EXPECT_EQ(got[1].outage_id(), got[0].outage_id());
  EXPECT_EQ(with->outages()[0].outage_id(), got[0].outage_id());
  EXPECT_GE(got[0].outage_id(), 0x10000u);  // above a launch file's scripted ids 1..n
  EXPECT_TRUE(ground.running());
}

TEST(OutageInject, UntilFurtherNoticeWithoutADuration) {
  ctest::TempDir dir("corvus_outage_");
  ctest::ChildProcess ground = start_ground(kUntilFurtherNoticeDomain, dir.path / "ground.log");
  corvus::dds::ParticipantOptions po;
  po.name = "outage_reader";
  po.domain_id = kUntilFurtherNoticeDomain;
  corvus::dds::Participant participant(po);
  corvus::dds::Reader schedules(participant, corvus::dds::topics::ground_schedule);
  const InjectRun r = inject("--station all --start 0", kUntilFurtherNoticeDomain);
  ASSERT_EQ(r.exit_code, 0) << r.output << ground.out();
  const std::optional<msg::Schedule> s =
      schedule_where(schedules, [](const msg::Schedule& m) { return m.outages().size() == 1; });
  ASSERT_TRUE(s.has_value()) << ground.out();
  EXPECT_EQ(s->outages()[0].station_mask(), 7u);
  EXPECT_EQ(s->outages()[0].start_ns(), 0);
  EXPECT_EQ(s->outages()[0].end_ns(), -1);
}

TEST(OutageInject, AnAcknowledgementFromAReaderThatIsNotTheGroundIsNoSuccess) {
  // The break of issue 16: a recorder or `topic echo` on /ground/outage acknowledged the sample
  // and the command reported success while no ground had it.
  corvus::dds::ParticipantOptions po;
  po.name = "recorder_stand_in";
  po.domain_id = kNoGroundDomain;
  corvus::dds::Participant participant(po);
  corvus::dds::Reader reader(participant, corvus::dds::topics::ground_outage);
  const InjectRun r = inject("--station goldstone --start 100 --duration 50 --wait 2", kNoGroundDomain);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output,
            "corvus outage inject: outage " +
                std::to_string(take_outages(reader, 1).at(0).outage_id()) +
                " was acknowledged but no /ground/schedule came within 2 s: no ground node took "
                "it (is the graph's ground running?)\n");
}

}  // namespace
