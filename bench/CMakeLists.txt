# Google Benchmark cases for the hot paths (not tests: nothing asserts a time).
add_executable(geometry_bench geometry_bench.cc)
target_link_libraries(geometry_bench PRIVATE auvhunt_geometry fcl benchmark::benchmark_main)
set_target_properties(geometry_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE auvhunt_sim benchmark::benchmark_main)
set_target_properties(sim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(remote_bench remote_bench.cc)
target_link_libraries(remote_bench PRIVATE auvhunt_remote auvhunt_server benchmark::benchmark_main)
set_target_properties(remote_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(learner_bench learner_bench.cc)
target_link_libraries(learner_bench PRIVATE auvhunt_learner_torch benchmark::benchmark_main)
set_target_properties(learner_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(planning_bench planning_bench.cc)
target_link_libraries(planning_bench PRIVATE auvhunt_planning benchmark::benchmark_main)
set_target_properties(planning_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Not a Google Benchmark: concurrent clients against a running server
# (scripts/load.sh), for the load figure of BENCHMARKS.md.
add_executable(world_load world_load.cc)
target_link_libraries(world_load PRIVATE auvhunt_proto auvhunt_credentials gRPC::grpc++ CLI11::CLI11)
set_target_properties(world_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Data-parallel MAPPO's all-reduce between two processes on loopback.
add_executable(collective_bench collective_bench.cc)
target_link_libraries(collective_bench PRIVATE auvhunt_learner_torch benchmark::benchmark)
set_target_properties(collective_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
