# Benchmarks (Google Benchmark): figures for docs/performance.md, not timed tests. Build Release.
foreach(bench bench_meshing)
  add_executable(${bench} ${bench}.cpp)
  target_link_libraries(${bench} PRIVATE fdem_common fdem_preprocess benchmark::benchmark fdem_warnings)
endforeach()
