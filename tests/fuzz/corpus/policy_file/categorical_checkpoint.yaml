# corvus policy file (format 1): a trained policy and everything needed to fly it.
# Weights: whitespace-separated C99 hexadecimal floats (exact), in the parameter layout
# of policy/network/network_spec.hpp. Other numbers: shortest exact decimals.
corvus_policy: 1
scenario: "earth_imaging"
code_version: "fuzz-seed"
steps_trained: 4096
seed: 7
evaluation_score: 0.75
observation:
  names: ["a", "b", "c"]
  normalization:
    mean: [0.5, 0.5, 0.5]
    var: [2, 2, 2]
    count: 100
    epsilon: 1e-08
    clip: 10
action:
  head: categorical
  names: ["charge", "image"]
network:
  observation_size: 3
  action_size: 2
  hidden: [2]
  activation: tanh
  actor: |
    -0x1.cp-1 -0x1.8p-1 -0x1.4p-1 -0x1p-1
    -0x1.8p-2 -0x1p-2 -0x1p-3 0x0p+0
    0x1p-3 0x1p-2 0x1.8p-2 0x1p-1
    0x1.4p-1 0x1.8p-1
  critic: |
    0x1.4p+0 0x1p+0 0x1.8p-1 0x1p-1
    0x1p-2 -0x0p+0 -0x1p-2 -0x1p-1
    -0x1.8p-1 -0x1p+0 -0x1.4p+0
  log_std: ""
training_config: |
  scenario: earth_imaging
checkpoint:
  vectors:
    "adam_m":
      size: 2
      values: |
        0x1.0624dd2f1a9fcp-10 0x1.0624dd2f1a9fcp-10
  text:
    "rng": "12345"
end_of_policy_file: true
