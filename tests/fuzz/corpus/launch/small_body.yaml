# The small_body mission through the node graph (issue 5; seed paper 001): the shipped policy,
# trained on the truth observation, flies seven days at the Bennu-like asteroid in lockstep with
# sim, nav, policy, shield, executive and ground as separate processes. The sim writes the mission
# summary (`corvus launch ... --summary out.json`) and its exit stops the graph. Relative paths
# resolve against this file's directory.
# `parameters` reach every node that takes them: `set` (scenario and mdp overrides) reaches sim,
# nav, policy, shield, executive and ground, so they all fly one setup. The EKF column of Table 7:
#   corvus launch launch_configs/small_body.yaml \
#     --set 'parameters.set=[mdp.observation=ekf_estimate]'
# The same seed through `corvus eval --scenario small_body --policy policy/trained/small_body.yaml
# --episodes 1 --seed 1000` gives the same trajectory hash.
launch: small_body
parameters: {scenario: small_body, set: []}
nodes:
  ground:
    node: ground
  executive:
    node: executive
    parameters: {safe_mode: charge, command_deadline_s: 2}
  shield:
    node: shield
    parameters: {enabled: true}
  policy:
    node: policy
    parameters: {policy: ../policy/trained/small_body.yaml, deterministic: true}
  nav:
    node: nav
    parameters: {mode: auto}   # truth, measurement or ekf: what mdp.observation needs
  sim:
    node: sim
    parameters: {seed: 1000, mode: lockstep, config_deadline_s: 5}
    on_exit: shutdown
