# A run long enough to be killed mid-way (tests/mpi/ranks_test.sh: a rank that dies): 2
# environments, a checkpoint after every update.
scenario: earth_imaging
scenario_overrides: []
shield: true
total_steps: 2000000
num_envs: 2
rollout_steps: 64
epochs: 1
num_minibatches: 1
network:
  hidden: [32, 32]
  activation: tanh
checkpoint_every_updates: 1
log_every_updates: 1000
