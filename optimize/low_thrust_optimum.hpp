// The deterministic optimum of the low_thrust transcription (seed paper 002, eqs 7-14): the N
// impulses that maximise the final mass subject to eq. 8's bound on each impulse and the terminal
// constraint |r_f − r_d| / |r_d| ≤ tol, |v_f − v_d| / |v_d| ≤ tol, with the final impulse of
// eq. 11 as the MDP applies it. Solved by NLopt's SLSQP (sequential quadratic programming with a
// dense quasi-Newton Hessian; central-difference derivatives of the same Sims-Flanagan functions
// the simulator steps). The
// paper compares its π_unp against an indirect method's 599.98 kg; this is the optimum of the
// problem the policy is trained on, so the policy's gap to it is what training left on the table.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/low_thrust/sims_flanagan.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace corvus::optimize {

struct LowThrustOptimumOptions {
  double terminal_tolerance = 1e-3;  ///< tol on both relative terminal errors (> 0)
  int max_evaluations = 20000;          ///< of the objective with its derivatives
  double objective_tolerance = 1e-14;  ///< relative change of m_f at which SLSQP stops
  double constraint_tolerance = 1e-10; ///< on each constraint g ≤ 1
};

/// The optimum, replayed through the simulator's own unperturbed step (sim::LowThrustSim).
struct LowThrustOptimum {
  bool converged = false;
  std::string status;                   ///< how SLSQP ended
  int evaluations = 0;                  ///< of the objective with its derivatives
  double final_mass = 0.0;              ///< m_f (non-dimensional: × m̄ for kg)
  sim::low_thrust::TerminalError error; ///< the relative terminal errors of the replay
  std::vector<Eigen::Vector3d> impulses;  ///< ΔV_0 … ΔV_{N−1} (non-dimensional)
  std::vector<double> max_impulses;       ///< ΔV_max,k of eq. 8 at each m_k of the replay
  Eigen::Vector3d final_impulse = Eigen::Vector3d::Zero();  ///< ΔV_N of eq. 11
  double worst_bound_ratio = 0.0;       ///< max_k |ΔV_k| / ΔV_max,k (≤ 1 when eq. 8 holds)
  std::uint64_t trajectory_hash = 0;    ///< of the replay, as `corvus eval` hashes a run
};

/// Solves the scenario's transcription with the unperturbed model whatever its environment.
/// Throws std::invalid_argument for a tolerance that is not finite and positive or an evaluation
/// limit below 1.
LowThrustOptimum optimize_low_thrust(const sim::LowThrustScenario& scenario,
                                     const LowThrustOptimumOptions& options);

}  // namespace corvus::optimize
