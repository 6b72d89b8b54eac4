# small_body safety spec: the safety MDP of the shield for sim/scenarios/small_body.yaml, after
# Herrmann & Schaub, "Autonomous Small Body Science Operations Using Reinforcement Learning" (seed
# paper 001): its failure condition, eq. 19 (battery empty, buffer full, collision with the body,
# ΔV budget spent), becomes the absorbing state, and each way of getting there gets an abstract
# hazard state with a recovery. The paper itself flies no shield (its agent learns to avoid eq. 19
# from the −F penalty); the construction is the one of nodes/shield/specs/earth_imaging.yaml
# (Alshiekh et al. 2018, post-posed shielding; solved by value iteration, nodes/shield/safety_game.hpp),
# whose header documents the file format.
#
# THE MODEL BELOW, AND THE SHIELD IT YIELDS
# Every non-failure state has a recovery mode with zero modelled failure probability that leads
# only to non-failure states, so value iteration gives P_min = 0 for all of them and Q_N(s,a) is
# the direct failure probability T(failure|s,a). The solver then allows:
#   safe            -> all 13 actions (nothing can reach eq. 19 in one step from here)
#   low_power       -> charge, downlink (both turn the panel to the sun; see below)
#   buffer_high     -> charge, downlink, navigation_update (downlink, or stop collecting)
#   delta_v_high    -> charge, map, downlink, image, navigation_update (no more moves)
#   position_uncertain -> navigation_update (the filter's P no longer bounds the error)
#   north_pole_row  -> everything but the three psi - 30 deg moves (they cross the body)
#   south_pole_row  -> everything but the three psi + 30 deg moves (they cross the body)
# tests/unit/small_body_env_test.cpp checks the solved sets on hand-built states.
#
# Numbers used below, measured on the scenario's simulator (rigid-body attitude, 1 s dynamics)
# from a waypoint at rest, or restated from Table 5:
#   battery 100 Wh. Per step: map (4000 s, instrument 30 W, panel turned away) uses 34.8 Wh =
#   35 % of capacity; image (2000 s) 17.5 Wh = 17.5 %; navigation update (1000 s, asteroid
#   pointing, wheels only) 0.47 Wh = 0.5 %; charge and the waypoint moves (sun pointing) gain
#   122 Wh, a full battery, in one step; downlink gains 113 Wh net of the 15-W transmitter,
#   because the antenna is the panel's axis (+b3, small_body.yaml) and the Earth stays within
#   9.2 deg of the sun seen from the asteroid.
#   buffer 125 GB = 1e12 bit; instrument 8 Mbps: a map step writes 3.2 %, an image step 1.6 %;
#   the 120-Mbps link moves 1.2e12 bit in one 10,000-s window (more than the whole buffer).
#   dV budget 40 m/s (Table 5). A move between neighbouring waypoints costs 0.33-0.74 m/s (the
#   azimuth and diagonal moves the most) on top of the hold; holding a waypoint costs
#   |f(x_w)| = 8.7e-6 m/s^2, 0.75 m/s per day, 5.3 m/s per 7-day episode.
#   A move that changes psi past a pole wraps to the opposite row (waypoints.hpp: psi 15 deg <->
#   165 deg, as the authors' grid): its chord passes 194 m from the centre of the 250-m body, so
#   under eq. 7 it always ends in a collision (measured from every azimuth). No other move comes
#   closer than 627 m.
# Probabilities that a step crosses a band edge are the fraction of the band within one step's
# change of that edge (uniform occupancy, as in earth_imaging.yaml), rounded.
safety_spec: small_body
version: 1
description: "eq. 19 of seed paper 001: battery, buffer, dV budget, collision with the body"

# The environment fills these by name at setup (nodes/shield/small_body_shield_inputs.hpp):
#   charge_fraction, buffer_fraction: z and b of eq. 19 (sim telemetry);
#   delta_v_fraction: dV used / dV budget (eq. 19 fails at 1);
#   range_radii: |r| / R_ast of the flight software's state (truth, measurement or estimate; eq. 19
#     fails at 1);
#   waypoint_polar_deg: psi of the current waypoint reference (the executive's selector);
#   waypoint_change_allowed: 1 when the 8000-s rule lets a move change the waypoint now, else 0
#     (executive::SmallBodyExecutive; when it is 0 a move is refused and flies as a hold);
#   position_sigma_m: sqrt(P_xx + P_yy + P_zz) of the EKF's covariance, the 1-sigma of the
#     position error's norm (0 when the flight software flies on the truth or the measurement).
telemetry: [charge_fraction, buffer_fraction, delta_v_fraction, range_radii, waypoint_polar_deg,
            waypoint_change_allowed, position_sigma_m]

