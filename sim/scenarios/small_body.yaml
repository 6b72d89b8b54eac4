# small_body: science operations about a small body, after Herrmann & Schaub, "Autonomous Small
# Body Science Operations Using Reinforcement Learning" (seed paper 001; "the paper" below).
# Every value is in SI units unless its key says otherwise. Values the paper states cite their
# table or section; values it leaves unstated say why they were chosen. Override any key with
# `--set key.path=value` (e.g. `--set observation=noisy`, `--set attitude.model=prescribed`).
scenario: small_body
version: 1

epoch_utc: "2018-12-31T07:47:48.965Z"  # the authors' utc_init, at which Table 6 holds (dsn.hpp)

episode:
  horizon_s: 604800.0           # the 7-day planning horizon of Tables 7-8 (Sec. IV); ~302 decision
                                # steps of the Sec. II.H mode durations
  dynamics_step_s: 1.0          # unstated: RK4 step of the Hill-frame (eq. 1) and attitude dynamics.
                                # The fastest closed-loop pole is K2 = 1 s^-1 (eq. 8) and the attitude
                                # rate loop P/I = 35/82 s^-1; RK4 at 1 s resolves both
  control_step_s: 1.0           # unstated: zero-order-hold period of the waypoint (eq. 7) and MRP
                                # controllers. With K2 = 1 s^-1 the hold must be well under 2 s
                                # (the discrete loop goes unstable at 2 s); 1 s makes it deadbeat in
                                # velocity. A whole multiple of dynamics_step_s
  science_step_s: 10.0          # unstated: the map and imaging checks, data recording, downlink and
                                # station-visibility updates run at this sub-step. The body turns
                                # 0.23 deg (1 m of surface) in 10 s, far below the 40-m map-point
                                # spacing, so no point's access is missed. A whole multiple of
                                # control_step_s
  integration: fast             # fast: per control step, the state eq. 7 acts on (truth or the
                                # estimate) advances by the held acceleration f(x_k) + u_k (exact for
                                # the zero-order hold but for the change of f inside one control
                                # step, < 1e-7 m/s^2); the truth flown on an estimate is that state
                                # plus e = x - x_hat, RK4 per science step (e is slow: gravity
                                # gradient and Coriolis on metres); the attitude is integrated at
                                # dynamics_step_s while it slews and is quasi-static once settled
                                # (small_body_sim.hpp), with power, link and science checks per
                                # science step (per control step near the shadow).
                                # reference: RK4 of everything at dynamics_step_s, the fine-step
                                # reference the fast integration is tested against
                                # (small_body_integration_test)
  settle_attitude_error: 1.0e-4 # chosen: the attitude counts as settled when it is within this MRP
                                # (0.023 deg) of the quasi-static one and its rate within
  settle_rate_error_rad_s: 1.0e-5  # this (left to decay with the loop's slow pole, ~17 s, a rate
                                # error of 1e-5 rad/s turns the body by ~2e-4 rad more); what is
                                # dropped then (it would decay within ~60 s anyway) is 1e-3 of the
                                # imaging tolerance (0.1) and 1e-4 of the 5-deg downlink and
                                # 22.5-deg map cones

asteroid:                       # Table 6 ("based on Bennu")
  semi_major_axis_au: 1.1259
  eccentricity: 0.016975
  inclination_deg: 0.0027666
  raan_deg: 177.42
  arg_periapsis_deg: 284.26
  true_anomaly_deg: 357.30      # at epoch_utc
  radius_m: 250.0               # mean radius; spherical (Table 6, Sec. II.B)
  gravitational_parameter_m3_s2: 4.892
  rotation_period_h: 4.297461   # about the orbit normal (Table 6); taken as sidereal (hill_dynamics.hpp)
  rotation_angle_at_epoch_deg: 0.0  # unstated: body-fixed e1 on the anti-sun direction at the epoch

environment:                    # Sec. II.C
  sun_gravitational_parameter_m3_s2: 1.32712440018e20  # unstated: IAU 2009 / DE405 value (Basilisk MU_SUN)
  reflectivity: 0.4             # rho, Sec. II.C (from Takahashi & Scheeres)
  solar_pressure_1au_n_m2: 4.56e-6  # P0, Sec. II.C
  sun_gravity: true             # eq. 5 on
  solar_radiation_pressure: true    # eq. 6 on

