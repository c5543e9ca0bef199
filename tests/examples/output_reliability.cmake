# Reliability CLI cases: output (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
# Output folders that cannot be written (issue 15, defect 7), stale output that looks complete
# (defect 8) and the exit code of a solve that stops early. Each case takes a second or two: the
# scene is tests/data/small_2d.yaml cut to 2 us (reliability_setup.sh), or 500 us where a run is
# killed after its first frames.
set(REL ${CMAKE_CURRENT_SOURCE_DIR})
set(REL_FIXTURE ${OUT}/output_fixture)
add_test(NAME output_setup_fixture
         COMMAND ${REL}/reliability_setup.sh ${FDEM} ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml ${REL_FIXTURE})
set_tests_properties(output_setup_fixture PROPERTIES FIXTURES_SETUP output_fixture)
set(rel_tests)

# --out a file, under a file, a directory that refuses new files, or to be made in one: exit 2
# naming the path, before any work, nothing left (no REPORT.tmp-post).
foreach(stage mesh solve post)
  foreach(kind file under_file unwritable unwritable_parent)
    add_test(NAME output_${stage}_out_${kind}
             COMMAND ${REL}/reliability_out_dir.sh ${FDEM} ${REL_FIXTURE} ${OUT}/output_${stage}_${kind} ${stage} ${kind})
    list(APPEND rel_tests output_${stage}_out_${kind})
  endforeach()
endforeach()
# A post that fails after it began writing (a directory where report.json must go) removes its
# staging directory.
add_test(NAME output_post_failure_cleans_staging
         COMMAND ${REL}/reliability_post_cleanup.sh ${FDEM} ${REL_FIXTURE} ${OUT}/output_post_cleanup)
list(APPEND rel_tests output_post_failure_cleans_staging)

# A killed solve: run.json says `running`, and post refuses the folder (and one without run.json).
foreach(signal KILL TERM)
  add_test(NAME output_killed_solve_${signal}_post_refuses
           COMMAND ${REL}/reliability_killed_solve.sh ${FDEM} ${REL_FIXTURE} ${OUT}/output_killed_${signal} ${signal})
  list(APPEND rel_tests output_killed_solve_${signal}_post_refuses)
endforeach()
# A stopped solve exits 3 (kExitRunStopped); its report warns.
add_test(NAME output_stopped_solve_exit_3_report_warns
         COMMAND ${REL}/reliability_stopped_solve.sh ${FDEM} ${CMAKE_SOURCE_DIR}/tests/data/unstable_forced_dt.yaml
                 ${REL_FIXTURE} ${OUT}/output_stopped)
# A shorter solve into a longer one's folder leaves none of its frames or cracks.
add_test(NAME output_solve_replaces_longer_run
         COMMAND ${REL}/reliability_shorter_solve.sh ${FDEM} ${REL_FIXTURE} ${OUT}/output_shorter)
list(APPEND rel_tests output_stopped_solve_exit_3_report_warns output_solve_replaces_longer_run)
# A scene whose plies, span or impactor differ from its mesh's: exit 2.
foreach(kind ply_thickness span impactor_radius impactor_gap)
  add_test(NAME bad_input_solve_mesh_of_other_${kind}
           COMMAND ${REL}/reliability_scene_mismatch.sh ${FDEM} ${REL_FIXTURE} ${OUT}/output_mismatch_${kind} ${kind})
  list(APPEND rel_tests bad_input_solve_mesh_of_other_${kind})
endforeach()
set_tests_properties(${rel_tests} PROPERTIES FIXTURES_REQUIRED output_fixture)

# `fdem run`: a failed stage removes the later stages' outputs; SIGTERM and SIGINT leave a
# manifest that says `interrupted`, and exit 128 + N.
add_test(NAME workflow_failed_stage_removes_later_outputs
         COMMAND ${REL}/reliability_workflow_stale.sh ${FDEM} ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml ${OUT}/output_workflow_stale)
foreach(signal TERM INT)
  add_test(NAME workflow_run_${signal}_manifest_interrupted
           COMMAND ${REL}/reliability_workflow_signal.sh ${FDEM} ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml
                   ${OUT}/output_workflow_${signal} ${signal})
endforeach()
set_tests_properties(workflow_failed_stage_removes_later_outputs workflow_run_TERM_manifest_interrupted
                     workflow_run_INT_manifest_interrupted PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
