# The `auvhunt` command-line client, one file per subcommand, built once and
# linked twice: `auvhunt` links no libtorch and hands a command over to
# `auvhunt-torch` when it needs torch (learner/torch_handover.h), so listing
# scenarios or running scripted, planner or exported learned hunters starts
# without loading it.
# The flags that describe a run (train's, the episode flags), resolved into a
# runs::RunSpec; torch-free and world-free, so the learner service resolves a
# request's flags with it in-process.
add_library(auvhunt_run_flags episode_flags.cc learning_flags.cc policy_flags.cc train_flags.cc)
target_include_directories(auvhunt_run_flags PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_run_flags
  PUBLIC auvhunt_runs auvhunt_learner auvhunt_sim CLI11::CLI11
  PRIVATE auvhunt_geometry absl::strings absl::str_format)

add_library(auvhunt_cli_commands OBJECT
  main.cc
  cmd_compare.cc
  cmd_demos.cc
  cmd_eval.cc
  cmd_jobs.cc
  cmd_layout.cc
  cmd_layout_generate.cc
  cmd_layout_octomap.cc
  cmd_plot.cc
  cmd_predictors.cc
  cmd_remote_layout.cc
  cmd_run.cc
  cmd_train.cc
  cmd_view.cc
  demo_recording.cc
  env_stack.cc
  method_eval.cc
  methods.cc
  train_ranks.cc
  train_run.cc
  trajectory_saver.cc
  server_flags.cc
  stop_signals.cc
)
target_link_libraries(auvhunt_cli_commands PUBLIC auvhunt_run_flags auvhunt_viewer auvhunt_runs auvhunt_learner auvhunt_learner_service auvhunt_planning auvhunt_remote auvhunt_proto auvhunt_credentials gRPC::grpc++ auvhunt_sim auvhunt_geometry CLI11::CLI11
  nlohmann_json::nlohmann_json absl::strings absl::str_format)
target_compile_definitions(auvhunt_cli_commands PRIVATE
  AUVHUNT_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/clients/plot/auvhunt_plot.py")
# `auvhunt --version`
set_source_files_properties(main.cc PROPERTIES COMPILE_DEFINITIONS AUVHUNT_VERSION="${PROJECT_VERSION}")

add_executable(auvhunt)
target_link_libraries(auvhunt PRIVATE auvhunt_cli_commands auvhunt_torch_stubs)
add_executable(auvhunt-torch)
target_link_libraries(auvhunt-torch PRIVATE auvhunt_cli_commands auvhunt_learner_torch)
set_target_properties(auvhunt auvhunt-torch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# `auvhunt` hands torch commands over to it.
add_dependencies(auvhunt auvhunt-torch)
