# The missed-thrust drill of issue 14 (seed paper 002, "Missed Thrust Events"): the low_thrust
# graph of low_thrust.yaml flown by π_mte,1, with the ground announcing a scripted fault on
# /fault/thruster before the episode starts: the thruster misses the impulses of segments 20-22
# (k̂ = 20, three segments, n_mte of Table 2). The sim waits for the ground's end-of-faults marker,
# so the event is flown exactly where it is scripted, and the summary (`--summary out.json`) equals
#   corvus eval --scenario low_thrust --policy policy/trained/low_thrust_mte1.yaml --episodes 1 \
#     --missed-thrust-start-step 20 --missed-thrust-steps 3 --seed 1000
# field for field; its `faults` list and the recorded /fault/thruster samples record the event.
# On a running graph, `corvus fault inject --missed-thrust --start-step K --steps N` sends one.
launch: low_thrust_mte
parameters: {scenario: low_thrust, set: []}
nodes:
  ground:
    node: ground
    parameters: {missed_thrust_start_step: 20, missed_thrust_steps: 3}
  executive:
    node: executive
    parameters: {command_deadline_s: 2}
  shield:
    node: shield
    parameters: {enabled: false}
  policy:
    node: policy
    parameters: {policy: ../policy/trained/low_thrust_mte1.yaml, deterministic: true}
  nav:
    node: nav
    parameters: {mode: auto}
  sim:
    node: sim
    parameters: {seed: 1000, mode: lockstep, config_deadline_s: 5}
    on_exit: shutdown
