# Every tests/unit/test_*.cpp and tests/verification/test_*.cpp is one GoogleTest executable.
include(GoogleTest)
set(FDEM_TEST_LIBS fdem_common fdem_preprocess fdem_solver fdem_postprocess fdem_workflows)
# What the tests share (tests/common): a temporary folder, a scene meshed and read back, its model.
add_library(fdem_test_common STATIC ${CMAKE_CURRENT_SOURCE_DIR}/common/scene_mesh.cpp)
target_link_libraries(fdem_test_common PUBLIC fdem_common fdem_preprocess fdem_solver
                                       PRIVATE fdem_warnings)
file(GLOB FDEM_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/verification/test_*.cpp)
foreach(source ${FDEM_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${FDEM_TEST_LIBS} fdem_test_common GTest::gtest_main
                                        Eigen3::Eigen fdem_warnings)
  target_compile_definitions(${name} PRIVATE FDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             FDEM_BINARY="$<TARGET_FILE:fdem>")
  # The test drivers themselves at -O1 (the libraries they test keep the build type's -O3): their
  # GoogleTest macros compile in about half the time (21.7 s against 12.4 s for test_joints), and
  # a fresh clone's ./test.sh spends much of its build on the 39 test executables.
  target_compile_options(${name} PRIVATE -O1)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# The tests that count heap allocations replace the global operator new (tests/common).
foreach(name test_contact_detection test_no_allocation test_contact_detection3d)
  target_sources(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common/allocation_counter.cpp)
endforeach()

add_subdirectory(examples)
add_subdirectory(fuzz)  # replays of the fuzz targets' corpus and crashers (tests/fuzz/CMakeLists.txt)
if(FDEM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(perf)
endif()
