# geometry: layouts, the OctoMap world, FCL collision checks, sonar ray casting.
# FCL and OctoMap types stay inside the .cc files.
add_library(auvhunt_geometry
  layout.cc
  ray_box.cc
  scenarios.cc
  world.cc
)
target_include_directories(auvhunt_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_geometry
  PUBLIC auvhunt_common absl::status absl::statusor Eigen3::Eigen
  PRIVATE fcl ccd ${OCTOMAP_LIBRARIES} nlohmann_json::nlohmann_json absl::strings absl::str_format)
target_compile_definitions(auvhunt_geometry PRIVATE
  AUVHUNT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
