# benchmarks (Google Benchmark), built in Release; not part of ctest
