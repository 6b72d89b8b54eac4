# earth_imaging safety spec: the safety MDP of the shield for sim/scenarios/earth_imaging.yaml,
# after Nazmy, Harris, Lahijanian & Schaub, "Shielded Deep Reinforcement Learning for Multi-Sensor
# Spacecraft Imaging" (seed paper 000): Sec. II.B (safety MDP, G !s_f), Sec. IV and Table I (the
# unsafe states). The shield construction follows Alshiekh et al., "Safe Reinforcement Learning via
# Shielding" (AAAI 2018) and Harris & Schaub, "Spacecraft Command and Control with Safety
# Guarantees using Shielded Deep Reinforcement Learning" (AIAA SciTech 2020).
#
# FORMAT (read by nodes/shield/safety_spec.cpp; every key is checked, unknown keys are errors)
#   safety_spec, version (1), description (optional)
#   telemetry:  the variables predicates may use; the caller fills them, in this order, per step.
#   actions:    the flight modes, in the agent's action-index order. `any` is reserved.
#   predicates: name: {variable, op (<, <=, >, >=), threshold}.
#   states:     abstract states, classified in this order, first match wins. `when: [p, q]` holds
#               when every listed predicate holds, `when_any: [p, q]` when at least one does. The
#               last state must be `safe`, with no predicates (it holds otherwise). A state whose
#               predicates contradict each other, or that an earlier state always pre-empts, is
#               refused. A non-finite telemetry value satisfies every predicate.
#   initial:    the states an episode may start in; every state must be reachable from them.
#   transitions: the coarse model T(s'|s,a): per state (not the failure state, which is absorbing),
#               per action or `any` (every action not listed), next-state probabilities summing
#               to 1. 000 Sec. II.B: "The transition probabilities ... are selected when
#               constructing the safety MDP."
#   game:       objective "G !<failure state>" (000 eq. 1), horizon_steps N, tolerance.
#               Solved at load by value iteration for P_min(reach failure within N steps); a state
#               allows the actions a with Q_N(s,a) <= min_a' Q_N(s,a') + tolerance.
#
# THE MODEL BELOW, AND WHY IT YIELDS TABLE I'S SHIELD
# Every unsafe state has a recovery mode whose modelled one-step failure probability is zero and
# which leads only to non-failure states. Value iteration therefore gives P_min = 0 exactly for
# every non-failure state (all of them are in the winning region of the safety game), and
# Q_N(s,a) reduces to the direct failure probability T(failure|s,a). The allowed sets follow:
#   safe            -> all four modes (no mode can reach failure from the safe band in one step)
#   low_power       -> charge
#   saturated_wheel -> momentum_dump
#   tumble          -> charge, momentum_dump
# These are derived by the solver from the probabilities, not written down anywhere; change a
# probability and the shield changes (tests/unit/shield_test.cpp checks the solved sets).
#
# Numbers used below (sim/scenarios/earth_imaging.yaml, 000 Tables II-III, Sec. VI.A):
#   decision step 180 s; battery 50 Wh; nominal load 5 W + 3 x 0.4 W wheel electronics = 6.2 W;
#   imaging adds 5 W (11.2 W); solar panel 0.09 m^2 x 0.20 x 1361 W/m^2 = 24.5 W when sun-pointed.
#   Per step: imaging off-sun drains 11.2 W x 0.05 h = 0.56 Wh = 1.1 % of capacity; anti-sun
#   (momentum dump) drains 6.2 W x 0.05 h = 0.31 Wh = 0.6 %; sun-pointing (charge) gains
#   (24.5 - 6.2) W x 0.05 h = 0.92 Wh = 1.8 %.
#   Wheel capacity 0.0796 kg m^2 x 314 rad/s = 25 N m s; the 0.2 mN m disturbance adds
#   0.036 N m s (0.14 %) per step; thruster dumping (0.14 N m mean) can remove ~25 N m s per step.
# Probabilities that a 3-minute step crosses a band edge are taken as the fraction of the band
# within one step's change of that edge (a uniform occupancy assumption), rounded.
safety_spec: earth_imaging
version: 1
description: "Table I shield of seed paper 000: low power, saturated wheel, uncontrolled tumble"

