# One GoogleTest binary per module, tests registered one by one.
function(auvhunt_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "AUVHUNT_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
endfunction()

add_subdirectory(geometry)
add_subdirectory(sim)
add_subdirectory(planning)
add_subdirectory(server)
add_subdirectory(learner)
add_subdirectory(cli)

# The Python plotting tool, on Debian's python3 (matplotlib, numpy).
add_test(NAME python_plot
  COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/clients/plot -p "test_*.py")
