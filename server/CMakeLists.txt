# server: the world service (hosts batched episodes) and its thin main.
add_library(auvhunt_server
  world_registry.cc
  world_service.cc
)
target_include_directories(auvhunt_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_server
  PUBLIC auvhunt_wire auvhunt_credentials auvhunt_sim gRPC::grpc++
  PRIVATE auvhunt_planning auvhunt_predictor_slot absl::strings absl::str_format absl::synchronization)

# The rendezvous store of data-parallel training runs (served by their rank 0).
add_library(auvhunt_rendezvous rendezvous_service.cc)
target_include_directories(auvhunt_rendezvous PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_rendezvous
  PUBLIC auvhunt_proto auvhunt_credentials gRPC::grpc++ absl::synchronization
  PRIVATE absl::strings absl::time)

# What both mains do alike: signals, the listening port, a graceful stop.
add_library(auvhunt_serve serve.cc)
target_include_directories(auvhunt_serve PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_serve
  PUBLIC gRPC::grpc++
  PRIVATE gRPC::grpc++_reflection absl::synchronization absl::time)

add_executable(auvhunt-world world_main.cc)
target_link_libraries(auvhunt-world PRIVATE auvhunt_server auvhunt_serve CLI11::CLI11)
set_target_properties(auvhunt-world PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The learner service: runs `auvhunt train` / `auvhunt eval` as child jobs,
# so it links neither torch nor the learner (only the torch-free ladders).
add_library(auvhunt_learner_service
  child_processes.cc
  job_requests.cc
  learner_evaluate.cc
  learner_service.cc
  run_store.cc
)
target_include_directories(auvhunt_learner_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_learner_service
  PUBLIC auvhunt_proto auvhunt_credentials auvhunt_common gRPC::grpc++ absl::synchronization absl::time
  PRIVATE auvhunt_run_flags auvhunt_geometry auvhunt_curriculum auvhunt_algorithm auvhunt_runs nlohmann_json::nlohmann_json absl::strings
          absl::str_format OpenSSL::Crypto)

add_executable(auvhunt-learner learner_main.cc)
target_link_libraries(auvhunt-learner PRIVATE auvhunt_learner_service auvhunt_serve CLI11::CLI11)
set_target_properties(auvhunt-learner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Its jobs run the CLI.
add_dependencies(auvhunt-learner auvhunt)
# `--version` of both services
set_source_files_properties(world_main.cc learner_main.cc PROPERTIES
  COMPILE_DEFINITIONS AUVHUNT_VERSION="${PROJECT_VERSION}")
