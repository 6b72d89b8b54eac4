# corvus_sim: dynamics, subsystems and scenario definitions, and the base utilities every library
# shares (sim/base: whole-file writes, the code version). Pure C++ and Eigen; no DDS.
file(GLOB_RECURSE CORVUS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(corvus_sim STATIC ${CORVUS_SIM_SOURCES})
target_include_directories(corvus_sim PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(corvus_sim PUBLIC Eigen3::Eigen yaml-cpp corvus_version)
file(GLOB CORVUS_SCENARIO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml)
corvus_embed_text(corvus_sim scenario_text ${CORVUS_SCENARIO_FILES})
