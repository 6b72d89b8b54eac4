// The shipped earth_imaging policy (policy/trained/earth_imaging.yaml) loads, matches the
// environment it flies, and keeps the results docs/policy_earth_imaging.md reports on unseen
// seeds: no failures with the shield, and a return well above the random policy's.
#include <gtest/gtest.h>

#include <string>

#include "policy/eval/earth_imaging_eval.hpp"
#include "policy/eval/network_policy.hpp"
#include "sim/scenarios/earth_imaging_scenario.hpp"
#include "tests/support/episode_statistics.hpp"

namespace corvus {
namespace {

const std::string shipped = std::string(CORVUS_SOURCE_DIR) + "/policy/trained/earth_imaging.yaml";

policy::EarthImagingEvalResult evaluate(policy::EarthImagingPolicy& pi, bool shield,
                                        const std::string& site = "boulder") {
  policy::EarthImagingEnv env(sim::load_earth_imaging_scenario("", {"site=" + site}),
                              shield::Shield::embedded("earth_imaging"), {shield});
  return policy::evaluate_earth_imaging(env, pi, 30, 3000000);
}

double mean_fsm_match(const policy::EarthImagingEvalResult& r) {
  return test::mean_over_episodes(r, [](const auto& e) { return e.fsm_match_fraction; });
}

double mean_return(const policy::EarthImagingEvalResult& r) {
  return test::mean_over_episodes(r, [](const auto& e) { return e.episode_return; });
}

int failures(const policy::EarthImagingEvalResult& r) {
  return test::failed_episodes(r);
}

TEST(TrainedEarthImagingPolicy, FliesSafelyAndBeatsRandom) {
  const auto trained = policy::make_earth_imaging_network_policy(shipped);
  const auto random = policy::make_random_policy();
  const auto t = evaluate(*trained, true);
  const auto r = evaluate(*random, true);
  EXPECT_EQ(failures(t), 0);
  EXPECT_GT(mean_fsm_match(t), 0.8);  // random: about 0.46
  EXPECT_GT(mean_return(t), mean_return(r) + 0.3);
}

// 000 Secs VI.C-D: the same network, not retrained, images the Indian Ocean target and a lunar
// target as it does Boulder. The measure: FSM match within 10 % of Boulder's, no failures.
TEST(TrainedEarthImagingPolicy, GeneralisesToTheIndianOceanAndTheMoonWithoutRetraining) {
  const auto trained = policy::make_earth_imaging_network_policy(shipped);
  const auto boulder = evaluate(*trained, true, "boulder");
  const double boulder_match = mean_fsm_match(boulder);
  for (const char* site : {"indian_ocean", "lunar"}) {
    const auto r = evaluate(*trained, true, site);
    EXPECT_EQ(failures(r), 0) << site;
    EXPECT_GE(mean_fsm_match(r), 0.9 * boulder_match) << site;
  }
}

}  // namespace
}  // namespace corvus