spacecraft:                     # Table 5
  mass_kg: 330.0
  dimensions_m: [1.38, 1.04, 1.58]  # hub inertia: homogeneous box of these sides (the authors' set-up)
  srp_area_m2: 2.0              # unstated: A_sc of eq. 6, the authors' srp_area (about one large bus face)
  delta_v_budget_m_s: 40.0      # Table 5: max dV
  # Body axes (unstated). The authors' environment points the same body axis +b3 at the sun (solar
  # panel normal), at the imaging target, at the asteroid (mapping instrument) and at the Earth
  # (antenna): one pHat_B = nHat_B = [0, 0, 1] for its four locationPointing tasks. So mapping faces
  # the panel away from the sun (the s/c then runs on its battery) and Earth pointing also charges
  # (the Earth is within 9.2 deg of the sun seen from the asteroid all week).
  panel_normal_b: [0.0, 0.0, 1.0]
  instrument_boresight_b: [0.0, 0.0, 1.0]  # imager and map instrument (co-aligned)
  antenna_b: [0.0, 0.0, 1.0]
  # Basilisk's locationPointing constrains only the pointed axis; the 3-axis references here
  # (TRIAD) also turn this body axis as close as possible to the orbit normal o3, an inertially
  # fixed direction, so that switching between references never adds a roll about the pointed axis.
  secondary_axis_b: [1.0, 0.0, 0.0]

power:                          # Table 5
  panel_area_m2: 1.0
  panel_efficiency: 0.20
  instrument_power_w: 30.0      # one sink for the imager and the map instrument (small_body_power.hpp)
  transmitter_power_w: 15.0
  battery_capacity_wh: 100.0
  bus_power_w: 0.0              # unstated: the paper's power system has no other sink (Fig. 6)

data:                           # Table 5
  buffer_capacity_gb: 125.0     # 125 GB = 1e12 bit (decimal GB; the authors' 1e12-bit storage)
  instrument_rate_mbps: 8.0
  map_instrument_rate_mbps: 8.0
  transmitter_rate_mbps: 120.0

reaction_wheels:                # three wheels along the body axes (Fig. 6: rwStateEffector x 3)
  spin_inertia_kg_m2: 0.0796    # unstated: Honeywell HR16 (the authors' balancedHR16Triad), 50 N.m.s
                                # at 6000 rpm: Js = 50 / 628.3 rad/s
  max_torque_n_m: 0.2           # unstated: HR16 u_max
  max_speed_rpm: 6000.0         # unstated: HR16 speed limit (the paper has no wheel-speed failure)
  base_power_w: 0.4             # unstated: the authors' rwBasePower per wheel
  elec_to_mech_efficiency: 0.5  # unstated: the authors' rwElecToMechEfficiency

attitude:                       # Sec. II.L: locationPointing -> mrpFeedback -> rwMotorTorque
  model: rigid_body             # rigid_body: hub + 3 wheels integrated with RK4 under MRP feedback;
                                # prescribed: the body follows the reference exactly (no slews, no
                                # wheel torque; the authors' "low" fidelity). A speed option only
  k_n_m: 7.0                    # unstated: the authors' mrpFeedback K (no integral term, Ki < 0)
  p_n_m_s: 35.0                 # unstated: the authors' mrpFeedback P
  torque_saturation: keep_direction  # chosen: a command beyond the 0.2 N.m limit is scaled so its
                                # largest wheel torque is at the limit (direction kept). per_wheel
                                # clips each wheel alone (the RW effector by itself): near 180 deg
                                # from the reference with ~24 N.m.s in the wheels that leaves the
                                # body in a limit cycle (2 of 100 starts; attitude_control_test)

waypoints:                      # Sec. II.B, II.H
  radius_m: 750.0               # r_w = 3 R_ast
  change_interval_s: 8000.0     # a new waypoint only 8000 s after the last change

