auvhunt_test(geometry_test
  SOURCES layout_test.cc world_test.cc sonar_test.cc scenarios_test.cc reach_ratio_test.cc
    layout_generator_test.cc bullet_backend_test.cc obstacle_motion_test.cc box_grid_test.cc
    octomap_boxes_test.cc
  LIBS auvhunt_geometry fcl ${OCTOMAP_LIBRARIES})
target_compile_definitions(geometry_test PRIVATE
  AUVHUNT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios"
  AUVHUNT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/testdata")
