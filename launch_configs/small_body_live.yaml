# The small_body mission of small_body.yaml (seed paper 001), paced at 600x wall clock (the seven
# days in 17 minutes) and served live to Foxglove: the `bridge` node is `corvus bridge` on
# ws://127.0.0.1:8765 (Foxglove: Open connection -> Foxglove WebSocket), advertising every topic
# with its ros2idl schema. A Foxglove client may publish to /ground/outage only, so an operator
# can take a station out from Foxglove's Publish panel, e.g.
#   {"header": {"source": "foxglove"}, "outage_id": 1, "station": "goldstone",
#    "start_ns": 86400000000000, "end_ns": 172800000000000, "reason": "drill"}
# and the ground drops the windows it overlaps, as `corvus outage inject` does.
#   corvus launch launch_configs/small_body_live.yaml --summary build/run/live.json
# Faster or slower: --pace R. Another port: --set nodes.bridge.parameters.port=9090 (0: any free
# port, printed as the bridge starts). Relative paths resolve against this file's directory.
launch: small_body_live
parameters: {scenario: small_body, set: []}
nodes:
  bridge:
    node: bridge
    parameters: {port: 8765, publish: [/ground/outage]}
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
    parameters: {mode: auto}
  sim:
    node: sim
    parameters: {seed: 1000, mode: paced, rate: 600}
    start_delay: 3    # seconds, for a Foxglove already open to reconnect before step 0
    on_exit: shutdown
