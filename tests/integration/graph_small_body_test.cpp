// The small_body mission through the node graph (issue 5; seed paper 001): `corvus launch` runs
// the real sim, nav, policy, shield, executive and ground processes in lockstep on a unique
// loopback domain.
//   - Parity: the graph's mission equals the in-process SmallBodyEnv run of the same seed and
//     policy (trajectory hash, return, ΔV, position error), on the truth and on the EKF.
//   - The DSN outage drill of Sec. IV.D (launch_configs/small_body_outage.yaml: the third window
//     removed), read back from the bags of `--record` through `corvus bag export`: the schedule
//     drops the window, nothing is downlinked or lost in it, the buffer only grows through it,
//     downlink resumes at the next window, the policy's probability of downlinking collapses in
//     it (Fig. 12), and the mission equals the in-process run with the same outage.
//   - An outage announced before the graph starts (a late-joining ground) flies as the scripted
//   one.
//   - The nav node killed and respawned: the executive flies its safe mode meanwhile, the new nav
//     re-initialises its EKF from the measurement of the step it joins at (with P0), the mission
//     completes.
// The references are independent of the graph: the in-process environment, the prescribed DSN
// schedule (window k = [k 86400 − 10000, k 86400) s), P0 = diag(b²/3) of Sec. II.E, and what this
// test saw on the topics. This file owns DDS domain ids 220, 221, 222, 223, 228, 229, 230 and 231.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "nodes/dds/participant.hpp"
#include "nodes/dds/tool_names.hpp"
#include "nodes/dds/typed_endpoint.hpp"
#include "nodes/shield/shield.hpp"
#include "policy/env/small_body_env.hpp"
#include "policy/env/small_body_setup.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "tests/support/drill_helpers.hpp"
#include "tests/support/process_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace cdds = corvus::dds;
namespace msg = corvus::msg;
namespace ctest = corvus::test;
namespace policy = corvus::policy;
using ctest::read_file;
using ctest::TempDir;
using namespace std::chrono_literals;

constexpr int kNominalDomain = 220;
constexpr int kOutageDomain = 221;
constexpr int kEkfDomain = 222;
constexpr int kNavigationModeDomain = 223;
constexpr int kRogueDomain = 230;
constexpr int kLateJoinerDomain = 228;
constexpr int kNavDrillDomain = 229;
constexpr int kPacedDomain = 231;
constexpr int kLongMissionDomain = 153;
constexpr int kWholeSummaryDomain = 183;
constexpr std::uint64_t kSeed = 1000;  // the launch files' seed
constexpr int kDownlink = 10;          // Sec. II.H: action 10, downlink

// The prescribed window k (1-based): [k 86400 − 10000, k 86400) s (Sec. II.I; the scenario's
// dsn section).
constexpr double window_start_s(int k) {
  return k * 86400.0 - 10000.0;
}
constexpr double window_end_s(int k) {
  return k * 86400.0;
}

const fs::path kSource = CORVUS_SOURCE_DIR;
const std::string kPolicy = (kSource / "policy/trained/small_body.yaml").string();

// ---- the in-process reference -------------------------------------------------------------------

policy::SmallBodyEpisodeMetrics in_process(const std::vector<std::string>& sets,
                                           const std::vector<corvus::sim::DsnOutage>& outages) {
  const policy::SmallBodySetup setup = policy::load_small_body_setup("", sets);
  policy::SmallBodyEnv env(setup, corvus::shield::Shield::embedded("small_body"), {});
  env.set_outages(outages);
  auto p = policy::make_small_body_network_policy(kPolicy, env);
  return policy::run_small_body_episode(env, *p, kSeed);
}

// `corvus eval --json` of the same mission: every field of the summary the graph must match.
nlohmann::json in_process_json(const std::vector<std::string>& sets,
                               const std::vector<corvus::sim::DsnOutage>& outages) {
  const policy::SmallBodySetup setup = policy::load_small_body_setup("", sets);
  policy::SmallBodyEnv env(setup, corvus::shield::Shield::embedded("small_body"), {});
  auto p = policy::make_small_body_network_policy(kPolicy, env);
  return nlohmann::json::parse(
      policy::small_body_eval_json(policy::evaluate_small_body(env, *p, 1, kSeed, outages)));
}

