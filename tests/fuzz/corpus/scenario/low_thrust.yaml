# low_thrust: the time-fixed minimum-fuel Earth-Mars rendezvous of Zavoli & Federici,
# "Reinforcement Learning for Robust Trajectory Design of Interplanetary Missions" (seed paper
# 002; "the paper" below), with the problem data of Lantoine & Russell that the paper's Table 1
# repeats. Dimensional values as the paper prints them (km, km/s, s, kg, N); the model runs in
# the paper's non-dimensional units (r̄ = the Earth-Sun mean distance, v̄ = √(μ☉/r̄), t̄ = r̄/v̄,
# m̄ = m0). Override any key with `--set key.path=value` (e.g. `--set environment=control`).
scenario: low_thrust
version: 1

# Which of the paper's environments to fly (Sec. "Formulating an Earth-Mars Mission", Table 5):
# unperturbed (π_unp), state (π_st, eqs 16-17), observation (π_obs, eqs 18-19), control (π_ctr,
# eqs 20-22), missed_thrust (π_mte,1: one MTE per episode) or missed_thrusts (π_mte,2: an MTE of
# up to n_mte successive steps).
environment: unperturbed

units:
  length_km: 149.6e6            # r̄, the Earth-Sun mean distance (Sec. "Problem statement")

transfer:
  segments: 40                  # N (Table 1)
  # Table 1 prints 358.79 d; the authors' code and the masses they report (600.23 kg RL,
  # 599.98 kg indirect) use 348.79 d = 5.99979199 t̄ (DESIGN.md), which is the default here.
  transfer_time_days: 348.79
  max_thrust_n: 0.50            # T_max (Table 1)
  exhaust_velocity_km_s: 19.6133  # u_eq (Table 1)
  initial_mass_kg: 1000.0       # m0 (Table 1)
  sun_mu_km3_s2: 132712440018.0  # μ☉ (Table 1)
  earth_position_km: [-140699693.0, -51614428.0, 980.0]        # r⊕ (Table 1)
  earth_velocity_km_s: [9.774596, -28.07828, 4.337725e-4]      # v⊕ (Table 1)
  mars_position_km: [-172682023.0, 176959469.0, 7948912.0]     # r_d (Table 1)
  mars_velocity_km_s: [-16.427384, -14.860506, 9.21486e-2]     # v_d (Table 1)

uncertainty:                    # Table 2
  position_sigma_km: 1.0        # σ_r (state and observation)
  velocity_sigma_km_s: 0.05     # σ_v (state and observation)
  euler_sigma_deg: 1.0          # σ_φ = σ_ϑ = σ_ψ
  magnitude_sigma: 0.05         # σ_u
  mte_probability: 0.1          # p_mte: an MTE goes on for another step with this probability
  mte_max_steps: 3              # n_mte

reward:                         # eqs 23-26
  impulse_penalty: 100.0        # λ1, on the ΔV above eq 8's limit (non-dimensional)
  terminal_penalty: 50.0        # λ2, on the relative terminal error above the tolerance
  terminal_tolerance: 1.0e-3    # ε of eq. 26 (eq. 37 schedules it during training)

# Success (the paper's Monte Carlo, DESIGN.md): both relative terminal errors below this, whatever
# ε the reward uses.
success_tolerance: 1.0e-3
