# Tests of the fdem command line: each example's mesh stage, every bad-input case (exit 2, the key
# named, nothing written), help and version, and docs/input.md against the key table.
set(FDEM $<TARGET_FILE:fdem>)
set(CASE ${CMAKE_CURRENT_SOURCE_DIR}/cli_case.sh)
set(OUT ${CMAKE_BINARY_DIR}/test-out)

# An example's full-size mesh stage (every output there, every check passed) and its `fdem check`;
# examples3d.cmake calls it for the 3D examples it runs.
function(add_example_mesh_and_check example)
  add_test(NAME example_${example}_mesh
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_mesh_outputs.sh ${FDEM}
                   ${CMAKE_SOURCE_DIR}/examples/${example}.yaml ${OUT}/${example})
  set_tests_properties(example_${example}_mesh PROPERTIES TIMEOUT 300)
  add_test(NAME example_${example}_check
           COMMAND ${CASE} 0 "is valid" ${OUT}/check_${example} -- ${FDEM} check ${CMAKE_SOURCE_DIR}/examples/${example}.yaml)
endfunction()
foreach(example laminate_2d_ball laminate_3d_plate laminate_interlayer_stiff hertz_sphere_3d)
  add_example_mesh_and_check(${example})
endforeach()

file(STRINGS ${CMAKE_SOURCE_DIR}/tests/data/bad/EXPECTED bad_cases)
foreach(line ${bad_cases})
  string(REGEX MATCH "^[^ ]+" name "${line}")
  string(REGEX REPLACE "^[^ ]+ (.*)$" "\\1" pattern "${line}")
  add_test(NAME bad_input_mesh_${name}
           COMMAND ${CASE} 2 "${pattern}" ${OUT}/bad_${name} -- ${FDEM} mesh
                   ${CMAKE_SOURCE_DIR}/tests/data/bad/${name}.yaml --out ${OUT}/bad_${name})
  add_test(NAME bad_input_check_${name}
           COMMAND ${CASE} 2 "${pattern}" ${OUT}/badcheck_${name} -- ${FDEM} check
                   ${CMAKE_SOURCE_DIR}/tests/data/bad/${name}.yaml)
endforeach()
add_test(NAME bad_input_missing_file
         COMMAND ${CASE} 2 "cannot read" ${OUT}/missing -- ${FDEM} mesh /nonexistent.yaml --out ${OUT}/missing)
# A mesh that fails a check writes nothing, unless --keep-failed.
add_test(NAME failed_check_writes_nothing
         COMMAND ${CASE} 2 "failed its checks" ${OUT}/failed -- ${FDEM} mesh
                 ${CMAKE_SOURCE_DIR}/tests/data/failing_check.yaml --out ${OUT}/failed)

add_test(NAME cli_version COMMAND ${CASE} 0 "^fdem [0-9]+\\.[0-9]+\\.[0-9]+" ${OUT}/v -- ${FDEM} --version)
add_test(NAME cli_help COMMAND ${CASE} 0 "mesh.*check|check.*mesh" ${OUT}/h -- ${FDEM} --help)
add_test(NAME cli_help_lists_run COMMAND ${CASE} 0 "  run .*workflow" ${OUT}/h2 -- ${FDEM} --help)
add_test(NAME cli_mesh_help COMMAND ${CASE} 0 "--out" ${OUT}/h3 -- ${FDEM} mesh --help)
add_test(NAME cli_unknown_subcommand COMMAND ${CASE} 2 "" ${OUT}/h4 -- ${FDEM} simulate x.yaml)
add_test(NAME cli_mesh_needs_out COMMAND ${CASE} 2 "--out" ${OUT}/h5 -- ${FDEM} mesh ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml)
add_test(NAME cli_quiet_mesh COMMAND ${CASE} 0 "" ${OUT}/quiet -- ${FDEM} -q mesh ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml --out ${OUT}/quiet)
set_tests_properties(cli_quiet_mesh PROPERTIES FAIL_REGULAR_EXPRESSION "info:")