# Sec. II.H, in the agent's action-index order (sim/small_body/mode_table.hpp): 0 charge, 1-8 the
# moves a)-h), 9 map, 10 downlink, 11 image, 12 navigation update. Without the navigation action
# the environment uses the first twelve.
actions: [charge, polar_plus, polar_plus_azimuth_plus, azimuth_plus, polar_minus_azimuth_plus,
          polar_minus, polar_minus_azimuth_minus, azimuth_minus, polar_plus_azimuth_minus, map,
          downlink, image, navigation_update]

predicates:
  # Eq. 19, with the simulator's inclusive boundaries.
  charge_depleted: {variable: charge_fraction, op: "<=", threshold: 0.0}      # z == 0
  buffer_overflow: {variable: buffer_fraction, op: ">=", threshold: 1.0}     # b >= 1
  delta_v_exhausted: {variable: delta_v_fraction, op: ">=", threshold: 1.0}  # dV >= dV_budget
  collided: {variable: range_radii, op: "<=", threshold: 1.0}                # |r| <= r_ast
  # Low charge: the largest one-step drain is a map step's 35 %; from 40 % no single step can
  # empty the battery (5 % margin for slew wheel power and a step begun in the shadow).
  charge_low: {variable: charge_fraction, op: "<", threshold: 0.40}
  # Buffer near full: from below 90 % even three map steps (3 x 3.2 %) cannot fill it.
  buffer_high: {variable: buffer_fraction, op: ">=", threshold: 0.90}
  # dV near budget: the 15 % left (6 m/s) covers holding a waypoint for a whole 7-day episode
  # (5.3 m/s), so once no dV goes to moves the hold alone cannot spend the budget.
  delta_v_high: {variable: delta_v_fraction, op: ">=", threshold: 0.85}
  # The pole rows of the waypoint grid (psi = 15 deg and 165 deg).
  north_row: {variable: waypoint_polar_deg, op: "<", threshold: 30.0}
  south_row: {variable: waypoint_polar_deg, op: ">", threshold: 150.0}
  change_allowed: {variable: waypoint_change_allowed, op: ">=", threshold: 0.5}
  # The filter's linearisation holds while the error is small against the range (A changes by
  # 3|e|/r). Measured on scripted flights with the Table 2 walk (20 runs each, a move every 12th
  # step, the navigation update every n-th): the mean NEES after the update is 4.0 / 5.9 / 20.6 (chi-square
  # mean 6) when sqrt(tr P_rr) has reached 20 / 27 / 37 m at the update (n = 6 / 7 / 8): above
  # ~30 m P no longer bounds the error, and with updates ten steps apart 4 of 20 flights collide.
  # The bound is checked at a decision and a 4000-s map step can grow sqrt(tr P_rr) x1.6, so it
  # sits below 30 m: with it, flights that never ask for an update are updated at 28 m on average
  # (at most 40 m), with a mean NEES of 4.4 after the update and none of 20 failing.
  position_uncertain: {variable: position_sigma_m, op: ">=", threshold: 25.0}

# Classification order = priority. Power first (a map step can take 35 % of the battery), then the
# buffer (3.2 % per map step), then dV (0.74 m/s, 1.9 % of the budget, per move); the collision
# states last, because the recoveries of the three resource states never move the waypoint.
# Consequence: buffer_high has charge >= 40 %; delta_v_high has charge >= 40 % and buffer < 90 %;
# position_uncertain and the pole rows have all three resources in their safe bands, and the pole
# rows a filter within its bound.
# Between updates sqrt(tr P_rr) grows x1.27 per 2000-s step (the Table 8 flights: 6.5 m after an
# update, 45 m eight steps later), so the band from 6.5 m to the 25-m bound is 5.6 steps wide and
# a step without an update leaves `safe` or a pole row for position_uncertain with probability
# 1/5.6 = 0.18 (taken from the state's own share; a navigation update resets it).
states:
  - {name: failure, when_any: [charge_depleted, buffer_overflow, delta_v_exhausted, collided]}
  - {name: low_power, when: [charge_low]}
  - {name: buffer_high, when: [buffer_high]}
  - {name: delta_v_high, when: [delta_v_high]}
  - {name: position_uncertain, when: [position_uncertain]}
  - {name: north_pole_row, when: [north_row, change_allowed]}
  - {name: south_pole_row, when: [south_row, change_allowed]}
  - {name: safe}

