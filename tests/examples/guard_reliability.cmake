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