control:                        # eqs. 7-8 (Schaub & Junkins Ch. 14)
  position_gain_s2: 5.0e-4      # [K1] = 5e-4 I s^-2
  velocity_gain_s: 1.0          # [K2] = I s^-1
  # The dead band of Sec. II.D, applied when a configuration asks for it (the controller then acts
  # on noisy measurements): "a dead band equal to the 1 sigma values in Table 2" (Sec. IV.C).
  position_dead_band_m: 5.0
  velocity_dead_band_m_s: 0.001

mapping:                        # Table 3, mapping
  min_elevation_deg: 45.0
  half_field_of_view_deg: 22.5
  azimuth_tolerance_deg: 1.0    # on the spacecraft's Hill azimuth, +-1 deg (science_maps.hpp)

imaging:                        # Table 3, imaging
  min_elevation_deg: 60.0
  max_attitude_error: 0.1       # |sigma_B/R| (MRP norm, as Basilisk's attErrTolerance)
  attitude_error_is_principal_angle: false
  target_layout: random         # unstated: 10 targets uniform on the sphere, drawn per episode
                                # (the authors redraw them per episode); lattice: a fixed
                                # 10-point Fibonacci lattice for deterministic evaluations

dsn:                            # Sec. II.G-II.H, IV.D; stations and windows of the authors' environment
  window_duration_s: 10000.0    # a prescribed 10,000-s downlink window ...
  period_s: 86400.0             # ... every 24 h ...
  first_window_end_s: 86400.0   # ... ending at each full day of sim time
  window_count: 32              # the authors' 32 days (more than any episode)
  stations: [canberra, goldstone, madrid]
  min_elevation_deg: 10.0       # station elevation mask
  station_visibility: true      # also require a station above its mask (checked every science
                                # step while downlinking in a window); always true in the nominal
                                # week (dsn.hpp), kept as a check
  pointing_tolerance_deg: 5.0   # unstated (Basilisk's transmitter has none): data flow only while
                                # the antenna is within 5 deg of the Earth, i.e. after the slew;
                                # settled tracking errors are below 0.01 deg

modes:                          # Sec. II.H durations
  nominal_duration_s: 2000.0    # charge, waypoint moves, image, downlink
  map_duration_s: 4000.0        # "approximately one quarter of a full revolution of the body"
  navigation_duration_s: 1000.0

navigation:                     # Table 2 (simpleNav, second-order Gauss-Markov; gauss_markov.hpp)
  position_sigma_m: 5.0
  velocity_sigma_m_s: 0.001
  position_walk_bound_m: 1.0
  velocity_walk_bound_m_s: 0.001
  walk_bound_sigmas: 3.0        # unstated: the walk bound is the walk's 3 sigma
  walk_natural_frequency_rad_s: 1.0e-3  # unstated: 1/a = 1400 s correlation

observation: truth              # what /sim/measurement carries at each boundary: truth (the
                                # paper's nominal observation) or noisy (truth + Table 2 errors,
                                # the SimpleNav column of Table 7)

randomization:                  # per-episode initial state, drawn from the episode seed
  # Sec. II.M: "the initial position of the spacecraft in the asteroid's Hill frame is randomized".
  # As in the authors' environment the spacecraft starts at rest on a waypoint drawn uniformly from
  # these polar angles and azimuths (the azimuths avoid the three mapping stations, so no episode
  # starts on a map), plus a uniform offset per axis of up to position_offset_m / velocity_offset_m_s.
  initial_polar_deg: [15.0, 45.0, 75.0, 105.0, 135.0, 165.0]
  initial_azimuth_deg: [30.0, 90.0, 330.0]
  position_offset_m: 0.0        # unstated: 0 (the authors start exactly on the waypoint)
  velocity_offset_m_s: 0.0
  charge_fraction_min: 0.5      # unstated: the authors' initial charge, uniform in [50, 100] W.h
  charge_fraction_max: 1.0
  attitude: uniform             # the authors' random tumble: a uniformly random attitude, body
  body_rate_max_rad_s: 1.0e-5   # rates up to their maxSpinRate 1e-5 rad/s (here each component
                                # uniform in +-1e-5 rad/s)
  wheel_speed_max_rpm: 2000.0   # unstated: the authors' wheel speeds, uniform in +-2000 rpm
