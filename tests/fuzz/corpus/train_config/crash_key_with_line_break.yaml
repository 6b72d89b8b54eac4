#"\n" PPO training config for π_mte1 of seed paper 002 (Zavoli & Federici), the Earth-Mars transfer in the
# 'missed_thrust' environment (Table 5), read by
#   corvus train --scenario low_thrust --config policy/configs/low_thrust_mte1.yaml --out FILE
# Table 3 (separate 64-64 tanh actor and critic, 3 outputs) and Table 4 (γ, λ, the value
# coefficient, the annealed learning rate and clip range, the entropy coefficient, 30 epochs) are
# the paper's; eq. 37's ε schedule is the `schedules` entry. Values the paper leaves unstated say so.
scenario: low_thrust
scenario_overrides: [environment=missed_thrust]
shield: false                   # the paper flies no shield (eq. 8 is a penalty, eq. 25)

total_steps: 5000000            # the paper needed 80e6-200e6 for the robust policies (10-12 h); this budget,
                                # what it reaches andtime it takes: docs/low_thrust.md
num_envs: 8                     # unstated
rollout_steps: 128             # unstated: Stable Baselines PPO2's default n_steps (the paper's implementation);
                                # 320 (whole episodes) learnt slower: docs/low_thrust.md
epochs: 30                      # n_opt (Table 4)
num_minibatches: 4              # n_b (Table 4)

learning_rate: 0.00025          # α = 2.5e-4 (1 − t/T) (Table 4)
anneal_learning_rate: true
clip_range: 0.3                 # ϵ = 0.3 (1 − t/T) (Table 4)
anneal_clip_range: true
value_clip_range: 0.0           # unstated: off
gamma: 0.9999                   # Table 4
gae_lambda: 0.99                # Table 4
entropy_coef: 4.75e-8           # c2 (Table 4)
value_coef: 0.5                 # c1 (Table 4)
max_grad_norm: 0.5              # unstated: CleanRL's default
normalize_advantages: true      # unstated: CleanRL's default

normalize_observations: false   # eq. 15 is O(1) in the paper's units already
observation_clip: 10.0
reward_scaling: false           # the rewards are the propellant fraction and penalties, O(1)
reward_clip: 10.0

network:
  hidden: [64, 64]              # Table 3, actor and critic alike
" activation: tanh              # Table 3
  initial_log_std: -0.5         # unstated: σ ≈ 0.6 of the action range at the start

# Eq. 37: ε = 0.01 for the first T/2 training steps, 0.001 for the second (a step at T/2: the
# schedule is linear between the two fractions, which are a millionth apart).
schedules:
  - {parameter: terminal_tolerance, start: 0.01, end: 0.001, start_fraction: 0.5,
     end_fraction: 1}

checkpoint_every_updates: 100
log_every_updates: 20
