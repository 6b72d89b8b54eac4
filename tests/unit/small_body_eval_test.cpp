// The small_body eval's bookkeeping for the paper's last two experiments (seed paper 001, Herrmann
// & Schaub): the DSN outage drill of Sec. IV.D (Fig. 12: "a DSN outage is simulated by simply
// removing the third downlink opportunity") flown in process with the scripted baseline, and the
// Sec. IV.F evidence (Fig. 16: the policy's distribution by the decade of ||diag P||).
// Window times restate the prescribed schedule (dsn.hpp; the authors' environment): window k
// (1-based) is [k · 86400 − 10000, k · 86400) s; never stored outputs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include <unistd.h>

#include "policy/env/small_body_env.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "policy/network/actor_critic.hpp"
#include "policy/policy_file.hpp"
#include "sim/config/yaml_config.hpp"

namespace corvus {
namespace {

using policy::SmallBodyEnv;
using policy::SmallBodyWindowMetrics;
using sim::small_body::SmallBodyAction;

constexpr double kDay = 86400.0;         // the schedule's period; windows end at full days
constexpr double kWindow = 10000.0;      // a window lasts 10,000 s
constexpr double kHorizon = 7.0 * kDay;  // the 7-day horizon of Tables 7-8
constexpr std::uint64_t kSeed = 7;

double window_start(int k) {
  return k * kDay - kWindow;
}
double window_end(int k) {
  return k * kDay;
}

SmallBodyEnv make_env(const std::vector<std::string>& overrides = {}) {
  return SmallBodyEnv(policy::load_small_body_setup("", overrides),
                      shield::Shield::embedded("small_body"), {true});
}

std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// ======================================================================== the options' values

TEST(SmallBodyEvalOutage, AnOutageSpecIsStationStartDuration) {
  const sim::DsnOutage madrid = policy::parse_small_body_outage("Madrid:100:50.5");
  EXPECT_EQ(madrid.stations, sim::small_body::station_bit(sim::small_body::DsnStationId::madrid));
  EXPECT_EQ(madrid.start_s, 100.0);
  EXPECT_EQ(madrid.end_s, 150.5);
  EXPECT_EQ(policy::parse_small_body_outage("ALL:0:1").stations, sim::small_body::all_dsn_stations);
  EXPECT_EQ(policy::parse_small_body_outage("canberra:1e3:2e3").end_s, 3000.0);

  const auto message = [](const std::string& spec) {
    return config_error([&spec] { policy::parse_small_body_outage(spec); });
  };
  EXPECT_EQ(message("boulder:0:10"),
            "--outage boulder:0:10: station 'boulder' is not one of: canberra, goldstone, madrid, "
            "all");
  EXPECT_EQ(message("madrid:x:10"), "--outage madrid:x:10: START_S 'x': expected sim seconds >= 0");
  EXPECT_EQ(message("madrid:-1:10"),
            "--outage madrid:-1:10: START_S '-1': expected sim seconds >= 0");
  EXPECT_EQ(message("madrid:0:0"), "--outage madrid:0:0: DURATION_S '0': expected sim seconds > 0");
  for (const std::string bad : {"madrid:0:nan", "madrid:0:inf", "madrid:0:10s", "madrid:0: 10"})
    EXPECT_NE(message(bad).find("DURATION_S"), std::string::npos) << bad;
  for (const std::string bad : {"madrid:10", "madrid:0:10:5", "", "madrid"})
    EXPECT_EQ(message(bad), "--outage " + bad +
                                ": expected STATION:START_S:DURATION_S (sim seconds), e.g. "
                                "all:249200:10000");
}

TEST(SmallBodyEvalOutage, RemoveWindowIsAnOutageOfAllStationsOverExactlyThatWindow) {
  const SmallBodyEnv env = make_env();
  const sim::small_body::DsnSchedule schedule(env.scenario().dsn_schedule);
  ASSERT_EQ(schedule.windows().size(), 32u);  // the authors' 32 days
  for (const int n : {1, 3, 32}) {
    const sim::DsnOutage o = policy::small_body_window_outage(schedule, n);
    EXPECT_EQ(o.stations, sim::small_body::all_dsn_stations);
    EXPECT_DOUBLE_EQ(o.start_s, window_start(n)) << n;
    EXPECT_DOUBLE_EQ(o.end_s, window_end(n)) << n;
  }
  for (const int n : {0, -1, 33})
    EXPECT_EQ(config_error([&] { policy::small_body_window_outage(schedule, n); }),
              "--remove-window " + std::to_string(n) +
                  ": expected 1..32 (the windows of the scenario's DSN schedule)");
  EXPECT_EQ(policy::small_body_station_names(sim::small_body::all_dsn_stations), "all");
  EXPECT_EQ(policy::small_body_station_names(0), "none");
  EXPECT_EQ(policy::small_body_station_names(
                sim::small_body::station_bit(sim::small_body::DsnStationId::canberra) |
                sim::small_body::station_bit(sim::small_body::DsnStationId::madrid)),
            "canberra+madrid");
}

// ======================================================================== Sec. IV.D, Fig. 12

const SmallBodyWindowMetrics& window(const policy::SmallBodyEpisodeMetrics& m, int k) {
  return m.downlink_windows.at(static_cast<std::size_t>(k - 1));
}

TEST(SmallBodyEvalOutage, RemovingTheThirdWindowStopsItsDownlinkLosesNothingAndWindowFourResumes) {
  SmallBodyEnv env = make_env();
  auto baseline = policy::make_small_body_baseline_policy();
  const sim::DsnOutage third = policy::small_body_window_outage(
      sim::small_body::DsnSchedule(env.scenario().dsn_schedule), 3);

  // Nominal first (no outage): the baseline downlinks in every window of the week.
  const policy::SmallBodyEvalResult nominal = policy::evaluate_small_body(env, *baseline, 1, kSeed);
  EXPECT_TRUE(nominal.outages.empty());
  const policy::SmallBodyEpisodeMetrics& n = nominal.episodes.at(0);
  ASSERT_FALSE(n.failed);
  // One entry per window that starts before the 7-day horizon: k = 1..7.
  ASSERT_EQ(n.downlink_windows.size(), 7u);
  for (int k = 1; k <= 7; ++k) {
    const SmallBodyWindowMetrics& w = window(n, k);
    EXPECT_EQ(w.window, k);
    EXPECT_DOUBLE_EQ(w.start_s, window_start(k));
    EXPECT_DOUBLE_EQ(w.end_s, window_end(k));
    // Canberra never rises in the first week's windows (ground_component_test's direct check).
    EXPECT_EQ(w.stations, sim::small_body::all_dsn_stations &
                              ~sim::small_body::station_bit(sim::small_body::DsnStationId::canberra));
    EXPECT_TRUE(w.reached && w.completed) << k;
    // The bracketing boundaries: at most one step (≤ 4000 s) outside the window.
    EXPECT_LE(w.before_s, w.start_s);
    EXPECT_GT(w.before_s, w.start_s - 4000.0);
    EXPECT_GE(w.after_s, w.end_s);
    EXPECT_LT(w.after_s, w.end_s + 4000.0);
  }
  EXPECT_GT(window(n, 3).downlinked_bits, 0);
  EXPECT_GT(window(n, 3).downlink_decisions, 0);
  EXPECT_LT(window(n, 3).stored_bits_after, window(n, 3).stored_bits_before);

  // The drill, over two episodes (the outage survives reset).
  const policy::SmallBodyEvalResult drill =
      policy::evaluate_small_body(env, *baseline, 2, kSeed, std::span(&third, 1));
  ASSERT_EQ(drill.outages.size(), 1u);
  for (const auto& m : drill.episodes) {
    ASSERT_EQ(m.downlink_windows.size(), 7u);
    EXPECT_FALSE(m.failed) << m.seed;  // no buffer overflow (or anything else)
    EXPECT_LT(m.max_buffer_fraction, 1.0);
    const SmallBodyWindowMetrics& w3 = window(m, 3);
    EXPECT_EQ(w3.stations, 0);  // removed
    EXPECT_TRUE(w3.reached && w3.completed);
    EXPECT_EQ(w3.downlinked_bits, 0) << m.seed;
    EXPECT_EQ(w3.downlink_decisions, 0);  // the indicator is 0: the baseline does not try
    EXPECT_GE(w3.stored_bits_after, w3.stored_bits_before) << m.seed;  // nothing lost
    EXPECT_GT(w3.stored_bits_before, 0);
    // Downlink resumes in window 4 and carries what window 3 could not.
    EXPECT_EQ(window(m, 4).stations, window(n, 4).stations);
    EXPECT_GT(window(m, 4).downlinked_bits, 0) << m.seed;
    EXPECT_GE(window(m, 4).stored_bits_before, w3.stored_bits_after);
  }
  // The same seed flies the same steps until the outage: windows 1-2 and the buffer when window
  // 3 opens are the nominal run's (the baseline reads the indicator only inside a window).
  const policy::SmallBodyEpisodeMetrics& d = drill.episodes.at(0);
  for (int k = 1; k <= 2; ++k) {
    EXPECT_EQ(window(d, k).downlinked_bits, window(n, k).downlinked_bits);
    EXPECT_EQ(window(d, k).stored_bits_after, window(n, k).stored_bits_after);
  }
  EXPECT_EQ(window(d, 3).before_s, window(n, 3).before_s);
  EXPECT_EQ(window(d, 3).stored_bits_before, window(n, 3).stored_bits_before);
  EXPECT_GT(window(d, 4).downlinked_bits, window(n, 4).downlinked_bits);

  // Boundary by boundary (the outage is still set on env): the buffer never drops inside the
  // removed window, and every bit downlinked in the episode went down in some window's steps.
  baseline->begin_episode(kSeed);
  env.reset(kSeed);
  std::array<double, sim::small_body::small_body_action_count> storage{};
  const std::span<double> preference(storage.data(), static_cast<std::size_t>(env.action_count()));
  std::int64_t total_downlinked = 0;
  int boundaries_in_third = 0;
  while (!env.done()) {
    const double t0 = env.sim().time_s();
    const std::int64_t stored0 = env.sim().telemetry().stored_bits;
    if (t0 >= window_start(3) && t0 < window_end(3)) {
      ++boundaries_in_third;
      EXPECT_EQ(env.sim().telemetry().ground_station_indicator, 0.0) << t0;
    }
    env.step(baseline->act(env, preference), preference);
    const sim::SmallBodyTelemetry& tm = env.sim().telemetry();
    total_downlinked += tm.downlinked_bits;
    if (tm.downlinked_bits > 0) {
      bool in_a_window = false;
      for (int k = 1; k <= 7; ++k)
        in_a_window |= k != 3 && t0 < window_end(k) && env.sim().time_s() > window_start(k);
      EXPECT_TRUE(in_a_window) << t0;
    }
    if (env.sim().time_s() > window_start(3) && t0 < window_end(3)) {
      EXPECT_GE(tm.stored_bits, stored0) << t0;
    }
  }
  EXPECT_EQ(boundaries_in_third, window(d, 3).decisions);
  std::int64_t in_windows = 0;
  for (const auto& w : d.downlink_windows) in_windows += w.downlinked_bits;
  EXPECT_EQ(in_windows, total_downlinked);

  // The JSON reports the outage flown and the windows.
  const nlohmann::json j = nlohmann::json::parse(policy::small_body_eval_json(drill));
  ASSERT_EQ(j["outages"].size(), 1u);
  EXPECT_EQ(j["outages"][0]["stations"],
            nlohmann::json::array({"canberra", "goldstone", "madrid"}));
  EXPECT_EQ(j["outages"][0]["start_s"], window_start(3));
  EXPECT_EQ(j["outages"][0]["end_s"], window_end(3));
  EXPECT_TRUE(j.contains("downlink_windows_definition"));
  const nlohmann::json& w3 = j["episodes"][0]["downlink_windows"][2];
  EXPECT_EQ(w3["window"], 3);
  EXPECT_TRUE(w3["stations"].empty());
  EXPECT_EQ(w3["downlinked_bits"], 0);
  EXPECT_FALSE(j.contains("navigation_by_covariance"));  // 12 actions
  const std::string summary = policy::format_small_body_summary(drill);
  EXPECT_NE(summary.find("DSN outages (every episode): all [249200 s, 259200 s)"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("downlink windows"), std::string::npos);
}

// Downlink availability sees the sky (dsn.hpp StationPasses). In the first week Canberra never
// rises during a window; an outage of Goldstone and Madrid over window 5 leaves it only Canberra:
// the window is dropped (no link, indicator 0) instead of "available" through a station below its
// horizon, and the baseline, which downlinks on the indicator, does not try. With Goldstone alone
// out, Madrid serves window 5 until it sets; after that the indicator is below 1 and no bit goes
// down, so no downlink decision lands after the set for nothing.
TEST(SmallBodyEvalOutage, AWindowLeftToAStationBelowItsHorizonIsNotAvailable) {
  SmallBodyEnv env = make_env();
  auto baseline = policy::make_small_body_baseline_policy();
  namespace sb = sim::small_body;
  const sb::StationMask goldstone = sb::station_bit(sb::DsnStationId::goldstone);
  const sb::StationMask madrid = sb::station_bit(sb::DsnStationId::madrid);
  const sim::DsnOutage two{static_cast<sb::StationMask>(goldstone | madrid), window_start(5),
                           window_end(5)};
  const policy::SmallBodyEvalResult r =
      policy::evaluate_small_body(env, *baseline, 1, kSeed, std::span(&two, 1));
  const policy::SmallBodyEpisodeMetrics& m = r.episodes.at(0);
  ASSERT_FALSE(m.failed);
  const SmallBodyWindowMetrics& w5 = window(m, 5);
  EXPECT_EQ(w5.stations, 0);
  EXPECT_TRUE(w5.reached && w5.completed);
  EXPECT_EQ(w5.downlinked_bits, 0);
  EXPECT_EQ(w5.downlink_decisions, 0);
  EXPECT_GT(window(m, 6).downlinked_bits, 0);

  // Goldstone alone: Madrid's link time in window 5 is all the window gives.
  const sim::DsnOutage one{goldstone, window_start(5), window_end(5)};
  env.set_outages(std::span(&one, 1));
  baseline->begin_episode(kSeed);
  env.reset(kSeed);
  std::array<double, sb::small_body_action_count> storage{};
  const std::span<double> preference(storage.data(), static_cast<std::size_t>(env.action_count()));
  const double madrid_link_s = env.sim().schedule().link_time_s(window_start(5), window_end(5));
  EXPECT_GT(madrid_link_s, 1000.0);
  EXPECT_LT(madrid_link_s, 9000.0);
  double link_in_5 = 0.0;
  while (!env.done()) {
    const double t0 = env.sim().time_s();
    const double indicator = env.sim().telemetry().ground_station_indicator;
    if (t0 >= window_start(5) && t0 < window_end(5)) {
      EXPECT_EQ(indicator == 1.0, env.sim().schedule().link_available(t0)) << t0;
    }
    env.step(baseline->act(env, preference), preference);
    if (t0 >= window_start(5) - 4000.0 && t0 < window_end(5))
      link_in_5 += env.sim().telemetry().link_time_s;
  }
  EXPECT_LE(link_in_5, madrid_link_s + 1e-6);
}

// ======================================================================== Sec. IV.F, Fig. 16

TEST(SmallBodyEvalCovariance, TheBinsAreTheDecadesOfTheNormOfDiagP) {
  using policy::small_body_covariance_bin;
  EXPECT_EQ(policy::small_body_covariance_bin_count, 7);
  EXPECT_EQ(small_body_covariance_bin(0.0), 0);
  EXPECT_EQ(small_body_covariance_bin(std::nextafter(0.1, 0.0)), 0);
  EXPECT_EQ(small_body_covariance_bin(0.1), 1);
  EXPECT_EQ(small_body_covariance_bin(std::nextafter(1.0, 0.0)), 1);
  EXPECT_EQ(small_body_covariance_bin(1.0), 2);
  EXPECT_EQ(small_body_covariance_bin(std::nextafter(10.0, 0.0)), 2);
  EXPECT_EQ(small_body_covariance_bin(10.0), 3);  // Fig. 16's 10^1 <= ||diag P|| < 10^2
  EXPECT_EQ(small_body_covariance_bin(std::nextafter(100.0, 0.0)), 3);
  EXPECT_EQ(small_body_covariance_bin(100.0), 4);
  EXPECT_EQ(small_body_covariance_bin(1e3), 5);
  EXPECT_EQ(small_body_covariance_bin(std::nextafter(1e4, 0.0)), 5);
  EXPECT_EQ(small_body_covariance_bin(1e4), 6);
  EXPECT_EQ(small_body_covariance_bin(1e30), 6);
  EXPECT_EQ(small_body_covariance_bin(std::numeric_limits<double>::infinity()), 6);
  EXPECT_EQ(small_body_covariance_bin(std::numeric_limits<double>::quiet_NaN()), -1);
  EXPECT_EQ(small_body_covariance_bin(-1.0), -1);
  EXPECT_EQ(policy::small_body_covariance_bin_label(0), "< 1e-1");
  EXPECT_EQ(policy::small_body_covariance_bin_label(3), "[1e1, 1e2)");
  EXPECT_EQ(policy::small_body_covariance_bin_label(6), ">= 1e4");
  // Sec. II.E's initial P (U[±5 m], U[±0.01 m/s]: variances 25/3 m², 1e-4/3 m²/s²) is in the
  // panel of Fig. 16 with the lowest covariance.
  EXPECT_EQ(small_body_covariance_bin(nav::initial_covariance().diagonal().norm()), 3);
}

TEST(SmallBodyEvalCovariance, TheAccumulatorBinsEachDecisionByTheNormItWasGiven) {
  sim::SmallBodyTelemetry initial;
  policy::SmallBodyMetricsAccumulator acc(1, 4, 3, initial);
  acc.track_covariance_bins();
  const std::vector<double> p1 = {0.5, 0.25, 0.25}, p2 = {0.1, 0.1, 0.8};
  acc.add_decision(2, p1, 20.0);
  acc.add_decision(0, p2, 50.0);
  acc.add_decision(1, p2, 5e4);
  acc.add_decision(1, p2, std::numeric_limits<double>::quiet_NaN());  // not binned
  const policy::SmallBodyEpisodeMetrics m = acc.finish(0);
  ASSERT_EQ(m.covariance_bins.size(), 7u);
  EXPECT_EQ(m.covariance_bins[3].steps, 2);
  EXPECT_EQ(m.covariance_bins[3].requested, (std::vector<long>{1, 0, 1}));
  EXPECT_EQ(m.covariance_bins[6].steps, 1);
  const std::vector<double> mean = policy::mean_probabilities(m.covariance_bins[3]);
  const std::vector<double> expected = {0.3, 0.175, 0.525};  // (p1 + p2) / 2
  ASSERT_EQ(mean.size(), 3u);
  for (std::size_t a = 0; a < 3; ++a) EXPECT_NEAR(mean[a], expected[a], 1e-15) << a;
  EXPECT_TRUE(policy::mean_probabilities(m.covariance_bins[0]).empty());
}

/// A small network for the POMDP with the navigation action (13 actions), orthogonal init with
/// the actor's output layer scaled up so that its distribution moves with the observation.
std::string write_random_navigation_policy(const SmallBodyEnv& env, const std::string& path) {
  policy::PolicyFile f;
  f.scenario = "small_body";
  for (const auto name : env.observation_names()) f.observation_names.emplace_back(name);
  const auto n = static_cast<Eigen::Index>(f.observation_names.size());
  f.normalization.mean = Eigen::VectorXd::Zero(n);
  f.normalization.var = Eigen::VectorXd::Ones(n);
  f.action_names = policy::small_body_action_names(true);
  policy::NetworkSpec spec;
  spec.observation_size = static_cast<int>(n);
  spec.action_size = static_cast<int>(f.action_names.size());
  spec.head = policy::ActionHead::categorical;
  spec.hidden = {16};
  const policy::ActorCritic net(spec);
  f.network = net.make_parameters();
  sim::Random rng(11);
  net.initialize(f.network, rng);
  f.network.actor *= 100.0;
  // The output layer's biases are the last 13 parameters: favour the navigation update a little
  // so that the estimate (and the episode) lasts.
  f.network.actor[f.network.actor.size() - spec.action_size +
                  static_cast<int>(SmallBodyAction::navigation_update)] += 2.0;
  f.code_version = "test";
  policy::save_policy_file(f, path);
  return path;
}

TEST(SmallBodyEvalCovariance, ANetworkPolicysMeanProbabilitiesPerBinSumToOne) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("small_body_eval_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  SmallBodyEnv env = make_env({"mdp.observation=ekf", "mdp.navigation_action=true"});
  ASSERT_EQ(env.action_count(), 13);
  ASSERT_TRUE(policy::small_body_tracks_covariance_bins(env));
  const std::string path = write_random_navigation_policy(env, (dir / "nav.yaml").string());
  auto network = policy::make_small_body_network_policy(path, env, /*deterministic=*/false);
  ASSERT_TRUE(network->preference_is_probability());

  const policy::SmallBodyEvalResult r = policy::evaluate_small_body(env, *network, 2, kSeed);
  EXPECT_TRUE(r.covariance_bins);
  EXPECT_TRUE(r.probabilities);
  const policy::SmallBodyEpisodeMetrics& m = r.episodes.at(0);
  const std::vector<policy::SmallBodyCovarianceBin> bins = policy::pooled_covariance_bins(r);
  ASSERT_EQ(bins.size(), 7u);
  long steps = 0;
  for (const auto& b : bins) {
    steps += b.steps;
    EXPECT_EQ(std::accumulate(b.requested.begin(), b.requested.end(), 0L), b.steps);
    if (b.steps == 0) continue;
    const std::vector<double> mean = policy::mean_probabilities(b);
    ASSERT_EQ(mean.size(), 13u);
    EXPECT_NEAR(std::accumulate(mean.begin(), mean.end(), 0.0), 1.0, 1e-12);
    for (const double p : mean) EXPECT_TRUE(p >= 0.0 && p <= 1.0);
  }
  EXPECT_EQ(steps, m.steps + r.episodes.at(1).steps);  // every decision is binned
  EXPECT_GT(m.navigation_updates, 0);

  // Replayed (the policy's generator is seeded per episode): each decision falls in the bin of
  // the covariance the policy acted on, before its step.
  std::vector<long> replay(7, 0);
  network->begin_episode(kSeed);
  env.reset(kSeed);
  std::array<double, sim::small_body::small_body_action_count> storage{};
  const std::span<double> preference(storage.data(), 13);
  while (!env.done()) {
    ++replay.at(static_cast<std::size_t>(
        policy::small_body_covariance_bin(env.ekf().covariance().diagonal().norm())));
    env.step(network->act(env, preference), preference);
  }
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(replay[i], m.covariance_bins[i].steps) << i;
  EXPECT_EQ(env.trajectory_hash(), m.trajectory_hash);

  // The JSON carries the full vectors; the summary the navigation update block.
  const nlohmann::json j = nlohmann::json::parse(policy::small_body_eval_json(r));
  ASSERT_TRUE(j.contains("navigation_by_covariance"));
  const nlohmann::json& jb = j["navigation_by_covariance"]["bins"];
  ASSERT_EQ(jb.size(), 7u);
  EXPECT_EQ(jb[3]["bin"], "[1e1, 1e2)");
  EXPECT_EQ(jb[3]["lower"], 10.0);
  EXPECT_EQ(jb[3]["upper"], 100.0);
  EXPECT_TRUE(jb[6]["upper"].is_null());
  for (const auto& b : jb)
    if (b["steps"].get<long>() > 0) {
      EXPECT_EQ(b["mean_probabilities"].size(), 13u);
      EXPECT_TRUE(b["mean_probabilities"].contains("navigation_update"));
    }
  EXPECT_NE(
      policy::format_small_body_summary(r).find("navigation update probability by ||diag P||"),
      std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SmallBodyEvalCovariance, NoBinsForTwelveActionsAndNoProbabilitiesForTheBaseline) {
  // The shipped policy (truth observation, 12 actions): its distribution is reported per window
  // (Fig. 12b/d), not by ||diag P||.
  SmallBodyEnv env = make_env();
  auto shipped = policy::make_small_body_network_policy(
      std::string(CORVUS_SOURCE_DIR) + "/policy/trained/small_body.yaml", env);
  const policy::SmallBodyEvalResult r = policy::evaluate_small_body(env, *shipped, 1, kSeed);
  EXPECT_FALSE(r.covariance_bins);
  EXPECT_TRUE(r.probabilities);
  EXPECT_TRUE(r.episodes.at(0).covariance_bins.empty());
  EXPECT_TRUE(policy::pooled_covariance_bins(r).empty());
  const nlohmann::json j = nlohmann::json::parse(policy::small_body_eval_json(r));
  EXPECT_FALSE(j.contains("navigation_by_covariance"));
  EXPECT_EQ(policy::format_small_body_summary(r).find("||diag P||"), std::string::npos);
  for (const auto& w : r.episodes.at(0).downlink_windows) {
    if (w.decisions == 0) continue;
    ASSERT_EQ(w.probability_sum.size(), 12u);
    EXPECT_NEAR(std::accumulate(w.probability_sum.begin(), w.probability_sum.end(), 0.0),
                w.decisions, 1e-9);
  }

  // The baseline with the navigation action: counts by bin, no probabilities.
  SmallBodyEnv nav_env = make_env({"mdp.observation=ekf", "mdp.navigation_action=true"});
  auto baseline = policy::make_small_body_baseline_policy();
  const policy::SmallBodyEvalResult b = policy::evaluate_small_body(nav_env, *baseline, 1, kSeed);
  EXPECT_TRUE(b.covariance_bins);
  EXPECT_FALSE(b.probabilities);
  long steps = 0;
  for (const auto& bin : policy::pooled_covariance_bins(b)) {
    steps += bin.steps;
    EXPECT_TRUE(bin.probability_sum.empty());
    EXPECT_TRUE(policy::mean_probabilities(bin).empty());
  }
  EXPECT_EQ(steps, b.episodes.at(0).steps);
  const nlohmann::json jb = nlohmann::json::parse(policy::small_body_eval_json(b));
  for (const auto& bin : jb["navigation_by_covariance"]["bins"])
    EXPECT_FALSE(bin.contains("mean_probabilities"));
}

}  // namespace
}  // namespace corvus
