cmake_minimum_required(VERSION 3.25)
project(corvus VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra -Wpedantic)
# No a * b + c contracted into one fused multiply-add: GCC does it by default in C++ wherever the
# target has FMA (AVX-512F code in mlp.cpp, any FMA-native CPU), and then a trajectory's bits
# would depend on the machine (mlp_kernels_test.cpp caught it).
add_compile_options(-ffp-contract=off)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# MPI ranks for training and evaluation campaigns (issue 19); optional: without it corvus runs in
# one process.
option(CORVUS_MPI "Run corvus train / eval on MPI ranks when an MPI is found" ON)
if(CORVUS_MPI)
  set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only (the C++ bindings are deprecated since MPI-2.2)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "corvus: no MPI found; corvus train and eval run in one process")
  endif()
endif()

# The code version stamped into results and policy files: `git describe --always --dirty` taken at
# every build (not only at configure time, which would stamp a stale version after a commit or an
# edit), written into a generated source only when it changed, so an unchanged tree relinks nothing.
set(CORVUS_VERSION_SOURCE ${CMAKE_BINARY_DIR}/generated/code_version.cpp)
set(CORVUS_VERSION_SCRIPT ${CMAKE_BINARY_DIR}/generated/code_version.cmake)
file(WRITE ${CORVUS_VERSION_SCRIPT} [=[
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT version)
  set(version "unknown")
endif()
set(text "// Generated at build time from `git describe --always --dirty`.\n#include <string>\nnamespace corvus {\nstd::string code_version() { return \"${version}\"; }\n}  // namespace corvus\n")
if(EXISTS ${OUTPUT})
  file(READ ${OUTPUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUTPUT} "${text}")
endif()
]=])
add_custom_target(corvus_code_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                          -DOUTPUT=${CORVUS_VERSION_SOURCE} -P ${CORVUS_VERSION_SCRIPT}
                  BYPRODUCTS ${CORVUS_VERSION_SOURCE}
                  COMMENT "code version")
add_library(corvus_version STATIC ${CORVUS_VERSION_SOURCE})
add_dependencies(corvus_version corvus_code_version)

# corvus_embed_text(TARGET NAMESPACE_FN FILES...): compiles the given text files into TARGET as
# `std::optional<std::string_view> FN(std::string_view file_name)`, so binaries carry their
# defaults and never read the source tree at run time.
function(corvus_embed_text target fn)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/${fn}_embedded.cpp")
  set(body "#include <optional>\n#include <string_view>\nnamespace corvus::embedded {\n")
  string(APPEND body "std::optional<std::string_view> ${fn}(std::string_view name) {\n")
  foreach(f IN LISTS ARGN)
    get_filename_component(base "${f}" NAME)
    file(READ "${f}" text)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${f}")
    string(APPEND body "  if (name == \"${base}\") return std::string_view{R\"corvus_embed(${text})corvus_embed\"};\n")
  endforeach()
  string(APPEND body "  return std::nullopt;\n}\n}  // namespace corvus::embedded\n")
  file(WRITE "${out}.tmp" "${body}")
  file(COPY_FILE "${out}.tmp" "${out}" ONLY_IF_DIFFERENT)
  target_sources(${target} PRIVATE "${out}")
endfunction()

# corvus_headers(TARGET [DIRS folder...] [FILES header...]): the include tree of TARGET, made of
# symbolic links in ${CMAKE_BINARY_DIR}/include/TARGET to the source folders and headers TARGET
# owns (paths from the source root), on TARGET's include path (PUBLIC; PRIVATE for an
# executable). Includes keep their spelling from the root ("sim/orbit/two_body.hpp") and resolve
# only in targets that link the owner: no target has the source root on its include path, so a
# wrong-way include (a lower layer including a higher one) fails to compile. The tree is laid anew
# at every configure, so a header taken off a list is gone from it.
function(corvus_headers target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DIRS;FILES")
  set(root ${CMAKE_BINARY_DIR}/include/${target})
  file(REMOVE_RECURSE ${root})  # removes the links, never what they point to
  foreach(path IN LISTS arg_DIRS arg_FILES)
    if(NOT EXISTS ${CMAKE_SOURCE_DIR}/${path})
      message(FATAL_ERROR "corvus_headers(${target}): ${path} does not exist")
    endif()
    get_filename_component(parent ${root}/${path} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${path} ${root}/${path} SYMBOLIC)
  endforeach()
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    target_include_directories(${target} PRIVATE ${root})
  elseif(type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE ${root})
  else()
    target_include_directories(${target} PUBLIC ${root})
  endif()
endfunction()

# Layers, each depending only on those before it (issue 13):
#   corvus_sim                                   sim/: dynamics, scenarios, base utilities
#   corvus_optimize                              optimize/: a transcription's optimum (NLopt)
#   corvus_shield, _executive, _nav, _ground     node logic (no DDS), over corvus_sim
#   corvus_msgs, corvus_dds, corvus_launch       the message set, the DDS layer, the launcher
#   corvus_env, corvus_eval, corvus_ppo,         policy/: environments, observations, networks,
#     corvus_launch_checks                         evaluation, the PPO trainer
#   corvus_step, corvus_components               the step components and what they are written in
#   corvus_graph, node executables, corvus       runners (DDS), the command, corvus_tools
# Every executable (the corvus command, node executables, tests, benchmarks) goes to build/bin, so
# `corvus launch` finds the node executables beside itself.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

enable_testing()

# CORVUS_FUZZ: also build each fuzz harness of tests/fuzz as a libFuzzer target corvus_fuzz_<name>
# (clang only: -fsanitize=fuzzer), with the whole build instrumented for coverage. Off by default;
# the seeded replay drivers corvus_fuzz_<name>_replay are built either way (any compiler).
option(CORVUS_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(CORVUS_FUZZ)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  check_cxx_source_compiles([=[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]=] CORVUS_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND CORVUS_HAVE_LIBFUZZER)
    add_compile_options(-fsanitize=fuzzer-no-link)
  else()
    message(WARNING "CORVUS_FUZZ: ${CMAKE_CXX_COMPILER_ID} cannot link -fsanitize=fuzzer; "
                    "only the replay drivers are built")
    set(CORVUS_HAVE_LIBFUZZER OFF)
  endif()
endif()

add_subdirectory(sim)
add_subdirectory(optimize)
add_subdirectory(idl)
add_subdirectory(nodes)
add_subdirectory(policy)
add_subdirectory(bench)
add_subdirectory(tests)
