# geometry: layouts, the OctoMap world, FCL collision checks, sonar ray casting.
# FCL and OctoMap types stay inside the .cc files.
add_library(auvhunt_geometry
  layout.cc
  layout_generator.cc
  ray_box.cc
  reach_ratio.cc
  scenarios.cc
  world.cc
)
target_include_directories(auvhunt_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_geometry
  PUBLIC auvhunt_common absl::status absl::statusor Eigen3::Eigen
  PRIVATE fcl ccd ${OCTOMAP_LIBRARIES} nlohmann_json::nlohmann_json absl::strings absl::str_format)
target_compile_definitions(auvhunt_geometry PRIVATE
  AUVHUNT_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# Generated layouts and their reach ratios must be the same on every machine
# (SPEC §11.2): no fused multiply-adds.
set_source_files_properties(layout_generator.cc reach_ratio.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
