# sim: vehicles, evader, current, acoustic delay, rewards, termination and
# batched episodes. No gRPC, no torch.
add_library(auvhunt_sim
  acoustic_links.cc
  batched_env.cc
  current.cc
  delay.cc
  difficulty.cc
  env_config.cc
  env_spec_json.cc
  episode.cc
  evader.cc
  evaluation.cc
  local_batched_env.cc
  observation_codec.cc
  outcome.cc
  policy_names.cc
  pursuit.cc
  ring_progress.cc
  ring_pursuit.cc
  rules.cc
  residual_env.cc
  scripted_policy.cc
  thread_pool.cc
  trajectory.cc
  vehicle.cc
)
target_include_directories(auvhunt_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_sim
  PUBLIC auvhunt_geometry auvhunt_common Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json absl::strings absl::str_format absl::inlined_vector absl::span)
