// How a graph starts (nodes/graph/node_dds.hpp): the sim publishes step 0 only once the heartbeat
// of every peer `corvus launch` names reports NODE_RUNNING, and a node reports it only after each
// of its readers has matched its writer. Without that, a reader still blind to its writer dropped
// step 0 and got it back only on the writer's next heartbeat (up to 50 ms): a paced mission at
// 3600 x (a 25 ms command deadline) then flew step 0 in the executive's safe mode.
//
// The peers are the real node executables; this process plays the sim with one participant (two
// participants in one process meet Fast DDS 2.9's intra-process liveliness deadlock, which no
// node, one participant per process, can meet).
#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/topics.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/graph/node_dds.hpp"
#include "nodes/step/node_runtime.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace cdds = corvus::dds;
namespace graph = corvus::graph;
namespace ctest = corvus::test;
using namespace std::chrono_literals;

constexpr int kStartDomain = 152;

ctest::ChildProcess start_node(const std::string& kind, const std::string& name,
                               const std::filesystem::path& log) {
  ctest::Stdio stdio;
  stdio.out = log;
  stdio.err_to_out = true;
  return ctest::ChildProcess(
      {(ctest::bin_dir() / ("corvus-" + kind)).string(), "--name", name, "--domain-id",
       std::to_string(kStartDomain), "--param", "scenario=earth_imaging"},
      ctest::domain_environment(kStartDomain), stdio, 5s);
}

// What wait_for_peers logged (stderr) and returned.
struct Wait {
  bool ready = false;
  std::string log;
};
Wait wait_for(const graph::PeerStart& peers, std::chrono::milliseconds timeout) {
  graph::NodeLog log("corvus-sim", "sim");
  testing::internal::CaptureStderr();
  Wait w;
  w.ready = peers.wait(log, timeout);
  w.log = testing::internal::GetCapturedStderr();
  return w;
}

TEST(GraphStart, TheSimWaitsUntilEveryPeerHasMatchedItsWriters) {
  ctest::TempDir dir("corvus_start_");
  cdds::ParticipantOptions po;
  po.name = "sim";
  po.domain_id = kStartDomain;
  cdds::Participant sim(po);
  const graph::PeerStart peers(sim, {"executive", "ground"});
  // The ground reports running at once; the executive waits for a reader of /fsw/config, then for
  // the writers of what it reads (/sim/clock, /sim/science, /shield/command).
  ctest::ChildProcess ground = start_node("ground", "ground", dir.path / "ground.log");
  ctest::ChildProcess executive = start_node("executive", "executive", dir.path / "executive.log");

  const Wait no_sim = wait_for(peers, 3s);
  EXPECT_FALSE(no_sim.ready);
  EXPECT_EQ(no_sim.log,
            "corvus-sim[sim]: error: timed out waiting for the heartbeat of executive to report "
            "running\n")
      << executive.out();

  // Its /fsw/config has a reader now, but two of its three inputs have no writer yet.
  cdds::Reader config_r(sim, cdds::topics::fsw_config);
  cdds::Writer clock_w(sim, cdds::topics::sim_clock);
  const Wait partly = wait_for(peers, 2s);
  EXPECT_FALSE(partly.ready);
  EXPECT_EQ(partly.log,
            "corvus-sim[sim]: error: timed out waiting for the heartbeat of executive to report "
            "running\n");

  // Every input has a writer: the executive matched them and reports running.
  cdds::Writer science_w(sim, cdds::topics::sim_science);
  cdds::Writer command_w(sim, cdds::topics::shield_command);
  const Wait all = wait_for(peers, 10s);
  EXPECT_TRUE(all.ready) << all.log << executive.out();
  EXPECT_EQ(all.log, "");
  EXPECT_TRUE(ground.running());
  EXPECT_TRUE(executive.running());
}

}  // namespace