add_test(NAME docs_input_key_reference
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_schema_docs.sh ${FDEM} ${CMAKE_SOURCE_DIR}/docs/input.md)

# The solver on each example at a small size (coarser mesh, shorter run). The 0.3 mm joints need
# twice the glass's joint penalty, or the elastic range of their shear law (cohesion 400 MPa)
# would store more than half of G_II, which the model refuses.
add_test(NAME example_hertz_cylinder_2d_solve
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_example.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/hertz_cylinder_2d.yaml
                 ${OUT}/hertz_solve 1e-3 "s/element_size: 0.015 mm/element_size: 0.05 mm/" "s/end_time: 22 us/end_time: 6 us/")
# The example on its default mesh, as ./run.sh runs it, to 8 of its 20 us: both glass plies must
# crack (the outer under the ball from 1.3 us, the inner in bending from 5.7 us), with the ledger
# within 1 %. The whole 20 us is the example's own run (2.5 x longer).
add_test(NAME example_laminate_2d_ball_fractures
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_example.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/laminate_2d_ball.yaml
                 ${OUT}/ball_default 1e-2 "s/end_time: 20 us/end_time: 8 us/")
# The longest test by far: a COST makes a fresh build's ctest start it first, so the others run
# beside it instead of after it (a clean clone has no timing data to order by).
set_tests_properties(example_laminate_2d_ball_fractures PROPERTIES COST 1000)
add_test(NAME example_laminate_2d_ball_cracks
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_cracks.sh ${OUT}/ball_default/results outer inner)
set_tests_properties(example_laminate_2d_ball_cracks PROPERTIES DEPENDS example_laminate_2d_ball_fractures)
# The report of that run, as ./run.sh writes it: cracks in both plies, a measured cone, pictures.
add_test(NAME example_laminate_2d_ball_post
         COMMAND sh -c "\"$0\" post \"$1/results\" --out \"$1/report\" && \"$2\" \"$1/report\""
                 ${FDEM} ${OUT}/ball_default ${CMAKE_CURRENT_SOURCE_DIR}/check_report.sh)
set_tests_properties(example_laminate_2d_ball_post PROPERTIES DEPENDS example_laminate_2d_ball_fractures
                     ENVIRONMENT "POST_EXPECT_CONE=1;POST_CRACKED_PLIES=outer inner")
add_test(NAME example_laminate_interlayer_stiff_solve
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_example.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/laminate_interlayer_stiff.yaml
                 ${OUT}/stiff_solve 1e-2
                 "s/element_size: 0.15 mm, transition: 20 mm/element_size: 0.3 mm, transition: 15 mm/"
                 "s/end_time: 20 us/end_time: 8 us/" "s/penalty_factor: 50/penalty_factor: 100/")
add_test(NAME example_laminate_interlayer_stiff_cracks
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_cracks.sh ${OUT}/stiff_solve/results outer)
set_tests_properties(example_laminate_interlayer_stiff_cracks PROPERTIES DEPENDS
                     example_laminate_interlayer_stiff_solve)
set_tests_properties(example_hertz_cylinder_2d_solve
                     example_laminate_2d_ball_fractures example_laminate_interlayer_stiff_solve
                     PROPERTIES TIMEOUT 900)

# Bad input to `fdem solve`: exit 2, the problem named, nothing written.
set(SMALL ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml)
add_test(NAME solve_setup_mesh COMMAND ${FDEM} -q mesh ${SMALL} --out ${OUT}/solve_bad_mesh)
set_tests_properties(solve_setup_mesh PROPERTIES FIXTURES_SETUP small_mesh)
add_test(NAME bad_input_solve_missing_mesh
         COMMAND ${CASE} 2 "cannot read" ${OUT}/solve_bad1 -- ${FDEM} solve ${SMALL} --mesh /nonexistent.msh --out ${OUT}/solve_bad1)
