# fdem — FEM-DEM simulation of laminated glass under hard-body impact.
cmake_minimum_required(VERSION 3.25)
project(fdem VERSION 0.1.0 LANGUAGES C CXX)  # C is needed by VTK's config

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)

option(FDEM_BUILD_TESTS "Build the test suite" ON)
option(FDEM_BUILD_BENCHMARKS "Build the benchmarks in tests/perf" ON)

include(FdemWarnings)

# Reliability builds (docs/reliability.md). Both flags go on every target, the libraries included,
# so that a bad access inside a reader is caught where it happens, not only in the test driver.
option(FDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (.ci/sanitize.sh)" OFF)
option(FDEM_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang; tests/fuzz/run_fuzzers.sh)" OFF)
if(FDEM_SANITIZE AND FDEM_FUZZ)
  message(FATAL_ERROR "FDEM_SANITIZE and FDEM_FUZZ are separate builds: the fuzz build sanitizes itself")
endif()
if(FDEM_SANITIZE)
  # No recovery: a UBSan report must fail the test that triggered it, not scroll past in its log.
  set(_fdem_sanitize -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${_fdem_sanitize})
  add_link_options(${_fdem_sanitize})
endif()
if(FDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FDEM_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # The libraries get the coverage instrumentation without libFuzzer's main; the fuzz targets
  # add -fsanitize=fuzzer themselves (tests/fuzz/CMakeLists.txt).
  # No recovery, as above: libFuzzer counts a UBSan report as a finding only if it aborts.
  set(_fdem_fuzz -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                 -fno-sanitize-recover=undefined)
  add_compile_options(${_fdem_fuzz})
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Gmsh REQUIRED)
# The rendering modules are for the report's pictures (postprocess/src/pictures.cpp); Debian's
# VTK renders through X only, hence X11 for HeadlessDisplay's check that a display answers.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel IOCore IOXML IOImage
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle
  ChartsCore RenderingContext2D RenderingContextOpenGL2 ViewsContext2D)
find_package(X11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(CGAL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED)

add_subdirectory(common)
add_subdirectory(preprocess)
add_subdirectory(solver)
add_subdirectory(postprocess)
add_subdirectory(workflows)

if(FDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
