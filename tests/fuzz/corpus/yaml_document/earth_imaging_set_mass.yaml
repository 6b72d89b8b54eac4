spacecraft.mass_kg=400
# earth_imaging: shielded multi-sensor Earth imaging, after Nazmy, Harris, Lahijanian & Schaub,
# "Shielded Deep Reinforcement Learning for Multi-Sensor Spacecraft Imaging" (seed paper 000).
# Every value is in SI units unless its key says otherwise. Values the paper states cite their
# table; values it leaves unstated say why they were chosen. Override any key with
# `--set key.path=value` (e.g. `--set site=lunar`, `--set imaging.mode_switch_failure_probability=0`).
scenario: earth_imaging
version: 1

epoch_utc: "2021-05-04T06:47:49Z"  # Table II

# Which of `sites` to fly. Each site fixes the central body, the target and the orbit size.
site: boulder
sites:
  boulder:                      # Boulder, CO, USA (000 Sec. VI.C)
    central_body: earth
    target_latitude_deg: 40.015
    target_longitude_deg: -105.2705
    target_altitude_m: 1655.0   # Boulder's elevation above the ellipsoid (approximate)
    semi_major_axis_km: 13878.0 # Table II
  indian_ocean:                 # "opposite side of the Earth from Boulder, in the Indian Ocean" (000 Sec. VI.C)
    central_body: earth
    target_latitude_deg: -40.015  # the antipode of Boulder, in the southern Indian Ocean;
    target_longitude_deg: 74.7295 # the Table II orbit passes it 19-45 min after the epoch
    target_altitude_m: 0.0
    semi_major_axis_km: 13878.0
  lunar:                        # 000 Sec. VI.D: a 2000 km-altitude lunar orbit, otherwise Table II
    central_body: moon
    target_latitude_deg: -8.0   # unstated: a point under the lunar ground track during an episode
    target_longitude_deg: 14.0  # (pass at about 83-116 min after the epoch)
    target_altitude_m: 0.0
    semi_major_axis_km: 3737.4  # 1737.4 km mean lunar radius + 2000 km altitude

orbit:                          # Table II (the semi-major axis comes from the site)
  eccentricity: 0.00001
  inclination_deg: 53.0
  raan_deg: 115.0
  arg_periapsis_deg: 5.0
  true_anomaly_deg: 240.0

episode:
  decision_step_s: 180.0        # "three-minute intervals" (Sec. VI.A)
  steps: 90                     # unstated: 90 x 180 s = 16,200 s, about one Table II orbit (16,271 s),
                                # with one Boulder pass (about 171-200 min after the epoch)
  dynamics_step_s: 0.5          # "0.5 s integration steps" (Sec. VI.A)
  control_period_s: 1.0         # "attitude feedback control is executed with 1.0 s time-steps"

target:
  min_elevation_deg: 57.0       # unstated: gives the "almost exactly 30 minutes" of Boulder access (Sec. VI.A):
                                # 10 decision steps (30 min) in view per pass; 30 deg would give 61 min.
                                # Indian Ocean: 27 min; lunar target: 33 min

spacecraft:                     # Table III
  mass_kg: 330.0
  hub_dimensions_m: [1.38, 1.04, 1.58]
  camera_boresight_b: [-1.0, 0.0, 0.0]  # unstated: nadir pointing aligns body with Hill frame (Sec. III), so -b1 looks down
  nominal_power_w: 5.0          # Table III
  imaging_power_w: 5.0          # "imaging modes draw an extra 5W" (Sec. VI.A)
  battery_capacity_wh: 50.0     # Table III
  solar_panel:
    area_m2: 0.09               # Table III
    efficiency: 0.20            # Table III
    normal_b: [0.0, 0.0, 1.0]   # unstated: +b3, which is the orbit normal while nadir pointing
  disturbance_torque_n_m: 0.0002  # 0.2 mN.m in a random (per-episode) body-fixed direction (Sec. VI.A)

