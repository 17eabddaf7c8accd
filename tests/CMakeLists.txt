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
add_subdirectory(remote)
add_subdirectory(learner)
add_subdirectory(runs)
add_subdirectory(cli)

# The Python plotting tool, on Debian's python3 (matplotlib, numpy).
add_test(NAME python_plot
  COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/clients/plot -p "test_*.py")

# Evaluation, episode by episode, against results recorded before the
# environment described itself: scripted, OMPL and every exported actor.
add_test(NAME evaluation_golden
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden/evaluation_golden.py check)
set_tests_properties(evaluation_golden PROPERTIES
  ENVIRONMENT "AUVHUNT_BIN=${PROJECT_BINARY_DIR}/bin/auvhunt;PYTHONDONTWRITEBYTECODE=1;AUVHUNT_GOLDEN_JOBS=2"
  PROCESSORS 2
  TIMEOUT 900)

# Training, bit for bit: four short runs (SAC, MADDPG, DAgger on scripted-v2,
# MAPPO with the curriculum) against their recorded metrics and actors.
add_test(NAME training_golden
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden/training_golden.py check)
set_tests_properties(training_golden PROPERTIES
  ENVIRONMENT "AUVHUNT_BIN=${PROJECT_BINARY_DIR}/bin/auvhunt;PYTHONDONTWRITEBYTECODE=1;AUVHUNT_GOLDEN_JOBS=2"
  PROCESSORS 2
  TIMEOUT 300)

# The 3D episode viewer (auvhunt view) in a real browser: Debian's chromium,
# headless, driven by puppeteer-core from clients/viewer/node_modules.
add_test(NAME viewer_browser
  COMMAND ${AUVHUNT_NODE} ${PROJECT_SOURCE_DIR}/clients/viewer/test/browser_test.mjs
          --auvhunt ${PROJECT_BINARY_DIR}/bin/auvhunt --work ${CMAKE_CURRENT_BINARY_DIR}/viewer_browser)
set_tests_properties(viewer_browser PROPERTIES TIMEOUT 120)

# Every page and section of docs/ that the repository cites exists, and nothing
# cites a specification outside it.
add_test(NAME doc_links
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/doc_links.py --root ${PROJECT_SOURCE_DIR})

# No two rooms of a module include each other.
add_test(NAME include_ties
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/include_ties.py --root ${PROJECT_SOURCE_DIR})

# No function of the repository's C++ over 120 lines.
add_test(NAME function_lengths
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --limit 120)
