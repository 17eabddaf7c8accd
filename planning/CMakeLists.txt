# planning: the OMPL baseline — validity checking on the world's geometry,
# path planning, and the planner hunters. OMPL and FCL types stay inside the
# .cc files.
add_library(auvhunt_planning
  path_planner.cc
  planner_policy.cc
  validity_checker.cc
)
target_include_directories(auvhunt_planning PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(auvhunt_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(auvhunt_planning
  PUBLIC auvhunt_sim auvhunt_geometry auvhunt_common absl::status absl::statusor
  PRIVATE ${OMPL_LIBRARIES} fcl ccd absl::strings absl::str_format)