reaction_wheels:                # three balanced wheels along the body axes (Sec. VI.A)
  spin_inertia_kg_m2: 0.0796    # unstated: Honeywell HR16-class wheel, 50 N.m.s at 6000 rpm
  max_torque_n_m: 0.2           # unstated: HR16 u_max
  max_speed_rpm: 3000.0         # Table III wheel limit
  base_power_w: 0.4             # unstated: per-wheel electronics draw, a common small-wheel figure
  elec_to_mech_efficiency: 0.5  # unstated: motor efficiency for the speed x torque draw

thrusters:                      # body-axis momentum-dumping thrusters (Sec. VI.A)
  torque_per_axis_n_m: 0.7      # unstated: 1 N thruster on a 0.7 m moment arm (about half the hub)
  max_on_time_per_period_s: 0.2 # unstated: 0.2 s per 1 s period, so the mean torque (0.14 N.m) stays below the wheel limit
  minimum_momentum_n_m_s: 2.0   # unstated: h_min of the dump law, about 8 % of the wheel limit

control:                        # MRP feedback, Schaub & Junkins ch. 8 (no integral term)
  k_n_m: 7.0                    # unstated: common gain choice of the authors' group
  p_n_m_s: 35.0                 # unstated: same

imaging:
  image_a_interval_s: 360.0     # T_A, unstated: two decision steps, so the FSM alternates within a pass
  image_b_interval_s: 360.0     # T_B >= T_A (eq. 4), unstated: two decision steps. Sec. IV says the
                                # episode return reaches its maximum of 1 when the correct image type
                                # is taken at every imaging opportunity, so eq. 4 must prefer an image
                                # at every step of a pass flown by the FSM: that holds exactly when
                                # t_step < T_A <= T_B <= 2 t_step (A B A B ...). T_B = 3 steps left
                                # charge/dump steps in the pass (A B A x A B A x), a maximum of 0.8
                                # and a reward optimum off the FSM (tests/unit/imaging_fsm_test.cpp)
  mode_switch_failure_probability: 0.01  # "stochastic failure model" (Sec. VI.A); 1 % per switch (Fig. 5)

randomization:                  # per-episode initial state, drawn from the episode seed (Sec. VI.A)
  wheel_speed_fraction_max: 0.65 # unstated: each wheel uniform in +-0.65 Omega_max: no wheel starts
                                # above Table I's 0.7, but the norm can (up to 1.13), so an unshielded
                                # slew can overspeed a wheel (random policy: 10 of 300 episodes fail
                                # without the shield, 0 with it)
  body_rate_max_rad_s: 0.006    # unstated: each body-rate component uniform in +-0.006 rad/s
  attitude: uniform             # uniform random attitude (a random rotation)
  charge_fraction_min: 0.3      # unstated: battery charge uniform in [0.3, 1.0] of capacity
  charge_fraction_max: 1.0
  target_under_track: false     # off: fly the site's target. On (a training option, not in 000): each
                                # episode places the target under the ground track at a random
                                # decision step (10-90 % of the episode), offset by up to
  target_offset_deg: 10.0       # this much in latitude and longitude, so passes of every direction
                                # and time are seen in training

observation:                    # the 12 values of Sec. V, scaled to order 1
  body_rate_scale_rad_s: 0.01   # rate norm divided by the Table I tumble limit
  time_scale_s: 360.0           # times since images divided by T_B ...
  time_cap_s: 720.0             # ... after capping them at 2 T_B: eq. 4 only compares t with T_A and
                                # T_B, and an uncapped count ties the policy to the time of the
                                # training target's pass (Boulder-trained, uncapped: FSM match 0.76 at
                                # Boulder but 0.28 over the Indian Ocean)

reward:                         # eqs 5-6
  preferred_factor: 1.0
  other_factor: 0.1
  failure_penalty: -1.0