add_test(NAME bad_input_solve_other_scene_mesh
         COMMAND ${CASE} 2 "plies" ${OUT}/solve_bad2 -- ${FDEM} solve ${CMAKE_SOURCE_DIR}/examples/hertz_cylinder_2d.yaml
                 --mesh ${OUT}/solve_bad_mesh/mesh.msh --out ${OUT}/solve_bad2)
add_test(NAME bad_input_solve_time_step_above_limit
         COMMAND ${CASE} 2 "solver.time_step.*stable limit" ${OUT}/solve_bad3 -- ${FDEM} solve
                 ${CMAKE_SOURCE_DIR}/tests/data/bad/solve_time_step.yaml --mesh ${OUT}/solve_bad_mesh/mesh.msh --out ${OUT}/solve_bad3)
add_test(NAME bad_input_solve_end_time
         COMMAND ${CASE} 2 "solver.end_time" ${OUT}/solve_bad4 -- ${FDEM} solve
                 ${CMAKE_SOURCE_DIR}/tests/data/bad/solve_end_time.yaml --mesh ${OUT}/solve_bad_mesh/mesh.msh --out ${OUT}/solve_bad4)
add_test(NAME bad_input_solve_poisson
         COMMAND ${CASE} 2 "materials.glass.nu" ${OUT}/solve_bad5 -- ${FDEM} solve
                 ${CMAKE_SOURCE_DIR}/tests/data/bad/solve_poisson.yaml --mesh ${OUT}/solve_bad_mesh/mesh.msh --out ${OUT}/solve_bad5)
add_test(NAME bad_input_solve_density
         COMMAND ${CASE} 2 "materials.glass.density" ${OUT}/solve_bad6 -- ${FDEM} solve
                 ${CMAKE_SOURCE_DIR}/tests/data/bad/solve_density.yaml --mesh ${OUT}/solve_bad_mesh/mesh.msh --out ${OUT}/solve_bad6)
set_tests_properties(bad_input_solve_other_scene_mesh bad_input_solve_time_step_above_limit bad_input_solve_end_time
                     bad_input_solve_poisson bad_input_solve_density PROPERTIES FIXTURES_REQUIRED small_mesh)

# A run that goes unstable stops with a message naming the cause and keeps its frames.
add_test(NAME solve_unstable_run_stops
         COMMAND ${CASE} 3 "stopped early.*(non-finite|energy balance|inverted)" ${OUT}/unstable -- ${FDEM} solve
                 ${CMAKE_SOURCE_DIR}/tests/data/unstable_forced_dt.yaml --mesh ${OUT}/solve_bad_mesh/mesh.msh --out ${OUT}/unstable)
add_test(NAME solve_unstable_run_keeps_frames
         COMMAND sh -c "grep -q '\"status\": \"stopped\"' ${OUT}/unstable/run.json && grep -q '<DataSet' ${OUT}/unstable/frames.pvd")
set_tests_properties(solve_unstable_run_stops PROPERTIES FIXTURES_REQUIRED small_mesh FIXTURES_SETUP unstable_run)
set_tests_properties(solve_unstable_run_keeps_frames PROPERTIES FIXTURES_REQUIRED unstable_run)

# `fdem post` end to end on a small fracturing run (small_2d with joints, a faster impactor), then
# the robustness cases on damaged copies of its results: exit 2 naming the file (and array), no
# report written; without cracks a valid report (no cracks, one piece per ply, no cone).
set(POST_CASE ${CMAKE_CURRENT_SOURCE_DIR}/post_case.sh)
set(POST_RESULTS ${OUT}/post_e2e/results)
add_test(NAME post_small_2d_fracture
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/post_example.sh ${FDEM} ${SMALL} ${OUT}/post_e2e
                 "s/fracture: false/fracture: true/" "s/velocity: 10 m\\/s/velocity: 30 m\\/s/"
                 "s/^solver:/solver:\\n  end_time: 10 us/")
