# One GoogleTest executable per file; ctest runs every test case.
#   tests/unit:        one process, no DDS: a library or a component alone
#   tests/integration: several processes (node executables, the corvus command) or DDS
# Each test names the libraries it uses. Every test also links corvus_allocation_counter (its
# operator new counts allocations; allocation checks read it) and GoogleTest's main.
include(GoogleTest)

# corvus_test_support: tests/support (child processes and their environment, drills, episode
# statistics), header-only.
add_library(corvus_test_support INTERFACE)
corvus_headers(corvus_test_support DIRS tests/support)

function(corvus_test_executable dir name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} corvus_allocation_counter GTest::gtest
                        GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CORVUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

# corvus_unit_test(NAME LIBRARIES...): tests/unit/NAME.cpp.
function(corvus_unit_test name)
  corvus_test_executable(unit ${name} ${ARGN})
  set_property(GLOBAL APPEND PROPERTY CORVUS_SANITIZE_TARGETS ${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS unit)
endfunction()

# corvus_integration_test(NAME LIBRARIES...): tests/integration/NAME.cpp. The DDS tests leave
# shared-memory port files their processes mapped: cleaned after them (fixture dds_shm).
function(corvus_integration_test name)
  corvus_test_executable(integration ${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
                       FIXTURES_REQUIRED dds_shm LABELS integration)
endfunction()

# corvus_realtime_test(NAME LIBRARIES...): an integration test whose assertions are wall-clock
# bounds (safe mode within the command deadline plus a margin, a publisher's rate, a paced
# schedule). It runs alone (RUN_SERIAL): its bounds are the graph's on this machine, not the
# graph's while another test's seven node processes share the two cores. In CI each of these
# failed at least once beside another test (docs/reliability.md, "The suite's own timing").
function(corvus_realtime_test name)
  corvus_test_executable(integration ${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE
                       FIXTURES_REQUIRED dds_shm LABELS integration)
endfunction()

corvus_unit_test(allocation_counter_test)
corvus_unit_test(attitude_control_test corvus_sim)
corvus_unit_test(attitude_test corvus_sim)
corvus_unit_test(earth_imaging_env_test corvus_eval)
corvus_unit_test(ekf_test corvus_nav)
corvus_unit_test(gae_adam_test corvus_ppo)
corvus_unit_test(components_test corvus_inprocess)
corvus_unit_test(ground_component_test corvus_components)
corvus_unit_test(kepler_test corvus_sim)
corvus_unit_test(keystore_test corvus_launch)
corvus_unit_test(low_thrust_sim_test corvus_sim)
corvus_unit_test(atomic_file_test corvus_sim)
corvus_unit_test(low_thrust_env_test corvus_inprocess)
corvus_unit_test(low_thrust_optimum_test corvus_optimize)
corvus_unit_test(low_thrust_faults_test corvus_inprocess corvus_launch_checks)
corvus_unit_test(ground_target_test corvus_sim)
corvus_unit_test(imaging_fsm_test corvus_executive corvus_inprocess)
corvus_unit_test(mlp_kernels_test corvus_env)
corvus_unit_test(orbit_test corvus_sim)
corvus_unit_test(policy_file_test corvus_env)
corvus_unit_test(ppo_gradient_test corvus_ppo)
corvus_unit_test(ppo_trainer_test corvus_ppo)
corvus_unit_test(progress_test corvus_cli)
corvus_unit_test(scenario_config_test corvus_sim)
corvus_unit_test(shield_test corvus_shield)
corvus_unit_test(small_body_dynamics_test corvus_sim)
corvus_unit_test(small_body_env_test corvus_eval corvus_ppo)
corvus_unit_test(small_body_integration_test corvus_sim)
corvus_unit_test(small_body_eval_test corvus_eval)
corvus_unit_test(small_body_science_test corvus_sim)
corvus_unit_test(small_body_sim_test corvus_sim)
corvus_unit_test(sun_test corvus_sim)
corvus_unit_test(time_test corvus_sim)
corvus_unit_test(trained_policy_test corvus_eval corvus_test_support)
corvus_unit_test(trained_small_body_policy_test corvus_eval corvus_test_support)
corvus_unit_test(trained_small_body_paper_policy_test corvus_eval corvus_test_support)

corvus_integration_test(bag_export_test corvus_tools corvus_test_support)
corvus_integration_test(bag_test corvus_tools corvus_test_support)
corvus_integration_test(dds_layer_test corvus_dds corvus_test_support)
corvus_integration_test(dds_security_test corvus_dds corvus_test_support nlohmann_json::nlohmann_json)
corvus_integration_test(dds_transport_test corvus_dds corvus_test_support)
corvus_integration_test(graph_attack_test corvus_dds corvus_eval corvus_test_support)
corvus_realtime_test(graph_drill_test corvus_dds corvus_sim corvus_test_support)
corvus_integration_test(graph_outage_test corvus_dds corvus_test_support)
corvus_integration_test(graph_parity_test corvus_dds corvus_eval corvus_test_support)
corvus_integration_test(graph_low_thrust_test corvus_eval corvus_test_support)
corvus_integration_test(dds_malformed_test corvus_tools corvus_test_support)
corvus_realtime_test(graph_small_body_test corvus_dds corvus_eval corvus_test_support)
corvus_integration_test(graph_start_test corvus_graph corvus_test_support)
corvus_integration_test(graph_tools_test corvus_graph corvus_tools corvus_test_support)
corvus_integration_test(launch_test corvus_launch corvus_launch_checks corvus_dds)
corvus_realtime_test(topic_tools_test corvus_tools)

add_executable(corvus_test_shm_cleanup ${CMAKE_CURRENT_SOURCE_DIR}/shm_cleanup_main.cpp)
target_link_libraries(corvus_test_shm_cleanup PRIVATE corvus_dds)
add_test(NAME shm.cleanup_after_dds_tests COMMAND corvus_test_shm_cleanup)
set_tests_properties(shm.cleanup_after_dds_tests PROPERTIES FIXTURES_CLEANUP dds_shm)

# Command-line refusals: a bad argument, file, key or value exits non-zero with one line naming it.
set(CORVUS_EXE $<TARGET_FILE:corvus>)
set(EXPECT_FAILURE ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_failure.sh)
function(corvus_cli_refusal name pattern)
  add_test(NAME cli.${name} COMMAND ${EXPECT_FAILURE} "${pattern}" ${CORVUS_EXE} ${ARGN})
endfunction()
corvus_cli_refusal(no_verb "A subcommand is required")
# `corvus launch` runs every node's --check before anything starts (issue 18).
foreach(case policy_truncated policy_nan policy_other_scenario safe_mode_unknown
        nav_mode_of_another_scenario profile_not_dds)
  add_test(NAME cli.launch_check_${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/launch_check_test.sh ${case} ${CORVUS_EXE}
                   ${PROJECT_SOURCE_DIR})
endforeach()
corvus_cli_refusal(unknown_verb "unknown verb .fly. \\(expected one of: eval, bench, train, launch" fly)
corvus_cli_refusal(unknown_scenario "--scenario.*mars" eval --scenario mars)
corvus_cli_refusal(unknown_policy "--policy.*genius" eval --policy genius)
corvus_cli_refusal(bad_episodes "--episodes" eval --episodes 0)
corvus_cli_refusal(bad_episodes_text "--episodes" eval --episodes many)
corvus_cli_refusal(bad_shield "--shield" eval --shield maybe)
corvus_cli_refusal(unknown_set_key "--set spacecraft.mass=1: unknown key 'spacecraft.mass' in earth_imaging.yaml"
                   eval --episodes 1 --set spacecraft.mass=1)
corvus_cli_refusal(bad_set_value "--set spacecraft.mass_kg=heavy: spacecraft.mass_kg: expected a finite number"
                   eval --episodes 1 --set spacecraft.mass_kg=heavy)
corvus_cli_refusal(nan_set_value "spacecraft.battery_capacity_wh: expected a finite number"
                   eval --episodes 1 --set spacecraft.battery_capacity_wh=.nan)
corvus_cli_refusal(missing_scenario_file "--scenario-file.*/nonexistent.yaml"
                   eval --scenario-file /nonexistent.yaml)
corvus_cli_refusal(malformed_scenario_file "malformed.yaml: line [0-9]+: malformed YAML"
                   eval --scenario-file ${CMAKE_CURRENT_SOURCE_DIR}/data/malformed.yaml)
corvus_cli_refusal(unknown_key_scenario_file "unknown_key.yaml: control.integral_gain: unknown key"
                   eval --scenario-file ${CMAKE_CURRENT_SOURCE_DIR}/data/unknown_key.yaml)
corvus_cli_refusal(bad_safety_spec "bad_spec.yaml: "
                   eval --safety-spec ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_spec.yaml)
corvus_cli_refusal(record_score_needs_file "--record-score: needs --policy to be a policy file" eval --episodes 1 --record-score)
corvus_cli_refusal(json_unwritable "/nonexistent/dir/out.json: cannot open for writing"
                   eval --episodes 1 --json /nonexistent/dir/out.json)
# small_body: the scenario's keys and the environment's `mdp` section are checked alike.
corvus_cli_refusal(small_body_unknown_set_key "--set unknown.key=1: unknown key 'unknown' in small_body.yaml"
                   eval --scenario small_body --episodes 1 --set unknown.key=1)
corvus_cli_refusal(small_body_unknown_mdp_key "--set mdp.bonus=1: unknown key 'mdp.bonus' in small_body mdp"
                   eval --scenario small_body --episodes 1 --set mdp.bonus=1)
corvus_cli_refusal(small_body_bad_observation "mdp.observation: 'psychic' is not one of: truth, noisy, ekf_estimate, ekf"
                   eval --scenario small_body --episodes 1 --set mdp.observation=psychic)
corvus_cli_refusal(small_body_policy_mismatch "earth_imaging.yaml: scenario: expected 'small_body', the file has 'earth_imaging'"
                   eval --scenario small_body --episodes 1
                   --policy ${CMAKE_SOURCE_DIR}/policy/trained/earth_imaging.yaml)
# small_body DSN outages in process (Sec. IV.D): refused before any episode runs.
corvus_cli_refusal(small_body_bad_outage "--outage boulder:0:10: station 'boulder' is not one of: canberra, goldstone, madrid, all"
                   eval --scenario small_body --episodes 1 --outage boulder:0:10)
corvus_cli_refusal(small_body_bad_outage_duration "--outage madrid:249200:-5: DURATION_S '-5': expected sim seconds > 0"
                   eval --scenario small_body --episodes 1 --outage madrid:249200:-5)
corvus_cli_refusal(small_body_remove_window_out_of_range "--remove-window 33: expected 1..32 \\(the windows of the scenario's DSN schedule\\)"
                   eval --scenario small_body --episodes 1 --remove-window 33)
corvus_cli_refusal(eval_remove_window_needs_small_body "--remove-window: only for --scenario small_body"
                   eval --episodes 1 --remove-window 3)
# corvus bench small_body: a bad --set or a missing policy is refused before anything is measured.
corvus_cli_refusal(bench_small_body_bad_set "--set unknown.key=1: unknown key 'unknown' in small_body.yaml"
                   bench small_body --set unknown.key=1)
corvus_cli_refusal(bench_small_body_missing_policy "--policy /nonexistent/policy.yaml: no such file"
                   bench small_body --policy /nonexistent/policy.yaml)
corvus_cli_refusal(bench_parent_option_before_subcommand
                   "--set: an option of `corvus bench` itself" bench --set x=1 small_body)

# ---- corvus launch: a bad launch file is refused with one line naming the file and the key,
# before anything starts.
set(LAUNCH_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data/launch)
corvus_cli_refusal(launch_no_file "file is required" launch)
corvus_cli_refusal(launch_missing_file "/nonexistent/graph.yaml: cannot open the file"
                   launch /nonexistent/graph.yaml)
corvus_cli_refusal(launch_unknown_kind "unknown_kind.yaml: nodes.engine.node: unknown node kind 'warp'"
                   launch ${LAUNCH_DATA}/unknown_kind.yaml)
corvus_cli_refusal(launch_missing_parameter
                   "missing_parameter.yaml: nodes.sim.parameters.seed: missing required parameter"
                   launch ${LAUNCH_DATA}/missing_parameter.yaml)
corvus_cli_refusal(launch_duplicate_name
                   "duplicate_name.yaml: nodes.sim: duplicate key 'sim' \\(line 6; first on line 5\\)"
                   launch ${LAUNCH_DATA}/duplicate_name.yaml)
corvus_cli_refusal(launch_bad_value
                   "bad_value.yaml: nodes.sim.parameters.mode: 'warp' is not one of: lockstep, paced"
                   launch ${LAUNCH_DATA}/bad_value.yaml)
corvus_cli_refusal(launch_unknown_key "unknown_key.yaml: nodes.sim.respawnn: unknown key"
                   launch ${LAUNCH_DATA}/unknown_key.yaml)
corvus_cli_refusal(launch_unknown_set_key
                   "--set nodes.sim.parameters.sed=1: unknown key 'nodes.sim.parameters.sed' in .*bad_value.yaml"
                   launch ${LAUNCH_DATA}/bad_value.yaml --set nodes.sim.parameters.sed=1)
corvus_cli_refusal(launch_summary_without_sim "--summary out.json: .*no_sim.yaml has 0 sim nodes; expected one"
                   launch ${LAUNCH_DATA}/no_sim.yaml --summary out.json)
corvus_cli_refusal(launch_pace_without_sim "--pace: .*no_sim.yaml has no sim node"
                   launch ${LAUNCH_DATA}/no_sim.yaml --pace 2)
corvus_cli_refusal(launch_bad_pace "--pace" launch ${LAUNCH_DATA}/no_sim.yaml --pace 0)
# ---- end corvus launch

# ---- corvus outage inject: arguments are checked before any DDS entity exists.
corvus_cli_refusal(outage_unknown_station "outage inject --station boulder: expected one of: canberra, goldstone, madrid, all"
                   outage inject --station boulder --start 0 --duration 10)
corvus_cli_refusal(outage_bad_duration "--duration: value -5 is not a finite number"
                   outage inject --station madrid --start 0 --duration -5)
corvus_cli_refusal(outage_no_station "--station is required" outage inject --start 0)
corvus_cli_refusal(outage_no_reader "0 reader\\(s\\) of /ground/outage matched within 0.2 s, expected 1"
                   outage inject --station all --start 0 --duration 10 --wait 0.2 --domain-id 186)

# ---- corvus topic / corvus bag: every bad argument is refused before any DDS entity exists.
corvus_cli_refusal(topic_unknown "corvus topic: unknown topic '/sim/clok' \\(corvus topics: /sim/clock, "
                   topic echo /sim/clok)
corvus_cli_refusal(topic_bad_name "topic 'sim/clock': expected a ROS 2 style name" topic info sim/clock)
corvus_cli_refusal(topic_bad_field "--field header.nope: corvus/msg/Clock has no field 'header.nope'"
                   topic echo /sim/clock --field header.nope)
corvus_cli_refusal(topic_bad_window "--window: Value 0 not in range 1 to 10000000" topic hz /sim/clock --window 0)
corvus_cli_refusal(topic_bad_domain "--domain-id 999: expected 0..232" topic list --domain-id 999)
corvus_cli_refusal(bag_info_missing "corvus bag: bag '/nonexistent/bag': no such directory"
                   bag info /nonexistent/bag)
corvus_cli_refusal(bag_play_missing "bag '/nonexistent/bag': no such directory" bag play /nonexistent/bag)
corvus_cli_refusal(bag_play_bad_rate "--rate: value 0 is not a finite number in \\[1e-06, 1e\\+06\\]" bag play /nonexistent/bag -r 0)
corvus_cli_refusal(bag_play_negative_rate "--rate: value -2 is not a finite number"
                   bag play /nonexistent/bag -r -2)
corvus_cli_refusal(bag_record_no_topics "name the topics to record, or -a" bag record -o /nonexistent/x)
corvus_cli_refusal(bag_record_unknown_topic "unknown topic '/sim/clok'" bag record -o /nonexistent/x /sim/clok)
corvus_cli_refusal(bag_record_exists "-o ${CMAKE_CURRENT_SOURCE_DIR}: already exists"
                   bag record -o ${CMAKE_CURRENT_SOURCE_DIR} /sim/clock)
# corvus bag export: a bag written without DDS by bag_export_test (BagExportCli) for the refusals
# that need one, and an export of it to stdout and to a file.
set(BAG_EXPORT_CLI_BAG ${CMAKE_CURRENT_BINARY_DIR}/bag_export_cli/bag)
add_test(NAME cli.bag_export_write_bag
         COMMAND bag_export_test --gtest_filter=BagExportCli.WriteBagForCliTests)
set_tests_properties(cli.bag_export_write_bag PROPERTIES
                     ENVIRONMENT CORVUS_BAG_EXPORT_CLI_BAG=${BAG_EXPORT_CLI_BAG}
                     FIXTURES_SETUP bag_export_cli_bag)
corvus_cli_refusal(bag_export_missing
                   "^corvus bag export: bag '/nonexistent/bag': no such directory$"
                   bag export /nonexistent/bag --topic /sim/resources)
corvus_cli_refusal(bag_export_unknown_topic
                   "^corvus bag export: --topic /sim/clock: not in bag '.*/bag_export_cli/bag' \\(its topics: /sim/resources, /policy/request\\)$"
                   bag export ${BAG_EXPORT_CLI_BAG} --topic /sim/clock)
corvus_cli_refusal(bag_export_unknown_field
                   "^corvus bag export: --fields header.nope: /sim/resources \\(corvus/msg/Resources\\) has no field 'header.nope'"
                   bag export ${BAG_EXPORT_CLI_BAG} --topic /sim/resources --fields header.step,header.nope)
corvus_cli_refusal(bag_export_unwritable
                   "^corvus bag export: /nonexistent/dir/out.csv: cannot open for writing \\(No such file or directory\\)$"
                   bag export ${BAG_EXPORT_CLI_BAG} --topic /sim/resources -o /nonexistent/dir/out.csv)
corvus_cli_refusal(bag_export_no_topic "--topic is required" bag export ${BAG_EXPORT_CLI_BAG})
add_test(NAME cli.bag_export_stdout
         COMMAND ${CORVUS_EXE} bag export ${BAG_EXPORT_CLI_BAG} --topic /policy/request
                 --fields header.step,probabilities,policy)
add_test(NAME cli.bag_export_file
         COMMAND ${CORVUS_EXE} bag export ${BAG_EXPORT_CLI_BAG} --topic /sim/resources
                 --fields header.step,stored_data_bits -o ${CMAKE_CURRENT_BINARY_DIR}/bag_export_cli/resources.csv)
set_tests_properties(cli.bag_export_stdout PROPERTIES PASS_REGULAR_EXPRESSION
  "^recv_time_ns,header.step,probabilities.0,probabilities.1,probabilities.2,policy\n1001,0,0.3333333333333333,0.25,,\"ppo, \"\"v2\"\"\"\n1003,1,0.3343333333333333,0.251,0.201,ppo\n$")
set_tests_properties(cli.bag_export_file PROPERTIES PASS_REGULAR_EXPRESSION
  "^exported 3 messages of /sim/resources \\(3 columns\\) to .*/resources.csv\n$")
set_tests_properties(cli.bag_export_unknown_topic cli.bag_export_unknown_field
                     cli.bag_export_unwritable cli.bag_export_stdout
                     cli.bag_export_file PROPERTIES FIXTURES_REQUIRED bag_export_cli_bag)
# ---- end corvus topic / corvus bag

# low_thrust (issue 14): refusals of the optimizer, the fault injector and eval's injected event,
# and the figures script on eval output.
corvus_cli_refusal(optimize_bad_tolerance "optimize --tolerance: expected a finite value in \\(0, 1\\]"
                   optimize --tolerance nan)
corvus_cli_refusal(optimize_unknown_scenario "--scenario" optimize --scenario small_body)
corvus_cli_refusal(fault_no_kind "fault inject: name the fault \\(--missed-thrust\\)"
                   fault inject --start-step 3 --wait 0)
corvus_cli_refusal(fault_bad_steps "--steps" fault inject --missed-thrust --start-step 3 --steps 0)
corvus_cli_refusal(eval_mte_steps_alone "--missed-thrust-steps: given without --missed-thrust-start-step"
                   eval --scenario low_thrust --missed-thrust-steps 2 --episodes 1)
corvus_cli_refusal(eval_mte_past_the_end "--missed-thrust-start-step: expected a segment below N = 40"
                   eval --scenario low_thrust --missed-thrust-start-step 40 --episodes 1)
corvus_cli_refusal(eval_mte_wrong_scenario "only for --scenario low_thrust"
                   eval --missed-thrust-start-step 3 --episodes 1)
# Numbers whose conversion would overflow or never come (issue 18): refused naming the option/key.
set(LT_LAUNCH ${CMAKE_SOURCE_DIR}/launch_configs/low_thrust.yaml)
corvus_cli_refusal(launch_pace_huge "--pace: value 1e308 is not a finite number" launch ${LT_LAUNCH} --pace 1e308 --print)
corvus_cli_refusal(launch_pace_nan "--pace: value nan is not a finite number" launch ${LT_LAUNCH} --pace nan --print)
corvus_cli_refusal(launch_sigint_nan "--sigint-grace: value nan" launch ${LT_LAUNCH} --sigint-grace nan --print)
corvus_cli_refusal(launch_sigterm_nan "--sigterm-grace: value nan" launch ${LT_LAUNCH} --sigterm-grace nan --print)
corvus_cli_refusal(launch_config_deadline_huge "config_deadline_s: expected at most 86400, got 1e\\+10"
                   launch ${LT_LAUNCH} --set nodes.sim.parameters.config_deadline_s=1e10 --print)
corvus_cli_refusal(launch_command_deadline_huge "command_deadline_s: expected at most 86400"
                   launch ${LT_LAUNCH} --set nodes.executive.parameters.command_deadline_s=1e10 --print)
corvus_cli_refusal(fault_wait_nan "--wait: value nan" fault inject --missed-thrust --start-step 3 --wait nan)
corvus_cli_refusal(eval_seed_negative "--seed: '-1' is not an integer" eval --episodes 1 --seed -1)
corvus_cli_refusal(eval_seed_too_big "--seed: '18446744073709551616' is not an integer"
                   eval --episodes 1 --seed 18446744073709551616)
corvus_cli_refusal(topic_hz_window_negative "--window" topic hz /sim/clock --window -1)
corvus_cli_refusal(bag_play_rate_tiny "--rate: value 1e-300 is not a finite number" bag play /nonexistent -r 1e-300)
corvus_cli_refusal(outage_start_huge "--start: value 1e300 is not a finite number"
                   outage inject --station all --start 1e300 --wait 0)
# The audit of every numeric option and launch-schema number (issue 18): ~950 refusals.
add_test(NAME cli.numeric_options
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/numeric_options_test.sh ${CORVUS_EXE}
                 ${CMAKE_SOURCE_DIR})
add_test(NAME cli.plot_low_thrust
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_low_thrust_test.sh ${CORVUS_EXE}
                 ${CMAKE_SOURCE_DIR})
# The seed papers' figures from recorded missions (issue 16): scripts/plot_earth_imaging (000
# Figs. 5-7) and scripts/plot_small_body (001 Figs. 11, 13-16), their numbers against eval.
add_test(NAME cli.plot_earth_imaging
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_earth_imaging_test.sh ${CORVUS_EXE}
                 ${CMAKE_SOURCE_DIR} 212)
add_test(NAME cli.plot_small_body
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/plot_small_body_test.sh ${CORVUS_EXE}
                 ${CMAKE_SOURCE_DIR} 213)
set_tests_properties(cli.plot_earth_imaging cli.plot_small_body PROPERTIES LABELS integration
                     TIMEOUT 300 FIXTURES_REQUIRED dds_shm)
set_tests_properties(cli.plot_small_body PROPERTIES RUN_SERIAL TRUE)  # as corvus_realtime_test

# A graph across two machines, made here of two network namespaces and a veth pair (issue 17;
# tests/integration/multi_host_test.sh): the discovery server and the unicast peers. It makes and
# removes its own namespaces (root), and is skipped (exit 77) where it cannot.
add_test(NAME integration.multi_host
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/multi_host_test.sh ${CORVUS_EXE}
                 ${CMAKE_SOURCE_DIR} 215)
set_tests_properties(integration.multi_host PROPERTIES LABELS integration TIMEOUT 300
                     SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)  # the link cut's timing: alone

# corvus train / eval on 1, 2 and 3 MPI ranks (issue 19): the same bytes as one process, resume
# across rank counts, agreed refusals, a killed rank (tests/mpi/ranks_test.sh). Shared memory and
# loopback only.
if(CORVUS_MPI AND MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME mpi.ranks
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/ranks_test.sh ${CORVUS_EXE} ${CMAKE_SOURCE_DIR}
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi.ranks PROPERTIES LABELS "integration;mpi" TIMEOUT 300)
endif()

# MCAP bags read by @mcap/core and decoded by Foxglove's ros2idl parser and CDR reader from npm
# (tests/npm, installed by scripts/setup from its lock file), field for field against bag export.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME integration.mcap_bag
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/mcap_bag_test.sh ${CORVUS_EXE}
                   ${CMAKE_SOURCE_DIR} ${NODE_EXECUTABLE} 185)
  set_tests_properties(integration.mcap_bag PROPERTIES LABELS integration TIMEOUT 300
                       FIXTURES_REQUIRED dds_shm)
  # corvus bridge through Foxglove's WebSocket protocol client (tests/npm/bridge_check.mjs).
  add_test(NAME integration.bridge
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/bridge_test.sh ${CORVUS_EXE}
                   ${CMAKE_SOURCE_DIR} ${NODE_EXECUTABLE} 187)
  set_tests_properties(integration.bridge PROPERTIES LABELS integration TIMEOUT 300
                       FIXTURES_REQUIRED dds_shm)
endif()

# A repeated eval option takes its last value (scripts/run passes defaults, users override them).
add_test(NAME cli.eval_last_value_wins
         COMMAND ${CORVUS_EXE} eval --episodes 3 --episodes 1 --set episode.steps=5)
set_tests_properties(cli.eval_last_value_wins PROPERTIES PASS_REGULAR_EXPRESSION "episodes=1\n")

# ---- fuzz harnesses (issue 18): tests/fuzz/<name>_fuzz.cpp, each with the libFuzzer entry point.
# corvus_fuzz_<name>_replay (always built): the seeded mutation driver (tests/fuzz/replay_main.cpp)
# over the harness; ctest's fuzz.<name> replays tests/fuzz/corpus/<name>/ and MUTATIONS mutations
# of it (seed 18: the same cases every run). corvus_fuzz_<name> (CORVUS_FUZZ=ON with clang): the
# libFuzzer target, e.g. `build/bin/corvus_fuzz_scenario tests/fuzz/corpus/scenario -max_total_time=60`.
add_library(corvus_fuzz_support INTERFACE)
corvus_headers(corvus_fuzz_support FILES tests/fuzz/fuzz_target.hpp)
set(CORVUS_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
function(corvus_fuzz_harness name mutations)
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${name}_fuzz.cpp)
  set(defs CORVUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CORVUS_BINARY_DIR="${CMAKE_BINARY_DIR}"
           CORVUS_FUZZ_HARNESS="${name}")
  add_executable(corvus_fuzz_${name}_replay ${source} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp)
  set_property(GLOBAL APPEND PROPERTY CORVUS_SANITIZE_TARGETS corvus_fuzz_${name}_replay)
  target_link_libraries(corvus_fuzz_${name}_replay PRIVATE ${ARGN} corvus_fuzz_support
                        corvus_allocation_counter)
  target_compile_definitions(corvus_fuzz_${name}_replay PRIVATE ${defs})
  add_test(NAME fuzz.${name}
           COMMAND corvus_fuzz_${name}_replay ${CORVUS_FUZZ_CORPUS}/${name} --mutations ${mutations}
                   --seed 18 --artifacts ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  if(CORVUS_HAVE_LIBFUZZER)
    add_executable(corvus_fuzz_${name} ${source})
    target_link_libraries(corvus_fuzz_${name} PRIVATE ${ARGN} corvus_fuzz_support
                          corvus_allocation_counter)
    target_compile_definitions(corvus_fuzz_${name} PRIVATE ${defs})
    target_link_options(corvus_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()
corvus_fuzz_harness(yaml_document 5000 corvus_sim)
corvus_fuzz_harness(scenario 3000 corvus_sim)
corvus_fuzz_harness(safety_spec 3000 corvus_shield)
corvus_fuzz_harness(train_config 3000 corvus_ppo)
corvus_fuzz_harness(policy_file 1500 corvus_env)
corvus_fuzz_harness(launch 1000 corvus_launch corvus_launch_checks)
corvus_fuzz_harness(messages 20000 corvus_components corvus_dds)
corvus_fuzz_harness(bag 1000 corvus_tools)
corvus_fuzz_harness(cli 5000 corvus_cli)
# The generator of the corpora's serialized messages, policy files and bags (run by hand, output
# committed): `build/bin/corvus_fuzz_make_corpus tests/fuzz/corpus`.
add_executable(corvus_fuzz_make_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/make_corpus.cpp)
target_link_libraries(corvus_fuzz_make_corpus PRIVATE corvus_tools corvus_env corvus_fuzz_support
                      corvus_allocation_counter)

# What `scripts/test --sanitize` builds and runs (ctest labels unit and fuzz): the unit tests and
# the fuzz replay drivers, not the node graph, the benchmarks or the integration tests.
get_property(corvus_sanitize_targets GLOBAL PROPERTY CORVUS_SANITIZE_TARGETS)
add_custom_target(corvus_sanitize_targets DEPENDS ${corvus_sanitize_targets})
