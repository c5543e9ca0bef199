# Reliability CLI cases: input (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
# Each reproduces a defect of issue 15 (items 3-6 and 10): hostile or mistaken input gets exit 2
# with the file, key path and expectation, and nothing is written.
set(BAD ${CMAKE_SOURCE_DIR}/tests/data/bad)
set(SMALL_SCENE ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml)

# Workflow files (fdem check and fdem run read them; `fdem run` must refuse before it takes its
# lock or creates a case folder, so the --out directory stays empty).
foreach(case
        "wf_latin1_name|name: got 'd\\\\xE9bonding', expected UTF-8 text"
        "wf_latin1_scene_path|:2:8: scene: got 'sm\\\\xE9ll_2d.yaml', expected UTF-8 text"
        "wf_override_index_overflow|:5:3: overrides.geometry.plies.99999999999999999999..thickness.*an index below 3"
        "wf_sweep_index_overflow|:5:5: sweep.parameters.geometry.plies.18446744073709551616..thickness.*an index below 3"
        "wf_threads_overflow|stages.solve.threads: got '4294967296', expected an integer >= 0 and <= 1024")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 pattern)
  add_test(NAME input_check_${name}
           COMMAND ${CASE} 2 "${pattern}" ${OUT}/input_check_${name} -- ${FDEM} check ${BAD}/${name}.yaml)
  add_test(NAME input_run_${name}
           COMMAND ${CASE} 2 "${pattern}" ${OUT}/input_run_${name} -- ${FDEM} run ${BAD}/${name}.yaml
                   --out ${OUT}/input_run_${name})
endforeach()

# Files that are no regular file, or too large, are refused before they are read: /dev/zero
# read until memory ran out, a FIFO blocked forever.
add_test(NAME input_check_dev_zero
         COMMAND ${CASE} 2 "/dev/zero: cannot read the file: it is a character device" ${OUT}/input_zero
                 -- ${FDEM} check /dev/zero)
add_test(NAME input_mesh_dev_zero
         COMMAND ${CASE} 2 "it is a character device" ${OUT}/input_mesh_zero
                 -- ${FDEM} mesh /dev/zero --out ${OUT}/input_mesh_zero)
add_test(NAME input_check_fifo
         COMMAND ${CASE} 2 "cannot read the file: it is a FIFO" ${OUT}/input_fifo_out
                 -- sh -c "rm -f \"$1\" && mkfifo \"$1\" && \"$0\" check \"$1\"; code=$?; rm -f \"$1\"; exit $code"
                 ${FDEM} ${OUT}/input_fifo.yaml)
add_test(NAME input_check_too_large
         COMMAND ${CASE} 2 "it has 16777217 bytes, more than the limit of 16 MiB" ${OUT}/input_big_out
                 -- sh -c "truncate -s 16777217 \"$1\" && \"$0\" check \"$1\"; code=$?; rm -f \"$1\"; exit $code"
                 ${FDEM} ${OUT}/input_big.yaml)
add_test(NAME input_solve_mesh_dev_zero
         COMMAND ${CASE} 2 "/dev/zero: cannot read the (mesh|file): it is a character device" ${OUT}/input_solve_zero
                 -- ${FDEM} solve ${SMALL_SCENE} --mesh /dev/zero --out ${OUT}/input_solve_zero)
add_test(NAME input_solve_mesh_fifo
         COMMAND ${CASE} 2 "input_fifo.msh: cannot read the (mesh|file): it is a FIFO" ${OUT}/input_solve_fifo
                 -- sh -c "rm -f \"$2\" && mkfifo \"$2\" && \"$0\" solve \"$1\" --mesh \"$2\" --out \"$3\"; code=$?; rm -f \"$2\"; exit $code"
                 ${FDEM} ${SMALL_SCENE} ${OUT}/input_fifo.msh ${OUT}/input_solve_fifo)
set_tests_properties(input_check_fifo input_solve_mesh_fifo input_check_dev_zero input_mesh_dev_zero
                     input_solve_mesh_dev_zero PROPERTIES TIMEOUT 30)

# A 1 MB value is echoed as 80 characters and its size (it was a 31 MB stderr line): the whole
# message stays under 1000 bytes.
string(REPEAT "m" 1000000 long_unit)
file(READ ${SMALL_SCENE} small_scene_text)
string(REPLACE "thickness: 0.76 mm}" "thickness: 0.76 ${long_unit}}" long_value_text "${small_scene_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/long_value.yaml "${long_value_text}")
add_test(NAME input_long_value_is_cut
         COMMAND ${CASE} 2 "got '0.76 m{75}… \\(1000005 bytes\\)'" ${OUT}/input_long
                 -- ${FDEM} check ${CMAKE_CURRENT_BINARY_DIR}/long_value.yaml)
add_test(NAME input_long_value_message_is_short
         COMMAND sh -c "bytes=$(\"$0\" check \"$1\" 2>&1 | wc -c); echo \"$bytes bytes\"; [ \"$bytes\" -gt 100 ] && [ \"$bytes\" -lt 1000 ]"
                 ${FDEM} ${CMAKE_CURRENT_BINARY_DIR}/long_value.yaml)
