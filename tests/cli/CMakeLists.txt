auvhunt_test(cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES})
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(cli_test PRIVATE AUVHUNT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  AUVHUNT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test auvhunt auvhunt-world)
