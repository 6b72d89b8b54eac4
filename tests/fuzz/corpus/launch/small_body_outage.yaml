# The DSN outage drill of seed paper 001, Sec. IV.D ("a DSN outage is simulated by simply removing
# the third downlink opportunity"), through the node graph: launch_configs/small_body.yaml with a
# scripted outage of every station over the third prescribed window, [249200 s, 259200 s) (window
# k ends at k x 86400 s and lasts 10,000 s: sim/scenarios/small_body.yaml `dsn`). The ground node
# announces it on /ground/outage and drops the window from /ground/schedule before the episode
# starts; the policy sees the paper's zero indicator there and the sim refuses downlink in it.
# Record it to draw Fig. 12 (buffer level and action probabilities in the window):
#   corvus launch launch_configs/small_body_outage.yaml --record build/run/outage_bag \
#     --summary build/run/outage_summary.json
#   scripts/plot_fig12 build/run/outage_bag build/run/nominal_bag   (a bag of small_body.yaml)
# The same mission in process: corvus eval --scenario small_body --policy
#   policy/trained/small_body.yaml --episodes 1 --seed 1000 --remove-window 3 (same hash).
# An outage can also be injected into a running graph: corvus outage inject --station all
#   --start 249200 --duration 10000 (or before the launch: the ground takes it as it starts).
launch: small_body_outage
parameters: {scenario: small_body, set: []}
nodes:
  ground:
    node: ground
    parameters:
      outages: [{station: all, start_s: 249200, duration_s: 10000}]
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
