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
  min_elevation_deg: 58.0       # unstated: gives the "almost exactly 30 minutes" of Boulder access (Sec. VI.A):
                                # 29-30 min per pass (10 decision steps); 30 deg would give 61 min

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
  p_n_m_s: 35.0
  integral_gain: 0.1

imaging:
  image_a_interval_s: 360.0     # T_A, unstated: two decision steps, so the FSM alternates within a pass
  image_b_interval_s: 540.0     # T_B >= T_A (eq. 4), unstated: three decision steps
  mode_switch_failure_probability: 0.01  # "stochastic failure model" (Sec. VI.A); 1 % per switch (Fig. 5)

randomization:                  # per-episode initial state, drawn from the episode seed (Sec. VI.A)
  wheel_speed_fraction_max: 0.5 # unstated: each wheel uniform in +-0.5 Omega_max
  body_rate_max_rad_s: 0.006    # unstated: each body-rate component uniform in +-0.006 rad/s
  attitude: uniform             # uniform random attitude (a random rotation)
  charge_fraction_min: 0.3      # unstated: battery charge uniform in [0.3, 1.0] of capacity
  charge_fraction_max: 1.0

observation:                    # the 12 values of Sec. V, scaled to order 1
  body_rate_scale_rad_s: 0.01   # rate norm divided by the Table I tumble limit
  time_scale_s: 1800.0          # times since images divided by 30 min (one pass)

reward:                         # eqs 5-6
  preferred_factor: 1.0
  other_factor: 0.1
  failure_penalty: -1.0
