// Safety shield (nodes/shield): the solved earth_imaging spec against Table I of seed paper 000,
// classification and post-posed overrides (Alshiekh et al. 2018), value iteration against a
// hand-computed game (Baier & Katoen Ch. 10), and every refused spec.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "nodes/shield/safety_game.hpp"
#include "nodes/shield/safety_spec.hpp"
#include "nodes/shield/shield.hpp"
#include "sim/config/yaml_config.hpp"

#include "nodes/corvus/allocation_counter.hpp"

namespace corvus::shield {
namespace {

// The message must contain `part`; on failure, shows the whole message.
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

std::uint32_t bits(std::initializer_list<int> actions) {
  std::uint32_t m = 0;
  for (const int a : actions) m |= 1u << a;
  return m;
}

// ---- earth_imaging: the solved shield equals Table I's intended actions ------------------------

class EarthImagingShield : public ::testing::Test {
 protected:
  const Shield shield = Shield::embedded("earth_imaging");
  const int image_a = shield.action_index("image_a");
  const int image_b = shield.action_index("image_b");
  const int charge = shield.action_index("charge");
  const int dump = shield.action_index("momentum_dump");
  const int i_charge = shield.telemetry_index("charge_fraction");
  const int i_wheel = shield.telemetry_index("max_wheel_speed_fraction");
  const int i_wheel_norm = shield.telemetry_index("wheel_speed_norm_fraction");
  const int i_rate = shield.telemetry_index("body_rate_rad_s");