# The scenario starts every episode at rest on a waypoint with 50-100 % charge, an empty buffer,
# no dV spent and the 8000-s clock just started: `safe`.
initial: [safe]

transitions:
  safe:
    # Charge >= 40 %, buffer < 90 %, dV < 85 %, and no move can cross the body (rows 1-4, or a pole
    # row whose waypoint cannot change yet, where a move flies as a hold).
    charge:
      # The 8000-s clock runs out while on a pole row: two rows of six, one step in four.
      {safe: 0.74, north_pole_row: 0.04, south_pole_row: 0.04, position_uncertain: 0.18}
    downlink:
      {safe: 0.74, north_pole_row: 0.04, south_pole_row: 0.04, position_uncertain: 0.18}
    map:
      # -35 %: 0.35/0.6 of the charge band drops below 40 %; +3.2 %: 0.032/0.9 of the buffer band
      # rises above 90 %; the hold (0.035 m/s) moves 0.001 of the dV band past 85 %.
      {safe: 0.203, low_power: 0.58, buffer_high: 0.036, delta_v_high: 0.001,
       position_uncertain: 0.18}
    image:
      # -17.5 %: 0.29; +1.6 %: 0.018.
      {safe: 0.512, low_power: 0.29, buffer_high: 0.018, position_uncertain: 0.18}
    navigation_update:
      # -0.5 %: 0.008.
      {safe: 0.992, low_power: 0.008}
    any:
      # The eight moves: up to 0.8 m/s, 2 % of the budget: 0.02/0.85 of the dV band passes 85 %.
      {safe: 0.796, delta_v_high: 0.024, position_uncertain: 0.18}
  low_power:
    # Charge in (0, 40 %).
    charge:
      # Recovery: sun pointing gains a full battery per step; only a step in the shadow (never on
      # a waypoint, possible during a transit) leaves it low.
      {safe: 0.95, low_power: 0.05}
    downlink:
      # The antenna is the panel's axis and the Earth is within 9.2 deg of the sun: as charge.
      {safe: 0.95, low_power: 0.05}
    map:
      # -35 %: 0.35/0.4 of the band empties.
      {failure: 0.875, low_power: 0.125}
    image:
      # -17.5 %: 0.175/0.4.
      {failure: 0.44, low_power: 0.56}
    navigation_update:
      # -0.5 %: 0.0047/0.4 = 0.012.
      {failure: 0.012, low_power: 0.988}
    any:
      # The eight moves point the panel at the sun as charge does, but this state bounds neither
      # dV nor the row: a move fails when the dV left is below its cost (the top 2 % of the range)
      # or when it wraps over a pole from a pole row whose waypoint can change (for the psi moves,
      # 6 of the 48 row-move pairs: 1/8); lumped for the eight: 0.02 + 0.125 ~ 0.15.
      {safe: 0.8, low_power: 0.05, failure: 0.15}
  buffer_high:
    # Buffer in [90 %, 100 %), charge >= 40 %.
    downlink:
      # Recovery: inside a window one step empties the buffer; windows are 10,000 s of every
      # 86,400 s, so from a random step ~0.2 (outside one the step moves nothing).
      {safe: 0.2, buffer_high: 0.8}
    charge:
      {buffer_high: 1.0}
    navigation_update:
      {buffer_high: 0.992, low_power: 0.008}
    map:
      # +3.2 %: 0.032/0.1 of the band overflows; -35 % of charge as from safe.
      {failure: 0.32, low_power: 0.4, buffer_high: 0.28}
    image:
      # +1.6 %: 0.16.
      {failure: 0.16, low_power: 0.29, buffer_high: 0.55}
    any:
      # The eight moves: dV and row unknown, as in low_power.
      {buffer_high: 0.85, failure: 0.15}
  delta_v_high:
    # dV in [85 %, 100 %) of the budget, charge >= 40 %, buffer < 90 %.
    # The hold costs the same per second in every mode (eq. 7 holds the waypoint in all of them,
    # Table 4), so no mode changes it and the model leaves it out (it would only make the shield
    # prefer the shortest mode); the 6 m/s above the threshold cover a week of it.
    charge:
      {delta_v_high: 1.0}
    downlink:
      {delta_v_high: 1.0}
    map:
      {delta_v_high: 0.384, low_power: 0.58, buffer_high: 0.036}
    image:
      {delta_v_high: 0.692, low_power: 0.29, buffer_high: 0.018}
    navigation_update:
      {delta_v_high: 0.992, low_power: 0.008}
    any:
      # The eight moves: up to 0.8 m/s of the <= 6 m/s left (0.13 of the band), plus the unknown
      # row's 1/8 for the psi moves: 0.25.
      {delta_v_high: 0.75, failure: 0.25}
  position_uncertain:
    # sqrt(tr P_rr) >= 25 m, resources in their safe bands.
    navigation_update:
      # Recovery: the update brings sqrt(tr P_rr) to about 6.5 m; -0.5 % of charge as from safe.
      {safe: 0.992, low_power: 0.008}
    any:
      # Every other mode leaves the filter unchecked. On the scripted flights with updates ten
      # steps apart, 4 of 20 collide, with ~80 decisions each at sqrt(tr P_rr) >= 30 m: 0.2 / 80
      # = 0.0025 per step, taken for the whole state.
      # Their resource effects are those of `safe` and are left out: the failure term alone
      # decides the shield.
      {position_uncertain: 0.9975, failure: 0.0025}
  north_pole_row:
    # psi = 15 deg and the waypoint can change now; resources in their safe bands.
    polar_minus:
      # psi - 30 deg wraps to 165 deg: the transit crosses the body (closest approach 194 m).
      {failure: 1.0}
    polar_minus_azimuth_plus:
      {failure: 1.0}
    polar_minus_azimuth_minus:
      {failure: 1.0}
    charge:
      {north_pole_row: 0.82, position_uncertain: 0.18}
    downlink:
      {north_pole_row: 0.82, position_uncertain: 0.18}
    map:
      {north_pole_row: 0.203, low_power: 0.58, buffer_high: 0.036, delta_v_high: 0.001,
       position_uncertain: 0.18}
    image:
      {north_pole_row: 0.512, low_power: 0.29, buffer_high: 0.018, position_uncertain: 0.18}
    navigation_update:
      {north_pole_row: 0.992, low_power: 0.008}
    any:
      # The other five moves (psi + 30 deg, or the azimuth only) stay clear of the body and
      # restart the 8000-s clock: safe until it runs out again.
      {safe: 0.796, delta_v_high: 0.024, position_uncertain: 0.18}
  south_pole_row:
    # psi = 165 deg and the waypoint can change now; resources in their safe bands.
    polar_plus:
      # psi + 30 deg wraps to 15 deg: the transit crosses the body (closest approach 194 m).
      {failure: 1.0}
    polar_plus_azimuth_plus:
      {failure: 1.0}
    polar_plus_azimuth_minus:
      {failure: 1.0}
    charge:
      {south_pole_row: 0.82, position_uncertain: 0.18}
    downlink:
      {south_pole_row: 0.82, position_uncertain: 0.18}
    map:
      {south_pole_row: 0.203, low_power: 0.58, buffer_high: 0.036, delta_v_high: 0.001,
       position_uncertain: 0.18}
    image:
      {south_pole_row: 0.512, low_power: 0.29, buffer_high: 0.018, position_uncertain: 0.18}
    navigation_update:
      {south_pole_row: 0.992, low_power: 0.008}
    any:
      {safe: 0.796, delta_v_high: 0.024, position_uncertain: 0.18}

game:
  objective: "G !failure"  # eq. 19 never holds
  # Finite horizon, undiscounted: P_min is the probability of failing within N steps. N is the
  # 7-day episode in the nominal 2000-s modes (604,800 / 2000 = 302).
  horizon_steps: 302
  tolerance: 1e-9
