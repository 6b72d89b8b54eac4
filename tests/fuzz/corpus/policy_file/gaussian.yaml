# corvus policy file (format 1): a trained policy and everything needed to fly it.
# Weights: whitespace-separated C99 hexadecimal floats (exact), in the parameter layout
# of policy/network/network_spec.hpp. Other numbers: shortest exact decimals.
corvus_policy: 1
scenario: "low_thrust"
code_version: "fuzz-seed"
steps_trained: 4096
seed: 7
evaluation_score: .nan
observation:
  names: ["a", "b", "c"]
  normalization:
    mean: [0.5, 0.5, 0.5]
    var: [2, 2, 2]
    count: 100
    epsilon: 1e-08
    clip: 10
action:
  head: gaussian
  names: ["x", "y"]
network:
  observation_size: 3
  action_size: 2
  hidden: [2]
  activation: relu
  actor: |
    -0x1.cp-1 -0x1.8p-1 -0x1.4p-1 -0x1p-1
    -0x1.8p-2 -0x1p-2 -0x1p-3 0x0p+0
    0x1p-3 0x1p-2 0x1.8p-2 0x1p-1
    0x1.4p-1 0x1.8p-1
  critic: |
    0x1.4p+0 0x1p+0 0x1.8p-1 0x1p-1
    0x1p-2 -0x0p+0 -0x1p-2 -0x1p-1
    -0x1.8p-1 -0x1p+0 -0x1.4p+0
  log_std: |
    -0x1p-1 -0x1p-1
training_config: |
  scenario: low_thrust
end_of_policy_file: true
