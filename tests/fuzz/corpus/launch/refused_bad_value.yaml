# Refused: `warp` is not a sim mode.
launch: bad_value
parameters: {scenario: earth_imaging}
nodes:
  sim: {node: sim, parameters: {seed: 1, mode: warp}, on_exit: shutdown}
