# A short earth_imaging training run for the MPI tests (tests/mpi/ranks_test.sh): 6 environments
# (shared 6 / 3+3 / 2+2+2 by 1, 2 and 3 ranks), minibatches of 384 samples = 3 gradient chunks of
# 128 (3 / 1+2 / 1+1+1 chunks a rank): train_small.yaml with 4 updates, which the tests resume
# from that run's 2-update checkpoint.
scenario: earth_imaging
scenario_overrides: []
shield: true
total_steps: 1536
num_envs: 6
rollout_steps: 64
epochs: 2
num_minibatches: 1
learning_rate: 0.00025
network:
  hidden: [32, 32]
  activation: tanh
checkpoint_every_updates: 1
log_every_updates: 1
