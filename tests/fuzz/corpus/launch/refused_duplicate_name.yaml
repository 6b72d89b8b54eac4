# Refused: two nodes named sim.
launch: duplicate_name
parameters: {scenario: earth_imaging}
nodes:
  sim: {node: sim, parameters: {seed: 1}, on_exit: shutdown}
  sim: {node: sim, parameters: {seed: 2}}
