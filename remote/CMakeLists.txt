# remote: the batched-environment interface implemented over gRPC (a client of
# the world service).
add_library(auvhunt_remote remote_batched_env.cc rendezvous_client.cc)
target_include_directories(auvhunt_remote PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_remote
  PUBLIC auvhunt_sim
  PRIVATE auvhunt_wire auvhunt_credentials gRPC::grpc++ absl::strings absl::str_format)
