# The paper's own protocol (issue 15): no shield in training or evaluation; a failure (eq. 19:
# collision, empty battery, full buffer, ...) ends the episode with reward -F. Every other key
# is Table 7's shielded config, policy/configs/small_body.yaml.
# PPO training config for small_body (seed paper 001, Herrmann & Schaub, Sec. III-IV), read by
#   corvus train --scenario small_body --config policy/configs/small_body_paper.yaml --out FILE
# Every key is listed (policy/ppo/train_config.hpp has the defaults). The paper trains with
# Stable-Baselines3's PPO (Sec. III.B) and states the learning rate, the number of epochs, the
# "batch size" and the network (Sec. IV.A-IV.B, Figs. 8 and 10); every other value is CleanRL
# ppo.py's default unless noted, with SB3's where it differs said in the comment.
scenario: small_body
scenario_overrides: []          # Table 7's training set-up: the truth observation, 12 actions, eq. 18
                                # with A = B = C = D = 0.25, F = 1 (the mdp defaults). Table 8's adds
                                # --set mdp.observation=ekf --set mdp.navigation_action=true.
shield: false                   # the post-posed shield of nodes/shield/specs/small_body.yaml (the
                                # paper has none; `shield: false` trains on eq. 19's penalty alone)

total_steps: 3000000            # unstated (Fig. 9 plots the reward against the steps without a
                                # total): 750 updates; see the note at the end of this file
num_envs: 8                     # M actors (Algorithm 2); unstated
rollout_steps: 500              # about 1.7 seven-day episodes (~300 decision steps) per actor
epochs: 100                     # K = 100 epochs (Sec. IV.A: the best of the search, Fig. 8a)
num_minibatches: 2              # minibatches of 2000: the paper's "batch size = 2000" is SB3's
                                # batch_size, the minibatch of each gradient step (Sec. IV.A)

learning_rate: 0.00003          # 3e-5 (Sec. IV.A, fixed for every search)
anneal_learning_rate: false     # held constant, as the paper's SB3 does by default (CleanRL anneals)
clip_range: 0.2                 # CleanRL / SB3 default
anneal_clip_range: false        # CleanRL / SB3 keep it constant
value_clip_range: 0.0           # off (CleanRL's clip_vloss is on, SB3's clip_range_vf is None)
gamma: 0.99                     # unstated (Sec. II.F only says gamma < 1); CleanRL / SB3 default.
                                # 100 decision steps of 2000 s: about 2.3 days, longer than the 24-h
                                # gap between downlink windows that links collection to its reward
gae_lambda: 0.95                # CleanRL / SB3 default
entropy_coef: 0.01              # CleanRL default (SB3's is 0.0)
value_coef: 0.5                 # CleanRL / SB3 default
max_grad_norm: 0.5              # CleanRL / SB3 default
normalize_advantages: true      # per minibatch (CleanRL / SB3)

normalize_observations: true    # eq. 16 is scaled to about [-1, 1] already (Sec. II.G); the running
observation_clip: 10.0          # normaliser centres it; clip as SB3 VecNormalize
reward_scaling: true            # eq. 18's rewards are small (1/40 per image, 1/6000 per map point):
reward_clip: 10.0               # divided by the running std of the discounted return (Engstrom et
                                # al. 2020), clipped as SB3 VecNormalize

network:
  hidden: [320]                 # width 320, depth 1: the policies of Sec. IV.B-IV.C ("the network
                                # width is increased to 320"; the search's best was 160 x 1, Fig. 8b)
  activation: tanh              # SB3 MlpPolicy's default (unstated)
  initial_log_std: 0.0          # unused: categorical head (12 or 13 flight modes)

schedules: []                   # no environment-parameter schedules

checkpoint_every_updates: 25    # every 100,000 steps
log_every_updates: 5            # a progress line every 20,000 steps

# Note on the budget. Measured here (2026-12-25) with --threads 1, the other core training too:
# 900-980 environment steps per second including learning (40 % of it the rollouts), so these
# 3e6 steps (750 updates) took 55 minutes. The paper's total is unstated (it trained
# on a 64-core node); edit total_steps for a longer run.