// Every leaf of `expected` equals the same leaf of `actual` and neither has a key the other lacks,
// but for the top-level key `graph` (the graph runner's own record: wall times, deadline
// statistics). `outages` is compared: the ground lists the outages in force in every revision of
// /ground/schedule and the sim's summary records those of the last one flown.
void expect_same_json(const nlohmann::json& actual, const nlohmann::json& expected,
                      const std::string& path, int& differences) {
  if (actual.type() != expected.type() || (!actual.is_object() && !actual.is_array())) {
    if (actual != expected) {
      if (++differences <= 20)
        ADD_FAILURE() << path << ": graph " << actual.dump() << ", in process " << expected.dump();
    }
    return;
  }
  if (actual.is_array()) {
    if (actual.size() != expected.size()) {
      ++differences;
      ADD_FAILURE() << path << ": graph has " << actual.size() << " elements, in process "
                    << expected.size();
      return;
    }
    for (std::size_t i = 0; i < actual.size(); ++i)
      expect_same_json(actual[i], expected[i], path + "[" + std::to_string(i) + "]", differences);
    return;
  }
  for (auto it = expected.begin(); it != expected.end(); ++it) {
    if (path.empty() && it.key() == "graph") continue;
    if (!actual.contains(it.key())) {
      ++differences;
      ADD_FAILURE() << path << "." << it.key() << ": missing in the graph's summary";
      continue;
    }
    expect_same_json(actual.at(it.key()), it.value(), path + "." + it.key(), differences);
  }
  for (auto it = actual.begin(); it != actual.end(); ++it)
    if (!(path.empty() && it.key() == "graph") && !expected.contains(it.key())) {
      ++differences;
      ADD_FAILURE() << path << "." << it.key() << ": not in the in-process summary";
    }
}

corvus::sim::DsnOutage third_window_outage() {
  corvus::sim::DsnOutage o;
  o.stations = corvus::sim::small_body::all_dsn_stations;
  o.start_s = window_start_s(3);
  o.end_s = window_end_s(3);
  return o;
}

// ---- the graph ----------------------------------------------------------------------------------

struct Mission {
  int exit_code = -1;
  std::string output;
  nlohmann::json summary;
  nlohmann::json report;
};

Mission launch(const fs::path& file, const TempDir& dir, int domain,
               const std::vector<std::string>& extra = {}) {
  Mission m;
  const fs::path summary = dir.path / "summary.json";
  const fs::path log = dir.path / "launch.log";
  ctest::ChildProcess child = ctest::start_launch(file, summary, log, domain, extra);
  m.exit_code = child.wait_from_start(120s);
  m.output = read_file(log);
  EXPECT_FALSE(child.timed_out()) << m.output;
  if (fs::exists(summary)) m.summary = nlohmann::json::parse(read_file(summary));
  const fs::path report = dir.path / "summary.launch_report.json";
  if (fs::exists(report)) m.report = nlohmann::json::parse(read_file(report));
  return m;
}

std::string hex(std::uint64_t h) {
  char s[24];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(h));
  return s;
}

// The graph's episode against the in-process one, field by field (both are the same
// SmallBodyEpisodeMetrics JSON; doubles cross as the same bits).
void expect_same_mission(const Mission& m, const policy::SmallBodyEpisodeMetrics& ref) {
  ASSERT_EQ(m.exit_code, 0) << m.output;
  ASSERT_TRUE(m.summary.is_object()) << m.output;
  const nlohmann::json& e = m.summary.at("episodes").at(0);
  EXPECT_EQ(e.at("trajectory_hash").get<std::string>(), hex(ref.trajectory_hash)) << m.output;
  EXPECT_EQ(e.at("reward").get<double>(), ref.episode_return);
  EXPECT_EQ(e.at("steps").get<double>(), ref.steps);
  EXPECT_EQ(e.at("delta_v_m_s").get<double>(), ref.delta_v_m_s);
  EXPECT_EQ(e.at("images_downlinked").get<double>(), ref.images_downlinked);
  EXPECT_EQ(e.at("navigation_updates").get<double>(), ref.navigation_updates);
  EXPECT_EQ(e.at("mean_position_error_m").get<double>(), ref.mean_position_error_m);
  EXPECT_EQ(m.summary.at("graph").at("configs_missing").get<int>(), 0);
  EXPECT_EQ(m.summary.at("graph").at("safe_mode_steps").get<int>(), 0);
}

void expect_same_summary(const Mission& m, const nlohmann::json& expected) {
  ASSERT_TRUE(m.summary.is_object()) << m.output;
  int differences = 0;
  expect_same_json(m.summary, expected, "", differences);
  EXPECT_EQ(differences, 0) << m.output;
}

// ---- bags through `corvus bag export` -----------------------------------------------------------

// A CSV of numeric columns: header row, then one row per message.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  }
  double at(std::size_t row, const std::string& name) const {
    const int c = column(name);
    if (c < 0) throw std::runtime_error("no column " + name);
    return rows.at(row).at(static_cast<std::size_t>(c));
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// A cell as a number: booleans as 0/1, text (station names) and empty cells as NaN.
double cell_value(const std::string& c) {
  if (c == "true") return 1.0;
  if (c == "false") return 0.0;
  char* end = nullptr;
  const double v = std::strtod(c.c_str(), &end);
  return !c.empty() && end == c.c_str() + c.size() ? v : std::nan("");
}

Table export_topic(const fs::path& bag, const std::string& topic, const std::string& fields,
                   const TempDir& dir) {
  const fs::path csv =
      dir.path / (std::to_string(std::hash<std::string>{}(bag.string() + topic)) + ".csv");
  ctest::Stdio stdio;
  stdio.out = dir.path / "export.log";
  stdio.err_to_out = true;
  const ctest::RunResult r = ctest::run({ctest::corvus_exe(), "bag", "export", bag.string(),
                                         "--topic", topic, "--fields", fields, "-o", csv.string()},
                                        ctest::environment(), stdio, 60s, 5s);
  Table t;
  EXPECT_EQ(r.exit_code, 0) << read_file(dir.path / "export.log");
  if (r.exit_code != 0) return t;
  std::istringstream in(read_file(csv));
  std::string line;
  std::getline(in, line);
  t.columns = split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const std::string& c : split(line)) row.push_back(cell_value(c));
    t.rows.push_back(std::move(row));
  }
  return t;
}

