// The small_body policies trained by the paper's own protocol (seed paper 001: no shield in
// training or evaluation, a failure ends the episode with reward -F; policy/configs/
// small_body_paper*.yaml and small_body_navigation_paper.yaml), flown as the paper flies them, on
// 100 held-out seven-day episodes (seeds 5000..5099, none of them a training seed), with at most
// one failure in 100 per column (issue 15):
//   - Table 7: the truth-trained policy on the truth, on the noisy measurement (the controller with
//     the 1-sigma dead band) and on the EKF estimate, at or above the 0.93 / 0.90 / 0.90,
//     which are above the paper's 0.91 / 0.88 / 0.86;
//   - Table 8: the navigation-mode policy at or above the paper's 0.91 (the 0.93 is not
//     met: 0.922, docs/small_body.md "The paper's protocol").
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "nodes/shield/shield.hpp"
#include "policy/env/small_body_env.hpp"
#include "policy/env/small_body_setup.hpp"
#include "policy/eval/small_body_eval.hpp"
#include "tests/support/episode_statistics.hpp"

namespace corvus {
namespace {

const std::string kSource = CORVUS_SOURCE_DIR;
constexpr int kEpisodes = 100;
constexpr std::uint64_t kFirstSeed = 5000;

policy::SmallBodyEvalResult fly_unshielded(const std::string& file,
                                           const std::vector<std::string>& sets) {
  const policy::SmallBodySetup setup = policy::load_small_body_setup("", sets);
  policy::SmallBodyEnv env(setup, shield::Shield::embedded("small_body"),
                           policy::SmallBodyEnvOptions{.shield_enabled = false});
  auto p = policy::make_small_body_network_policy(kSource + "/policy/trained/" + file, env);
  return policy::evaluate_small_body(env, *p, kEpisodes, kFirstSeed);
}

double mean_reward(const policy::SmallBodyEvalResult& r) {
  return test::mean_over_episodes(r, [](const auto& e) { return e.episode_return; });
}

void expect_column(const policy::SmallBodyEvalResult& r, double at_least) {
  ASSERT_EQ(r.episodes.size(), static_cast<std::size_t>(kEpisodes));
  for (const auto& e : r.episodes)
    for (const int n : e.overrides_by_rule) EXPECT_EQ(n, 0) << "the shield is off";
  EXPECT_GE(mean_reward(r), at_least);
  EXPECT_LE(test::failed_episodes(r), 1);
}

TEST(TrainedSmallBodyPaperPolicy, Table7TruthWithoutShield) {
  expect_column(fly_unshielded("small_body_paper.yaml", {"mdp.observation=truth"}), 0.93);
}

TEST(TrainedSmallBodyPaperPolicy, Table7NoisyWithoutShield) {
  expect_column(fly_unshielded("small_body_paper.yaml", {"mdp.observation=noisy"}), 0.90);
}

TEST(TrainedSmallBodyPaperPolicy, Table7EkfEstimateWithoutShield) {
  expect_column(fly_unshielded("small_body_paper.yaml", {"mdp.observation=ekf_estimate"}), 0.90);
}

TEST(TrainedSmallBodyPaperPolicy, Table8NavigationWithoutShield) {
  expect_column(fly_unshielded("small_body_navigation_paper.yaml",
                               {"mdp.observation=ekf", "mdp.navigation_action=true"}),
                0.91);
}

}  // namespace
}  // namespace corvus
