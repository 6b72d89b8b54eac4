# Node logic libraries (no DDS, over corvus_sim), the DDS layer, the launcher, the step components
# and the runners: the node executables and the corvus command.

# corvus_shield: the safety game, its specs and the shield that enforces it; logic only.
add_library(corvus_shield STATIC
  shield/safety_game.cpp
  shield/safety_spec.cpp
  shield/shield.cpp
  shield/small_body_shield_inputs.cpp)
corvus_headers(corvus_shield FILES
  nodes/shield/earth_imaging_shield_inputs.hpp
  nodes/shield/safety_game.hpp
  nodes/shield/safety_spec.hpp
  nodes/shield/shield.hpp
  nodes/shield/small_body_shield_inputs.hpp)
target_link_libraries(corvus_shield PUBLIC corvus_sim yaml-cpp)
corvus_embed_text(corvus_shield safety_spec_text
  ${CMAKE_CURRENT_SOURCE_DIR}/shield/specs/earth_imaging.yaml
  ${CMAKE_CURRENT_SOURCE_DIR}/shield/specs/small_body.yaml)

# corvus_executive: the mode executives of both scenarios and the imaging state machine; logic only.
add_library(corvus_executive STATIC
  executive/earth_imaging_executive.cpp
  executive/imaging_fsm.cpp
  executive/small_body_executive.cpp)
corvus_headers(corvus_executive FILES
  nodes/executive/earth_imaging_executive.hpp
  nodes/executive/imaging_fsm.hpp
  nodes/executive/mode_executive.hpp
  nodes/executive/small_body_executive.hpp)
target_link_libraries(corvus_executive PUBLIC corvus_sim)

# corvus_ground: the ground segment's contact plan (DSN windows, outages in force); logic only.
add_library(corvus_ground STATIC ground/ground_schedule.cpp)
corvus_headers(corvus_ground FILES nodes/ground/ground_schedule.hpp)
target_link_libraries(corvus_ground PUBLIC corvus_sim)

# corvus_nav: the small-body EKF; logic only.
add_library(corvus_nav STATIC nav/ekf.cpp)
corvus_headers(corvus_nav FILES nodes/nav/ekf.hpp)
target_link_libraries(corvus_nav PUBLIC corvus_sim)

# corvus_security: DDS Security keystores (identity and permissions CAs, node enclaves, governance
# and permissions documents signed S/MIME) with the OpenSSL library; file generation only, no DDS.
find_package(OpenSSL REQUIRED)
add_library(corvus_security STATIC security/keystore.cpp)
corvus_headers(corvus_security DIRS nodes/security)
target_link_libraries(corvus_security PUBLIC corvus_sim PRIVATE OpenSSL::Crypto)

# corvus_dds: the shared DDS layer (participant from the embedded loopback profile, topic table,
# QoS table, typed writer/reader, heartbeat, shutdown, /dev/shm clean-up). Runners link it; node
# logic libraries, policy/ and the step components never do. The message set (corvus_msgs) comes
# from idl/.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
add_library(corvus_dds STATIC
  dds/heartbeat.cpp
  dds/participant.cpp
  dds/qos.cpp
  dds/shm_cleanup.cpp
  dds/shutdown.cpp
  dds/status.cpp
  dds/topics.cpp)
corvus_headers(corvus_dds DIRS nodes/dds)
target_link_libraries(corvus_dds PUBLIC corvus_msgs fastrtps fastcdr corvus_security)
corvus_embed_text(corvus_dds dds_profile_text ${CMAKE_CURRENT_SOURCE_DIR}/dds/profiles/corvus_loopback.xml)

# corvus_launch: `corvus launch` — launch files checked against the node parameter schema table
# (nodes/launch/node_schema.hpp, which node executables reuse for their own command lines) and
# the process supervisor. No DDS entities: it links corvus_dds only for the /dev/shm clean-up after
# a killed node and for the participant-id range a respawned node is given. The checks of a
# scenario above corvus_sim (small_body: policy/) come in through LaunchOptions.
add_library(corvus_launch STATIC
  launch/child_process.cpp
  launch/host_profile.cpp
  launch/launch_file.cpp
  launch/launch_report.cpp
  launch/line_prefixer.cpp
  launch/node_schema.cpp
  launch/security_roles.cpp
  launch/signal_pipe.cpp
  launch/supervisor.cpp
  launch/unique_fd.cpp)
