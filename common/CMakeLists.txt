# Small shared pieces: status helpers and math utilities (header-only).
add_library(auvhunt_common INTERFACE)
target_include_directories(auvhunt_common INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(auvhunt_common INTERFACE absl::status absl::statusor absl::strings absl::str_format Eigen3::Eigen)
