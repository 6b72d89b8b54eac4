# policy/: the in-process environments and what the trainer, the evaluation and the policy
# component share, over the node logic libraries.

# corvus_env: the scenarios' setups and step records, the observation builders, the networks
# (MLP, actor-critic, the policy runner) and policy files: what the components are written over.
add_library(corvus_env STATIC
  env/earth_imaging_setup.cpp
  env/earth_imaging_step.cpp
  env/small_body_setup.cpp
  env/small_body_step.cpp
  network/actor_critic.cpp
  network/mlp.cpp
  network/policy_runner.cpp
  observation/small_body_observation.cpp
  policy_file.cpp)
corvus_headers(corvus_env DIRS policy/network policy/observation
               FILES policy/policy_file.hpp
                     policy/env/earth_imaging_setup.hpp
                     policy/env/earth_imaging_step.hpp
                     policy/env/small_body_setup.hpp
                     policy/env/small_body_step.hpp)
target_link_libraries(corvus_env PUBLIC corvus_sim corvus_shield corvus_executive corvus_nav)

# corvus_inprocess: the in-process runner and the environments over it (the components of the
# node graph, stepped in topology order), and the training environments: the trainer's and `corvus
# eval`'s path.
add_library(corvus_inprocess STATIC
  env/earth_imaging_env.cpp
  env/low_thrust_env.cpp
  env/small_body_env.cpp
  env/training_env.cpp)
corvus_headers(corvus_inprocess FILES
  policy/env/earth_imaging_env.hpp
  policy/env/in_process_runner.hpp
  policy/env/low_thrust_env.hpp
  policy/env/small_body_env.hpp
  policy/env/training_env.hpp)
target_link_libraries(corvus_inprocess PUBLIC corvus_components corvus_env)

# corvus_parallel: the ranks of a training or evaluation run as the trainer and the evaluation see
# them (no MPI: `corvus` gives the MPI communicator), and records as bytes for their exchanges.
add_library(corvus_parallel STATIC parallel/communicator.cpp)
corvus_headers(corvus_parallel DIRS policy/parallel)
target_link_libraries(corvus_parallel PUBLIC corvus_sim)

# corvus_ppo: the PPO trainer (`corvus train`): the algorithm, its configuration, checkpoints and
# the training log. Only the corvus command, tests and benchmarks that train link it.
add_library(corvus_ppo STATIC
  ppo/ppo.cpp
  ppo/train_config.cpp
  ppo/trainer.cpp
  ppo/trainer_io.cpp)
corvus_headers(corvus_ppo DIRS policy/ppo)
target_link_libraries(corvus_ppo PUBLIC corvus_inprocess corvus_parallel)

# corvus_eval: evaluation of policies on the in-process environments (`corvus eval`).
add_library(corvus_eval STATIC
  eval/earth_imaging_eval.cpp
  eval/network_policy.cpp
  eval/small_body_eval.cpp
  eval/small_body_metrics.cpp
  eval/small_body_policies.cpp
  eval/low_thrust_eval.cpp
  eval/small_body_report.cpp)
corvus_headers(corvus_eval DIRS policy/eval)
target_link_libraries(corvus_eval PUBLIC corvus_inprocess corvus_parallel nlohmann_json::nlohmann_json)

# corvus_launch_checks: the policy layer's checks of a launch file's small_body nodes, which
# `corvus launch` hands the launcher (launch::LaunchOptions::check_scenario_node).
add_library(corvus_launch_checks STATIC launch_checks.cpp)
corvus_headers(corvus_launch_checks FILES policy/launch_checks.hpp)
target_link_libraries(corvus_launch_checks PUBLIC corvus_launch PRIVATE corvus_env)