  // Nominal values with one of them replaced.
  Telemetry telemetry(double charge_fraction, double wheel_fraction, double rate_rad_s) const {
    Telemetry t = shield.make_telemetry();
    t.values[i_charge] = charge_fraction;
    t.values[i_wheel] = wheel_fraction;  // one wheel spinning: its speed is also the norm
    t.values[i_wheel_norm] = wheel_fraction;
    t.set(i_rate, rate_rad_s);
    return t;
  }
};

TEST_F(EarthImagingShield, DeclaresTheScenarioInterface) {
  EXPECT_EQ(shield.spec().name, "earth_imaging");
  ASSERT_EQ(shield.action_count(), 4);
  // Same order as executive::ImagingMode (000 Sec. III: a0..a3).
  EXPECT_EQ(image_a, 0);
  EXPECT_EQ(image_b, 1);
  EXPECT_EQ(charge, 2);
  EXPECT_EQ(dump, 3);
  EXPECT_EQ(shield.telemetry_count(), 4);
  EXPECT_THROW(shield.telemetry_index("battery_soc"), std::invalid_argument);
  EXPECT_THROW(shield.action_index("slew"), std::invalid_argument);
  ASSERT_EQ(shield.state_count(), 5);
  EXPECT_EQ(shield.state_name(shield.failure_state()), "failure");
  EXPECT_EQ(shield.state_name(shield.safe_state()), "safe");
  EXPECT_EQ(shield.game().horizon_steps(), 90);
}

TEST_F(EarthImagingShield, SolvedAllowedSetsAreTableI) {
  // Table I: low power -> charge; saturated wheel -> momentum dump; tumble -> the modes that
  // damp the rate without the imaging load; safe -> everything.
  EXPECT_EQ(shield.allowed_mask(shield.state_index("low_power")), bits({charge}));
  EXPECT_EQ(shield.allowed_mask(shield.state_index("saturated_wheel")), bits({dump}));
  EXPECT_EQ(shield.allowed_mask(shield.state_index("tumble")), bits({charge, dump}));
  EXPECT_EQ(shield.allowed_mask(shield.state_index("safe")),
            bits({image_a, image_b, charge, dump}));
  // Absorbing failure: every action ties at probability 1.
  EXPECT_EQ(shield.allowed_mask(shield.failure_state()), bits({0, 1, 2, 3}));
}

TEST_F(EarthImagingShield, SolvedValuesFollowFromTheModel) {
  const SafetyGame& g = shield.game();
  // Every non-failure state has a zero-risk recovery mode, so P_min = 0 exactly there and
  // Q_N(s, a) is the direct failure probability T(failure | s, a) of the spec.
  for (const char* s : {"safe", "low_power", "saturated_wheel", "tumble"})
    EXPECT_EQ(g.failure_probability(shield.state_index(s)), 0.0) << s;
  EXPECT_EQ(g.failure_probability(shield.failure_state()), 1.0);
  const int low = shield.state_index("low_power");
  EXPECT_NEAR(g.action_risk(low, image_a), 0.05, 1e-12);
  EXPECT_NEAR(g.action_risk(low, image_b), 0.05, 1e-12);
  EXPECT_NEAR(g.action_risk(low, dump), 0.03, 1e-12);
  EXPECT_EQ(g.action_risk(low, charge), 0.0);
  const int sat = shield.state_index("saturated_wheel");
  EXPECT_NEAR(g.action_risk(sat, charge), 0.05, 1e-12);
  EXPECT_EQ(g.action_risk(sat, dump), 0.0);
  const int tumble = shield.state_index("tumble");
  EXPECT_NEAR(g.action_risk(tumble, image_a), 0.02, 1e-12);
  EXPECT_EQ(g.action_risk(tumble, charge), 0.0);
  EXPECT_EQ(g.action_risk(tumble, dump), 0.0);
  for (int a = 0; a < 4; ++a) EXPECT_EQ(g.action_risk(shield.safe_state(), a), 0.0);
  EXPECT_TRUE(Contains(shield.describe(), "low_power: 0 |"));
}

TEST_F(EarthImagingShield, ClassifiesTableIBoundaries) {
  const int safe = shield.state_index("safe");
  EXPECT_EQ(shield.classify(telemetry(0.80, 0.30, 0.001)), safe);
  EXPECT_EQ(shield.classify(telemetry(0.15, 0.30, 0.001)), shield.state_index("low_power"));
  EXPECT_EQ(shield.classify(telemetry(0.80, 0.75, 0.001)), shield.state_index("saturated_wheel"));
  EXPECT_EQ(shield.classify(telemetry(0.80, 0.30, 0.02)), shield.state_index("tumble"));
  // Table I's boundaries are strict: p < 20 %, Omega > 0.7, rate > 0.01.
  EXPECT_EQ(shield.classify(telemetry(0.20, 0.70, 0.01)), safe);
  // Failure: an empty battery or a wheel at its limit.
  EXPECT_EQ(shield.classify(telemetry(0.0, 0.30, 0.001)), shield.failure_state());
  EXPECT_EQ(shield.classify(telemetry(0.80, 1.0, 0.001)), shield.failure_state());
  // First match wins: low power outranks a saturated wheel and a tumble.
  EXPECT_EQ(shield.classify(telemetry(0.15, 0.75, 0.02)), shield.state_index("low_power"));
  EXPECT_EQ(shield.classify(telemetry(0.80, 0.75, 0.02)), shield.state_index("saturated_wheel"));
  // Three wheels at 0.5 Omega_max each: no single wheel is above 0.7, but their norm
  // (sqrt(3) x 0.5 = 0.87) is, and a slew can put all of it on one wheel: saturated.
  Telemetry spread = telemetry(0.80, 0.5, 0.001);
  spread.values[i_wheel_norm] = std::sqrt(3.0) * 0.5;
  EXPECT_EQ(shield.classify(spread), shield.state_index("saturated_wheel"));
  // A reading that is not a number is never nominal.
  EXPECT_NE(shield.classify(telemetry(0.80, 0.30, std::nan(""))), safe);
  EXPECT_NE(shield.classify(shield.make_telemetry()), safe);  // nothing filled in
  // Telemetry of the wrong size is refused.
  Telemetry wrong;
  wrong.count = 2;
  EXPECT_THROW(shield.classify(wrong), std::invalid_argument);
  EXPECT_THROW(telemetry(0.5, 0.5, 0.0).set(4, 1.0), std::out_of_range);
}

TEST_F(EarthImagingShield, OverridesLowPowerToCharge) {
  const std::array<double, 4> pref{0.7, 0.2, 0.04, 0.06};  // the agent wants image A, then B
  const Shield::Decision d = shield.filter(image_a, pref, telemetry(0.15, 0.30, 0.001));
  EXPECT_EQ(d.state, shield.state_index("low_power"));
  EXPECT_EQ(d.requested, image_a);
  EXPECT_EQ(d.action, charge);
  EXPECT_TRUE(d.overridden);
}

TEST_F(EarthImagingShield, OverridesSaturatedWheelToMomentumDump) {
  const std::array<double, 4> pref{0.1, 0.1, 0.7, 0.1};  // charge ranked first, but not allowed
  const Shield::Decision d = shield.filter(charge, pref, telemetry(0.80, 0.75, 0.001));
  EXPECT_EQ(d.state, shield.state_index("saturated_wheel"));
  EXPECT_EQ(d.action, dump);
  EXPECT_TRUE(d.overridden);
}

TEST_F(EarthImagingShield, TumbleOverrideFollowsTheAgentsRanking) {
  const Telemetry t = telemetry(0.80, 0.30, 0.02);
  // Two actions are allowed; the agent's ranking among them decides.
  const std::array<double, 4> prefers_dump{0.5, 0.3, 0.05, 0.15};
  const Shield::Decision d1 = shield.filter(image_b, prefers_dump, t);
  EXPECT_EQ(d1.state, shield.state_index("tumble"));
  EXPECT_EQ(d1.action, dump);
  EXPECT_TRUE(d1.overridden);
  const std::array<double, 4> prefers_charge{0.5, 0.3, 0.15, 0.05};
  EXPECT_EQ(shield.filter(image_b, prefers_charge, t).action, charge);
  // Ties go to the lower index; no ranking at all means the lowest allowed index.
  const std::array<double, 4> tie{0.4, 0.4, 0.1, 0.1};
  EXPECT_EQ(shield.filter(image_a, tie, t).action, charge);
  EXPECT_EQ(shield.filter(image_a, {}, t).action, charge);
  // NaN ranks lowest.
  const std::array<double, 4> nan_charge{0.5, 0.3, std::nan(""), 0.01};
  EXPECT_EQ(shield.filter(image_a, nan_charge, t).action, dump);
  // An allowed request in the unsafe state is kept.
  const Shield::Decision kept = shield.filter(dump, prefers_charge, t);
  EXPECT_EQ(kept.action, dump);
  EXPECT_FALSE(kept.overridden);
}

TEST_F(EarthImagingShield, SafeRequestInSafeStateIsUntouched) {
  const std::array<double, 4> pref{0.1, 0.6, 0.2, 0.1};
  for (int a = 0; a < 4; ++a) {
    const Shield::Decision d = shield.filter(a, pref, telemetry(0.80, 0.30, 0.001));
    EXPECT_EQ(d.state, shield.safe_state());
    EXPECT_EQ(d.action, a);
    EXPECT_EQ(d.requested, a);
    EXPECT_FALSE(d.overridden);
  }
}

TEST_F(EarthImagingShield, RefusesBadFilterArguments) {
  const Telemetry t = telemetry(0.80, 0.30, 0.001);
  const std::array<double, 3> short_pref{0.1, 0.2, 0.3};
  EXPECT_THROW(shield.filter(4, {}, t), std::out_of_range);
  EXPECT_THROW(shield.filter(-1, {}, t), std::out_of_range);
  EXPECT_THROW(shield.filter(0, short_pref, t), std::invalid_argument);
  EXPECT_THROW(shield.allowed_mask(5), std::out_of_range);
}

TEST_F(EarthImagingShield, MaskingModeMatchesFilter) {
  // Preemptive shielding: the agent sees the allowed set first and can only pick from it; every
  // pick from the mask passes filter() untouched and every pick outside it is overridden.
  const std::array<Telemetry, 4> cases{telemetry(0.80, 0.30, 0.001), telemetry(0.15, 0.30, 0.001),
                                       telemetry(0.80, 0.75, 0.001), telemetry(0.80, 0.30, 0.02)};
  for (const Telemetry& t : cases) {
    const int s = shield.classify(t);
    const std::uint32_t mask = shield.allowed_mask(s);
    EXPECT_NE(mask, 0u);
    for (int a = 0; a < 4; ++a) {
      EXPECT_EQ(shield.allowed(s, a), ((mask >> a) & 1u) != 0);
      const Shield::Decision d = shield.filter_in_state(a, {}, s);
      EXPECT_EQ(d.overridden, !shield.allowed(s, a)) << shield.state_name(s) << " " << a;
      EXPECT_TRUE((mask >> d.action) & 1u);
    }
  }
}

TEST_F(EarthImagingShield, OverrideLogCountsPerRule) {
  OverrideLog log(shield);
  const Telemetry low = telemetry(0.15, 0.30, 0.001);
  const Telemetry safe = telemetry(0.80, 0.30, 0.001);
  log.record(shield.filter(image_a, {}, low));  // overridden
  log.record(shield.filter(charge, {}, low));   // kept
  log.record(shield.filter(image_a, {}, safe));
  const int lp = shield.state_index("low_power");
  EXPECT_EQ(log.decisions(), 3u);
  EXPECT_EQ(log.overrides(), 1u);
  EXPECT_EQ(log.decisions_in(lp), 2u);
  EXPECT_EQ(log.overrides_in(lp), 1u);
  EXPECT_EQ(log.overrides_in(shield.safe_state()), 0u);
  EXPECT_TRUE(Contains(log.summary(shield), "low_power: 1 of 2 decisions overridden"));
  OverrideLog other(shield);
  other.record(shield.filter(image_b, {}, low));
  log.merge(other);
  EXPECT_EQ(log.overrides_in(lp), 2u);
  log.reset();
  EXPECT_EQ(log.decisions(), 0u);
  EXPECT_THROW(log.overrides_in(7), std::out_of_range);
}

TEST_F(EarthImagingShield, PerStepFunctionsDoNotAllocate) {
  const std::array<Telemetry, 4> cases{telemetry(0.80, 0.30, 0.001), telemetry(0.15, 0.30, 0.001),
                                       telemetry(0.80, 0.75, 0.001), telemetry(0.80, 0.30, 0.02)};
  const std::array<double, 4> pref{0.4, 0.3, 0.2, 0.1};
  OverrideLog log(shield);
  long checksum = 0;
  const std::uint64_t before = corvus::heap_allocation_count();
  for (int i = 0; i < 1000; ++i) {
    Telemetry t = cases[i % 4];
    t.values[i_charge] += 1e-6;  // per-step fill by index
    const int state = shield.classify(t);
    checksum += static_cast<long>(shield.allowed_mask(state));
    const Shield::Decision d = shield.filter(i % 4, pref, t);
    log.record(d);
    checksum += d.action;
  }
  EXPECT_EQ(corvus::heap_allocation_count() - before, 0u);
  EXPECT_GT(checksum, 0);
  EXPECT_EQ(log.decisions(), 1000u);
}

TEST(ShieldEmbedded, UnknownSpecIsRefused) {
  try {
    Shield::embedded("lunar_mapping");
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(Contains(e.what(), "embedded:lunar_mapping.yaml"));
  }
  EXPECT_NO_THROW(Shield::embedded("earth_imaging.yaml"));
}

// ---- value iteration against a hand-computed game ---------------------------------------------

// Three states (failure, risky, safe), two actions (stay, fix):
//   safe:  stay -> {safe 0.9, risky 0.1}             fix -> {safe 1.0}
//   risky: stay -> {risky 0.5, failure 0.5}          fix -> {safe 0.6, risky 0.2, failure 0.2}
// By hand, with P_0 = (failure 1, risky 0, safe 0):
//   n = 1: Q(risky,stay) = 0.5*0 + 0.5*1 = 0.5      Q(risky,fix) = 0.6*0 + 0.2*0 + 0.2 = 0.2
//          Q(safe,stay)  = 0.9*0 + 0.1*0 = 0        Q(safe,fix)  = 0
//          P_1 = (1, 0.2, 0)
//   n = 2: Q(risky,stay) = 0.5*0.2 + 0.5 = 0.6      Q(risky,fix) = 0.2*0.2 + 0.2 = 0.24
//          Q(safe,stay)  = 0.1*0.2 = 0.02           Q(safe,fix)  = 0
//          P_2 = (1, 0.24, 0)
//   n = 3: Q(risky,stay) = 0.5*0.24 + 0.5 = 0.62    Q(risky,fix) = 0.2*0.24 + 0.2 = 0.248
//          Q(safe,stay)  = 0.1*0.24 = 0.024         Q(safe,fix)  = 0
//          P_3 = (1, 0.248, 0)
// So with N = 1 the safe state allows both actions (one step of `stay` cannot fail), while with
// N >= 2 it allows only `fix`: staying risks entering `risky`, which can fail later.
constexpr const char* kHandSpec = R"(safety_spec: hand_example
version: 1
telemetry: [level]
actions: [stay, fix]
predicates:
  empty: {variable: level, op: "<=", threshold: 0.0}
  low: {variable: level, op: "<", threshold: 0.5}
states:
  - {name: failure, when: [empty]}
  - {name: risky, when: [low]}
  - {name: safe}
initial: [safe]
transitions:
  safe:
    stay: {safe: 0.9, risky: 0.1}
    fix: {safe: 1.0}
  risky:
    stay: {risky: 0.5, failure: 0.5}
    fix: {safe: 0.6, risky: 0.2, failure: 0.2}
game: {objective: "G !failure", horizon_steps: 3, tolerance: 1e-9}
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos)
    ADD_FAILURE() << "fixture text not found: " << from;
  else
    text.replace(at, from.size(), to);
  return text;
}

