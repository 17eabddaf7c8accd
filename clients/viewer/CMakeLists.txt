# The episode viewer of `auvhunt view`: src/*.js (three.js, from the npm
# registry through package-lock.json) bundled by esbuild into one script that
# is compiled into the library, so every page the CLI writes is one
# self-contained file.
find_program(AUVHUNT_NODE NAMES node nodejs)
set(viewer_modules ${CMAKE_CURRENT_SOURCE_DIR}/node_modules)
if(NOT AUVHUNT_NODE OR NOT EXISTS ${viewer_modules}/esbuild/package.json
   OR NOT EXISTS ${viewer_modules}/three/package.json)
  message(FATAL_ERROR "clients/viewer: Node.js or the viewer's npm packages are missing; "
                      "run scripts/setup.sh (it installs nodejs and npm and runs "
                      "'npm ci' in clients/viewer)")
endif()

file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.css)
set(viewer_bundle ${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle.js)
add_custom_command(
  OUTPUT ${viewer_bundle}
  COMMAND ${AUVHUNT_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${viewer_bundle}
  DEPENDS ${viewer_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Bundling the episode viewer (three.js + clients/viewer/src) with esbuild"
  VERBATIM)

add_library(auvhunt_viewer viewer_page.cc viewer_bundle.cc ${viewer_bundle})
set_source_files_properties(viewer_bundle.cc PROPERTIES OBJECT_DEPENDS ${viewer_bundle})
target_compile_definitions(auvhunt_viewer PRIVATE AUVHUNT_VIEWER_BUNDLE="${viewer_bundle}")
target_link_libraries(auvhunt_viewer PUBLIC auvhunt_common PRIVATE nlohmann_json::nlohmann_json)