set_tests_properties(post_small_2d_fracture PROPERTIES FIXTURES_SETUP post_results TIMEOUT 300)
# Everything shattered: weak glass (5 MPa, 0.5 J/m²) with joints through both glass plies; the
# report must still hold, with hundreds of glass pieces and the mass conserved.
add_test(NAME post_shattered
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/post_example.sh ${FDEM} ${SMALL} ${OUT}/post_shattered
                 "s/fracture: false/fracture: true/" "s/velocity: 10 m\\/s/velocity: 30 m\\/s/"
                 "s/^solver:/solver:\\n  end_time: 10 us/" "s/radius: 3 mm}/}/"
                 "s/tensile_strength: 45 MPa, fracture_energy_I: 8 J\\/m2/tensile_strength: 5 MPa, fracture_energy_I: 0.5 J\\/m2/")
set_tests_properties(post_shattered PROPERTIES ENVIRONMENT POST_MIN_GLASS_PIECES=200 TIMEOUT 300)
add_test(NAME post_bad_missing_dir
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad1 missing 2 "nonexistent.*not a directory")
add_test(NAME post_bad_empty_dir
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad2 empty 2 "results.*is empty")
add_test(NAME post_bad_no_pvd
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad3 no_pvd 2 "frames.pvd.*missing")
add_test(NAME post_bad_missing_frame
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad4 missing_frame 2 "frames.pvd.*frame_[0-9]+.vtu.*missing")
add_test(NAME post_bad_missing_array
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad5 missing_array 2 "frame_[0-9]+.vtu.*velocity")
add_test(NAME post_old_results
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_old old_results 0 "report in")
add_test(NAME post_bad_old_results_no_scene
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad_old old_results_no_scene 2 "frame_[0-9]+.vtu.*density")
add_test(NAME post_bad_wrong_type
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad6 wrong_type 2 "frame_[0-9]+.vtu.*ply")
add_test(NAME post_bad_missing_impactor_csv
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_bad7 missing_csv 2 "impactor.csv")
add_test(NAME post_no_cracks
         COMMAND ${POST_CASE} ${FDEM} ${POST_RESULTS} ${OUT}/post_nocracks no_cracks 0 "no cone")
set_tests_properties(post_bad_missing_dir post_bad_empty_dir post_bad_no_pvd post_bad_missing_frame
                     post_bad_missing_array post_bad_wrong_type post_bad_missing_impactor_csv
                     post_no_cracks post_old_results post_bad_old_results_no_scene
                     PROPERTIES FIXTURES_REQUIRED post_results)

