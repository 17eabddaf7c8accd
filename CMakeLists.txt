cmake_minimum_required(VERSION 3.22)
project(auvhunt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUVHUNT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AUVHUNT_BUILD_BENCH "Build the Google Benchmark cases" ON)

# -Werror=switch: a switch over an enum that misses one of its values does not
# compile (learner/algorithm.h relies on it).
add_compile_options(-Wall -Wextra -Werror=switch)

# A sanitizer build (scripts/sanitize.sh): e.g. "address,undefined" or "thread".
set(AUVHUNT_SANITIZE "" CACHE STRING "sanitizers for every target (-fsanitize=...), empty = none")
if(AUVHUNT_SANITIZE)
  add_compile_options(-fsanitize=${AUVHUNT_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${AUVHUNT_SANITIZE})
endif()
# libFuzzer harnesses under fuzz/ (clang; scripts/fuzz.sh): every target is
# compiled with the fuzzer's coverage, only the harnesses link its main.
option(AUVHUNT_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(AUVHUNT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(absl REQUIRED)
find_package(fcl REQUIRED)
find_package(ccd REQUIRED)
find_package(octomap REQUIRED)
# Bullet in double precision (Debian's -float64 libraries): geometry's
# bounding-volume tree over large layouts.
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of bearer tokens (the learner service's run owners)
find_package(Torch REQUIRED)
# OMPL gives variables (OMPL_INCLUDE_DIRS, OMPL_LIBRARIES), not a target; its
# libraries name Boost serialization/filesystem/system (scripts/packages.txt).
find_package(ompl REQUIRED)

add_subdirectory(common)
add_subdirectory(geometry)
add_subdirectory(sim)
add_subdirectory(planning)
add_subdirectory(learner)
add_subdirectory(runs)
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(remote)
add_subdirectory(clients)

if(AUVHUNT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  add_subdirectory(clients/python)
endif()
if(AUVHUNT_FUZZ)
  add_subdirectory(fuzz)
endif()
if(AUVHUNT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