// What a recorded mission says about window `k`, from its /sim/science, /sim/resources and
// /policy/request. Boundary i (sim time t_i) reports the step (t_{i−1}, t_i] that ended there.
struct WindowSeen {
  double downlinked_bits = 0.0;        // over the steps that overlap the window
  int boundaries_inside = 0;           // decision boundaries in [start, end)
  double max_indicator_inside = -1.0;  // the sim's indicator there
  bool stored_only_grows = true;       // across the boundaries bracketing the window
  double stored_at_start = 0.0;        // at the last boundary at or before the start
  double stored_at_end = 0.0;          // at the first boundary at or after the end
  double mean_p_downlink = 0.0;        // the policy's, at the boundaries inside
  int requests_inside = 0;
};

struct Recording {
  Table science, resources, requests, schedule;
};

Recording read_recording(const fs::path& bag, const TempDir& dir) {
  Recording r;
  r.science = export_topic(bag, "/sim/science",
                           "header.step,header.sim_time_ns,downlinked_bits,"
                           "small_body.ground_station_indicator",
                           dir);
  r.resources =
      export_topic(bag, "/sim/resources",
                   "header.step,header.sim_time_ns,stored_data_bits,buffer_overflow", dir);
  r.requests =
      export_topic(bag, "/policy/request", "header.step,header.sim_time_ns,probabilities", dir);
  // The windows' times and station masks (the station names are quoted text with commas). The
  // plan holds the windows that start before the horizon + 24 h: 8 for the 7-day episode.
  std::string windows = "revision";
  for (int i = 0; i < 8; ++i)
    windows += ",windows." + std::to_string(i) + ".start_ns,windows." + std::to_string(i) +
               ".station_mask";
  r.schedule = export_topic(bag, "/ground/schedule", windows, dir);
  return r;
}

WindowSeen window_seen(const Recording& r, int k) {
  const double start = window_start_s(k), end = window_end_s(k);
  WindowSeen w;
  double previous_t = -1.0;
  for (std::size_t i = 0; i < r.science.rows.size(); ++i) {
    const double t = r.science.at(i, "header.sim_time_ns") / 1e9;
    if (previous_t >= 0.0 && previous_t < end && t > start)
      w.downlinked_bits += r.science.at(i, "downlinked_bits");
    if (t >= start && t < end) {
      ++w.boundaries_inside;
      w.max_indicator_inside =
          std::max(w.max_indicator_inside, r.science.at(i, "small_body.ground_station_indicator"));
    }
    previous_t = t;
  }
  double last = -1.0;
  bool started = false;
  for (std::size_t i = 0; i < r.resources.rows.size(); ++i) {
    const double t = r.resources.at(i, "header.sim_time_ns") / 1e9;
    const double stored = r.resources.at(i, "stored_data_bits");
    if (t <= start) {
      w.stored_at_start = stored;
      last = stored;
      started = true;
      continue;
    }
    if (!started) continue;
    if (stored < last) w.stored_only_grows = false;
    last = stored;
    if (t >= end) {
      w.stored_at_end = stored;
      break;
    }
  }
  const int p = r.requests.column("probabilities." + std::to_string(kDownlink));
  for (std::size_t i = 0; i < r.requests.rows.size() && p >= 0; ++i) {
    const double t = r.requests.at(i, "header.sim_time_ns") / 1e9;
    if (t < start || t >= end) continue;
    w.mean_p_downlink += r.requests.rows[i][static_cast<std::size_t>(p)];
    ++w.requests_inside;
  }
  if (w.requests_inside > 0) w.mean_p_downlink /= w.requests_inside;
  return w;
}

// The station mask of window k in the last /ground/schedule revision recorded.
int recorded_station_mask(const Recording& r, int k) {
  const std::size_t last = r.schedule.rows.size() - 1;
  for (int i = 0; r.schedule.column("windows." + std::to_string(i) + ".start_ns") >= 0; ++i) {
    const std::string w = "windows." + std::to_string(i) + ".";
    if (r.schedule.at(last, w + "start_ns") == window_start_s(k) * 1e9)
      return static_cast<int>(r.schedule.at(last, w + "station_mask"));
  }
  return -1;
}

// ---- parity -------------------------------------------------------------------------------------