# `fdem run`: a tiny 2-case workflow end to end and re-run (every stage skipped; a material change
# re-runs solve and post, not mesh), a failing case that does not stop the other, and a run killed
# mid-solve that resumes. Bad workflow input: exit 2, the key named, nothing written.
set(WORKFLOW_RUN ${CMAKE_CURRENT_SOURCE_DIR}/workflow_run.sh)
foreach(mode rerun failure resume)
  add_test(NAME workflow_run_${mode} COMMAND ${WORKFLOW_RUN} ${FDEM} ${SMALL} ${OUT}/workflow_${mode} ${mode})
  set_tests_properties(workflow_run_${mode} PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endforeach()
set(WORKFLOW_DATA ${CMAKE_SOURCE_DIR}/tests/data/workflows)
add_test(NAME workflow_bad_unknown_path
         COMMAND ${CASE} 2 "unknown_path.yaml:4.*materials.glas.E.*one of: glass, pvb, steel" ${OUT}/wf_bad1 --
                 ${FDEM} run ${WORKFLOW_DATA}/unknown_path.yaml --out ${OUT}/wf_bad1)
add_test(NAME workflow_bad_zip_lengths
         COMMAND ${CASE} 2 "sweep.combine.*equal length" ${OUT}/wf_bad2 --
                 ${FDEM} run ${WORKFLOW_DATA}/zip_lengths.yaml --out ${OUT}/wf_bad2)
add_test(NAME workflow_bad_case_scene
         COMMAND ${CASE} 2 "bad_case_scene.yaml:6.*impactor.velocity: got '-5 m/s'" ${OUT}/wf_bad3 --
                 ${FDEM} run ${WORKFLOW_DATA}/bad_case_scene.yaml --out ${OUT}/wf_bad3)
add_test(NAME workflow_check_bad_case
         COMMAND ${CASE} 2 "impactor.velocity: got '-5 m/s'" ${OUT}/wf_bad4 --
                 ${FDEM} check ${WORKFLOW_DATA}/bad_case_scene.yaml)
add_test(NAME workflow_check_valid
         COMMAND ${CASE} 0 "workflow 'tiny study' is valid: 3 case\\(s\\)" ${OUT}/wf_ok --
                 ${FDEM} check ${WORKFLOW_DATA}/tiny_study.yaml)
add_test(NAME workflow_run_on_a_scene
         COMMAND ${CASE} 2 "small_2d.yaml: is a scene, not a workflow" ${OUT}/wf_bad7 -- ${FDEM} run ${SMALL} --out ${OUT}/wf_bad7)
add_test(NAME workflow_run_needs_out
         COMMAND ${CASE} 2 "--out" ${OUT}/wf_bad5 -- ${FDEM} run ${WORKFLOW_DATA}/tiny_study.yaml)
add_test(NAME workflow_run_bad_from
         COMMAND ${CASE} 2 "--from" ${OUT}/wf_bad6 -- ${FDEM} run ${WORKFLOW_DATA}/tiny_study.yaml --out ${OUT}/wf_bad6 --from report)

# The workflow examples at a small size (each case a few seconds of solve): every stage of every
# case runs and the comparison lists them; the quickstart is also run twice (all skipped).
set(WORKFLOW_EXAMPLE ${CMAKE_CURRENT_SOURCE_DIR}/workflow_example.sh)
set(COARSE_OVERRIDES
    "s|^overrides:|overrides:\\n  mesh.impact_zone: {radius: 6 mm, element_size: 0.3 mm, transition: 15 mm}\\n  materials.glass.fracture.penalty_factor: 100|")
add_test(NAME example_quickstart_run
         COMMAND ${WORKFLOW_EXAMPLE} ${FDEM} ${CMAKE_SOURCE_DIR}/examples/quickstart.yaml ${OUT}/quickstart
                 "s/solver.end_time: 12 us/solver.end_time: 5 us/")
set_tests_properties(example_quickstart_run PROPERTIES ENVIRONMENT RERUN=1 TIMEOUT 600)
add_test(NAME example_small_missile_run
         COMMAND ${WORKFLOW_EXAMPLE} ${FDEM} ${CMAKE_SOURCE_DIR}/examples/small_missile.yaml ${OUT}/small_missile
                 "$ a overrides:\\n  solver.end_time: 4 us\\n  solver.output_interval: 1 us"
                 ${COARSE_OVERRIDES})
add_test(NAME example_interlayer_modulus_study_run
         COMMAND ${WORKFLOW_EXAMPLE} ${FDEM} ${CMAKE_SOURCE_DIR}/examples/interlayer_modulus_study.yaml
                 ${OUT}/interlayer_study
                 "s/solver.end_time: 30 us/solver.end_time: 4 us/"
                 "s/\\[\"1 MPa\", \"10 MPa\", \"100 MPa\", \"300 MPa\", \"1 GPa\"\\]/[\"1 MPa\", \"1 GPa\"]/"
                 "s/\\[200, 50, 50, 50, 50\\]/[200, 50]/"
                 "s/\\[0.4999167, 0.4991667, 0.4916667, 0.475, 0.4166667\\]/[0.4999167, 0.4166667]/"
                 ${COARSE_OVERRIDES})
set_tests_properties(example_small_missile_run example_interlayer_modulus_study_run PROPERTIES TIMEOUT 600)

# examples/verification.yaml at a tiny size (two cases per study, coarse, a few simulated
# microseconds): every study and case is in verification.md and .json with its figures and errors.
add_test(NAME example_verification_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verification_example.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples
                 ${OUT}/verification
                 "s/\\[\"0.08 mm\", \"0.04 mm\", \"0.02 mm\"\\]/[\"0.16 mm\", \"0.08 mm\"]/"
                 "s/solver.end_time: 24 us/solver.end_time: 5 us/"
                 "s/element_size: 0.04 mm/element_size: 0.16 mm/"
                 "s/\\[0.127, 1, 10, 100, 1000\\]/[0.127, 10]/"
                 "s/solver.end_time: 36 us/solver.end_time: 5 us/"
                 "s/\\[0.9, 0.45, 0.225, 0.1125\\]/[0.45, 0.225]/"
                 "s/element_size: 0.08 mm/element_size: 0.16 mm\\n      solver.end_time: 5 us/"
                 "s/\\[\"0.8 mm\", \"0.4 mm\", \"0.2 mm\"\\]/[\"0.8 mm\", \"0.4 mm\"]/"
                 "s/\\[\"0.18 mm\", \"0.09 mm\", \"0.045 mm\"\\]/[\"0.8 mm\", \"0.4 mm\"]/"
                 "s/solver.end_time: 8 us/solver.end_time: 2 us/")
set_tests_properties(example_verification_run PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# Reliability cases (bad and hostile input, output folders, stale output, physics guards): one
# file per area, each a list of command lines with their exit code and message.
include(${CMAKE_CURRENT_SOURCE_DIR}/input_reliability.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/output_reliability.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/guard_reliability.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/checkpoint.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/figures.cmake)

# The 3D Hertzian cone (issue 16): examples/hertz_cone_3d.yaml at 0.3 mm near the contact (the
# example's 0.2 mm costs 4 times more): report.json finds a cone and gives its angle against 22 deg
# (the angles at 0.3, 0.2 and 0.15 mm: docs/verification.md, "3D Hertzian cone", from
# tests/examples/run_studies.sh's committed results).
foreach(example hertz_cone_3d radial_cracks_3d)
  add_test(NAME example_${example}_check
           COMMAND ${CASE} 0 "is valid" ${OUT}/check_${example} -- ${FDEM} check ${CMAKE_SOURCE_DIR}/examples/${example}.yaml)
endforeach()
add_test(NAME example_hertz_cone_3d_cone
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cone3d_report.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/hertz_cone_3d.yaml
                 ${OUT}/hertz_cone_3d 1e-3 "s/element_size: 0.2 mm, transition/element_size: 0.3 mm, transition/")
set_tests_properties(example_hertz_cone_3d_cone PROPERTIES TIMEOUT 300)
# The 3D radial-crack sweep (issue 16): examples/radial_cracks_3d.yaml at 10 and 80 m/s, 4 us,
# 0.8 mm near the impact: every case reported with its radial count per ply (in the model and the
# full pane), at least one radial crack at 80 m/s (measured: none at 10 m/s, 1 in the model and 2
# in the full pane at 80 m/s). The full sweep's counts: docs/verification.md, "3D radial cracks
# against the impact speed". 19 s at a load average of 7 on 2 cores; 4 us, since at 3 us
# 80 m/s has no radial crack yet.
add_test(NAME example_radial_cracks_3d_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/radial3d_workflow.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/radial_cracks_3d.yaml
                 ${OUT}/radial_cracks_3d
                 "s/\\[\"10 m\\/s\", \"20 m\\/s\", \"40 m\\/s\", \"80 m\\/s\"\\]/[\"10 m\\/s\", \"80 m\\/s\"]/"
                 "s/end_time: 10 us/end_time: 4 us/"
                 "s/element_size: 0.6 mm, transition: 10 mm/element_size: 0.8 mm, transition: 6 mm/")
set_tests_properties(example_radial_cracks_3d_run PROPERTIES TIMEOUT 300 ENVIRONMENT "RADIAL_MIN_FASTEST=1")
include(${CMAKE_CURRENT_SOURCE_DIR}/examples3d.cmake)
