# server: the world service (hosts batched episodes) and its thin main.
add_library(auvhunt_server
  world_registry.cc
  world_service.cc
)
target_include_directories(auvhunt_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_server
  PUBLIC auvhunt_wire auvhunt_credentials auvhunt_sim gRPC::grpc++
  PRIVATE auvhunt_planning absl::strings absl::str_format absl::synchronization)

add_executable(auvhunt-world world_main.cc)
target_link_libraries(auvhunt-world PRIVATE auvhunt_server gRPC::grpc++_reflection CLI11::CLI11)
set_target_properties(auvhunt-world PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
