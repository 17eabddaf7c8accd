# learner: SAC, MADDPG, replay buffer, trainer, checkpoints, exported actors, group predictors.
# libtorch is linked privately: only learner/*.cc include torch.

# The capture curriculum's ladders, torch-free: the learner service checks
# uploaded ladders with it.
add_library(auvhunt_curriculum curriculum.cc)
target_include_directories(auvhunt_curriculum PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_curriculum
  PUBLIC auvhunt_sim
  PRIVATE nlohmann_json::nlohmann_json absl::strings absl::str_format)

# The algorithms by name, torch-free: the learner service checks requests
# with it.
add_library(auvhunt_algorithm algorithm.cc)
target_include_directories(auvhunt_algorithm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_algorithm PUBLIC absl::status absl::statusor PRIVATE absl::strings)

# The predictor slot and the hand-written state predictors, torch-free: the
# world service serves the slot with a world (config.predictor).
add_library(auvhunt_predictor_slot
  group_predictor.cc
  group_state.cc
  predictor_slot.cc
  predictors.cc
)
target_include_directories(auvhunt_predictor_slot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_predictor_slot
  PUBLIC auvhunt_sim Eigen3::Eigen
  PRIVATE absl::strings)

# The torch-free learner: configs, trainers' loops, replay, checkpoints'
# files, exported actors, the torch-free predictors. What needs torch (the
# agents, the learned predictors, the on-policy trainer) it reaches through
# factories that auvhunt_learner_torch provides, or, in the torch-free
# `auvhunt`, auvhunt_torch_stubs (learner/torch_handover.h).
add_library(auvhunt_learner
  checkpoint.cc
  cpu_threads.cc
  curriculum_run.cc
  dagger.cc
  demo_file.cc
  demo_render.cc
  exported_actor.cc
  group_pair_buffer.cc
  jump_start.cc
  maddpg_config.cc
  mappo_config.cc
  minibatch.cc
  predicting_env.cc
  predictor_eval.cc
  ppo_math.cc
  rank_sync.cc
  replay_buffer.cc
  run_folder.cc
  sac_config.cc
  torch_handover.cc
  train_log.cc
  train_presets.cc
  trainer.cc
)
target_include_directories(auvhunt_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_learner
  PUBLIC auvhunt_sim auvhunt_predictor_slot auvhunt_curriculum auvhunt_algorithm Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json absl::strings absl::str_format ${CMAKE_DL_LIBS})

# What needs libtorch. An object library, so that whatever links it gets all
# of it, and auvhunt_learner's factory calls resolve on any link line.
add_library(auvhunt_learner_torch OBJECT
  collective.cc
  collective_torch.cc
  cpu_threads_torch.cc
  group_predictor_factory.cc
  maddpg_agent.cc
  mappo_agent.cc
  mlp_predictor.cc
  onpolicy_trainer.cc
  sac_agent.cc
  ssig_predictor.cc
  team_agent_factory.cc
  team_networks.cc
  torch_layers.cc
)
target_link_libraries(auvhunt_learner_torch
  PUBLIC auvhunt_learner ${TORCH_LIBRARIES}
  # Data-parallel ranks (collective.cc): the gRPC rendezvous store, served by
  # rank 0 and called by every rank.
  PRIVATE auvhunt_remote auvhunt_rendezvous auvhunt_credentials
  PRIVATE nlohmann_json::nlohmann_json absl::strings absl::str_format ${CMAKE_DL_LIBS})
# torch/torch.h defines glog-style CHECK/LOG macros and warns a lot in its
# own headers; keep it as a system include.
target_include_directories(auvhunt_learner_torch SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})

# The torch entry points of the torch-free `auvhunt`: each hands over to
# `auvhunt-torch`.
add_library(auvhunt_torch_stubs OBJECT torch_stubs.cc)
target_link_libraries(auvhunt_torch_stubs PUBLIC auvhunt_learner)
