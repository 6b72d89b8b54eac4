# Refused: `warp` is not a node kind.
launch: unknown_kind
parameters: {scenario: earth_imaging}
nodes:
  sim: {node: sim, parameters: {seed: 1}, on_exit: shutdown}
  engine: {node: warp}
