#include "optimize/low_thrust_optimum.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <nlopt.hpp>

#include "sim/scenarios/low_thrust_sim.hpp"

namespace corvus::optimize {
namespace {

namespace lt = sim::low_thrust;

// The variables are x_k = ΔV_k / ΔV_max,0, three per segment, so that eq. 8 reads
// |x_k| m_k ≤ 1 (ΔV_max,k = ΔV_max,0 / m_k) and every variable is O(1).
//
// Constraints, N + 2 of them, each ≤ 1:
//   g_k     = |x_k|² m_k²            (eq. 8), k = 0 … N − 1
//   g_N     = (Δr_f / (|r_d| tol))²  (the position constraint)
//   g_{N+1} = (Δv_f / (|v_d| tol))²  (the velocity constraint, after eq. 11's final impulse)
// Objective: −m_f.
class Transcription {
 public:
  Transcription(const sim::LowThrustScenario& s, double tolerance)
      : s_(s),
        n_(s.segments),
        tolerance_(tolerance),
        unit_impulse_(lt::max_impulse(s.max_thrust, 1.0, s.segment_time())),
        states_(static_cast<std::size_t>(n_) + 1) {}

  int segments() const { return n_; }
  int variables() const { return 3 * n_; }
  int constraints() const { return n_ + 2; }

  /// The objective and every constraint at x, from segment `from` on (states_[from] must hold
  /// the state at the start of segment `from` for this x): writes g[from … N+1].
  double evaluate_from(const double* x, int from, double* g) { return fly(x, from, g, false); }

  /// Recomputes the states along x, then the objective and constraints.
  double evaluate(const double* x, double* g) {
    states_[0] = {s_.earth_position, s_.earth_velocity, 1.0};
    return fly(x, 0, g, true);
  }

  double unit_impulse() const { return unit_impulse_; }

 private:
  // Segments from..N−1 (eq. 8's constraint, then eq. 10), then the terminal rows; `record` keeps
  // each segment's start state for the differences that restart there.
  double fly(const double* x, int from, double* g, bool record) {
    lt::SpacecraftState s = states_[static_cast<std::size_t>(from)];
    for (int k = from; k < n_; ++k) {
      const Eigen::Vector3d xk(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
      g[k] = xk.squaredNorm() * s.mass * s.mass;
      s = lt::impulse_and_coast(s, xk * unit_impulse_, s_.exhaust_velocity, s_.segment_time());
      if (record) states_[static_cast<std::size_t>(k) + 1] = s;
    }
    return terminal(s, g);
  }

  double terminal(const lt::SpacecraftState& s_n, double* g) const {
    const double max_n = lt::max_impulse(s_.max_thrust, s_n.mass, s_.segment_time());
    const lt::Rendezvous r =
        lt::final_impulse(s_n, s_.mars_velocity, max_n, s_.exhaust_velocity);  // eqs 11-14
    const lt::TerminalError e = lt::terminal_error(r.final_state, s_.mars_position,
                                                   s_.mars_velocity);  // eq. 26
    g[n_] = (e.position / tolerance_) * (e.position / tolerance_);
    g[n_ + 1] = (e.velocity / tolerance_) * (e.velocity / tolerance_);
    return -r.final_state.mass;
  }

  const sim::LowThrustScenario& s_;
  const int n_;
  const double tolerance_;
  const double unit_impulse_;
  std::vector<lt::SpacecraftState> states_;
};

// The objective, the constraints and their central-difference derivatives at x, kept for the
// last x asked (SLSQP asks for the objective and the constraints at the same points). A change of
// x_k only changes what follows segment k, so each difference restarts from the stored state at
// segment k: 6 (N − k) coasts per segment, about 5,000 coasts (1 ms) per gradient.
class Derivatives {
 public:
  Derivatives(const sim::LowThrustScenario& s, double tolerance)
      : t_(s, tolerance),
        x_(static_cast<std::size_t>(t_.variables())),
        g_(static_cast<std::size_t>(t_.constraints())),
        grad_(static_cast<std::size_t>(t_.variables())),
        jac_(static_cast<std::size_t>(t_.constraints() * t_.variables())),
        g_plus_(static_cast<std::size_t>(t_.constraints())),
        g_minus_(static_cast<std::size_t>(t_.constraints())),
        x_work_(static_cast<std::size_t>(t_.variables())) {}

  int variables() const { return t_.variables(); }
  int constraints() const { return t_.constraints(); }
  double unit_impulse() const { return t_.unit_impulse(); }
  int evaluations() const { return evaluations_; }

  void at(const double* x) {
    const int n = t_.variables();
    const int m = t_.constraints();
    if (have_ && std::equal(x, x + n, x_.begin())) return;
    ++evaluations_;
    std::copy(x, x + n, x_.begin());
    f_ = t_.evaluate(x, g_.data());
    std::copy(x, x + n, x_work_.begin());
    std::fill(jac_.begin(), jac_.end(), 0.0);
    constexpr double h = 1e-6;  // x is O(1): truncation ~h², rounding ~1e-16 / h
    for (int j = 0; j < n; ++j) {
      const int k = j / 3;
      const auto ju = static_cast<std::size_t>(j);
      x_work_[ju] = x[j] + h;
      const double f_plus = t_.evaluate_from(x_work_.data(), k, g_plus_.data());
      x_work_[ju] = x[j] - h;
      const double f_minus = t_.evaluate_from(x_work_.data(), k, g_minus_.data());
      x_work_[ju] = x[j];
      grad_[ju] = (f_plus - f_minus) / (2.0 * h);
      for (int i = k; i < m; ++i) {
        const auto iu = static_cast<std::size_t>(i);
        jac_[iu * static_cast<std::size_t>(n) + ju] = (g_plus_[iu] - g_minus_[iu]) / (2.0 * h);
      }
    }
    have_ = true;
  }
  double objective() const { return f_; }
  const std::vector<double>& constraints_values() const { return g_; }
  const std::vector<double>& gradient() const { return grad_; }
  const std::vector<double>& jacobian() const { return jac_; }  // row-major m × n

