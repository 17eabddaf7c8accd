auvhunt_test(learner_test
  SOURCES sac_agent_test.cc maddpg_agent_test.cc replay_buffer_test.cc trainer_test.cc predictors_test.cc predicting_env_test.cc
          group_predictor_test.cc jump_start_test.cc demos_test.cc dagger_test.cc
          train_log_test.cc ppo_test.cc curriculum_test.cc run_folder_test.cc algorithm_test.cc
  LIBS auvhunt_learner_torch)

# SAC learning a small task: minutes, so a binary of its own (ctest runs it
# beside the others).
auvhunt_test(learning_test
  SOURCES learning_test.cc
  LIBS auvhunt_learner_torch)

# Two processes all-reducing over torch's c10d Gloo process group, as
# Debian's libtorch (and libgloo-dev's headers) ship it.
auvhunt_test(gloo_probe_test
  SOURCES gloo_probe_test.cc
  LIBS ${TORCH_LIBRARIES})
target_include_directories(gloo_probe_test PRIVATE ${PROJECT_SOURCE_DIR})

# Data-parallel MAPPO: forked ranks on loopback (a binary of its own, so no
# other test has started torch's threads before the fork).
auvhunt_test(data_parallel_test
  SOURCES data_parallel_test.cc
  LIBS auvhunt_learner_torch)
