# The `corvus` command: one executable with verbs, as `ros2` has.
add_library(corvus_allocation_counter STATIC allocation_counter.cpp)
target_include_directories(corvus_allocation_counter PUBLIC ${CMAKE_SOURCE_DIR})

add_executable(corvus main.cpp eval_command.cpp bench_command.cpp bench_support.cpp dds_bench.cpp
                      small_body_bench.cpp train_command.cpp launch_command.cpp topic_command.cpp
                      bag_command.cpp outage_command.cpp)
# `corvus bench graph` and `bench small_body` default to the launch files and policies of this
# source tree.
target_compile_definitions(corvus PRIVATE CORVUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(corvus PRIVATE corvus_eval corvus_allocation_counter CLI11::CLI11 spdlog::spdlog)
target_link_libraries(corvus PRIVATE corvus_launch corvus_launch_checks)
target_link_libraries(corvus PRIVATE corvus_tools)