 private:
  Transcription t_;
  std::vector<double> x_;
  bool have_ = false;
  int evaluations_ = 0;
  double f_ = 0.0;
  std::vector<double> g_, grad_, jac_, g_plus_, g_minus_, x_work_;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<Derivatives*>(data);
  d->at(x);
  if (grad != nullptr) std::copy(d->gradient().begin(), d->gradient().begin() + n, grad);
  return d->objective();
}

// NLopt's constraints are c(x) ≤ 0: g(x) − 1.
void constraints(unsigned m, double* c, unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<Derivatives*>(data);
  d->at(x);
  for (unsigned i = 0; i < m; ++i) c[i] = d->constraints_values()[i] - 1.0;
  if (grad != nullptr)
    std::copy(d->jacobian().begin(), d->jacobian().begin() + std::size_t{m} * n, grad);
}

std::string status_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stop value reached";
    case nlopt::FTOL_REACHED: return "converged (objective tolerance)";
    case nlopt::XTOL_REACHED: return "converged (step tolerance)";
    case nlopt::MAXEVAL_REACHED: return "evaluation limit reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    case nlopt::FAILURE: return "failure";
    case nlopt::INVALID_ARGS: return "invalid arguments";
    case nlopt::OUT_OF_MEMORY: return "out of memory";
    case nlopt::ROUNDOFF_LIMITED: return "roundoff limited";
    case nlopt::FORCED_STOP: return "forced stop";
    default: return "NLopt result " + std::to_string(static_cast<int>(r));
  }
}

}  // namespace

LowThrustOptimum optimize_low_thrust(const sim::LowThrustScenario& scenario_in,
                                     const LowThrustOptimumOptions& options) {
  if (!std::isfinite(options.terminal_tolerance) || options.terminal_tolerance <= 0.0)
    throw std::invalid_argument("optimize: the terminal tolerance must be finite and positive");
  if (options.max_evaluations < 1)
    throw std::invalid_argument("optimize: the evaluation limit must be at least 1");
  sim::LowThrustScenario scenario = scenario_in;
  scenario.environment = sim::LowThrustEnvironment::unperturbed;
  const int n = scenario.segments;

  // The start: half the admissible impulse along the velocity of the coast from Earth, a point
  // that meets eq. 8 everywhere and misses Mars, from which SLSQP reaches the rendezvous.
  std::vector<double> start(static_cast<std::size_t>(3 * n), 0.0);
  {
    lt::SpacecraftState s{scenario.earth_position, scenario.earth_velocity, 1.0};
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d u = 0.5 * s.velocity.normalized();
      for (int i = 0; i < 3; ++i) start[static_cast<std::size_t>(3 * k + i)] = u[i];
      s = lt::impulse_and_coast(s, Eigen::Vector3d::Zero(), scenario.exhaust_velocity,
                                scenario.segment_time());
    }
  }

  Derivatives d(scenario, options.terminal_tolerance);
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(d.variables()));
  // |x_k| m_k ≤ 1 and m_k ≥ m_f > 0.3 for any transfer worth flying: |x| ≤ 1 / 0.3.
  opt.set_lower_bounds(std::vector<double>(static_cast<std::size_t>(d.variables()), -3.4));
  opt.set_upper_bounds(std::vector<double>(static_cast<std::size_t>(d.variables()), 3.4));
  opt.set_min_objective(objective, &d);
  opt.add_inequality_mconstraint(
      constraints, &d,
      std::vector<double>(static_cast<std::size_t>(d.constraints()), options.constraint_tolerance));
  opt.set_ftol_rel(options.objective_tolerance);
  opt.set_xtol_rel(1e-12);
  opt.set_maxeval(options.max_evaluations);
  std::vector<double> x = std::move(start);
  double f = 0.0;
  nlopt::result result = nlopt::FAILURE;
  LowThrustOptimum out;
  try {
    result = opt.optimize(x, f);
    out.status = status_name(result);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;
    out.status = status_name(result);
  } catch (const std::runtime_error& e) {
    out.status = std::string("failure: ") + e.what();
  }
  out.converged = result == nlopt::FTOL_REACHED || result == nlopt::XTOL_REACHED ||
                  result == nlopt::SUCCESS || result == nlopt::ROUNDOFF_LIMITED;
  out.evaluations = d.evaluations();

  // The replay: the impulses flown through the simulator's own unperturbed step.
  sim::LowThrustSim sim(scenario);
  sim.reset(0);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d dv =
        Eigen::Vector3d(x[static_cast<std::size_t>(3 * k)], x[static_cast<std::size_t>(3 * k + 1)],
                        x[static_cast<std::size_t>(3 * k + 2)]) *
        d.unit_impulse();
    const double max_k = sim.telemetry().max_impulse;
    out.impulses.push_back(dv);
    out.max_impulses.push_back(max_k);
    out.worst_bound_ratio = std::max(out.worst_bound_ratio, dv.norm() / max_k);
    sim.advance(dv);
  }
  const sim::LowThrustStepRecord& last = sim.last_step();
  out.final_impulse = last.rendezvous.delta_v;
  out.final_mass = last.rendezvous.final_state.mass;
  out.error = lt::terminal_error(last.rendezvous.final_state, scenario.mars_position,
                                 scenario.mars_velocity);
  out.trajectory_hash = sim.trajectory_hash();
  return out;
}

}  // namespace corvus::optimize
