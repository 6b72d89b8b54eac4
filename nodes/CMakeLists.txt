# Node logic libraries (no DDS) and the corvus command.
file(GLOB CORVUS_SHIELD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shield/*.cpp)
list(REMOVE_ITEM CORVUS_SHIELD_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/shield/main.cpp)  # corvus-shield
list(FILTER CORVUS_SHIELD_SOURCES EXCLUDE REGEX "_(node|components)\\.cpp$")  # node bodies (DDS) go with main.cpp
add_library(corvus_shield STATIC ${CORVUS_SHIELD_SOURCES})
target_include_directories(corvus_shield PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_shield PUBLIC corvus_sim yaml-cpp)
file(GLOB CORVUS_SHIELD_SPECS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shield/specs/*.yaml)
corvus_embed_text(corvus_shield safety_spec_text ${CORVUS_SHIELD_SPECS})

file(GLOB CORVUS_EXECUTIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/executive/*.cpp)
list(REMOVE_ITEM CORVUS_EXECUTIVE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/executive/main.cpp)  # corvus-executive
list(FILTER CORVUS_EXECUTIVE_SOURCES EXCLUDE REGEX "_(node|components)\\.cpp$")  # node bodies (DDS) go with main.cpp
add_library(corvus_executive STATIC ${CORVUS_EXECUTIVE_SOURCES})
target_include_directories(corvus_executive PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_executive PUBLIC corvus_sim)

# corvus_ground: the ground segment's contact plan (DSN windows, outages in force); logic only.
file(GLOB CORVUS_GROUND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ground/*.cpp)
list(REMOVE_ITEM CORVUS_GROUND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ground/main.cpp)  # corvus-ground
list(FILTER CORVUS_GROUND_SOURCES EXCLUDE REGEX "_(node|components)\\.cpp$")
add_library(corvus_ground STATIC ${CORVUS_GROUND_SOURCES})
target_include_directories(corvus_ground PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_ground PUBLIC corvus_sim)

# corvus_nav: the small-body EKF (logic only, no DDS); corvus-nav's main.cpp is the node.
file(GLOB CORVUS_NAV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nav/*.cpp)
list(REMOVE_ITEM CORVUS_NAV_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/nav/main.cpp)  # corvus-nav
list(FILTER CORVUS_NAV_SOURCES EXCLUDE REGEX "_(node|components)\\.cpp$")  # node bodies (DDS) go with main.cpp
add_library(corvus_nav STATIC ${CORVUS_NAV_SOURCES})
target_include_directories(corvus_nav PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_nav PUBLIC corvus_sim)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corvus/CMakeLists.txt)
  add_subdirectory(corvus)
endif()

# ---- corvus_dds: the shared DDS layer (participant from the embedded loopback profile, topic
# table, QoS table, typed writer/reader, heartbeat, shutdown, /dev/shm clean-up). Node main.cpp
# files link it; node logic libraries never do. The message set (corvus_msgs) comes from idl/.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
file(GLOB CORVUS_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/*.cpp)
add_library(corvus_dds STATIC ${CORVUS_DDS_SOURCES})
target_include_directories(corvus_dds PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_dds PUBLIC corvus_msgs fastrtps fastcdr)
corvus_embed_text(corvus_dds dds_profile_text ${CMAKE_CURRENT_SOURCE_DIR}/dds/profiles/corvus_loopback.xml)
# ---- end corvus_dds

# ---- corvus_launch: `corvus launch` — launch files checked against the node parameter schema
# table (nodes/launch/node_schema.hpp, which node executables reuse for their own command lines)
# and the process supervisor. No DDS entities: it links corvus_dds only for the /dev/shm clean-up
# after a killed node and for the participant-id range a respawned node is given.
file(GLOB CORVUS_LAUNCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/launch/*.cpp)
add_library(corvus_launch STATIC ${CORVUS_LAUNCH_SOURCES})
target_include_directories(corvus_launch PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_launch PUBLIC corvus_sim yaml-cpp nlohmann_json::nlohmann_json
                      PRIVATE corvus_dds corvus_env)
# ---- end corvus_launch

# ---- corvus_tools: `corvus topic` (list, info, echo, hz) and `corvus bag` (record, info, play)
# over the DDS layer: pass-through CDR endpoints, discovery of the graph, field reflection of the
# message set, and rosbag2-layout sqlite3 bags.
find_package(SQLite3 REQUIRED)
file(GLOB CORVUS_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_library(corvus_tools STATIC ${CORVUS_TOOLS_SOURCES})
target_include_directories(corvus_tools PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_tools PUBLIC corvus_dds SQLite::SQLite3 yaml-cpp)
# ---- end corvus_tools

# ---- corvus_graph and the node executables: the earth_imaging lockstep graph. corvus_graph is
# the glue every node main.cpp shares (node command line via the launcher's schema, step gate,
# message checks and conversions); the logic stays in the libraries above and in policy/.
file(GLOB CORVUS_GRAPH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/graph/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/step/*.cpp)
add_library(corvus_graph STATIC ${CORVUS_GRAPH_SOURCES})
target_include_directories(corvus_graph PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_graph PUBLIC corvus_eval corvus_dds corvus_launch corvus_ground)
foreach(kind sim nav policy shield executive ground)
  # main.cpp and the scenario bodies it dispatches to (<scenario>_node.cpp).
  file(GLOB node_bodies CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*_node.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*_components.cpp)
  add_executable(corvus-${kind} ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/main.cpp ${node_bodies})
  target_link_libraries(corvus-${kind} PRIVATE corvus_graph)
endforeach()
# ---- end corvus_graph
