# Refused: a sim node needs a seed.
launch: missing_parameter
parameters: {scenario: earth_imaging}
nodes:
  sim: {node: sim, on_exit: shutdown}
