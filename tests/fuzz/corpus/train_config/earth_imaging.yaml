# PPO training config for earth_imaging (seed paper 000, Nazmy et al., Sec. VI.B), read by
#   corvus train --scenario earth_imaging --config policy/configs/earth_imaging.yaml --out FILE
# Every key is listed (policy/ppo/train_config.hpp has the defaults). The paper trained with the
# stable-baselines PPO2 for 5e6 steps on a 24-core workstation; it states the learning rate, the
# network and gamma, and the other values are PPO2's / CleanRL ppo.py's defaults unless noted.
scenario: earth_imaging
scenario_overrides: []          # Boulder, as the paper trains (Sec. VI.C); `--set` adds overrides.
                                # The shipped policy adds --set randomization.target_under_track=true:
                                # each training episode puts the target under a random part of the
                                # ground track, so the policy sees passes of every direction and time
                                # (Boulder only generalised to the Indian Ocean but not to the Moon:
                                # docs/policy_earth_imaging.md).
shield: true                    # train with the post-posed shield on (Sec. IV; issue 3)

total_steps: 5000000            # 5e6 as the paper (Sec. VI.B): see the note at the end of this file
num_envs: 16                    # 16 x 128 = 2048 steps per update (CleanRL's Atari batch is 8 x 128)
rollout_steps: 128              # about 1.4 episodes (90 decision steps) per env per rollout
epochs: 4                       # PPO2 / CleanRL default
num_minibatches: 4              # minibatches of 512 (PPO2 default nminibatches=4)

learning_rate: 0.00025          # alpha = 0.00025 (Sec. VI.B)
anneal_learning_rate: true      # linear to 0 (PPO2 takes a schedule; CleanRL anneals by default)
clip_range: 0.2                 # PPO2 / CleanRL default
anneal_clip_range: false        # CleanRL keeps it constant
value_clip_range: 0.0           # off: Engstrom et al. 2020 and Andrychowicz et al. 2021 find value
                                # clipping does not help (PPO2 clips at 0.2 by default)
gamma: 0.99                     # gamma = 0.99 (Sec. IV.C)
gae_lambda: 0.95                # PPO2 / CleanRL default
entropy_coef: 0.01              # PPO2 / CleanRL default for discrete actions
value_coef: 0.5                 # PPO2 / CleanRL default
max_grad_norm: 0.5              # PPO2 / CleanRL default
normalize_advantages: true      # per minibatch (CleanRL)

normalize_observations: true    # the observations are scaled to order 1 already (Sec. V), the
observation_clip: 10.0          # running normaliser centres them; clip as SB3 VecNormalize
reward_scaling: true            # rewards are small and sparse (f/N = 0.1 per preferred image,
reward_clip: 10.0               # 10 access steps per 90-step episode): divided by the running std
                                # of the discounted return (Engstrom et al. 2020), clipped as SB3

network:
  hidden: [96, 96]              # "[96, 96]" (Sec. VI.B)
  activation: tanh              # "hyperbolic tangent activation" (Sec. VI.B)
  initial_log_std: 0.0          # unused: categorical head (4 flight modes)

schedules: []                   # no environment-parameter schedules for earth_imaging

checkpoint_every_updates: 50    # about every 100k steps
log_every_updates: 10           # a progress line about every 20k steps

# Note on the budget. The trainer runs about 16,000-18,000 environment steps per second including
# learning with --threads 2 on the 2-core development machine (the environment alone: about
# 14,000 steps/s per core), so the paper's 5e6 steps take about 5 minutes here, against the
# paper's 24-core workstation. total_steps is rounded down to whole updates: 2441 updates of
# 2048 steps = 4,999,168 steps. Measured here (seed 1, 2 threads): the mean training return
# passes the baseline policy's (0.958) after about 1e5 steps and ends near 0.99, with no
# failures; the deterministic policy scored 0.995 on 100 unseen seeds (`corvus eval`).
