cmake_minimum_required(VERSION 3.25)
project(hdtrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HDTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HDTRACK_BUILD_TESTS "Build tests and benchmarks" ${PROJECT_IS_TOP_LEVEL})
# Machine-specific code is opt-in: empty builds for the compiler's default target (what a
# parent project or a distribution package gets); the presets set x86-64-v2. Programs
# using the installed libraries need no such flag (v2 adds no wider vectors than Eigen's
# default SSE2 layout; with an AVX level, build the users of the headers with it too).
set(HDTRACK_MARCH "" CACHE STRING "-march= value for hdtrack's own code (e.g. x86-64-v2, native; empty: none)")
option(HDTRACK_FUZZ "Build only the readers' libFuzzer targets (fuzz/), with clang, ASan and UBSan" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O2)
endif()
if(HDTRACK_MARCH)
  add_compile_options(-march=${HDTRACK_MARCH})
endif()
if(HDTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HDTRACK_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
  endif()
  # Everything instrumented for coverage; UB aborts so libFuzzer records it as a finding.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HDTRACK_SANITIZE)
  # UB aborts (a report fails its test even without UBSAN_OPTIONS). The asan preset's
  # flags are -O1 -g1 -fno-var-tracking with asserts on (cold-build cost: docs/BENCHMARKS.md).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d video)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Where the shared real data lives (../shared/data beside the repository);
# tests that need it skip with a message when it is absent. HDTRACK_DATA overrides at run time.
set(HDTRACK_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared motion-capture and calibration data")

include(GNUInstallDirs)
include(cmake/HdtrackBuildSpeed.cmake)  # unity builds, precompiled headers
# One version, from project(): the binary's --version and the CMake package.
include(cmake/HdtrackLibrary.cmake)
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/include/hdtrack/core/util/version.h @ONLY)

add_subdirectory(core)
add_subdirectory(calibration)
if(HDTRACK_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(segmentation)
add_subdirectory(render)
add_subdirectory(app)

include(cmake/HdtrackPackage.cmake)

if(HDTRACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests)
endif()