corvus_headers(corvus_launch DIRS nodes/launch)
target_link_libraries(corvus_launch PUBLIC corvus_sim yaml-cpp nlohmann_json::nlohmann_json
                      corvus_dds)

# corvus_step: what the step components are written in, DDS-free: the step-component interface,
# the node runtime (command line, logs, step gate, scenario loading) and the scenarios' message
# checks and conversions.
add_library(corvus_step STATIC
  step/earth_imaging_messages.cpp
  step/low_thrust_messages.cpp
  step/node_runtime.cpp
  step/small_body_messages.cpp)
corvus_headers(corvus_step DIRS nodes/step)
target_link_libraries(corvus_step PUBLIC corvus_msgs corvus_launch corvus_env corvus_shield
                      corvus_executive corvus_nav)

# corvus_components: the components of every participant (sim, nav, policy, shield, executive and
# ground; both scenarios), DDS-free; the runners (corvus_graph) make them nodes and the in-process
# runner (corvus_inprocess) steps them.
add_library(corvus_components STATIC
  executive/executive_components.cpp
  ground/ground_components.cpp
  nav/nav_components.cpp
  policy/policy_components.cpp
  shield/shield_components.cpp
  sim/sim_components.cpp)
corvus_headers(corvus_components FILES
  nodes/executive/executive_components.hpp
  nodes/ground/ground_components.hpp
  nodes/nav/nav_components.hpp
  nodes/policy/policy_components.hpp
  nodes/scenario_components.hpp
  nodes/shield/shield_components.hpp
  nodes/sim/sim_components.hpp)
target_link_libraries(corvus_components PUBLIC corvus_step corvus_env corvus_shield
                      corvus_executive corvus_nav corvus_ground)

# corvus_graph: the runner every node executable shares (DDS endpoints of a node, the graph runner
# of step components, the exact-step synchroniser, the paced schedule, the sim's /fsw/config
# intake and mission statistics).
add_library(corvus_graph STATIC
  graph/component_ports.cpp
  graph/mission_stats.cpp
  graph/node_dds.cpp
  graph/source_gate.cpp)
corvus_headers(corvus_graph DIRS nodes/graph)
target_link_libraries(corvus_graph PUBLIC corvus_step corvus_dds corvus_launch
                      PRIVATE nlohmann_json::nlohmann_json)

# The node executables corvus-<kind>: main.cpp and the scenario bodies it dispatches to.
add_executable(corvus-sim sim/main.cpp sim/sim_missions.cpp)
target_link_libraries(corvus-sim PRIVATE corvus_graph corvus_components corvus_eval)
corvus_headers(corvus-sim FILES nodes/sim/sim_missions.hpp)
foreach(kind ground nav policy shield executive)
  add_executable(corvus-${kind} ${kind}/main.cpp)
  target_link_libraries(corvus-${kind} PRIVATE corvus_graph corvus_components)
endforeach()

# corvus_tools: `corvus topic` (list, info, echo, hz) and `corvus bag` (record, info, play,
# export) over the DDS layer: pass-through CDR endpoints, discovery of the graph, field reflection
# of the message set, and bags in rosbag2's sqlite3 layout or MCAP (zstd chunks with libzstd).
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(corvus_tools STATIC
  tools/bag_export.cpp
  tools/bag_files.cpp
  tools/bag_player.cpp
  tools/bag_recorder.cpp
  tools/bag_storage.cpp
  tools/bridge.cpp
  tools/graph.cpp
  tools/mcap.cpp
  tools/message_value.cpp
  tools/raw_endpoint.cpp
  tools/ros2idl.cpp
  tools/sqlite.cpp
  tools/topic_tools.cpp
  tools/ws_server.cpp)
# websocketpp 0.8.2 does not compile as C++20: its one user is built as C++17.
set_source_files_properties(tools/ws_server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
corvus_headers(corvus_tools DIRS nodes/tools)
# The bridge: websocketpp (Debian's libwebsocketpp-dev, over Boost.Asio) and nlohmann JSON.
find_package(websocketpp REQUIRED)
find_package(Boost REQUIRED)
find_package(Threads REQUIRED)
target_link_libraries(corvus_tools PUBLIC corvus_dds SQLite::SQLite3 yaml-cpp PRIVATE corvus_sim
                      PkgConfig::ZSTD websocketpp::websocketpp Boost::boost Threads::Threads
                      nlohmann_json::nlohmann_json)

add_subdirectory(corvus)
