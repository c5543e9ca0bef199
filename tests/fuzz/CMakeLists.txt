# The fuzz targets of the input readers (docs/reliability.md). Each fuzz_<target>.cpp defines
# LLVMFuzzerTestOneInput; it is built twice:
# - replay_<target>: with replay_main.cpp, in every build (gcc is fine), run by ctest on the seed
#   corpus and on every crasher kept under regressions/<target>/;
# - fuzz_<target>: with libFuzzer, in the FDEM_FUZZ build only (clang; tests/fuzz/run_fuzzers.sh).
set(FDEM_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The library each reader lives in (with what it links).
set(fuzz_library_scene fdem_common)
set(fuzz_library_workflow fdem_workflows)
set(fuzz_library_msh fdem_solver)
set(fuzz_library_vtu fdem_postprocess)

# The seed inputs: the target's own corpus/ and the repository's inputs of that kind.
set(fuzz_seeds_scene ${FDEM_FUZZ_DIR}/corpus/scene ${CMAKE_SOURCE_DIR}/examples ${CMAKE_SOURCE_DIR}/tests/data)
set(fuzz_seeds_workflow ${FDEM_FUZZ_DIR}/corpus/workflow ${CMAKE_SOURCE_DIR}/tests/data/workflows
    ${CMAKE_SOURCE_DIR}/examples/interlayer_modulus_study.yaml ${CMAKE_SOURCE_DIR}/examples/verification.yaml)
set(fuzz_seeds_msh ${FDEM_FUZZ_DIR}/corpus/msh)
set(fuzz_seeds_vtu ${FDEM_FUZZ_DIR}/corpus/vtu)

foreach(target scene workflow msh vtu)
  set(inputs ${fuzz_seeds_${target}})
  if(IS_DIRECTORY ${FDEM_FUZZ_DIR}/regressions/${target})
    list(APPEND inputs ${FDEM_FUZZ_DIR}/regressions/${target})
  endif()

  add_executable(replay_${target} fuzz_${target}.cpp replay_main.cpp)
  target_link_libraries(replay_${target} PRIVATE ${fuzz_library_${target}} fdem_warnings)
  target_compile_definitions(replay_${target} PRIVATE
                             FDEM_FUZZ_WORKFLOW_DIR="${CMAKE_SOURCE_DIR}/tests/data/workflows")
  add_test(NAME replay_${target} COMMAND replay_${target} ${inputs})
  set_tests_properties(replay_${target} PROPERTIES TIMEOUT 120)

  if(FDEM_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE ${fuzz_library_${target}} fdem_warnings)
    target_compile_definitions(fuzz_${target} PRIVATE
                               FDEM_FUZZ_WORKFLOW_DIR="${CMAKE_SOURCE_DIR}/tests/data/workflows")
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
