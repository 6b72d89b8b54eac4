# Refused: `respawnn` is a typo.
launch: unknown_key
parameters: {scenario: earth_imaging}
nodes:
  sim: {node: sim, parameters: {seed: 1}, on_exit: shutdown, respawnn: true}
