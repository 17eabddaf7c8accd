# RemoteBatchedEnv against real auvhunt-world processes (the helper that
# starts them is tests/server/server_process.h).
auvhunt_test(remote_test
  SOURCES remote_batched_env_test.cc
  LIBS auvhunt_remote auvhunt_sim)
target_include_directories(remote_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(remote_test auvhunt-world)