TEST(SafetyGameHand, ThreeStepsMatchHandComputation) {
  const Shield s = Shield::from_spec_text(kHandSpec, "hand.yaml");
  const int failure = s.state_index("failure");
  const int risky = s.state_index("risky");
  const int safe = s.state_index("safe");
  const int stay = s.action_index("stay");
  const int fix = s.action_index("fix");
  const SafetyGame& g = s.game();
  EXPECT_NEAR(g.action_risk(risky, stay), 0.62, 1e-12);
  EXPECT_NEAR(g.action_risk(risky, fix), 0.248, 1e-12);
  EXPECT_NEAR(g.action_risk(safe, stay), 0.024, 1e-12);
  EXPECT_EQ(g.action_risk(safe, fix), 0.0);
  EXPECT_NEAR(g.failure_probability(risky), 0.248, 1e-12);
  EXPECT_EQ(g.failure_probability(safe), 0.0);
  EXPECT_EQ(g.failure_probability(failure), 1.0);
  EXPECT_EQ(s.allowed_mask(safe), bits({fix}));
  EXPECT_EQ(s.allowed_mask(risky), bits({fix}));
}

TEST(SafetyGameHand, HorizonOneAndTwo) {
  const Shield one = Shield::from_spec_text(
      replaced(kHandSpec, "horizon_steps: 3", "horizon_steps: 1"), "hand1.yaml");
  const int safe = one.state_index("safe");
  const int risky = one.state_index("risky");
  EXPECT_NEAR(one.game().action_risk(risky, 0), 0.5, 1e-12);
  EXPECT_NEAR(one.game().action_risk(risky, 1), 0.2, 1e-12);
  EXPECT_EQ(one.game().action_risk(safe, 0), 0.0);
  EXPECT_EQ(one.allowed_mask(safe), bits({0, 1}));

  const Shield two = Shield::from_spec_text(
      replaced(kHandSpec, "horizon_steps: 3", "horizon_steps: 2"), "hand2.yaml");
  EXPECT_NEAR(two.game().action_risk(risky, 0), 0.6, 1e-12);
  EXPECT_NEAR(two.game().action_risk(risky, 1), 0.24, 1e-12);
  EXPECT_NEAR(two.game().action_risk(safe, 0), 0.02, 1e-12);
  EXPECT_NEAR(two.game().failure_probability(risky), 0.24, 1e-12);
  EXPECT_EQ(two.allowed_mask(safe), bits({1}));
}