// The whole summary, every field, three times over: the sim books a step's decision with that
// step's /policy/request (it waits for it as for the estimate), so the per-window mean
// probabilities cannot come from an earlier request when the configuration overtakes it.
TEST(SmallBodyGraph, NominalSummaryEqualsEvalFieldByFieldEveryRun) {
  const nlohmann::json expected = in_process_json({}, {});
  for (int run = 0; run < 3; ++run) {
    TempDir dir("corvus_sb_whole_");
    const Mission m = launch(kSource / "launch_configs/small_body.yaml", dir, kWholeSummaryDomain);
    SCOPED_TRACE("run " + std::to_string(run + 1));
    ASSERT_EQ(m.exit_code, 0) << m.output;
    expect_same_summary(m, expected);
  }
}

TEST(SmallBodyGraph, EkfMissionMatchesTheInProcessRun) {
  TempDir dir("corvus_sb_ekf_");
  const Mission m = launch(kSource / "launch_configs/small_body.yaml", dir, kEkfDomain,
                           {"--set", "parameters.set=[mdp.observation=ekf_estimate]"});
  const policy::SmallBodyEpisodeMetrics ref = in_process({"mdp.observation=ekf_estimate"}, {});
  expect_same_mission(m, ref);
  // The EKF ran at every boundary (Sec. IV.C) and its error is the filter's, not zero.
  EXPECT_EQ(ref.navigation_updates, ref.steps);
  EXPECT_GT(ref.mean_position_error_m, 0.0);
}

TEST(SmallBodyGraph, MonthLongMissionFliesPastSevenHundredStepsAndMatchesTheInProcessRun) {
  // 31 days: no step cap hides in a node; the episode ends at the horizon in both runners.
  const std::string horizon = "episode.horizon_s=2678400";
  TempDir dir("corvus_sb_month_");
  const Mission m = launch(kSource / "launch_configs/small_body.yaml", dir, kLongMissionDomain,
                           {"--set", "parameters.set=[" + horizon + "]"});
  const policy::SmallBodyEpisodeMetrics ref = in_process({horizon}, {});
  EXPECT_GT(ref.steps, 700);
  expect_same_mission(m, ref);
  // Flown to the horizon, not to a failure: the executive cuts the last step there (Sec. II.H).
  EXPECT_FALSE(ref.failed);
  EXPECT_NEAR(ref.days, 31.0, 1e-9);
  ASSERT_TRUE(m.summary.is_object());
  EXPECT_EQ(m.summary.at("episodes").at(0).at("days").get<double>(), ref.days);
}

TEST(SmallBodyGraph, NavigationModeMissionMatchesTheInProcessRun) {
  // Table 8's set-up: the EKF POMDP observation and action 12; the filter updates only after a
  // navigation step (the sim's navigation_mode flag on /sim/measurement).
  TempDir dir("corvus_sb_navmode_");
  const std::string policy = (kSource / "policy/trained/small_body_navigation.yaml").string();
  const Mission m =
      launch(kSource / "launch_configs/small_body.yaml", dir, kNavigationModeDomain,
             {"--set", "parameters.set=[mdp.observation=ekf, mdp.navigation_action=true]", "--set",
              "nodes.policy.parameters.policy=" + policy});
  const policy::SmallBodySetup setup =
      policy::load_small_body_setup("", {"mdp.observation=ekf", "mdp.navigation_action=true"});
  policy::SmallBodyEnv env(setup, corvus::shield::Shield::embedded("small_body"), {});
  auto p = policy::make_small_body_network_policy(policy, env);
  const policy::SmallBodyEpisodeMetrics ref = policy::run_small_body_episode(env, *p, kSeed);
  // The policy navigates on a fraction of the steps only.
  expect_same_mission(m, ref);
  EXPECT_GT(ref.navigation_updates, 0);
  EXPECT_LT(ref.navigation_updates, ref.steps / 2);
  // The IV.F bins of the graph's summary are the in-process ones.
  const nlohmann::json& bins = m.summary.at("episodes").at(0).at("covariance_bin_steps");
  ASSERT_EQ(bins.size(), ref.covariance_bins.size());
  for (std::size_t b = 0; b < bins.size(); ++b)
    EXPECT_EQ(bins[b].get<long>(), ref.covariance_bins[b].steps) << b;
}

