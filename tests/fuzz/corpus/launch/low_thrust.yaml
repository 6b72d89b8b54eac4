# The low_thrust transfer through the node graph (issue 14; seed paper 002): a trained policy flies
# the 40 segments of the Earth-Mars transfer in lockstep with sim, nav, policy, shield, executive
# and ground as separate processes, each the component of nodes/scenario_components.hpp's
# low_thrust row. The sim writes the mission summary (`corvus launch ... --summary out.json`), the
# JSON of `corvus eval --scenario low_thrust --episodes 1` with the same seed and policy, and its
# exit stops the graph. Relative paths resolve against this file's directory.
# `parameters.set` reaches every node (one scenario for all), e.g. the control-error environment:
#   corvus launch launch_configs/low_thrust.yaml --set 'parameters.set=[environment=control]'
launch: low_thrust
parameters: {scenario: low_thrust, set: []}
nodes:
  ground:
    node: ground
  executive:
    node: executive
    parameters: {command_deadline_s: 2}
  shield:
    node: shield
    parameters: {enabled: false}   # eq. 8's limiter; off in the paper's protocol
  policy:
    node: policy
    parameters: {policy: ../policy/trained/low_thrust_unp.yaml, deterministic: true}
  nav:
    node: nav
    parameters: {mode: auto}       # eq. 15's observation (eqs 18-19's noise in `observation`)
  sim:
    node: sim
    parameters: {seed: 1000, mode: lockstep, config_deadline_s: 5}
    on_exit: shutdown
