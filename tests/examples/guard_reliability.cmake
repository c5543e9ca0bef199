# Reliability CLI cases: guards (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
# Scenes in tests/data/guards/ that would never finish, write a frame every step or move faster
# than the contact search resolves: `fdem solve` refuses them before the first step (exit 2,
# naming the key) or, when only the run shows it, stops with the cause (exit 3).
set(GUARDS ${CMAKE_SOURCE_DIR}/tests/data/guards)
set(GUARD_MESH ${OUT}/solve_bad_mesh/mesh.msh)
foreach(case_and_key
        "contact_penalty_huge|solver.contact.penalty_factor: got 'dt = 0 s"
        "density_tiny|materials.glass: got 'dt = nan"
        "modulus_huge|materials.glass: got 'dt = nan"
        "time_step_tiny|solver.time_step: got"
        "end_time_huge|solver.end_time: got '1e\\+300 s'"
        "output_interval_tiny|solver.output_interval: got"
        "impactor_too_fast|impactor.velocity: got '1e\\+06 m/s', expected a speed the contact search resolves"
        "impactor_speed_of_light|impactor.velocity: got '3e\\+08 m/s'")
  string(REPLACE "|" ";" parts "${case_and_key}")
  list(GET parts 0 name)
  list(GET parts 1 pattern)
  add_test(NAME guard_solve_${name}
           COMMAND ${CASE} 2 "${pattern}" ${OUT}/guard_${name} -- ${FDEM} solve
                   ${GUARDS}/${name}.yaml --mesh ${GUARD_MESH} --out ${OUT}/guard_${name})
  set_tests_properties(guard_solve_${name} PROPERTIES FIXTURES_REQUIRED small_mesh TIMEOUT 60)
endforeach()
add_test(NAME guard_solve_runaway_stops_with_cause
         COMMAND ${CASE} 3 "the run stopped early: node [0-9]+ .* more than the contact buffer"
                 ${OUT}/guard_runaway -- ${FDEM} solve ${GUARDS}/runaway_gravity.yaml
                 --mesh ${GUARD_MESH} --out ${OUT}/guard_runaway)
set_tests_properties(guard_solve_runaway_stops_with_cause PROPERTIES FIXTURES_REQUIRED small_mesh TIMEOUT 60)

# `fdem check` refuses the same scenes on its estimate (the step, the buffer and the counts from
# the scene alone, workflows/src/run_cost.cpp), and prints what a run will cost.
foreach(case_and_key
        "contact_penalty_huge|solver.contact.penalty_factor: got"
        "modulus_huge|materials.glass: got"
        "time_step_tiny|solver.time_step: got"
        "end_time_huge|solver.end_time: got '1e\\+300 s'"
        "output_interval_tiny|solver.output_interval: got"
        "impactor_too_fast|impactor.velocity: got '1e\\+06 m/s'"
        "impactor_speed_of_light|impactor.velocity: got '3e\\+08 m/s'")
  string(REPLACE "|" ";" parts "${case_and_key}")
  list(GET parts 0 name)
  list(GET parts 1 pattern)
  add_test(NAME guard_check_${name}
           COMMAND ${CASE} 2 "${pattern}" ${OUT}/guard_check_${name} -- ${FDEM} check
                   ${GUARDS}/${name}.yaml --out ${OUT}/guard_check_${name})
endforeach()
add_test(NAME guard_check_cost_table_of_a_study
         COMMAND ${CASE} 0 "all 5 cases, one at a time +[0-9.]+ k +[0-9.]+ k +- +[0-9.]+ k +50 "
                 ${OUT}/guard_check_study -- ${FDEM} check ${CMAKE_SOURCE_DIR}/examples/interlayer_modulus_study.yaml)
add_test(NAME guard_check_cost_of_a_scene
         COMMAND ${CASE} 0 "step +about 3.[0-9]+ ns, 0.5 x the limit of the elements of"
                 ${OUT}/guard_check_scene -- ${FDEM} check ${CMAKE_SOURCE_DIR}/examples/laminate_2d_ball.yaml)
add_test(NAME guard_check_warns_of_a_1000_case_sweep
         COMMAND ${CASE} 0 "warning: all cases take up to [0-9.]+ h one at a time"
                 ${OUT}/guard_check_sweep -- ${FDEM} check ${GUARDS}/sweep_1000_cases.yaml)
set_tests_properties(guard_check_warns_of_a_1000_case_sweep PROPERTIES TIMEOUT 120)
# check --out makes its folder as the other commands do, and refuses a file in the way.
add_test(NAME guard_check_out_makes_the_folder
         COMMAND sh -c "rm -rf '${OUT}/guard_check_new' && '${FDEM}' check '${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml' --out '${OUT}/guard_check_new/a/b' && grep -q '\"cost\"' '${OUT}/guard_check_new/a/b/check.json'")
add_test(NAME guard_check_out_on_a_file
         COMMAND sh -c "mkdir -p '${OUT}' && touch '${OUT}/guard_check_file' && '${FDEM}' check '${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml' --out '${OUT}/guard_check_file'; test $? -eq 2")

# Threads that sleep while they wait (issue 15, defect 12): fdem sets OMP_WAIT_POLICY=PASSIVE for
# itself unless the user chose a policy, which is kept.
add_test(NAME guard_wait_policy_passive_by_default
         COMMAND ${CASE} 0 "OpenMP wait policy: PASSIVE \\(set by fdem\\)" ${OUT}/guard_wait1 --
                 env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT ${FDEM} -vv check ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml)
add_test(NAME guard_wait_policy_of_the_user_kept
         COMMAND ${CASE} 0 "OpenMP wait policy: ACTIVE \\(from the environment\\)" ${OUT}/guard_wait2 --
                 env OMP_WAIT_POLICY=ACTIVE ${FDEM} -vv check ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml)
add_test(NAME guard_solve_threads_limit
         COMMAND ${CASE} 2 "--threads" ${OUT}/guard_threads -- ${FDEM} solve
                 ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml --mesh ${GUARD_MESH} --threads 100000 --out ${OUT}/guard_threads)
set_tests_properties(guard_solve_threads_limit PROPERTIES FIXTURES_REQUIRED small_mesh)