// Paced (hardware-in-the-loop style) at 20,000 x wall clock: the seven days take 30.24 s, a
// 1000-s navigation step 50 ms and a 2000-s step 100 ms, against the graph's answer in about a
// millisecond. No configuration is late, so the mission is the lockstep one, and the boundaries
// and /sim/clock ticks kept their wall schedule.
TEST(SmallBodyGraph, PacedMissionKeepsItsScheduleAndMatchesTheInProcessRun) {
  TempDir dir("corvus_sb_paced_");
  const Mission m =
      launch(kSource / "launch_configs/small_body.yaml", dir, kPacedDomain, {"--pace", "20000"});
  const policy::SmallBodyEpisodeMetrics ref = in_process({}, {});
  expect_same_mission(m, ref);
  const nlohmann::json& g = m.summary.at("graph");
  EXPECT_EQ(g.at("time_mode"), "paced");
  EXPECT_EQ(g.at("rate"), 20000.0);
  EXPECT_EQ(g.at("steps").get<int>(), ref.steps);
  EXPECT_EQ(g.at("configs_late"), 0) << m.output;
  EXPECT_EQ(g.at("configs_missing"), 0) << m.output;
  // The schedule, not the graph's speed: the episode's sim time over the rate.
  const double sim_s = ref.days * 86400.0;
  EXPECT_NEAR(g.at("wall_s").get<double>(), sim_s / 20000.0, 0.3);
  // Every boundary and at least the ticks between them (10 a wall second, less the ones that
  // fall on a boundary) were published on their schedule.
  const nlohmann::json& lateness = m.summary.at("graph").at("clock_lateness_ms");
  EXPECT_GT(lateness.at("count").get<int>(), ref.steps + 1);
  EXPECT_LT(lateness.at("p50").get<double>(), 5.0);
  std::printf("paced x20000: wall %.3f s, step latency p50 %.3f ms, clock lateness p99 %.3f ms\n",
              g.at("wall_s").get<double>(), g.at("step_latency_ms").at("p50").get<double>(),
              lateness.at("p99").get<double>());
}

