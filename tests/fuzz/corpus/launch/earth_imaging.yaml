# The earth_imaging mission through the node graph (issue 4): the shipped policy flies Boulder in
# lockstep; the sim writes the mission summary (`corvus launch ... --summary out.json`) and its
# exit stops the graph. Relative paths resolve against this file's directory.
# `parameters` reach every node that takes them: `set` (scenario overrides) reaches sim, policy and
# executive, so `corvus launch ... --set 'parameters.set=[site=lunar]'` flies the Moon everywhere.
# `corvus launch ... --pace R` flies it paced at R x wall clock instead of lockstep.
launch: earth_imaging
parameters: {scenario: earth_imaging, set: []}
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
    parameters: {policy: ../policy/trained/earth_imaging.yaml, deterministic: true}
  nav:
    node: nav
    parameters: {mode: truth}
  sim:
    node: sim
    parameters: {seed: 1000000, mode: lockstep, config_deadline_s: 5}
    on_exit: shutdown
