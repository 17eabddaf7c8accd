auvhunt_test(cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES})
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(cli_test PRIVATE AUVHUNT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  AUVHUNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test auvhunt auvhunt-world)

# `train` on several ranks: processes of the real binaries on loopback.
auvhunt_test(train_ranks_test SOURCES train_ranks_test.cc LIBS nlohmann_json::nlohmann_json)
target_include_directories(train_ranks_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(train_ranks_test auvhunt)