# The environment fills these from sim::EarthImagingTelemetry (charge_fraction,
# max_wheel_speed_fraction, body_rate_norm_rad_s) by name at setup.
# body_rate_rad_s is |omega_BN|, the body angular-velocity norm, rather than Table I's
# |sigma_dot|: sigma_dot = (1/4) B(sigma) omega with B^T B = (1 + sigma^2)^2 I (Schaub & Junkins,
# Analytical Mechanics of Space Systems, Sec. 3.5), so |sigma_dot| = (1 + |sigma|^2)/4 |omega|
# depends on the attitude itself (a factor 2 across |sigma| <= 1) and is not a physical rate; the
# simulator and the Sec. V observation ("attitude rate 2-norm") use |omega| as well. Applying
# 0.01 rad/s to |omega| is the conservative reading: |sigma_dot| > 0.01 implies |omega| > 0.02.
# wheel_speed_norm_fraction is |Omega| / Omega_max, the norm of the three wheel speeds. Table I's
# "Omega > 0.7 Omega_max" is applied to it rather than to the largest single wheel: a slew
# redistributes the wheels' momentum among the body axes (the inertial total is conserved), so
# one wheel can reach the norm of the three within a step. Keeping the norm below 0.7 keeps every
# wheel below 0.7 Omega_max whatever attitude a mode commands; the largest single wheel
# (max_wheel_speed_fraction) only decides the failure state.
telemetry: [charge_fraction, max_wheel_speed_fraction, wheel_speed_norm_fraction, body_rate_rad_s]

# 000 Sec. III: a0 imaging A, a1 imaging B (both nadir pointing, instrument on), a2 charging (sun
# pointing), a3 momentum dumping (anti-sun pointing, thrusters unload the wheels). All four command
# MRP-feedback pointing (Schaub & Junkins ch. 8). Same order as executive::ImagingMode.
actions: [image_a, image_b, charge, momentum_dump]

predicates:
  # Failure (000 Sec. IV: "the reaction wheels spinning more than the maximum rate or the battery
  # draining completely"). The simulator reports a wheel that reaches its limit and a battery that
  # runs empty, so both boundaries are inclusive.
  charge_depleted: {variable: charge_fraction, op: "<=", threshold: 0.0}
  wheel_overspeed: {variable: max_wheel_speed_fraction, op: ">=", threshold: 1.0}
  # Table I.
  charge_low: {variable: charge_fraction, op: "<", threshold: 0.20}  # Low Power: p < 20 %
  # Saturated Wheel: Omega > 0.7 Omega_max (on the norm of the wheel speeds, see telemetry).
  wheel_saturated: {variable: wheel_speed_norm_fraction, op: ">", threshold: 0.70}
  rate_high: {variable: body_rate_rad_s, op: ">", threshold: 0.01}  # Uncontrolled Tumble

# Classification order = priority when several conditions hold at once. Power first: from the
# 20 % edge an imaging-heavy schedule empties the battery in about 18 steps (20 % / 1.1 %),
# while the wheels gain 0.14 % of their capacity per step from the disturbance, so low power is
# the faster hazard. A saturated wheel comes before a tumble: with the wheels near their limit,
# damping the tumble into them is itself the hazard, and momentum dumping (what saturated_wheel
# forces) damps the rate too.
# Consequence: low_power covers any wheel speed and rate, saturated_wheel has charge >= 20 %, and
# tumble has charge >= 20 % and wheel <= 0.7 — the transition choices below rely on this.
states:
  - {name: failure, when_any: [charge_depleted, wheel_overspeed]}  # s_f, absorbing
  - {name: low_power, when: [charge_low]}
  - {name: saturated_wheel, when: [wheel_saturated]}
  - {name: tumble, when: [rate_high]}
  - {name: safe}

# Episodes start in any state but failure (the scenario draws charge in [0.3, 1], each wheel within
# 0.65 Omega_max, whose norm may exceed 0.7, and a rate up to ~0.01 rad/s); `safe` is declared
# initial and the others must be reachable through the model from it.
initial: [safe]

