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

find_package(Gmsh REQUIRED)
# The rendering modules are for the report's pictures (postprocess/src/pictures.cpp); Debian's
# VTK renders through X only, hence X11 for HeadlessDisplay's check that a display answers.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel IOXML IOImage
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
