# Benchmarks (Google Benchmark): figures for docs/performance.md, not timed tests (ctest never runs
# them). Build Release: tests/perf/run_benchmarks.sh builds them in build-release and writes their
# results to docs/results/<bench>.json, which the doc's marked figures quote (tests/docs/figures.py).
foreach(bench bench_meshing bench_element_forces bench_contact_detection bench_contact_detection3d
              bench_contact_forces3d bench_solver
              bench_tet_solver)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${bench}.cpp)
    add_executable(${bench} ${bench}.cpp)
    target_link_libraries(${bench} PRIVATE fdem_common fdem_preprocess fdem_solver benchmark::benchmark
                                           fdem_warnings)
  endif()
endforeach()