TEST(SafetyGameHand, ToleranceWidensTheAllowedSet) {
  // Q_3(risky, stay) - Q_3(risky, fix) = 0.372: within a 0.4 tolerance both are "equally safe".
  const Shield loose = Shield::from_spec_text(
      replaced(kHandSpec, "tolerance: 1e-9", "tolerance: 0.4"), "loose.yaml");
  EXPECT_EQ(loose.allowed_mask(loose.state_index("risky")), bits({0, 1}));
}

TEST(SafetyGameHand, SolverOnAnExplicitMdp) {
  AbstractMdp mdp(3, 2, 0);  // 0 failure, 1 risky, 2 safe
  mdp.set_probability(2, 0, 2, 0.9);
  mdp.set_probability(2, 0, 1, 0.1);
  mdp.set_probability(2, 1, 2, 1.0);
  mdp.set_probability(1, 0, 1, 0.5);
  mdp.set_probability(1, 0, 0, 0.5);
  mdp.set_probability(1, 1, 2, 0.6);
  mdp.set_probability(1, 1, 1, 0.2);
  mdp.set_probability(1, 1, 0, 0.2);
  const SafetyGame g = SafetyGame::solve(mdp, 3, 1e-9);
  EXPECT_NEAR(g.failure_probability(1), 0.248, 1e-12);
  EXPECT_NEAR(g.action_risk(2, 0), 0.024, 1e-12);
  EXPECT_TRUE(g.has_safe_action(1));
  EXPECT_FALSE(g.has_safe_action(0));
  EXPECT_THROW(mdp.set_probability(0, 0, 1, 0.5), std::invalid_argument);  // s_f is absorbing
  EXPECT_THROW(mdp.set_probability(1, 2, 1, 0.5), std::out_of_range);
  EXPECT_THROW(SafetyGame::solve(mdp, 0, 1e-9), std::invalid_argument);
}