TEST(SmallBodyGraph, RoguePublisherIsRejectedAndMissionUnaffected) {
  // Malformed samples on the topics the small_body nodes take, from a participant not of the
  // launch: a NaN estimate, a configuration for a waypoint off the grid, a schedule whose window
  // ends before it starts, an outage of a station that is not a DSN station. Each is refused as
  // a stranger's (nodes/graph/source_gate.hpp) before its content is looked at (the content
  // checks are components_test's); the sim books the stranger's writers; the mission is the
  // in-process one.
  TempDir dir("corvus_sb_rogue_");
  cdds::ParticipantOptions po;
  po.name = "rogue";
  po.domain_id = kRogueDomain;
  cdds::Participant rogue(po);
  cdds::Writer estimates(rogue, cdds::topics::nav_estimate);
  cdds::Writer configs(rogue, cdds::topics::fsw_config);
  cdds::Writer schedules(rogue, cdds::topics::ground_schedule);
  cdds::Writer outages(rogue, cdds::topics::ground_outage);
  msg::Schedule bad_schedule;
  bad_schedule.header().source() = "rogue";
  bad_schedule.revision(99);
  bad_schedule.windows().resize(1);
  bad_schedule.windows()[0].start_ns(2'000'000'000'000);
  bad_schedule.windows()[0].end_ns(1'000'000'000'000);
  msg::Outage bad_outage;
  bad_outage.header().source() = "rogue";
  bad_outage.outage_id(7);
  bad_outage.station() = "Boulder";
  bad_outage.start_ns(0);
  bad_outage.end_ns(1'000'000'000'000'000);
  std::atomic<bool> stop{false};
  std::thread spammer([&] {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    msg::Estimate e;
    e.header().source() = "rogue";
    e.state({nan, 0.0, 0.0, 0.0, 0.0, 0.0});
    e.covariance(std::vector<double>(36, 1.0));
    msg::FswConfig c;
    c.header().source() = "rogue";
    c.waypoint(99);
    c.duration_ns(2'000'000'000'000);
    while (!stop.load()) {
      estimates.publish(e);
      configs.publish(c);
      std::this_thread::sleep_for(2ms);
    }
  });
  ASSERT_TRUE(schedules.publish(bad_schedule));
  ASSERT_TRUE(outages.publish(bad_outage));
  std::this_thread::sleep_for(200ms);  // the rogue writers match before the graph starts
  const Mission m = launch(kSource / "launch_configs/small_body.yaml", dir, kRogueDomain);
  stop = true;
  spammer.join();
  expect_same_mission(m, in_process({}, {}));
  // Which rogue samples reach a node before the (two-second) mission ends depends on discovery
  // under load; every one that does is refused naming the rogue, none for its content.
  EXPECT_NE(m.output.find("from participant 'rogue' ("), std::string::npos) << m.output;
  for (const std::string r : {"station 'Boulder' is not a DSN station",
                              "window 0: end not after start", "non-finite estimate",
                              "waypoint 99 is not in 0..35"})
    EXPECT_EQ(m.output.find(r), std::string::npos) << r;
  // Whether the sim's discovery learnt the rogue's writers before the mission ended varies;
  // those it did are the rogue's.
  const std::set<std::string> rogue_topics = {"/fsw/config", "/ground/outage", "/ground/schedule",
                                              "/nav/estimate"};
  for (const nlohmann::json& st : m.summary.at("graph").at("strangers")) {
    EXPECT_EQ(st.value("participant", ""), "rogue") << st.dump();
    for (const nlohmann::json& t : st.at("topics_written"))
      EXPECT_EQ(rogue_topics.count(t.get<std::string>()), 1u) << t;
  }
}

// ---- the outage drill ---------------------------------------------------------------------------

TEST(SmallBodyGraph, OutageDrillDropsTheThirdWindowAndLosesNothing) {
  TempDir dir("corvus_sb_outage_");
  TempDir nominal_dir("corvus_sb_nominal_");
  const fs::path nominal_bag = nominal_dir.path / "bag";
  const fs::path outage_bag = dir.path / "bag";
  const Mission nominal = launch(kSource / "launch_configs/small_body.yaml", nominal_dir,
                                 kNominalDomain, {"--record", nominal_bag.string()});
  const Mission outage = launch(kSource / "launch_configs/small_body_outage.yaml", dir,
                                kOutageDomain, {"--record", outage_bag.string()});

  // Parity with and without the outage.
  const policy::SmallBodyEpisodeMetrics nominal_ref = in_process({}, {});
  const policy::SmallBodyEpisodeMetrics outage_ref = in_process({}, {third_window_outage()});
  expect_same_mission(nominal, nominal_ref);
  expect_same_mission(outage, outage_ref);
  EXPECT_NE(nominal_ref.trajectory_hash, outage_ref.trajectory_hash);
  expect_same_summary(nominal, in_process_json({}, {}));
  expect_same_summary(outage, in_process_json({}, {third_window_outage()}));

  const Recording n = read_recording(nominal_bag, nominal_dir);
  const Recording o = read_recording(outage_bag, dir);
  ASSERT_FALSE(o.science.rows.empty());
  ASSERT_FALSE(o.schedule.rows.empty());
  // Every boundary was recorded (the final one included).
  EXPECT_EQ(static_cast<int>(o.science.rows.size()), outage_ref.steps + 1);

  // The schedule the policy flew on dropped the third window, and only it.
  // (Canberra never rises in the first week's windows: Goldstone and Madrid, mask 6, serve them.)
  for (int k = 1; k <= 7; ++k) {
    EXPECT_EQ(recorded_station_mask(n, k), 6) << "window " << k;
    EXPECT_EQ(recorded_station_mask(o, k), k == 3 ? 0 : 6) << "window " << k;
  }

  const WindowSeen n3 = window_seen(n, 3), o3 = window_seen(o, 3), o4 = window_seen(o, 4);
  // Nominal: the window is used. With the outage: nothing goes down in it, the indicator is the
  // paper's zero, the buffer only grows through it, and the next window downlinks.
  EXPECT_GT(n3.downlinked_bits, 0.0);
  EXPECT_EQ(n3.max_indicator_inside, 1.0);
  EXPECT_EQ(o3.downlinked_bits, 0.0);
  ASSERT_GT(o3.boundaries_inside, 0);
  EXPECT_EQ(o3.max_indicator_inside, 0.0);
  EXPECT_TRUE(o3.stored_only_grows);
  EXPECT_GE(o3.stored_at_end, o3.stored_at_start);
  EXPECT_GT(o4.downlinked_bits, 0.0);
  // Nothing lost: no overflow anywhere, no failure, and every downlinked product was collected.
  for (std::size_t i = 0; i < o.resources.rows.size(); ++i)
    EXPECT_EQ(o.resources.at(i, "buffer_overflow"), 0.0) << "boundary " << i;
  const nlohmann::json& e = outage.summary.at("episodes").at(0);
  EXPECT_EQ(e.at("failed").get<double>(), 0.0);
  EXPECT_LE(e.at("images_downlinked").get<double>(), e.at("images_collected").get<double>());

  // Fig. 12: inside the window the policy's downlink probability collapses once the indicator
  // says the window is gone.
  ASSERT_GT(n3.requests_inside, 0);
  ASSERT_GT(o3.requests_inside, 0);
  EXPECT_GT(n3.mean_p_downlink, 0.5) << "nominal P(downlink) in window 3";
  EXPECT_LT(o3.mean_p_downlink, 0.05) << "P(downlink) in the removed window 3";
}

TEST(SmallBodyGraph, OutageAnnouncedBeforeTheGraphStartsIsFlown) {
  TempDir dir("corvus_sb_late_");
  // This test's participant announces the outage (TRANSIENT_LOCAL) before any node exists, and
  // stays up during the mission, as `corvus outage inject` would for a graph that is not up yet.
  cdds::ParticipantOptions po;
  po.name = std::string(cdds::tool_names::outage);  // the participant corvus outage inject makes
  po.domain_id = kLateJoinerDomain;
  cdds::Participant participant(po);
  cdds::Writer writer(participant, cdds::topics::ground_outage);
  msg::Outage o;
  o.header().source() = "test";
  o.outage_id(4242);
  o.station() = "all";
  o.start_ns(static_cast<std::int64_t>(window_start_s(3)) * 1'000'000'000);
  o.end_ns(static_cast<std::int64_t>(window_end_s(3)) * 1'000'000'000);
  o.reason() = "announced before the launch";
  ASSERT_TRUE(writer.publish(o));

  const Mission m = launch(kSource / "launch_configs/small_body.yaml", dir, kLateJoinerDomain);
  expect_same_mission(m, in_process({}, {third_window_outage()}));
  expect_same_summary(m, in_process_json({}, {third_window_outage()}));
  EXPECT_NE(m.output.find("applied outage 4242 (all)"), std::string::npos) << m.output;
  const nlohmann::json& w3 = m.summary.at("episodes").at(0).at("downlink_windows").at(2);
  EXPECT_EQ(w3.at("downlinked_bits").get<double>(), 0.0);
  EXPECT_TRUE(w3.at("stations").empty());
}

// ---- the nav node killed and respawned ----------------------------------------------------------

constexpr std::int64_t kNavKillStep = 40;
constexpr double kCommandDeadlineS = 0.3;

// A reader of /sim/clock on the drill's domain: `on_clock(step)` runs in its callback (the killer).
class ClockObserver {
 public:
  ClockObserver(int domain, std::function<void(std::int64_t)> on_clock)
      : on_clock_(std::move(on_clock)), participant_(options(domain)) {
    cdds::QosOverrides deep;
    deep.depth = 64;
    cdds::ReaderOptions<msg::Clock> co;
    co.qos = deep;
    co.on_sample = [this](const msg::Clock& c, const auto&) {
      if (!c.episode_done()) on_clock_(c.header().step());
    };
    clock_.emplace(participant_, cdds::topics::sim_clock, co);
  }
  ~ClockObserver() { clock_.reset(); }

 private:
  static cdds::ParticipantOptions options(int domain) {
    cdds::ParticipantOptions o;
    o.name = "nav_drill_clock";
    o.domain_id = domain;
    return o;
  }
  std::function<void(std::int64_t)> on_clock_;
  cdds::Participant participant_;
  std::optional<cdds::Reader<msg::ClockPubSubType>> clock_;
};

// launch_configs/small_body.yaml on the EKF, with a short command deadline and a respawning nav
// that starts late (so that this test's observer is matched before step 0, as in the earth_imaging
// drill: a participant that joins may learn of another only from its periodic announcement).
std::string nav_drill_yaml() {
  char executive[160];
  std::snprintf(executive, sizeof executive,
                "  executive:\n    node: executive\n    parameters: {safe_mode: charge, "
                "command_deadline_s: %g}\n",
                kCommandDeadlineS);
  return std::string("launch: nav_drill\n") +
         "parameters: {scenario: small_body, set: [mdp.observation=ekf_estimate]}\n" +
         "shutdown: {sigint_grace_s: 3, sigterm_grace_s: 2}\n" + "nodes:\n" +
         "  ground:\n    node: ground\n" + executive +
         "  shield:\n    node: shield\n    parameters: {enabled: true}\n" +
         "  policy:\n    node: policy\n    parameters: {policy: " + kPolicy +
         ", deterministic: true}\n" +
         "  nav:\n    node: nav\n    parameters: {mode: ekf}\n    start_delay: 3\n"
         "    respawn: true\n    respawn_delay: 0.5\n" +
         "  sim:\n    node: sim\n    parameters: {seed: 1000, mode: lockstep, "
         "config_deadline_s: 5}\n    on_exit: shutdown\n";
}

TEST(SmallBodyGraph, NavKilledAndRespawnedReinitialisesTheFilter) {
  TempDir dir("corvus_sb_nav_");
  const fs::path file = dir.path / "nav_drill.yaml";
  const fs::path bag = dir.path / "bag";
  ctest::write_text_file(file, nav_drill_yaml());
  ctest::NodeKiller killer("corvus-nav", kNavKillStep);
  Mission m;
  {
    ClockObserver observer(kNavDrillDomain, [&killer](std::int64_t k) { killer.on_clock(k); });
    const fs::path summary = dir.path / "summary.json";
    const fs::path log = dir.path / "launch.log";
    // Recorded: every node (the respawned nav too) waits for the recorder's readers before it
    // publishes, so the bag holds the new nav's first estimate.
    ctest::ChildProcess child =
        ctest::start_launch(file, summary, log, kNavDrillDomain, {"--record", bag.string()});
    killer.launcher = child.pid();
    killer.find(10s);
    m.exit_code = child.wait_from_start(120s);
    m.output = read_file(log);
    ASSERT_FALSE(child.timed_out()) << m.output;
    if (fs::exists(summary)) m.summary = nlohmann::json::parse(read_file(summary));
    const fs::path report = dir.path / "summary.launch_report.json";
    if (fs::exists(report)) m.report = nlohmann::json::parse(read_file(report));
  }
  SCOPED_TRACE(m.output);
  ASSERT_TRUE(killer.error.empty()) << killer.error;
  ASSERT_GE(killer.kill_step.load(), kNavKillStep);
  ASSERT_EQ(m.exit_code, 0);
  ASSERT_TRUE(m.summary.is_object());
  const std::int64_t kill_step = killer.kill_step.load();

  const Table estimates =
      export_topic(bag, "/nav/estimate", "header.step,kind,measurement_step,state,covariance", dir);
  const Table measurements =
      export_topic(bag, "/sim/measurement", "header.step,position_m,velocity_m_s", dir);
  const Table configs = export_topic(bag, "/fsw/config", "header.step,safe_mode", dir);
  ASSERT_FALSE(estimates.rows.empty());
  // The respawned nav: the first estimate after the gap in the estimate steps (the steps flown
  // in safe mode have none). The kill lands some steps after the clock the killer saw, so the
  // dead nav's last estimates may come after kill_step; the bag may hold them out of order.
  std::optional<std::size_t> rejoin;
  {
    std::set<std::int64_t> steps;
    for (std::size_t i = 0; i < estimates.rows.size(); ++i)
      steps.insert(static_cast<std::int64_t>(estimates.at(i, "header.step")));
    std::optional<std::int64_t> after_gap;
    for (auto it = std::next(steps.begin()); it != steps.end() && !after_gap; ++it)
      if (*it != *std::prev(it) + 1) after_gap = *it;
    ASSERT_TRUE(after_gap.has_value()) << "no gap in the estimate steps: nav was never down";
    ASSERT_GT(*after_gap, kill_step);
    for (std::size_t i = 0; i < estimates.rows.size() && !rejoin; ++i)
      if (estimates.at(i, "header.step") == *after_gap) rejoin = i;
  }
  ASSERT_TRUE(rejoin.has_value()) << "no estimate from a respawned nav";
  const auto rejoin_step = static_cast<std::int64_t>(estimates.at(*rejoin, "header.step"));
  EXPECT_NE(m.output.find("joined at step " + std::to_string(rejoin_step) +
                          ": the filter re-initialised from that step's measurement"),
            std::string::npos);
  // It re-initialised from that step's measurement, with P0 = diag(b²/3) of Sec. II.E.
  EXPECT_EQ(estimates.at(*rejoin, "kind"), msg::ESTIMATE_UPDATED);
  EXPECT_EQ(estimates.at(*rejoin, "measurement_step"), rejoin_step);
  std::optional<std::size_t> measured;
  for (std::size_t i = 0; i < measurements.rows.size(); ++i)
    if (measurements.at(i, "header.step") == rejoin_step) measured = i;
  ASSERT_TRUE(measured.has_value());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(estimates.at(*rejoin, "state." + std::to_string(i)),
              measurements.at(*measured, "position_m." + std::to_string(i)));
    EXPECT_EQ(estimates.at(*rejoin, "state." + std::to_string(i + 3)),
              measurements.at(*measured, "velocity_m_s." + std::to_string(i)));
    EXPECT_DOUBLE_EQ(estimates.at(*rejoin, "covariance." + std::to_string(7 * i)), 5.0 * 5.0 / 3.0);
    EXPECT_DOUBLE_EQ(estimates.at(*rejoin, "covariance." + std::to_string(7 * (i + 3))),
                     0.01 * 0.01 / 3.0);
  }
  // The next boundary is an update (eqs. 11-14 with H = I): P⁺ = (P⁻⁻¹ + R⁻¹)⁻¹ ≤ R, so each
  // variance is at most Table 2's σ² (5 m, 0.001 m/s), whatever P⁻ was.
  ASSERT_LT(*rejoin + 1, estimates.rows.size());
  const std::size_t next = *rejoin + 1;
  EXPECT_EQ(estimates.at(next, "header.step"), rejoin_step + 1);
  EXPECT_EQ(estimates.at(next, "kind"), msg::ESTIMATE_UPDATED);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(estimates.at(next, "covariance." + std::to_string(7 * i)), 5.0 * 5.0) << i;
    EXPECT_LE(estimates.at(next, "covariance." + std::to_string(7 * (i + 3))), 0.001 * 0.001) << i;
  }

  // Safe mode on the steps without navigation, only around the gap; the mission completed.
  std::vector<std::int64_t> safe_steps;
  for (std::size_t i = 0; i < configs.rows.size(); ++i)
    if (configs.at(i, "safe_mode") == 1.0)
      safe_steps.push_back(static_cast<std::int64_t>(configs.at(i, "header.step")));
  ASSERT_FALSE(safe_steps.empty());
  EXPECT_GE(safe_steps.front(), kill_step);
  EXPECT_LT(safe_steps.back(), rejoin_step);
  EXPECT_EQ(safe_steps.back() - safe_steps.front() + 1,
            static_cast<std::int64_t>(safe_steps.size()))
      << "one contiguous stretch";
  EXPECT_EQ(m.summary.at("graph").at("safe_mode_steps").get<int>(),
            static_cast<int>(safe_steps.size()));
  EXPECT_EQ(m.summary.at("episodes").at(0).at("failed").get<double>(), 0.0);
  EXPECT_EQ(m.report.at("nodes").at("nav").at("restarts").get<int>(), 1);
}

}  // namespace
