# A graph without a sim node: --summary and --pace are refused.
launch: no_sim
nodes:
  nav: {node: nav, parameters: {scenario: earth_imaging}}
