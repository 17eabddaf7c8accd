# runs: what a training run is (RunSpec, its JSON mapping and its checks),
# torch-free.
add_library(auvhunt_runs run_spec.cc run_spec_json.cc)
target_include_directories(auvhunt_runs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_runs
  PUBLIC auvhunt_sim auvhunt_curriculum auvhunt_algorithm auvhunt_learner
  PRIVATE auvhunt_common auvhunt_geometry nlohmann_json::nlohmann_json absl::strings)
