# In-process environments and observation builders (shared by trainer, eval and the policy node).
file(GLOB_RECURSE CORVUS_ENV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/env/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/observation/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/network/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/ppo/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/policy_file.cpp)
file(GLOB CORVUS_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cpp)
add_library(corvus_env STATIC ${CORVUS_ENV_SOURCES})
target_include_directories(corvus_env PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_env PUBLIC corvus_sim corvus_shield corvus_executive corvus_nav)

# Evaluation of policies on the in-process environments (`corvus eval`).
add_library(corvus_eval STATIC ${CORVUS_EVAL_SOURCES})
target_link_libraries(corvus_eval PUBLIC corvus_env nlohmann_json::nlohmann_json)

# The policy layer's checks of a launch file's small_body nodes, which `corvus launch` hands the
# launcher (launch::LaunchOptions::check_scenario_node).
add_library(corvus_launch_checks STATIC ${CMAKE_CURRENT_SOURCE_DIR}/launch_checks.cpp)
target_link_libraries(corvus_launch_checks PUBLIC corvus_launch PRIVATE corvus_env)
