# The earth_imaging mission of earth_imaging.yaml across two machines (a hardware-in-the-loop
# bench): the flight software (nav, policy, shield, executive) on the flight computer, the
# simulator and the ground on the simulation host, discovering each other through a Fast DDS
# discovery server (fastdds-tools' fast-discovery-server, started by the simulation host's
# launcher). Each host's nodes use shared memory among themselves and UDPv4 on the address named
# here alone; nothing is multicast. On each machine, with its own name:
#   simulation$ corvus launch launch_configs/earth_imaging_two_hosts.yaml --host simulation \
#                 --summary run.json
#   flight$     corvus launch launch_configs/earth_imaging_two_hosts.yaml --host flight
# Put each machine's address below (or --set hosts.flight.address=...); `discovery: {mode: peers}`
# announces to both addresses instead of using a server. docs/node_graph.md, "Two machines".
launch: earth_imaging_two_hosts
hosts:
  flight: {address: 10.77.0.1}
  simulation: {address: 10.77.0.2}
discovery: {mode: server, host: simulation, port: 11811}
parameters: {scenario: earth_imaging, set: []}
nodes:
  ground:
    node: ground
    host: simulation
  executive:
    node: executive
    host: flight
    parameters: {safe_mode: charge, command_deadline_s: 2}
  shield:
    node: shield
    host: flight
    parameters: {enabled: true}
  policy:
    node: policy
    host: flight
    parameters: {policy: ../policy/trained/earth_imaging.yaml, deterministic: true}
  nav:
    node: nav
    host: flight
    parameters: {mode: truth}
  sim:
    node: sim
    host: simulation
    parameters: {seed: 1000000, mode: lockstep, config_deadline_s: 5}
    on_exit: shutdown
