# libFuzzer harnesses (clang only): scripts/fuzz.sh builds and runs them.
function(auvhunt_fuzzer name)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

auvhunt_fuzzer(layout_fuzz auvhunt_geometry)
auvhunt_fuzzer(config_fuzz auvhunt_wire auvhunt_geometry)
auvhunt_fuzzer(step_fuzz auvhunt_server auvhunt_wire gRPC::grpc++)
