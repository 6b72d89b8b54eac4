// The ground's components alone, no DDS (nodes/ground/ground_components.hpp). The small_body one
// against independent references: the prescribed DSN windows of sim/small_body/dsn.hpp with the
// outages' stations removed by hand, and the windows SmallBodySim::set_outages flies for the same
// outages (seed paper 001, Sec. IV.D: the DSN outage removes the third downlink opportunity).
#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "corvus/msg/ground.h"
#include "corvus/msg/sim.h"
#include "nodes/ground/ground_components.hpp"
#include "nodes/launch/node_schema.hpp"
#include "nodes/step/node_runtime.hpp"
#include "nodes/step/small_body_messages.hpp"
#include "policy/env/small_body_setup.hpp"
#include "sim/config/yaml_config.hpp"
#include "sim/scenarios/small_body_sim.hpp"
#include "sim/small_body/dsn.hpp"

namespace {

using corvus::ground::EarthImagingGroundComponent;
using corvus::ground::SmallBodyGroundComponent;
namespace sb = corvus::sim::small_body;
namespace msg = corvus::msg;

constexpr sb::StationMask kMadrid = sb::station_bit(sb::DsnStationId::madrid);
constexpr sb::StationMask kGoldstone = sb::station_bit(sb::DsnStationId::goldstone);

// Window n (1, 2, ...) of the prescribed schedule: [n·86400 − 10000, n·86400) s (dsn.hpp).
double window_start_s(int n) {
  return n * 86400.0 - 10000.0;
}
double window_end_s(int n) {
  return n * 86400.0;
}
std::int64_t ns(double s) {
  return static_cast<std::int64_t>(s) * 1'000'000'000;
}

corvus::policy::SmallBodySetup default_setup() {
  return corvus::policy::load_small_body_setup("", {});
}

// The scripted outage of these tests: Madrid over the second window.
const std::vector<corvus::launch::Outage> kScripted = {
    {"madrid", window_start_s(2), window_end_s(2) - window_start_s(2)}};

// What the ground publishes as windows (the message, in sim seconds).
std::vector<sb::DownlinkWindow> published(const SmallBodyGroundComponent& g) {
  return corvus::graph::schedule_windows(g.schedule());
}

// The stations that see the asteroid at or above the scenario's mask at some minute of [t0, t1),
// by direct evaluation of the geometry (not the pass finder of dsn.hpp).
sb::StationMask rising_in(const corvus::sim::SmallBodyScenario& scenario, double t0, double t1) {
  const sb::DsnGeometry geometry(
      sb::AsteroidOrbit(scenario.asteroid_orbit, scenario.sun_mu_m3_s2),
      sb::AsteroidOrbit{sb::earth_orbit_elements()}, scenario.epoch_utc);
  sb::StationMask seen = 0;
  for (double t = t0; t < t1; t += 60.0)
    for (int i = 0; i < sb::dsn_station_count; ++i) {
      const auto id = static_cast<sb::DsnStationId>(i);
      if (geometry.station_elevation_rad(id, t, Eigen::Vector3d::Zero()) >=
          scenario.dsn_min_elevation_rad)
        seen |= sb::station_bit(id);
    }
  return seen;
}

// The prescribed windows that start before the horizon plus the indicator's 24 h, each without
// the stations that never rise in it and those of every outage it overlaps.
std::vector<sb::DownlinkWindow> prescribed_less(const corvus::sim::SmallBodyScenario& scenario,
                                                std::span<const corvus::sim::DsnOutage> outages) {
  const sb::DsnSchedule prescribed(scenario.dsn_schedule);
  std::vector<sb::DownlinkWindow> out;
  for (sb::DownlinkWindow w : prescribed.windows()) {
    if (w.start_s >= scenario.horizon_s + sb::ground_station_indicator_horizon_s) continue;
    w.stations = static_cast<sb::StationMask>(w.stations & rising_in(scenario, w.start_s, w.end_s));
    for (const corvus::sim::DsnOutage& o : outages)
      if (w.start_s < o.end_s && o.start_s < w.end_s)
        w.stations = static_cast<sb::StationMask>(w.stations & ~o.stations);
    out.push_back(w);
  }
  return out;
}

// The first `count` windows the simulator flies under `outages`.
std::vector<sb::DownlinkWindow> sim_windows(const corvus::sim::SmallBodyScenario& scenario,
                                            std::span<const corvus::sim::DsnOutage> outages,
                                            std::size_t count) {
  corvus::sim::SmallBodySim sim(scenario);
  sim.set_outages(outages);
  const auto w = sim.schedule().windows();
  EXPECT_GE(w.size(), count);
  return {w.begin(), w.begin() + static_cast<std::ptrdiff_t>(std::min(count, w.size()))};
}

void expect_same_windows(const std::vector<sb::DownlinkWindow>& actual,
                         const std::vector<sb::DownlinkWindow>& expected, const char* what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (std::size_t k = 0; k < actual.size(); ++k) {
    EXPECT_EQ(actual[k].start_s, expected[k].start_s) << what << ", window " << k + 1;
    EXPECT_EQ(actual[k].end_s, expected[k].end_s) << what << ", window " << k + 1;
    EXPECT_EQ(actual[k].stations, expected[k].stations) << what << ", window " << k + 1;
  }
}

msg::Outage outage(std::uint32_t id, const char* station, double start_s, double end_s) {
  msg::Outage o;
  o.header().source() = "test";
  o.outage_id(id);
  o.station() = station;
  o.start_ns(ns(start_s));
  o.end_ns(ns(end_s));
  o.reason() = "test";
  return o;
}

TEST(SmallBodyGround, FirstRevisionIsThePrescribedScheduleLessTheScriptedOutage) {
  const corvus::policy::SmallBodySetup setup = default_setup();
  const SmallBodyGroundComponent g(setup, kScripted);
  const corvus::sim::DsnOutage madrid{kMadrid, window_start_s(2), window_end_s(2)};

  EXPECT_EQ(g.revision(), 1u);
  EXPECT_EQ(g.schedule().revision(), 1u);
  EXPECT_EQ(g.schedule().outages_applied(), 1u);
  EXPECT_EQ(g.schedule().header().step(), 0);
  const std::vector<sb::DownlinkWindow> w = published(g);
  expect_same_windows(w, prescribed_less(setup.scenario, {&madrid, 1}), "prescribed less Madrid");
  ASSERT_GE(w.size(), 4u);
  // Canberra never rises in the first week's windows (the asteroid is ~23° north and overhead
  // near Goldstone's midnight, dsn.hpp): Goldstone and Madrid serve them.
  EXPECT_EQ(w[0].stations, kGoldstone | kMadrid);
  EXPECT_EQ(w[1].stations, kGoldstone);
  EXPECT_EQ(w[2].stations, kGoldstone | kMadrid);
  expect_same_windows(w, sim_windows(setup.scenario, {&madrid, 1}, w.size()), "the sim's");
  EXPECT_EQ(g.schedule().windows()[1].station().to_string(), "Goldstone");

  // The scripted outage as /ground/outage announces it.
  ASSERT_EQ(g.scripted_outages().size(), 1u);
  const msg::Outage& s = g.scripted_outages()[0];
  EXPECT_EQ(s.outage_id(), 1u);
  EXPECT_EQ(s.station().to_string(), "madrid");
  EXPECT_EQ(s.start_ns(), ns(window_start_s(2)));
  EXPECT_EQ(s.end_ns(), ns(window_end_s(2)));
  EXPECT_FALSE(s.cancelled());
  EXPECT_EQ(g.revision_line(), "schedule revision 1: " + std::to_string(w.size()) +
                                   " window(s), 0 dropped, 1 outage(s) in force");
}

TEST(SmallBodyGround, WithoutOutagesTheFirstRevisionIsZeroAndPrescribed) {
  const corvus::policy::SmallBodySetup setup = default_setup();
  const SmallBodyGroundComponent g(setup, {});
  EXPECT_EQ(g.revision(), 0u);
  EXPECT_TRUE(g.scripted_outages().empty());
  const std::vector<sb::DownlinkWindow> w = published(g);
  expect_same_windows(w, prescribed_less(setup.scenario, {}), "prescribed");
  expect_same_windows(w, sim_windows(setup.scenario, {}, w.size()), "the sim's");
}

TEST(SmallBodyGround, OutageDropsTheThirdWindowAndCancellationRestoresIt) {
  const corvus::policy::SmallBodySetup setup = default_setup();
  SmallBodyGroundComponent g(setup, kScripted);
  corvus::graph::NodeLog log("ground_component_test", "ground");
  const corvus::sim::DsnOutage madrid{kMadrid, window_start_s(2), window_end_s(2)};
  const corvus::sim::DsnOutage third{sb::all_dsn_stations, window_start_s(3), window_end_s(3)};

  // A revision is stamped with the latest clock.
  msg::Clock clock;
  clock.header().step(12);
  clock.header().sim_time_ns(ns(24000));
  g.on_clock(clock);

  EXPECT_TRUE(g.on_outage(outage(7, "all", window_start_s(3), window_end_s(3)), log));
  EXPECT_EQ(g.revision(), 2u);
  EXPECT_EQ(g.schedule().revision(), 2u);
  EXPECT_EQ(g.schedule().outages_applied(), 2u);
  EXPECT_EQ(g.schedule().header().step(), 12);
  EXPECT_EQ(g.schedule().header().sim_time_ns(), ns(24000));
  std::vector<sb::DownlinkWindow> w = published(g);
  ASSERT_GE(w.size(), 4u);
  EXPECT_FALSE(w[2].available());
  EXPECT_EQ(w[2].start_s, window_start_s(3));
  EXPECT_EQ(w[3].stations, kGoldstone | kMadrid);
  EXPECT_EQ(w[3].start_s, window_start_s(4));
  const std::vector<corvus::sim::DsnOutage> both = {madrid, third};
  expect_same_windows(w, prescribed_less(setup.scenario, both), "prescribed less both");
  expect_same_windows(w, sim_windows(setup.scenario, both, w.size()), "the sim's, both");
  EXPECT_EQ(g.revision_line(), "schedule revision 2: " + std::to_string(w.size()) +
                                   " window(s), 1 dropped, 2 outage(s) in force");

  // The same outage again changes nothing.
  EXPECT_FALSE(g.on_outage(outage(7, "all", window_start_s(3), window_end_s(3)), log));
  EXPECT_EQ(g.revision(), 2u);

  msg::Outage cancel = outage(7, "all", window_start_s(3), window_end_s(3));
  cancel.cancelled(true);
  EXPECT_TRUE(g.on_outage(cancel, log));
  EXPECT_EQ(g.revision(), 3u);
  EXPECT_EQ(g.schedule().outages_applied(), 1u);
  w = published(g);
  EXPECT_EQ(w[2].stations, kGoldstone | kMadrid);
  expect_same_windows(w, prescribed_less(setup.scenario, {&madrid, 1}), "after the cancellation");
  expect_same_windows(w, sim_windows(setup.scenario, {&madrid, 1}, w.size()),
                      "the sim's, after the cancellation");
  // Cancelling an outage not in force changes nothing.
  cancel.outage_id(99);
  EXPECT_FALSE(g.on_outage(cancel, log));
  EXPECT_EQ(g.revision(), 3u);
  EXPECT_EQ(log.rejected(), 0u);
}

// /ground/schedule sees the sky: an outage of Goldstone and Madrid over window 5 leaves it only
// Canberra, below its horizon all window long (rising_in), so the ground publishes it dropped.
TEST(SmallBodyGround, AWindowLeftOnlyToAStationBelowItsHorizonIsPublishedDropped) {
  const corvus::policy::SmallBodySetup setup = default_setup();
  SmallBodyGroundComponent g(setup, {});
  corvus::graph::NodeLog log("ground_component_test", "ground");
  ASSERT_EQ(rising_in(setup.scenario, window_start_s(5), window_end_s(5)) &
                sb::station_bit(sb::DsnStationId::canberra),
            0);
  EXPECT_TRUE(g.on_outage(outage(3, "goldstone", window_start_s(5), window_end_s(5)), log));
  std::vector<sb::DownlinkWindow> w = published(g);
  ASSERT_GE(w.size(), 6u);
  EXPECT_EQ(w[4].stations, kMadrid);  // Madrid still rises in it
  EXPECT_TRUE(g.on_outage(outage(4, "madrid", window_start_s(5), window_end_s(5)), log));
  w = published(g);
  EXPECT_FALSE(w[4].available());
  EXPECT_EQ(g.schedule().windows()[4].station().to_string(), "");
  const std::vector<corvus::sim::DsnOutage> both = {
      {kGoldstone, window_start_s(5), window_end_s(5)}, {kMadrid, window_start_s(5), window_end_s(5)}};
  expect_same_windows(w, prescribed_less(setup.scenario, both), "prescribed less both");
  expect_same_windows(w, sim_windows(setup.scenario, both, w.size()), "the sim's");
  EXPECT_EQ(g.revision_line(), "schedule revision 2: " + std::to_string(w.size()) +
                                   " window(s), 1 dropped, 2 outage(s) in force");
}

TEST(SmallBodyGround, MalformedOutageIsRefusedWithItsReasonAndChangesNothing) {
  const corvus::policy::SmallBodySetup setup = default_setup();
  SmallBodyGroundComponent g(setup, kScripted);
  corvus::graph::NodeLog log("ground_component_test", "ground");
  const msg::Schedule before = g.schedule();

  struct Case {
    msg::Outage outage;
    std::string reason;
  };
  std::vector<Case> cases = {
      {outage(8, "all", window_end_s(3), window_start_s(3)), "end_ns not after start_ns"},
      {outage(9, "Boulder", window_start_s(3), window_end_s(3)),
       "station 'Boulder' is not a DSN station (or 'all')"},
      {outage(10, "madrid", window_start_s(3), window_end_s(3)), "negative step"},
  };
  cases[2].outage.header().step(-1);
  std::uint64_t rejected = 0;
  for (const Case& c : cases) {
    EXPECT_EQ(SmallBodyGroundComponent::check_outage(c.outage), c.reason);
    testing::internal::CaptureStderr();
    const bool revised = g.on_outage(c.outage, log);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_FALSE(revised) << c.reason;
    EXPECT_EQ(log.rejected(), ++rejected);
    EXPECT_NE(err.find("rejected /ground/outage"), std::string::npos) << err;
    EXPECT_NE(err.find(c.reason), std::string::npos) << err;
    EXPECT_TRUE(g.schedule() == before) << c.reason;
  }
  EXPECT_EQ(g.revision(), 1u);
}

TEST(SmallBodyGround, NodeParametersGiveTheSamePlanAndTheNodesMessages) {
  const corvus::launch::NodeArguments args = corvus::launch::parse_node_arguments(
      "ground", {"--param", "scenario=small_body", "--param",
                 "outages=[{station: madrid, start_s: 162800, duration_s: 10000}]"});
  const SmallBodyGroundComponent from_node(args.parameters);
  const SmallBodyGroundComponent in_process(default_setup(), kScripted);
  EXPECT_TRUE(from_node.schedule() == in_process.schedule());
  ASSERT_EQ(from_node.scripted_outages().size(), 1u);
  EXPECT_TRUE(from_node.scripted_outages()[0] == in_process.scripted_outages()[0]);

  const std::vector<corvus::launch::Outage> boulder = {{"Boulder", 0.0, 10.0}};
  try {
    const SmallBodyGroundComponent bad(default_setup(), boulder);
    ADD_FAILURE() << "accepted an outage of Boulder";
  } catch (const corvus::config::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "corvus-ground --param: outages: station 'Boulder' is not a DSN station "
                 "(Canberra, Goldstone, Madrid or all)");
  }
}

TEST(EarthImagingGround, RevisionZeroWithoutWindowsAndTheConfiguredOutages) {
  const std::vector<corvus::launch::Outage> outages = {{"madrid", 100.0, 50.5},
                                                       {"all", 300.0, 10.0}};
  const EarthImagingGroundComponent g(outages);
  EXPECT_EQ(g.schedule().revision(), 0u);
  EXPECT_TRUE(g.schedule().windows().empty());
  ASSERT_EQ(g.scripted_outages().size(), 2u);
  EXPECT_EQ(g.scripted_outages()[0].outage_id(), 1u);
  EXPECT_EQ(g.scripted_outages()[0].end_ns(), 150'500'000'000);
  EXPECT_EQ(g.scripted_outages()[1].outage_id(), 2u);
  EXPECT_EQ(g.scripted_outages()[1].station().to_string(), "all");
  EXPECT_EQ(g.scripted_outages()[1].reason().to_string(), "configured outage");
  EXPECT_EQ(g.revision_line(),
            "schedule revision 0 (earth_imaging: no contact windows), 2 outage(s)");
}

}  // namespace
