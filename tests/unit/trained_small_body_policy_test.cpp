// The shipped small_body policies (policy/trained/small_body*.yaml) load, match the environment
// they fly, and keep the results docs/small_body.md reports against the paper's (seed paper 001):
//   - Table 7: the truth-trained policy over the same 20 seven-day episodes (seeds 1000..1019),
//     reward at or above the paper's 0.91 on the truth, its 0.88 on the noisy measurement (with a
//     ΔV near the truth's) and its 0.86 on the EKF estimate, with no failure;
//   - Table 8: the navigation-mode policy over the same 20 episodes inside the paper's 0.91 ± 0.02,
//     with no failure;
//   - Sec. IV.F / Fig. 16: the navigation-mode policy's probability of the navigation update grows
//     with ||diag P|| (seeds 1001..1005).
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

policy::SmallBodyEvalResult evaluate(const std::string& file, const std::vector<std::string>& sets,
                                     int episodes, std::uint64_t seed) {
  const policy::SmallBodySetup setup = policy::load_small_body_setup("", sets);
  policy::SmallBodyEnv env(setup, shield::Shield::embedded("small_body"), {});
  auto p = policy::make_small_body_network_policy(kSource + "/policy/trained/" + file, env);
  return policy::evaluate_small_body(env, *p, episodes, seed);
}

double mean_reward(const policy::SmallBodyEvalResult& r) {
  return test::mean_over_episodes(r, [](const auto& e) { return e.episode_return; });
}

double mean_delta_v(const policy::SmallBodyEvalResult& r) {
  return test::mean_over_episodes(r, [](const auto& e) { return e.delta_v_m_s; });
}

int failures(const policy::SmallBodyEvalResult& r) {
  return test::failed_episodes(r);
}

TEST(TrainedSmallBodyPolicy, Table7MeetsThePaperOnTruthAndEkf) {
  const policy::SmallBodyEvalResult truth = evaluate("small_body.yaml", {}, 20, 1000);
  EXPECT_GE(mean_reward(truth), 0.91);  // paper Table 7, nominal: 0.91 ± 0.02
  EXPECT_EQ(failures(truth), 0);
  const policy::SmallBodyEvalResult ekf =
      evaluate("small_body.yaml", {"mdp.observation=ekf_estimate"}, 20, 1000);
  EXPECT_GE(mean_reward(ekf), 0.86);  // paper Table 7, EKF: 0.86 ± 0.05
  EXPECT_EQ(failures(ekf), 0);
  // The simpleNav column: the measurement with the controller's dead band. The paper's ΔV is the
  // truth's (9.5 against 9.4 m/s): the dead band keeps the controller off the noise.
  const policy::SmallBodyEvalResult noisy =
      evaluate("small_body.yaml", {"mdp.observation=noisy"}, 20, 1000);
  EXPECT_GE(mean_reward(noisy), 0.88);  // paper Table 7, SimpleNav: 0.88 ± 0.04
  EXPECT_EQ(failures(noisy), 0);
  EXPECT_LT(mean_delta_v(noisy), 1.25 * mean_delta_v(truth));
}

TEST(TrainedSmallBodyPolicy, Table8IsInsideThePapersBandWithoutFailure) {
  const policy::SmallBodyEvalResult r =
      evaluate("small_body_navigation.yaml", {"mdp.observation=ekf", "mdp.navigation_action=true"},
               20, 1000);
  EXPECT_GE(mean_reward(r), 0.89);  // paper Table 8: 0.91 ± 0.02
  EXPECT_EQ(failures(r), 0);
}

TEST(TrainedSmallBodyPolicy, NavigationUpdateGrowsWithTheCovariance) {
  const policy::SmallBodyEvalResult r = evaluate(
      "small_body_navigation.yaml", {"mdp.observation=ekf", "mdp.navigation_action=true"}, 5, 1001);
  ASSERT_TRUE(r.covariance_bins);
  const std::vector<policy::SmallBodyCovarianceBin> bins = policy::pooled_covariance_bins(r);
  // P(action 12) in the decades 10^1, 10^2 and 10^3 of ||diag P|| (Fig. 16's panels start at the
  // first); each needs decisions to be a mean.
  std::vector<double> p_nav;
  for (const double lower : {1e1, 1e2, 1e3}) {
    const int b = policy::small_body_covariance_bin(lower);
    ASSERT_GE(b, 0);
    ASSERT_GT(bins[b].steps, 10) << "bin " << lower;
    const std::vector<double> mean = policy::mean_probabilities(bins[b]);
    ASSERT_EQ(mean.size(), 13u);
    p_nav.push_back(mean[12]);
  }
  EXPECT_LT(p_nav[0], 0.05);  // the least likely action where P is smallest (Fig. 16a)
  EXPECT_LT(p_nav[0], p_nav[1]);
  EXPECT_LT(p_nav[1], p_nav[2]);
  EXPECT_GT(p_nav[2], 0.5);  // the most likely one in the largest bin (the paper: ≈ 0.55)
}

}  // namespace
}  // namespace corvus
