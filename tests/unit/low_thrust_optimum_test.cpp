// corvus optimize's solution of the low_thrust transcription against independent references: a
// target reached by coasting (the optimum spends nothing, m_f = m0 exactly), the paper's own
// π_unp as a feasible point of the same transcription (600.23 kg at Δr_f/r_d = 0.999 ‰ and
// Δv_f = 0, Table 5 of 002: the optimum can be no lighter), Tsiolkovsky's equation over the
// replayed impulses, and eq. 8 and the terminal constraint checked on the simulator's replay.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "optimize/low_thrust_optimum.hpp"
#include "sim/orbit/kepler.hpp"
#include "sim/scenarios/low_thrust_scenario.hpp"

namespace {

using namespace corvus;

sim::LowThrustScenario scenario(const std::vector<std::string>& overrides = {}) {
  return sim::load_low_thrust_scenario("", overrides);
}

TEST(LowThrustOptimum, ATargetOnTheCoastCostsNothing) {
  sim::LowThrustScenario s = scenario();
  const sim::CartesianState end =
      sim::kepler_coast({s.earth_position, s.earth_velocity}, s.transfer_time, 1.0).state;
  s.mars_position = end.position_m;
  s.mars_velocity = end.velocity_m_s;
  const optimize::LowThrustOptimum r = optimize::optimize_low_thrust(s, {});
  ASSERT_TRUE(r.converged) << r.status;
  // |ΔV| has no derivative at 0, where this optimum sits, so SLSQP ends a hair from it: within
  // 10 g of m0 and 0.3 m/s per segment (the admissible impulse is 377 m/s).
  EXPECT_NEAR(r.final_mass, 1.0, 1e-5);
  for (const auto& dv : r.impulses) EXPECT_LT(dv.norm(), 1e-5);
}

TEST(LowThrustOptimum, ThePapersTransferIsNoLighterThanThePapersPolicy) {
  const sim::LowThrustScenario s = scenario();
  optimize::LowThrustOptimumOptions o;
  o.terminal_tolerance = 1e-3;
  const optimize::LowThrustOptimum r = optimize::optimize_low_thrust(s, o);
  ASSERT_TRUE(r.converged) << r.status;
  // π_unp of Table 5 flies this transcription within the tolerance at 600.23 kg: an optimum
  // must carry at least that much.
  EXPECT_GE(r.final_mass * s.units.mass_kg, 600.23);
  // The replay through the simulator: eq. 8 at every segment, both terminal errors within tol.
  EXPECT_LE(r.worst_bound_ratio, 1.0 + 1e-8);
  EXPECT_LE(r.error.position, 1e-3 * (1.0 + 1e-6));
  EXPECT_LE(r.error.velocity, 1e-3 * (1.0 + 1e-6));
  // Tsiolkovsky over the whole transfer: m_f = m0 exp(−Σ|ΔV| / u_eq).
  double total = r.final_impulse.norm();
  for (const auto& dv : r.impulses) total += dv.norm();
  EXPECT_NEAR(r.final_mass, std::exp(-total / s.exhaust_velocity), 1e-12);
  ASSERT_EQ(r.impulses.size(), 40U);
  ASSERT_EQ(r.max_impulses.size(), 40U);
  // ΔV_max,0 at m0 is eq. 8 by hand: 0.5 N / 1000 kg · 348.79 d / 40 = 376.6932 m/s.
  EXPECT_NEAR(r.max_impulses[0] * s.units.velocity_km_s * 1e3, 376.6932, 1e-3);
}

TEST(LowThrustOptimum, ATighterToleranceCostsPropellant) {
  const sim::LowThrustScenario s = scenario();
  optimize::LowThrustOptimumOptions loose;
  loose.terminal_tolerance = 1e-3;
  optimize::LowThrustOptimumOptions tight;
  tight.terminal_tolerance = 1e-6;
  const optimize::LowThrustOptimum a = optimize::optimize_low_thrust(s, loose);
  const optimize::LowThrustOptimum b = optimize::optimize_low_thrust(s, tight);
  ASSERT_TRUE(a.converged && b.converged) << a.status << " / " << b.status;
  // SLSQP stops on the objective's change; the constraint is then met to 1e-4 of itself (1e-10).
  EXPECT_LE(b.error.position, 1e-6 * (1.0 + 1e-4));
  EXPECT_LE(b.error.velocity, 1e-6 * (1.0 + 1e-4));
  // Every point feasible at 1e-6 is feasible at 1e-3.
  EXPECT_GE(a.final_mass, b.final_mass);
}

TEST(LowThrustOptimum, BadOptionsAreRefused) {
  optimize::LowThrustOptimumOptions o;
  o.terminal_tolerance = std::nan("");
  EXPECT_THROW(optimize::optimize_low_thrust(scenario(), o), std::invalid_argument);
  o.terminal_tolerance = 0.0;
  EXPECT_THROW(optimize::optimize_low_thrust(scenario(), o), std::invalid_argument);
  o = {};
  o.max_evaluations = 0;
  EXPECT_THROW(optimize::optimize_low_thrust(scenario(), o), std::invalid_argument);
}

}  // namespace
