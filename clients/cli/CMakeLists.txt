# The `auvhunt` command-line client: one binary, one file per subcommand.
add_executable(auvhunt
  main.cc
  cmd_layout.cc
)
target_link_libraries(auvhunt PRIVATE auvhunt_geometry CLI11::CLI11 absl::strings absl::str_format)
set_target_properties(auvhunt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
