// Evaluation of policies on the low_thrust environment (seed paper 002, Tables 5-6): per episode
// the final mass, the relative terminal errors, success (both below 1e-3), the return J, eq. 25's
// summed violation and the impulse of every segment (Fig. 3); the JSON is also the sim node's
// mission summary.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "policy/env/low_thrust_env.hpp"
#include "policy/parallel/communicator.hpp"

namespace corvus::policy {

/// A policy flown by eval: the normalised action of eq. 9 from the observation of eq. 15.
class LowThrustPolicy {
 public:
  virtual ~LowThrustPolicy() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode(std::uint64_t /*seed*/) {}
  virtual std::array<double, 3> act(std::span<const double, low_thrust_observation_size> o) = 0;
};

/// A policy file's Gaussian head, deterministic (the mean) as the paper's Table 5 flies it, or
/// sampled from the episode's own stream.
std::unique_ptr<LowThrustPolicy> make_low_thrust_network_policy(const std::string& path,
                                                                bool deterministic);
/// No impulse at all (the yardstick of a policy that learnt nothing: the final impulse alone).
std::unique_ptr<LowThrustPolicy> make_low_thrust_coast_policy();

struct LowThrustEpisodeMetrics {
  std::uint64_t seed = 0;
  double episode_return = 0.0;  ///< J: the sum of eq. 23
  int steps = 0;
  double final_mass_kg = 0.0;
  double position_error = 0.0;  ///< |r_f − r_d| / |r_d|
  double velocity_error = 0.0;  ///< |v_f − v_d| / |v_d|
  bool success = false;
  double impulse_violation = 0.0;  ///< Σ e_u (eq. 25), non-dimensional
  int shield_overrides = 0;
  int missed_thrust_steps = 0;
  int missed_thrust_start = -1;     ///< k̂, the first missed segment (−1: none; Fig. 5)
  std::vector<double> impulse_m_s;  ///< |u_k| of each segment, then |ΔV_N|
  std::vector<std::array<double, 3>> delta_v_m_s;  ///< u_k of each segment, then ΔV_N (Fig. 2)
  std::vector<std::array<double, 3>> position_au;  ///< r_0 … r_N in r̄ (Figs 2, 4)
  std::uint64_t trajectory_hash = 0;
};

/// Accumulates one episode's metrics step by step (eval and the sim node's mission summary).
class LowThrustMetricsAccumulator {
 public:
  LowThrustMetricsAccumulator(std::uint64_t seed, const sim::LowThrustScenario& scenario);
  void add(const sim::LowThrustStepInfo& info);
  LowThrustEpisodeMetrics finish(std::uint64_t trajectory_hash) const;

 private:
  LowThrustEpisodeMetrics m_;
  double velocity_m_s_;
  double mass_kg_;
};

/// The deterministic optimum of the same transcription (`corvus optimize`), against which eval
/// states a policy's optimality gap.
struct LowThrustOptimumReference {
  double final_mass_kg = 0.0;
  double terminal_tolerance = 0.0;
  std::string solver;
};

struct LowThrustEvalResult {
  std::string policy;
  std::string environment;
  bool shield_enabled = false;
  double success_tolerance = 1e-3;  ///< the scenario's, on both relative errors
  double initial_mass_kg = 0.0;     ///< m0
  std::vector<LowThrustEpisodeMetrics> episodes;
  std::optional<LowThrustOptimumReference> optimum;  ///< unperturbed runs of a policy file
  /// The thruster faults injected (/fault/thruster), as the sim took them.
  std::vector<sim::low_thrust::InjectedMissedThrust> faults;
};

/// Runs `episodes` episodes with seeds seed, seed+1, ..., split over the ranks of `comm` (every
/// rank returns all episodes in order). `on_episode` (if set) is called after each episode this
/// rank flies, with (done, total) of its own share (parallel::run_shared).
LowThrustEvalResult evaluate_low_thrust(
    LowThrustEnv& env, LowThrustPolicy& policy, int episodes, std::uint64_t seed,
    parallel::Communicator& comm = parallel::single_process(),
    const std::function<void(int done, int total)>& on_episode = {});

std::string low_thrust_eval_json(const LowThrustEvalResult& result);
std::string format_low_thrust_summary(const LowThrustEvalResult& result);

}  // namespace corvus::policy
