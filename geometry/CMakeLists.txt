# geometry: layouts, the OctoMap world, FCL collision checks, sonar ray casting.
# FCL, OctoMap and Bullet types stay inside the .cc files.
add_library(auvhunt_geometry
  box_grid.cc
  box_tree.cc
  obstacle_field.cc
  obstacle_motion.cc
  octomap_boxes.cc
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
# Bullet's double-precision build: its headers must see the same define.
list(TRANSFORM BULLET_INCLUDE_DIRS PREPEND "${BULLET_ROOT_DIR}/")
set_source_files_properties(box_tree.cc PROPERTIES
  INCLUDE_DIRECTORIES "${BULLET_INCLUDE_DIRS}" COMPILE_DEFINITIONS BT_USE_DOUBLE_PRECISION)
target_link_libraries(auvhunt_geometry PRIVATE BulletCollision-float64 LinearMath-float64)
# Generated layouts and their reach ratios must be the same on every machine
# (docs/layouts.md#generated-layouts): no fused multiply-adds.
set_source_files_properties(layout_generator.cc reach_ratio.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
