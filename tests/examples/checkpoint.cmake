# Reliability CLI cases: checkpoint and restart (included from CMakeLists.txt; FDEM, CASE, OUT are set there).
set(SMALL_SCENE ${CMAKE_SOURCE_DIR}/tests/data/small_2d.yaml)
# kill -9 in the middle of a fracturing solve, restart: every frame, energy.csv, impactor.csv and
# the cracks bitwise those of an uninterrupted run (2 threads killed, 1 restarted); and a finished
# run extended with --restart --end-time bitwise the longer run.
add_test(NAME checkpoint_kill_restart_bitwise
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_kill_restart.sh ${FDEM} ${SMALL_SCENE}
                 ${OUT}/checkpoint_kill_restart)
# Missing, corrupt, truncated, foreign and other-format checkpoints, and the flags' mistakes: exit
# 2 naming the cause, the results folder unchanged.
add_test(NAME checkpoint_bad_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_bad_restart.sh ${FDEM} ${SMALL_SCENE}
                 ${OUT}/checkpoint_bad_restart)
# fdem run resumes a killed case's solve from its checkpoint (bitwise), and redoes it when the
# checkpoint cannot be used.
add_test(NAME checkpoint_workflow_resume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_workflow_resume.sh ${FDEM} ${SMALL_SCENE}
                 ${OUT}/checkpoint_workflow_resume)
set_tests_properties(checkpoint_kill_restart_bitwise checkpoint_bad_restart
                     checkpoint_workflow_resume
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