// ---- refused specs: every error names the file and the key path
// ----------------------------------

// The hand spec plus predicates that the faulty variants below use (unused predicates are fine),
// so each variant differs from a valid spec by one fault.
std::string bad_base() {
  return replaced(kHandSpec, "  low: {variable: level, op: \"<\", threshold: 0.5}\n",
                  "  low: {variable: level, op: \"<\", threshold: 0.5}\n"
                  "  mid: {variable: level, op: \"<\", threshold: 0.8}\n"
                  "  high: {variable: level, op: \">\", threshold: 0.7}\n"
                  "  lower: {variable: level, op: \"<\", threshold: 0.3}\n");
}

struct Edit {
  std::string from;
  std::string to;
};

struct BadSpec {
  const char* what;
  std::vector<Edit> edits;
  std::string expected;  // the message must contain "bad.yaml: " + this
};

void PrintTo(const BadSpec& b, std::ostream* os) {
  *os << b.what;
}

std::string apply(const std::vector<Edit>& edits) {
  std::string text = bad_base();
  for (const Edit& e : edits) text = replaced(text, e.from, e.to);
  return text;
}

TEST(RefusedSpecBase, IsValid) {
  EXPECT_NO_THROW(Shield::from_spec_text(bad_base(), "bad.yaml"));
  // Within the +-1e-9 sum tolerance is accepted.
  EXPECT_NO_THROW(Shield::from_spec_text(replaced(bad_base(), "stay: {safe: 0.9, risky: 0.1}",
                                                  "stay: {safe: 0.9, risky: 0.1000000001}"),
                                         "bad.yaml"));
}

