# corvus_allocation_counter: counts heap allocations (a replacement operator new), for the
# allocation checks of tests and benchmarks.
add_library(corvus_allocation_counter STATIC allocation_counter.cpp)
corvus_headers(corvus_allocation_counter FILES nodes/corvus/allocation_counter.hpp)

# The `corvus` command: one executable with verbs, as `ros2` has. The top layer: it trains
# (corvus_ppo), evaluates, launches, inspects and benchmarks. corvus_cli is everything but main()
# (the verbs on one CLI11 app), which tests/fuzz/cli_fuzz.cpp parses without running a command.
add_library(corvus_cli STATIC app.cpp eval_command.cpp bench_command.cpp bench_support.cpp
                       dds_bench.cpp small_body_bench.cpp low_thrust_bench.cpp train_command.cpp
                       launch_command.cpp topic_command.cpp bag_command.cpp outage_command.cpp
                       optimize_command.cpp fault_command.cpp mpi_world.cpp
                       train_bench.cpp bridge_command.cpp progress.cpp security_command.cpp)
corvus_headers(corvus_cli FILES
  nodes/corvus/app.hpp
  nodes/corvus/bench_support.hpp
  nodes/corvus/commands.hpp
  nodes/corvus/dds_bench.hpp
  nodes/corvus/inject_support.hpp
  nodes/corvus/low_thrust_bench.hpp
  nodes/corvus/mpi_world.hpp
  nodes/corvus/progress.hpp
  nodes/corvus/train_bench.hpp
  nodes/corvus/small_body_bench.hpp
  nodes/corvus/tool_verb.hpp)
# `corvus bench graph` and `bench small_body` default to the launch files and policies of this
# source tree.
target_compile_definitions(corvus_cli PRIVATE CORVUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(corvus_cli PUBLIC corvus_eval corvus_ppo corvus_launch corvus_launch_checks
                      corvus_tools corvus_allocation_counter corvus_optimize CLI11::CLI11
                      spdlog::spdlog)
# MPI ranks for `corvus train` and `corvus eval` (mpirun -np R corvus ...): FindMPI's C API,
# private to the one source that calls it. Without it (CORVUS_MPI=OFF or none found) corvus runs
# in one process as before and refuses to be started on several ranks.
if(CORVUS_MPI AND MPI_CXX_FOUND)
  target_link_libraries(corvus_cli PRIVATE MPI::MPI_CXX)
  set_property(SOURCE mpi_world.cpp APPEND PROPERTY COMPILE_DEFINITIONS CORVUS_HAVE_MPI=1)
  set_property(SOURCE train_bench.cpp APPEND PROPERTY COMPILE_DEFINITIONS
               CORVUS_MPIEXEC="${MPIEXEC_EXECUTABLE}")
else()
  set_property(SOURCE mpi_world.cpp APPEND PROPERTY COMPILE_DEFINITIONS CORVUS_HAVE_MPI=0)
endif()
add_executable(corvus main.cpp)
target_link_libraries(corvus PRIVATE corvus_cli)
