cmake_minimum_required(VERSION 3.25)
project(lfd VERSION 0.1.0 LANGUAGES CXX)

# Portable by default (DESIGN.md, conventions): -O3 for a generic x86-64 baseline;
# LFD_NATIVE adds -march=native for a machine-specific build.
option(LFD_NATIVE "Build with -march=native" OFF)
option(LFD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LFD_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3")  # checks stay on in release: no -DNDEBUG games

add_compile_options(-Wall -Wextra)
if(LFD_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizers (DESIGN.md "Reliability rules"): LFD_SANITIZE=address,undefined builds everything
# instrumented (`make test-asan`, in its own build folder); undefined behaviour aborts rather
# than being reported and carried on.
set(LFD_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")
if(LFD_SANITIZE)
  add_compile_options(-fsanitize=${LFD_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=${LFD_SANITIZE})
endif()
# libFuzzer targets (fuzz/): clang only; every library gets coverage instrumentation, and the
# targets link libFuzzer's main. Combine with LFD_SANITIZE (as `make fuzz` does).
option(LFD_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(LFD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LFD_FUZZ needs clang (e.g. CXX=clang++-14); this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# The Leap service's WebSocket (interact/): websocketpp on standalone asio, both header-only.
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/client.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)

include(cmake/lfd_helpers.cmake)

if(LFD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(LFD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Where tests find the real external data (../shared/data beside the checkout).
set(LFD_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "shared external data")

add_subdirectory(src/lfd/util)
add_subdirectory(src/lfd/geometry)
add_subdirectory(src/lfd/display)
add_subdirectory(src/lfd/capture)
add_subdirectory(src/lfd/calibrate)
add_subdirectory(src/lfd/scene)
add_subdirectory(src/lfd/lightfield)
add_subdirectory(src/lfd/retarget)
add_subdirectory(src/lfd/emulate)
add_subdirectory(src/lfd/transmit)
add_subdirectory(src/lfd/cluster)
add_subdirectory(src/lfd/interact)
add_subdirectory(src/lfd/gl)
add_subdirectory(src/lfd/serve)
add_subdirectory(src/lfd/cli)
add_subdirectory(fuzz)
if(LFD_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(LFD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