class RefusedSpec : public ::testing::TestWithParam<BadSpec> {};

TEST_P(RefusedSpec, NamesFileAndKey) {
  const BadSpec& b = GetParam();
  const std::string text = apply(b.edits);
  try {
    Shield::from_spec_text(text, "bad.yaml");
    FAIL() << b.what << ": the spec was accepted";
  } catch (const config::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(Contains(msg, "bad.yaml: " + b.expected)) << b.what;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

const std::string kRisky = "  - {name: risky, when: [low]}\n";
const std::string kSafeStay = "    stay: {safe: 0.9, risky: 0.1}\n";
const std::string kTransitions = "transitions:\n";

INSTANTIATE_TEST_SUITE_P(
    Shield, RefusedSpec,
    ::testing::Values(
        // References.
        BadSpec{"unknown predicate in a state",
                {{"when: [low]", "when: [lo]"}},
                "states[1].when: unknown predicate 'lo'"},
        BadSpec{"unknown telemetry variable",
                {{"low: {variable: level", "low: {variable: lvl"}},
                "predicates.low.variable: unknown telemetry variable 'lvl'"},
        BadSpec{"unknown comparison",
                {{R"(op: "<", threshold: 0.5)", R"(op: "=<", threshold: 0.5)"}},
                "predicates.low.op: '=<' is not one of"},
        BadSpec{"unknown action in transitions",
                {{"    fix: {safe: 1.0}", "    repair: {safe: 1.0}"}},
                "transitions.safe.repair: unknown action 'repair'"},
        BadSpec{"unknown next state",
                {{"fix: {safe: 1.0}", "fix: {saef: 1.0}"}},
                "transitions.safe.fix.saef: unknown next state 'saef'"},
        BadSpec{"unknown distribution key",
                {{"fix: {safe: 1.0}", "fix: {safe: 1.0, p: 0}"}},
                "transitions.safe.fix.p: unknown next state 'p'"},
        BadSpec{"transitions for an unknown state",
                {{kTransitions, kTransitions + "  riksy:\n    any: {safe: 1.0}\n"}},
                "transitions.riksy: unknown state 'riksy'"},
        BadSpec{"objective naming an unknown state",
                {{"G !failure", "G !crash"}},
                "game.objective: unknown state 'crash'"},
        BadSpec{"unknown initial state",
                {{"initial: [safe]", "initial: [home]"}},
                "initial: unknown state 'home'"},
        // Probabilities.
        BadSpec{"negative probability",
                {{"stay: {risky: 0.5, failure: 0.5}", "stay: {risky: -0.5, failure: 1.5}"}},
                "transitions.risky.stay.risky: value -0.5 is outside [0, 1]"},
        BadSpec{"probability above 1",
                {{"stay: {risky: 0.5, failure: 0.5}", "stay: {risky: 0.0, failure: 1.5}"}},
                "transitions.risky.stay.failure: value 1.5 is outside [0, 1]"},
        BadSpec{"probabilities not summing to 1",
                {{"stay: {risky: 0.5, failure: 0.5}", "stay: {risky: 0.5, failure: 0.4}"}},
                "transitions.risky.stay: next-state probabilities sum to 0.9, not 1"},
        BadSpec{"sum off by more than 1e-9",
                {{"stay: {safe: 0.9, risky: 0.1}", "stay: {safe: 0.9, risky: 0.1000001}"}},
                "transitions.safe.stay: next-state probabilities sum to 1.0000001"},
        // States.
        BadSpec{"unreachable state",
                {{kRisky, kRisky + "  - {name: orphan, when: [mid]}\n"},
                 {kTransitions, kTransitions + "  orphan:\n    any: {safe: 1.0}\n"}},
                "states[2].name: state 'orphan' is not reachable from the initial states (safe)"},
        BadSpec{"contradictory state",
                {{kRisky, kRisky + "  - {name: odd, when: [low, high]}\n"}},
                "states[2].when: contradictory state 'odd': predicates 'low' and 'high' cannot "
                "hold together"},
        BadSpec{"state pre-empted by an earlier one",
                {{kRisky, kRisky + "  - {name: lowest, when: [lower]}\n"}},
                "states[2].when: state 'lowest' can never be classified: whenever its predicates "
                "hold, the earlier state 'risky' matches first"},
        BadSpec{"no safe default state",
                {{"  - {name: safe}\n", "  - {name: nominal}\n"}},
                "states: no `safe` default state"},
        BadSpec{"a second state without predicates",
                {{"  - {name: safe}\n", "  - {name: idle}\n  - {name: safe}\n"}},
                "states[2].name: state 'idle' has no predicates"},
        BadSpec{"safe state with predicates",
                {{"  - {name: safe}\n", "  - {name: safe, when: [mid]}\n"}},
                "states[2].when: the default state `safe` takes no predicates"},
        BadSpec{"safe state not last",
                {{"  - {name: safe}\n", "  - {name: safe}\n  - {name: late, when: [mid]}\n"}},
                "states[2].name: the default state `safe` must be last"},
        BadSpec{"both when and when_any",
                {{"{name: risky, when: [low]}", "{name: risky, when: [low], when_any: [low]}"}},
                "states[1].when_any: give either `when`"},
        BadSpec{"state with no safe action",
                {{kRisky, kRisky + "  - {name: doomed, when: [mid]}\n"},
                 {kSafeStay, "    stay: {safe: 0.8, risky: 0.1, doomed: 0.1}\n"},
                 {kTransitions, kTransitions + "  doomed:\n    any: {failure: 1.0}\n"}},
                "transitions.doomed: state 'doomed' has no safe action: every action reaches "
                "'failure' with probability 1 within 3 steps"},
        // Duplicates.
        BadSpec{"duplicate action",
                {{"actions: [stay, fix]", "actions: [stay, fix, stay]"}},
                "actions: duplicate action 'stay'"},
        BadSpec{"duplicate telemetry variable",
                {{"telemetry: [level]", "telemetry: [level, level]"}},
                "telemetry: duplicate telemetry variable 'level'"},
        BadSpec{"duplicate state",
                {{"  - {name: safe}\n", "  - {name: risky, when: [mid]}\n  - {name: safe}\n"}},
                "states[2].name: duplicate state name 'risky' (also states[1])"},
        BadSpec{"duplicate predicate",
                {{"  low: {", "  empty: {variable: level, op: \"<\", threshold: 0.1}\n  low: {"}},
                "predicates.empty: duplicate key 'empty'"},  // the YAML reader's refusal
        BadSpec{"duplicate next state",
                {{"fix: {safe: 1.0}", "fix: {safe: 0.5, safe: 0.5}"}},
                "transitions.safe.fix.safe: duplicate key 'safe'"},
        BadSpec{"duplicate action in transitions",
                {{"    fix: {safe: 1.0}\n", "    fix: {safe: 1.0}\n    fix: {safe: 1.0}\n"}},
                "transitions.safe.fix: duplicate key 'fix'"},
        BadSpec{"duplicate transition entry",
                {{"  risky:\n", "  safe:\n    any: {safe: 1.0}\n  risky:\n"}},
                "transitions.safe: duplicate key 'safe'"},
        BadSpec{"duplicate initial state",
                {{"initial: [safe]", "initial: [safe, safe]"}},
                "initial: 'safe' is listed twice"},
        // Unknown and missing keys.
        BadSpec{
            "unknown root key", {{"version: 1", "version: 1\nhorizon: 3"}}, "horizon: unknown key"},
        BadSpec{"unknown predicate key",
                {{"threshold: 0.5}", "threshold: 0.5, units: m}"}},
                "predicates.low.units: unknown key"},
        BadSpec{"unknown state key",
                {{"{name: risky, when: [low]}", "{name: risky, when: [low], colour: red}"}},
                "states[1].colour: unknown key"},
        BadSpec{"unknown game key",
                {{"tolerance: 1e-9}", "tolerance: 1e-9, discount: 0.99}"}},
                "game.discount: unknown key"},
        BadSpec{"missing key", {{"initial: [safe]\n", ""}}, "initial: missing required key"},
        BadSpec{"missing transitions for a state",
                {{"  risky:\n    stay: {risky: 0.5, failure: 0.5}\n"
                  "    fix: {safe: 0.6, risky: 0.2, failure: 0.2}\n",
                  ""}},
                "transitions.risky: missing"},
        BadSpec{"an action with no transition",
                {{"    fix: {safe: 1.0}\n", ""}},
                "transitions.safe.fix: missing: no transition for action 'fix'"},
        // Other structure.
        BadSpec{"`any` that covers nothing",
                {{"    fix: {safe: 1.0}\n", "    fix: {safe: 1.0}\n    any: {safe: 1.0}\n"}},
                "transitions.safe.any: covers no action"},
        BadSpec{"transitions for the absorbing failure state",
                {{kTransitions, kTransitions + "  failure:\n    any: {failure: 1.0}\n"}},
                "transitions.failure: the failure state is absorbing"},
        BadSpec{"objective of the wrong form",
                {{"G !failure", "F failure"}},
                "game.objective: 'F failure' is not a safety objective"},
        BadSpec{"failure as an initial state",
                {{"initial: [safe]", "initial: [safe, failure]"}},
                "initial: the failure state 'failure' cannot be initial"},
        BadSpec{"reserved action name",
                {{"actions: [stay, fix]", "actions: [stay, any]"}},
                "actions: 'any' is reserved"},
        BadSpec{
            "wrong version", {{"version: 1", "version: 2"}}, "version: value 2 is outside [1, 1]"},
        BadSpec{"horizon of zero",
                {{"horizon_steps: 3", "horizon_steps: 0"}},
                "game.horizon_steps: value 0 is outside"}));

// ---- files --------------------------------------------------------------------------------------

TEST(ShieldFile, LoadsAndNamesThePathInErrors) {
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "/shield_test_good.yaml";
  const std::string bad = dir + "/shield_test_bad.yaml";
  {
    std::ofstream(good) << kHandSpec;
    std::ofstream(bad) << replaced(kHandSpec, "when: [low]", "when: [high]");
  }
  EXPECT_EQ(Shield::from_file(good).state_count(), 3);
  try {
    Shield::from_file(bad);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_TRUE(Contains(e.what(), bad + ": states[1].when: unknown predicate 'high'"));
  }
  EXPECT_THROW(Shield::from_file(dir + "/does_not_exist.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace corvus::shield