transitions:
  safe:
    # Charge >= 20 %, wheels <= 0.7, rate <= 0.01: one step can empty neither the battery (at most
    # 1.1 %) nor overspeed a wheel, so no mode has a failure probability here.
    any:
      # image_a, image_b (same attitude and load, 000 Sec. III). Off-sun at 11.2 W: the bottom
      # 1.1 % of the 80 %-wide band drops below 20 %: 0.011/0.8 = 0.014. Slews into nadir and the
      # disturbance push a wheel over 0.7, or leave a residual rate above 0.01 rad/s at the step
      # boundary, in a small fraction of steps (0.01 each, judgement).
      {safe: 0.966, low_power: 0.014, saturated_wheel: 0.01, tumble: 0.01}
    charge:
      # Net +1.8 %: cannot enter low_power. The slew to the sun loads the wheels or leaves a
      # residual rate as above.
      {safe: 0.98, saturated_wheel: 0.01, tumble: 0.01}
    momentum_dump:
      # Anti-sun at 6.2 W: 0.006/0.8 = 0.008 of the band drops below 20 %. The thrusters unload
      # the wheels, so no saturated_wheel; thruster firings can leave a residual rate.
      {safe: 0.982, low_power: 0.008, tumble: 0.01}
  low_power:
    # Charge in (0, 0.2): the band is 20 % wide.
    charge:
      # Recovery. Sun pointing gains 1.8 % per step and cannot empty the battery; the top
      # 0.018/0.2 = 0.09 of the band climbs out. (Leaving the band may land in saturated_wheel or
      # tumble when those hold too; the coarse model sends it to safe.)
      {safe: 0.09, low_power: 0.91}
    momentum_dump:
      # Anti-sun: the bottom 0.6 % of the band empties: 0.006/0.2 = 0.03.
      {low_power: 0.97, failure: 0.03}
    any:
      # image_a, image_b: off-sun at 11.2 W: the bottom 1.1 % empties: 0.011/0.2 = 0.055 ~ 0.05.
      {low_power: 0.95, failure: 0.05}
  saturated_wheel:
    # Wheel fraction in (0.7, 1.0), charge >= 20 %.
    momentum_dump:
      # Recovery. Thruster dumping can remove the full wheel capacity in one step (0.14 N m x
      # 180 s ~ 25 N m s), so most steps end below 0.7; some end just above it while the dump
      # law's minimum-momentum threshold holds. Anti-sun drain as from safe (0.008).
      {safe: 0.9, saturated_wheel: 0.092, low_power: 0.008}
    any:
      # image_a, image_b, charge: pointing modes keep the wheels as the only momentum sink, and
      # their slews and the disturbance can add about 1.5 % of Omega_max in a step; the top
      # 0.015/0.3 = 0.05 of the band overspeeds. Charging is no safer than imaging here.
      {saturated_wheel: 0.95, failure: 0.05}
  tumble:
    # Rate > 0.01 rad/s with charge >= 20 % and wheels <= 0.7. Both non-imaging modes bring the
    # rate down under MRP feedback without the imaging load (the choice the shield must express):
    charge:
      # Sun pointing damps the rate into the wheels (risk: saturated_wheel, which momentum_dump
      # then recovers) with the panel on the sun, so the power margin is positive.
      {safe: 0.8, tumble: 0.1, saturated_wheel: 0.1}
    momentum_dump:
      # The thrusters carry the tumble's momentum away instead of storing it in the wheels (risk:
      # the anti-sun drain into low_power, which charge then recovers).
      {safe: 0.8, tumble: 0.192, low_power: 0.008}
    any:
      # image_a, image_b: nadir pointing damps the rate into the wheels like charge does, but at
      # the highest load (11.2 W) with the panel off the sun, for a tumble whose size and duration
      # the abstract state does not bound. This is the one mode in which both failure mechanisms
      # are stressed at once, and the coarse model gives it a small direct failure probability
      # (0.02, judgement: the lumped risk of a large tumble that the 0.3 wheel margin cannot
      # absorb while the battery has no input). Otherwise as charge, plus the imaging drain.
      {safe: 0.6, tumble: 0.266, saturated_wheel: 0.1, low_power: 0.014, failure: 0.02}

game:
  objective: "G !failure"  # 000 eq. 1: always avoid s_f
  # Finite horizon, undiscounted: P_min is then the probability of failing within N steps. N is
  # the episode length of the scenario: 90 x 180 s, about one orbit. (The paper's gamma = 0.99 is
  # the RL reward discount, Sec. IV, not a property of the safety game.)
  horizon_steps: 90
  # Actions within 1e-9 of the best failure probability are equally safe (round-off only).
  tolerance: 1e-9
